/* stride — fuzz target: the world-file parser (sil/sim/sim_worldfile.h sim_worldfile_parse),
 * fed the bytes of a file. The loader refuses NUL bytes before parsing, so the text is cut at
 * the first NUL and terminated; byte 0 of the input picks the size of the error buffer (1..256)
 * so the message's truncation is exercised too.
 *
 * Checked beyond "no crash":
 *   - a refusal is -EINVAL, leaves *w byte-identical, and writes a NUL-terminated message
 *     inside the buffer that starts "NAME:LINE: " (as much of it as fits);
 *   - an accepted file gives counts within SIM_WF_MAX_PUSHES / SIM_WF_MAX_BOXES, pushes inside
 *     the header's ranges (force 0..2000 N, duration 0.001..10 s, t 0..86400 s or step
 *     1..10000 at a fraction 0..1, |up| <= 90 deg, body 0..SIM_WF_NUM_LINKS-1), probabilities
 *     in 0..1, and parsing it again gives the same struct, byte for byte.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_check.h"
#include "sim_worldfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_WF_TEXT_MAX 65536u

static char text[FUZZ_WF_TEXT_MAX + 1u];
static sim_worldfile_t w1, w2, w0;

static int prob(double p)
{
    return isfinite(p) && p >= 0.0 && p <= 1.0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1u || size - 1u > FUZZ_WF_TEXT_MAX) {
        return 0;
    }
    const size_t n_err = 1u + data[0];
    size_t len = 0;
    while (len < size - 1u && data[1u + len] != 0u) {
        text[len] = (char)data[1u + len];
        len++;
    }
    text[len] = '\0';
    const robot_t *r = robot_table();
    char err[256 + 1];
    memset(err, 0x7f, sizeof err);
    memset(&w0, 0x5a, sizeof w0);
    w1 = w0;
    const int rc = sim_worldfile_parse(&w1, r, "f.world", text, err, n_err);
    FUZZ_CHECK(err[n_err] == 0x7f); /* nothing written past the buffer */
    FUZZ_CHECK(memchr(err, '\0', n_err) != NULL);
    if (rc != 0) {
        FUZZ_CHECK(rc == -EINVAL);
        FUZZ_CHECK(memcmp(&w1, &w0, sizeof w1) == 0);
        const char prefix[] = "f.world:";
        const size_t k = strlen(err);
        FUZZ_CHECK(strncmp(err, prefix, k < sizeof prefix - 1u ? k : sizeof prefix - 1u) == 0);
        if (k > sizeof prefix) {
            FUZZ_CHECK(err[sizeof prefix - 1u] >= '1' && err[sizeof prefix - 1u] <= '9');
        }
        return 0;
    }
    FUZZ_CHECK(w1.n_push <= SIM_WF_MAX_PUSHES && w1.n_box <= SIM_WF_MAX_BOXES);
    for (unsigned i = 0; i < w1.n_push; i++) {
        const sim_push_t *p = &w1.push[i];
        FUZZ_CHECK(p->body < SIM_WF_NUM_LINKS);
        FUZZ_CHECK(isfinite(p->force_N) && p->force_N >= 0.0 && p->force_N <= 2000.0);
        FUZZ_CHECK(isfinite(p->duration_s) && p->duration_s >= 0.001 && p->duration_s <= 10.0);
        FUZZ_CHECK(isfinite(p->up_rad) && fabs(p->up_rad) <= 0.5 * 3.14159265358979324 + 1e-12);
        FUZZ_CHECK(isfinite(p->dir_rad));
        if (p->when == SIM_PUSH_AT_TIME) {
            FUZZ_CHECK(isfinite(p->t_s) && p->t_s >= 0.0 && p->t_s <= 86400.0);
        } else {
            FUZZ_CHECK(p->when == SIM_PUSH_AT_PHASE);
            FUZZ_CHECK(p->step >= 1u && p->step <= 10000u && prob(p->at));
            FUZZ_CHECK(p->phase == SIM_PHASE_SS || p->phase == SIM_PHASE_DS);
        }
    }
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; b++) {
        const sim_can_err_t *c = &w1.can[b];
        FUZZ_CHECK(prob(c->drop_p) && prob(c->reorder_p) && prob(c->corrupt_p) &&
                   prob(c->error_p));
    }
    w2 = w0;
    char err2[64];
    FUZZ_CHECK(sim_worldfile_parse(&w2, r, "f.world", text, err2, sizeof err2) == 0);
    FUZZ_CHECK(memcmp(&w1, &w2, sizeof w1) == 0);
    return 0;
}
