/* stride — named scenarios and the step-file parser (contract in scenario.h).
 *
 * Built-in scenarios (the robot table's gait defaults, the paper's T_s 0.4 s, T_dbl 0.1 s):
 *   stand        no steps: hold the walking posture 5.2 s after the stand ramp (the
 *                acceptance asks 5 s of standing; 0.2 s to spare), then damp and exit
 *   straight     10 steps of 0.15 m forward
 *   circle       the paper's Figure 7: 20 steps of 0.2 m, the frame turned pi/10 per step,
 *                back to the start
 *   stop-and-go  4 steps of 0.2 m, come to rest and stand 1 s, 4 more steps
 *   stairs       up five stairs of 0.10 m rise and 0.25 m tread, turn round on the top
 *                landing, down again (step over step: one foot per tread), COM at
 *                z_c = 0.46 m (gait_check_step's reach at a 0.10 m step needs z_c <= 0.466)
 *   slope        up a 10 deg ramp (0.22 m rise), turn round on the top, down again, at
 *                z_c = 0.50 m (the reach of 0.25 m steps with a 10 deg sole needs <= 0.514)
 *   Both at T_s = 0.6 s: at the paper's 0.4 s the simulated robot's swing feet lagged their
 *   references and landed short on the stairs (walksim, stairs world: fell while climbing;
 *   at 0.6 s it climbed and turned, and caught a heel on the first step down).
 * Both walk 0.25 m steps along +x from the start (0, 0) with footholds at x = 0.25 k (k = 1 ..
 * 8, the turn on the spot at x = 2.0 in 8 steps of pi / 8, then back down to x = 0.25, where
 * the closing step sets the feet side by side). The terrain they expect (world x, the ground
 * flat at z = 0 before it, every edge midway between two footholds, at least 1 m wide):
 *   stairs  tread i = 1 .. 5 spans x in [0.125 + 0.25 i, 0.375 + 0.25 i] at z = 0.10 i; the
 *           fifth tread is the top landing and reaches at least to x = 2.5
 *   slope   the ramp rises at 10 deg from x = 0.375 to x = 1.625 (z = 1.25 tan 10 deg =
 *           0.2204 m), then the top, flat, to at least x = 2.5
 * Timeline: enable 1 s, stand ramp 2 s, walk from t = 3 s, rest 1 s after the walk (stand:
 * 5.2 s).
 *
 * The step-file parser reads numbers itself (the core has no strtod): optional sign, digits,
 * optional fraction, optional exponent; anything else on a line is an error.
 */
#include "scenario.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define SCN_PI 3.14159265358979323846

static const char *const names[] = {"stand", "straight", "circle", "stop-and-go", "stairs", "slope", 0};

const char *const *scenario_names(void)
{
    return names;
}

static void base(scenario_t *s, const char *name)
{
    memset(s, 0, sizeof *s);
    strncpy(s->name, name, SCENARIO_NAME_MAX - 1u);
    gait_default_params(&s->gait);
    s->t_enable_s = 1.0;
    s->t_stand_s = 2.0;
    s->t_walk_s = 3.0;
    s->t_rest_s = 1.0;
}

static void add(scenario_t *s, double len, double lat, double turn)
{
    s->steps[s->n_steps].length_m = len;
    s->steps[s->n_steps].lateral_m = lat;
    s->steps[s->n_steps].turn_rad = turn;
    s->n_steps++;
}

static void add_terrain(scenario_t *s, double len, double turn, double dz, double pitch)
{
    add(s, len, 0.0, turn);
    s->steps[s->n_steps - 1u].dz_m = dz;
    s->steps[s->n_steps - 1u].pitch_rad = pitch;
}

/* Up 8 steps of 0.25 m with rises dz_up[0..7] and sole pitches pitch_up[0..7] (- toe up), the
 * turn on the spot, and down the same footholds: each step down undoes the step up that ended
 * on the foothold it leaves (the frame now faces -x, so the pitch changes sign). The turn
 * leaves the body's sway off the walk primitive, and (42) places the first step after it up
 * to 2 cm off its nominal foothold: hence the turn one step beyond the top's edge, so that
 * step lands on the top, clear of the edge. */
