/* stride — fuzz target: walksim's option parser (sil/walksim/walksim_opts.h
 * walksim_parse_args), fed a command line: the input split at NUL bytes into at most 32
 * arguments after "walksim".
 *
 * Checked beyond "no crash":
 *   - the result is 0 or -EINVAL; a refusal leaves the options byte-identical;
 *   - an accepted line (but for --help) is inside the ranges --help states (traj and LCM every
 *     1..1000000 ticks, rate 50..20000 Hz, substeps 1..100, timeout 1..600000 ms, idle and start
 *     0.01..86400 s, max 0.001..86400 s, watchdog 1..60000 ms, gain scales 0..10, stab-tc 0 or
 *     0.01..10 s, stab-hip 0..500 N m), names exactly one of --can and --inproc and of --scenario
 *     and --steps, --push only with --inproc and --realtime only with --can, and every string
 *     it keeps is one of the arguments;
 *   - parsing it again gives the same options, byte for byte.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_check.h"
#include "walksim_opts.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_ARGS_MAX 32u

static char buf[4096 + 1];
static char *argv[FUZZ_ARGS_MAX + 2u];
static int argc;

static int in(double x, double lo, double hi)
{
    return isfinite(x) && x >= lo && x <= hi;
}

/* NULL or one of the arguments (not the program's name). */
static int arg_or_null(const char *s)
{
    if (s == NULL) {
        return 1;
    }
    for (int k = 1; k < argc; k++) {
        if (s == argv[k]) {
            return 1;
        }
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > sizeof buf - 1u) {
        return 0;
    }
    static char prog[] = "walksim";
    memcpy(buf, data, size);
    buf[size] = '\0';
    argc = 0;
    argv[argc++] = prog;
    size_t i = 0;
    while (i < size && argc < (int)FUZZ_ARGS_MAX + 1) {
        argv[argc++] = buf + i;
        i += strlen(buf + i) + 1u;
    }
    argv[argc] = NULL;

    walksim_opts_t o, o0, o2;
    memset(&o0, 0x5a, sizeof o0);
    o = o0;
    const int rc = walksim_parse_args(argc, argv, &o);
    FUZZ_CHECK(rc == 0 || rc == -EINVAL);
    if (rc != 0) {
        FUZZ_CHECK(memcmp(&o, &o0, sizeof o) == 0);
        return 0;
    }
    memset(&o2, 0x5a, sizeof o2);
    FUZZ_CHECK(walksim_parse_args(argc, argv, &o2) == 0);
    FUZZ_CHECK(memcmp(&o, &o2, sizeof o) == 0);
    if (o.help) {
        return 0;
    }
    FUZZ_CHECK(o.traj_every >= 1u && o.traj_every <= 1000000u);
    FUZZ_CHECK(o.lcm_every >= 1u && o.lcm_every <= 1000000u);
    FUZZ_CHECK(in(o.rate_hz, 50.0, 20000.0) && o.substeps >= 1u && o.substeps <= 100u);
    FUZZ_CHECK(o.timeout_ms >= 1u && o.timeout_ms <= 600000u);
    FUZZ_CHECK(in(o.idle_s, 0.01, 86400.0) && in(o.start_s, 0.01, 86400.0) && in(o.max_s, 0.001, 86400.0));
    FUZZ_CHECK(o.watchdog_ms >= 1u && o.watchdog_ms <= 60000u);
    FUZZ_CHECK(in(o.kp_scale, 0.0, 10.0) && in(o.kd_scale, 0.0, 10.0));
    FUZZ_CHECK(!(o.stab_tc_s > 0.0 || o.stab_tc_s < 0.0) || in(o.stab_tc_s, 0.01, 10.0));
    FUZZ_CHECK(in(o.stab_hip_Nm, 0.0, 500.0));
    FUZZ_CHECK((o.inproc != 0) != (o.can_list != NULL));
    FUZZ_CHECK((o.scenario != NULL) != (o.steps_file != NULL));
    FUZZ_CHECK(o.push_file == NULL || o.inproc);
    FUZZ_CHECK(!(o.realtime && o.inproc));
    FUZZ_CHECK(arg_or_null(o.can_list) && arg_or_null(o.scenario) && arg_or_null(o.steps_file));
    FUZZ_CHECK(arg_or_null(o.results) && arg_or_null(o.traj) && arg_or_null(o.snap));
    FUZZ_CHECK(arg_or_null(o.snap_times) && arg_or_null(o.lcm_url) && arg_or_null(o.push_file));
    FUZZ_CHECK(arg_or_null(o.world));
    FUZZ_CHECK(o.progress == NULL || !strcmp(o.progress, "off") || (arg_or_null(o.progress) &&
               (!strcmp(o.progress, "auto") || !strcmp(o.progress, "tty") || !strcmp(o.progress, "lines"))));
    FUZZ_CHECK(!(o.progress_every_s > 0.0 || o.progress_every_s < 0.0) || in(o.progress_every_s, 0.05, 3600.0));
    return 0;
}
