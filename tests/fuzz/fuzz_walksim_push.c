/* stride — fuzz target: walksim's --push schedule parser (sil/walksim/walksim_push.h
 * walksim_push_parse), fed the raw bytes of a file (no NUL terminator: the parser is given the
 * length). Byte 0 of the input picks the capacity, 1..WALKSIM_MAX_PUSH commands, so -ENOSPC is
 * reached with short inputs too.
 *
 * Checked beyond "no crash" (ASan catches a read past the length):
 *   - a refusal is -EINVAL or -ENOSPC (only with more than cap commands' lines) with *line a
 *     line of the text (1-based), and the output array and count untouched;
 *   - an accepted file gives at most cap commands, times finite, >= 0 and not decreasing,
 *     numbers finite, a stop only as the last command and with a zero step;
 *   - parsing it again gives the same commands, and so does the text the commands print to
 *     (each number with 17 significant digits, one command a line): the schedule round-trips.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_check.h"
#include "walksim_push.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static walksim_push_t p1[WALKSIM_MAX_PUSH], p2[WALKSIM_MAX_PUSH], p0[WALKSIM_MAX_PUSH];
static char text2[WALKSIM_MAX_PUSH * 128u];

static int same(const walksim_push_t *a, const walksim_push_t *b)
{
    return memcmp(&a->t_s, &b->t_s, sizeof a->t_s) == 0 && a->stop == b->stop &&
           memcmp(&a->cmd.length_m, &b->cmd.length_m, sizeof(double)) == 0 &&
           memcmp(&a->cmd.lateral_m, &b->cmd.lateral_m, sizeof(double)) == 0 &&
           memcmp(&a->cmd.turn_rad, &b->cmd.turn_rad, sizeof(double)) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1u || size - 1u > 65536u) {
        return 0;
    }
    const unsigned cap = 1u + data[0] % WALKSIM_MAX_PUSH;
    const char *text = (const char *)data + 1;
    const size_t len = size - 1u;
    unsigned lines = 1u;
    for (size_t i = 0; i < len; i++) {
        lines += text[i] == '\n' ? 1u : 0u;
    }
    memset(p0, 0x5a, sizeof p0);
    memcpy(p1, p0, sizeof p1);
    unsigned n = 0xdeadu, line = 0xdeadu;
    const int err = walksim_push_parse(text, len, p1, cap, &n, &line);
    if (err != 0) {
        FUZZ_CHECK(err == -EINVAL || (err == -ENOSPC && lines > cap)); /* a line per command */
        FUZZ_CHECK(line >= 1u && line <= lines);
        FUZZ_CHECK(n == 0xdeadu && memcmp(p1, p0, sizeof p1) == 0);
        return 0;
    }
    FUZZ_CHECK(n <= cap);
    for (unsigned i = 0; i < n; i++) {
        const walksim_push_t *c = &p1[i];
        FUZZ_CHECK(isfinite(c->t_s) && c->t_s >= 0.0 && (i == 0 || c->t_s >= p1[i - 1u].t_s));
        FUZZ_CHECK(c->stop == 0 || c->stop == 1);
        FUZZ_CHECK(!c->stop || i + 1u == n);
        FUZZ_CHECK(isfinite(c->cmd.length_m) && isfinite(c->cmd.lateral_m) && isfinite(c->cmd.turn_rad));
        FUZZ_CHECK(!c->stop || (c->cmd.length_m == 0.0 && c->cmd.lateral_m == 0.0 && c->cmd.turn_rad == 0.0));
    }
    for (unsigned i = n; i < WALKSIM_MAX_PUSH; i++) { /* nothing written past the count */
        FUZZ_CHECK(memcmp(&p1[i], &p0[i], sizeof p1[i]) == 0);
    }
    unsigned n2 = 0, line2 = 0;
    FUZZ_CHECK(walksim_push_parse(text, len, p2, cap, &n2, &line2) == 0 && n2 == n);
    for (unsigned i = 0; i < n; i++) {
        FUZZ_CHECK(same(&p1[i], &p2[i]));
    }
    size_t k = 0;
    for (unsigned i = 0; i < n; i++) {
        const walksim_push_t *c = &p1[i];
        const int w = c->stop ? snprintf(text2 + k, sizeof text2 - k, "%.17g stop\n", c->t_s)
                              : snprintf(text2 + k, sizeof text2 - k, "%.17g step %.17g %.17g %.17g\n", c->t_s,
                                         c->cmd.length_m, c->cmd.lateral_m, c->cmd.turn_rad);
        FUZZ_CHECK(w > 0 && (size_t)w < sizeof text2 - k);
        k += (size_t)w;
    }
    FUZZ_CHECK(walksim_push_parse(text2, k, p2, cap, &n2, &line2) == 0 && n2 == n);
    for (unsigned i = 0; i < n; i++) {
        FUZZ_CHECK(same(&p1[i], &p2[i]));
    }
    return 0;
}