static void up_turn_down(scenario_t *s, const double dz_up[8], const double pitch_up[8])
{
    unsigned i;
    for (i = 0; i < 8u; i++) add_terrain(s, 0.25, 0.0, dz_up[i], pitch_up[i]);
    for (i = 0; i < 8u; i++) add_terrain(s, 0.0, SCN_PI / 8.0, 0.0, 0.0);
    /* down: from x = 2.0 to 1.75 (the rise of step 8 undone), ... to 0.25 (step 2's) */
    for (i = 8u; i-- > 1u;) add_terrain(s, 0.25, 0.0, -dz_up[i], -pitch_up[i - 1u]);
}

int scenario_by_name(const char *name, scenario_t *out)
{
    uint32_t i;
    if (name == 0 || out == 0) return -ENOENT;
    if (strcmp(name, "stand") == 0) {
        base(out, name);
        out->t_rest_s = 5.2;
    } else if (strcmp(name, "straight") == 0) {
        base(out, name);
        for (i = 0; i < 10u; i++) add(out, 0.15, 0.0, 0.0);
    } else if (strcmp(name, "circle") == 0) {
        base(out, name);
        for (i = 0; i < 20u; i++) add(out, 0.2, 0.0, SCN_PI / 10.0);
    } else if (strcmp(name, "stop-and-go") == 0) {
        base(out, name);
        for (i = 0; i < 8u; i++) add(out, 0.2, 0.0, 0.0);
        out->pause_after_s[3] = 1.0;
    } else if (strcmp(name, "stairs") == 0) {
        static const double dz[8] = {0.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0}, pitch[8] = {0.0};
        base(out, name);
        out->gait.z_c_m = 0.46;
        out->gait.t_single_s = 0.6;
        up_turn_down(out, dz, pitch);
    } else if (strcmp(name, "slope") == 0) {
        const double tn = tan(10.0 * SCN_PI / 180.0), a = -10.0 * SCN_PI / 180.0;
        const double dz[8] = {0.0, 0.125 * tn, 0.25 * tn, 0.25 * tn, 0.25 * tn, 0.25 * tn, 0.125 * tn, 0.0};
        const double pitch[8] = {0.0, a, a, a, a, a, 0.0, 0.0};
        base(out, name);
        out->gait.z_c_m = 0.50;
        out->gait.t_single_s = 0.6;
        up_turn_down(out, dz, pitch);
    } else {
        return -ENOENT;
    }
    return 0;
}

int scenario_queue_steps(const scenario_t *s, gait_t *g)
{
    uint32_t i;
    int err;
    if (s == 0 || g == 0 || s->n_steps > STRIDE_MAX_STEPS) return -EINVAL;
    for (i = 0; i < s->n_steps; i++) {
        err = gait_push(g, &s->steps[i]);
        if (err) return err;
        if (s->pause_after_s[i] > 0.0 && i + 1u < s->n_steps) {
            err = gait_push_pause(g, s->pause_after_s[i]);
            if (err) return err;
        }
    }
    return 0;
}

int scenario_queue(const scenario_t *s, gait_t *g)
{
    int err = scenario_queue_steps(s, g);
    return err ? err : gait_stop(g);
}

/* ---- step files -------------------------------------------------------------------------- */

/* Parse one number at *pp (leading blanks skipped); advances *pp. -EINVAL if none. */
static int number(const char **pp, const char *end, double *out)
{
    const char *p = *pp;
    double mant = 0.0, sign = 1.0;
    int digits = 0, frac = 0, ex = 0, exsign = 1, exdigits = 0;
    while (p < end && (*p == ' ' || *p == '\t')) p++;
    if (p < end && (*p == '+' || *p == '-')) {
        if (*p == '-') sign = -1.0;
        p++;
    }
    while (p < end && *p >= '0' && *p <= '9') {
        if (digits < 18) mant = mant * 10.0 + (double)(*p - '0');
        else frac--; /* beyond double's precision: keep the magnitude */
        digits++;
        p++;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && *p >= '0' && *p <= '9') {
            if (digits < 18) {
                mant = mant * 10.0 + (double)(*p - '0');
                frac++;
            }
            digits++;
            p++;
        }
    }
    if (digits == 0) return -EINVAL;
    if (p < end && (*p == 'e' || *p == 'E')) {
        p++;
        if (p < end && (*p == '+' || *p == '-')) {
            if (*p == '-') exsign = -1;
            p++;
        }
        while (p < end && *p >= '0' && *p <= '9') {
            if (ex < 10000) ex = ex * 10 + (*p - '0');
            exdigits++;
            p++;
        }
        if (exdigits == 0) return -EINVAL;
    }
    if (p < end && !(*p == ' ' || *p == '\t' || *p == '#' || *p == '\r')) return -EINVAL;
    ex = exsign * ex - frac;
    /* 10^k is exact for k <= 22, so dividing keeps values like 0.3 correctly rounded */
    *out = ex < 0 ? sign * mant / pow(10.0, (double)-ex) : sign * mant * pow(10.0, (double)ex);
    if (!isfinite(*out)) return -EINVAL;
    *pp = p;
    return 0;
}

