/* stride — fuzz target: the step-file parser (firmware/core/scenario.h scenario_parse_steps),
 * fed the raw bytes of a file (no NUL terminator: the parser is given the length).
 *
 * Checked beyond "no crash" (ASan catches a read past the length):
 *   - a refusal is -EINVAL, -ERANGE or -ENOSPC with *err_line a line of the text (1-based);
 *   - an accepted file is inside the ranges the header gives: at most STRIDE_MAX_STEPS steps,
 *     each within the gait limits, t_single_s, t_double_s and z_c_m in (0, 10], pauses in
 *     [0, 3600] s and only after a step; parsing it again gives the same scenario, byte for byte;
 *   - an accepted file is one the pattern generator takes: scenario_queue succeeds.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_check.h"
#include "gait.h"
#include "scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static scenario_t s1, s2;
static gait_t g;

static int in_0_10(double x)
{
    return isfinite(x) && x > 0.0 && x <= 10.0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 65536u) {
        return 0;
    }
    const char *text = (const char *)data;
    const uint32_t len = (uint32_t)size;
    uint32_t lines = 1u;
    for (size_t i = 0; i < size; i++) {
        lines += data[i] == '\n' ? 1u : 0u;
    }
    memset(&s1, 0x5a, sizeof s1);
    uint32_t err_line = 0xdeadu;
    const int err = scenario_parse_steps(text, len, &s1, &err_line);
    if (err != 0) {
        FUZZ_CHECK(err == -EINVAL || err == -ERANGE || err == -ENOSPC);
        FUZZ_CHECK(err_line >= 1u && err_line <= lines);
        return 0;
    }
    FUZZ_CHECK(s1.n_steps <= STRIDE_MAX_STEPS);
    const gait_params_t *p = &s1.gait;
    FUZZ_CHECK(in_0_10(p->t_single_s) && in_0_10(p->t_double_s) && in_0_10(p->z_c_m));
    for (uint32_t i = 0; i < STRIDE_MAX_STEPS; i++) {
        const double pause = s1.pause_after_s[i];
        FUZZ_CHECK(isfinite(pause) && pause >= 0.0 && pause <= 3600.0);
        FUZZ_CHECK(i < s1.n_steps || !(pause > 0.0));
    }
    for (uint32_t i = 0; i < s1.n_steps; i++) {
        const gait_step_cmd_t *c = &s1.steps[i];
        FUZZ_CHECK(isfinite(c->length_m) && fabs(c->length_m) <= p->max_length_m);
        FUZZ_CHECK(isfinite(c->lateral_m) && fabs(c->lateral_m) <= p->max_lateral_m);
        FUZZ_CHECK(isfinite(c->turn_rad) && fabs(c->turn_rad) <= p->max_turn_rad);
    }
    memset(&s2, 0x5a, sizeof s2); /* the same fill: padding need not be written */
    uint32_t err_line2 = 0u;
    FUZZ_CHECK(scenario_parse_steps(text, len, &s2, &err_line2) == 0);
    FUZZ_CHECK(memcmp(&s1, &s2, sizeof s1) == 0);
    FUZZ_CHECK(gait_init(&g, &s1.gait, s1.start_x_m, s1.start_y_m, s1.start_yaw_rad,
                         s1.t_walk_s) == 0);
    FUZZ_CHECK(scenario_queue(&s1, &g) == 0);
    return 0;
}
