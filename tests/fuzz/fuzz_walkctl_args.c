/* stride — fuzz target: walkctl's option parser (firmware/walkctl/walkctl.h
 * walkctl_parse_args), fed a command line: the input split at NUL bytes into at most 24
 * arguments after "walkctl".
 *
 * Checked beyond "no crash": the result is 0 or 2; an accepted command line is inside the
 * ranges the options state (rate 1..20000 Hz, bitrate 10000..1000000, prio 0..99, cpu -1..1023,
 * gain scales 0..10, torso-k >= 0, duration 0..86400 s, sync timeout 1..600000 ms, ff and stab
 * known values), names 1..STRIDE_MAX_BUSES non-empty CAN interfaces inside can_list or none with
 * --loopback (unless --help), takes commands only with --key or with --insecure-commands on a
 * URL that stays on the machine (tlm_auth.h), and parsing it again gives the same options (the
 * interface names at the same places of can_list).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_check.h"
#include "tlm_auth.h"
#include "walkctl.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_ARGS_MAX 24u

static char buf[4096 + 1];

static int in(double x, double lo, double hi)
{
    return isfinite(x) && x >= lo && x <= hi;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > sizeof buf - 1u) {
        return 0;
    }
    static char prog[] = "walkctl";
    char *argv[FUZZ_ARGS_MAX + 2u];
    memcpy(buf, data, size);
    buf[size] = '\0';
    int argc = 0;
    argv[argc++] = prog;
    size_t i = 0;
    while (i < size && argc < (int)FUZZ_ARGS_MAX + 1) {
        argv[argc++] = buf + i;
        i += strlen(buf + i) + 1u;
    }
    argv[argc] = NULL;
    char *argv2[FUZZ_ARGS_MAX + 2u];
    memcpy(argv2, argv, sizeof argv);

    walkctl_opts_t o, o2;
    memset(&o, 0x5a, sizeof o);
    const int rc = walkctl_parse_args(argc, argv, &o);
    FUZZ_CHECK(rc == 0 || rc == 2);
    if (rc != 0) {
        return 0;
    }
    memset(&o2, 0x5a, sizeof o2);
    FUZZ_CHECK(walkctl_parse_args(argc, argv2, &o2) == 0);
    FUZZ_CHECK(o2.n_can == o.n_can && o.n_can <= STRIDE_MAX_BUSES);
    for (unsigned k = 0; k < STRIDE_MAX_BUSES; k++) { /* into each one's own can_list */
        FUZZ_CHECK(k >= o.n_can || o2.ifname[k] - o2.can_list == o.ifname[k] - o.can_list);
        o2.ifname[k] = o.ifname[k]; /* beyond n_can: left from an earlier --can, unused */
    }
    FUZZ_CHECK(memcmp(&o, &o2, sizeof o) == 0);
    if (o.help) {
        return 0;
    }
    FUZZ_CHECK(in(o.rate_hz, 1.0, 20000.0));
    FUZZ_CHECK(o.bitrate_bps >= 10000u && o.bitrate_bps <= 1000000u);
    FUZZ_CHECK(o.prio >= 0 && o.prio <= 99 && o.cpu >= -1 && o.cpu <= 1023);
    FUZZ_CHECK(in(o.kp_scale, 0.0, 10.0) && in(o.kd_scale, 0.0, 10.0));
    FUZZ_CHECK(in(o.torso_k, 0.0, 1e6) && in(o.duration_s, 0.0, 86400.0));
    FUZZ_CHECK(o.sync_timeout_ms >= 1 && o.sync_timeout_ms <= 600000);
    FUZZ_CHECK(o.ff == WALKCTL_FF_DYNAMICS || o.ff == WALKCTL_FF_GRAVITY || o.ff == WALKCTL_FF_NONE);
    FUZZ_CHECK(o.stab >= -1 && o.stab <= 1);
    FUZZ_CHECK(o.n_can <= STRIDE_MAX_BUSES && (o.loopback != 0) == (o.n_can == 0u));
    FUZZ_CHECK(memchr(o.can_list, '\0', sizeof o.can_list) != NULL || o.n_can == 0u);
    for (unsigned k = 0; k < o.n_can; k++) {
        FUZZ_CHECK(o.ifname[k] >= o.can_list && o.ifname[k] < o.can_list + sizeof o.can_list);
        FUZZ_CHECK(o.ifname[k][0] != '\0');
    }
    FUZZ_CHECK(!(o.scenario != NULL && o.steps_file != NULL));
    FUZZ_CHECK(!o.commands || (o.key_file != NULL && !o.insecure_commands) ||
               (o.key_file == NULL && o.insecure_commands && tlm_url_local(o.lcm_url)));
    FUZZ_CHECK(o.commands || (o.key_file == NULL && !o.insecure_commands));
    return 0;
}