static int rest_blank(const char *p, const char *end)
{
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) p++;
    return p == end || *p == '#';
}

static int key_is(const char *p, const char *end, const char *key, const char **after)
{
    size_t n = strlen(key);
    if ((size_t)(end - p) < n || memcmp(p, key, n) != 0) return 0;
    if ((size_t)(end - p) > n && !(p[n] == ' ' || p[n] == '\t')) return 0;
    *after = p + n;
    return 1;
}

static int parse_line(const char *p, const char *end, scenario_t *s)
{
    const char *q;
    double v[6];
    gait_step_cmd_t st;
    unsigned n;
    int err;
    while (p < end && (*p == ' ' || *p == '\t')) p++;
    if (rest_blank(p, end)) return 0;
    if (key_is(p, end, "t_single_s", &q) || key_is(p, end, "t_double_s", &q) ||
        key_is(p, end, "z_c_m", &q) || key_is(p, end, "pause", &q)) {
        char k = p[0] == 'z' ? 'z' : (p[0] == 'p' ? 'p' : p[2]);
        err = number(&q, end, &v[0]);
        if (err || !rest_blank(q, end)) return -EINVAL;
        if (!(v[0] > 0.0)) return -ERANGE;
        if (k == 'z') {
            if (v[0] > 10.0) return -ERANGE;
            s->gait.z_c_m = v[0];
        } else if (k == 's') {
            if (v[0] > 10.0) return -ERANGE;
            s->gait.t_single_s = v[0];
        } else if (k == 'd') {
            if (v[0] > 10.0) return -ERANGE;
            s->gait.t_double_s = v[0];
        } else {
            if (s->n_steps == 0u || v[0] > 3600.0) return -ERANGE;
            s->pause_after_s[s->n_steps - 1u] = v[0];
        }
        return 0;
    }
    q = p;
    err = number(&q, end, &v[0]);
    if (!err) err = number(&q, end, &v[1]);
    if (!err) err = number(&q, end, &v[2]);
    if (err) return -EINVAL;
    /* optional terrain columns: dz_m, then pitch_rad, then roll_rad (0 when left out) */
    v[3] = v[4] = v[5] = 0.0;
    for (n = 3u; n < 6u && !rest_blank(q, end); n++) {
        if (number(&q, end, &v[n]) != 0) return -EINVAL;
    }
    if (!rest_blank(q, end)) return -EINVAL;
    memset(&st, 0, sizeof st);
    st.length_m = v[0];
    st.lateral_m = v[1];
    st.turn_rad = v[2];
    st.dz_m = v[3];
    st.pitch_rad = v[4];
    st.roll_rad = v[5];
    if (gait_check_step(&s->gait, &st, 0) != 0) return -ERANGE;
    /* The generator's queue holds the steps and the pauses between them (scenario_queue). */
    uint32_t queued = s->n_steps;
    for (uint32_t i = 0; i < s->n_steps; i++) {
        if (s->pause_after_s[i] > 0.0) queued++;
    }
    if (queued >= STRIDE_MAX_STEPS) return -ENOSPC;
    s->steps[s->n_steps] = st;
    s->n_steps++;
    return 0;
}

int scenario_parse_steps(const char *text, uint32_t len, scenario_t *out, uint32_t *err_line)
{
    uint32_t line = 1u, i = 0u;
    if (err_line) *err_line = 0u;
    if (out == 0 || (text == 0 && len > 0u)) return -EINVAL;
    base(out, "steps");
    while (i < len) {
        uint32_t j = i;
        int err;
        while (j < len && text[j] != '\n') {
            if (text[j] == '\0') {
                if (err_line) *err_line = line;
                return -EINVAL;
            }
            j++;
        }
        err = parse_line(text + i, text + j, out);
        if (err) {
            if (err_line) *err_line = line;
            return err;
        }
        i = j + 1u;
        line++;
    }
    return 0;
}
