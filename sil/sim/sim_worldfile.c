/* stride simulator — the world file's parser (syntax and ranges in sim_worldfile.h).
 *
 * A line is cut into whitespace-separated words: the keyword, for `seed` and `link` one bare
 * word after it, then key=value fields. Every field is checked against the directive's list of
 * keys before any value is read, so that a misspelt key is reported as such and not as a missing
 * one. The whole file is parsed into a copy; *w is written only when every line was good.
 */
#include "sim_worldfile.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WF_LINE_MAX 512u     /* characters of one line, comment included */
#define WF_MAX_WORDS 24u     /* words of one line */
#define WF_TEXT_MAX 65536u   /* bytes of a file */
#define WF_PI 3.14159265358979323846
#define WF_DEG (WF_PI / 180.0)
#define WF_TIME_MAX_S 86400.0

typedef struct {
    const char *key, *val;
} field_t;

typedef struct {
    const char *name;
    unsigned line;
    char *err;
    size_t n;
    const robot_t *r;
    const char *kw;            /* the directive's keyword */
    field_t f[WF_MAX_WORDS];
    unsigned nf;
    int seen_seed, seen_slope;
} ctx_t;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static int fail(ctx_t *c, const char *fmt, ...)
{
    if (c->err && c->n > 0) {
        int k = snprintf(c->err, c->n, "%s:%u: ", c->name, c->line);
        if (k >= 0 && (size_t)k < c->n) {
            va_list ap;
            va_start(ap, fmt);
            vsnprintf(c->err + k, c->n - (size_t)k, fmt, ap);
            va_end(ap);
        }
    }
    return -EINVAL;
}

void sim_worldfile_default(sim_worldfile_t *w)
{
    memset(w, 0, sizeof *w);
    w->seed = 1;
    for (unsigned i = 0; i < SIM_WF_NUM_LINKS; ++i) {
        w->link[i].mass_scale = 1.0;
        w->link[i].inertia_scale = 1.0;
        w->link[i].length_scale = 1.0;
    }
    w->ground.mu = w->ground.erp = w->ground.cfm = w->ground.bounce = -1.0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        w->drive[j].silent_t_s = -1.0;
    }
}

/* ---- fields ------------------------------------------------------------------------------- */

/* The value of field key (NULL when the line does not give it). */
static const char *field(const ctx_t *c, const char *key)
{
    for (unsigned i = 0; i < c->nf; ++i)
        if (!strcmp(c->f[i].key, key)) return c->f[i].val;
    return NULL;
}

/* Every field's key is one of keys (NULL-terminated) and none is given twice. */
static int check_keys(ctx_t *c, const char *const *keys)
{
    for (unsigned i = 0; i < c->nf; ++i) {
        int known = 0;
        for (const char *const *k = keys; *k; ++k)
            if (!strcmp(*k, c->f[i].key)) known = 1;
        if (!known) {
            char list[160];
            size_t at = 0;
            list[0] = '\0';
            for (const char *const *k = keys; *k && at < sizeof list; ++k) {
                int m = snprintf(list + at, sizeof list - at, "%s%s", k == keys ? "" : " ", *k);
                if (m < 0) break;
                at += (size_t)m;
            }
            return fail(c, "%s: unknown field '%s' (fields: %s)", c->kw, c->f[i].key, list);
        }
        for (unsigned k = 0; k < i; ++k)
            if (!strcmp(c->f[k].key, c->f[i].key))
                return fail(c, "%s: field '%s' given twice", c->kw, c->f[i].key);
    }
    return 0;
}

static int parse_real(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v)) return -EINVAL;
    *out = v;
    return 0;
}

/* Number field key in lo..hi into *out (untouched when absent). Returns 1 given, 0 absent,
 * or -EINVAL. */
static int num(ctx_t *c, const char *key, double lo, double hi, double *out)
{
    const char *v = field(c, key);
    double x;
    if (!v) return 0;
    if (parse_real(v, &x) != 0 || x < lo || x > hi)
        return fail(c, "%s: %s=%s: want a number in %g..%g", c->kw, key, v, lo, hi);
    *out = x;
    return 1;
}

/* Whole number field key in lo..hi. */
static int whole(ctx_t *c, const char *key, unsigned long lo, unsigned long hi, unsigned long *out)
{
    const char *v = field(c, key);
    char *end;
    if (!v) return 0;
    errno = 0;
    unsigned long x = strtoul(v, &end, 10);
    if (v[0] < '0' || v[0] > '9' || *end || errno || x < lo || x > hi)
        return fail(c, "%s: %s=%s: want a whole number in %lu..%lu", c->kw, key, v, lo, hi);
    *out = x;
    return 1;
}

/* Ticks field (a whole number 0..hi) into a uint32_t. */
static int ticks(ctx_t *c, const char *key, unsigned long hi, uint32_t *out)
{
    unsigned long x = 0;
    int g = whole(c, key, 0, hi, &x);
    if (g == 1) *out = (uint32_t)x;
    return g;
}

/* "A,B[,C]": exactly n comma-separated numbers, each in lo..hi. */
static int tuple(ctx_t *c, const char *key, unsigned n, double lo, double hi, double *out)
{
    const char *v = field(c, key);
    if (!v) return 0;
    char buf[WF_LINE_MAX + 1u];
    double x[3];
    unsigned k = 0;
    int ok = n <= 3u && strlen(v) <= WF_LINE_MAX;
    if (ok) {
        memcpy(buf, v, strlen(v) + 1u);
        for (char *p = buf; ok; ++k) {
            char *comma = strchr(p, ',');
            if (comma) *comma = '\0';
            ok = k < n && parse_real(p, &x[k]) == 0 && x[k] >= lo && x[k] <= hi;
            if (!comma) {
                k += ok ? 1u : 0u;
                break;
            }
            p = comma + 1;
        }
    }
    if (!ok || k != n)
        return fail(c, "%s: %s=%s: want %u numbers separated by commas, each in %g..%g", c->kw, key,
                    v, n, lo, hi);
    memcpy(out, x, sizeof(double) * n);
    return 1;
}

/* One of the words of choices (NULL-terminated): its index, -1 absent, or -EINVAL (< -1). */
static int choice(ctx_t *c, const char *key, const char *const *choices, int *out)
{
    const char *v = field(c, key);
    if (!v) return 0;
    for (int i = 0; choices[i]; ++i)
        if (!strcmp(choices[i], v)) {
            *out = i;
            return 1;
        }
    return fail(c, "%s: %s=%s: want %s%s%s", c->kw, key, v, choices[0], choices[1] ? " or " : "",
                choices[1] ? choices[1] : "");
}

/* ---- names -------------------------------------------------------------------------------- */

static int joint_by_name(const robot_t *r, const char *s)
{
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (r->joint[j].name && !strcmp(r->joint[j].name, s)) return (int)j;
    return -1;
}

/* joint=NAME|all (default all) into a mask of joints. */
static int joint_mask(ctx_t *c, uint32_t *mask)
{
    const char *v = field(c, "joint");
    if (!v || !strcmp(v, "all")) {
        *mask = (1u << STRIDE_NUM_JOINTS) - 1u;
        return 0;
    }
    int j = joint_by_name(c->r, v);
    if (j < 0)
        return fail(c, "%s: joint=%s: not a joint (want all or one of %s ... %s)", c->kw, v,
                    c->r->joint[0].name, c->r->joint[STRIDE_NUM_JOINTS - 1u].name);
    *mask = 1u << (unsigned)j;
    return 0;
}

/* A link name for link and push: torso (0) or a joint's name (1 + j); legs (-2) when allowed. */
static int link_by_name(ctx_t *c, const char *s, int legs_ok, int *out)
{
    if (!strcmp(s, "torso")) {
        *out = 0;
        return 0;
    }
    if (legs_ok && !strcmp(s, "legs")) {
        *out = -2;
        return 0;
    }
    int j = joint_by_name(c->r, s);
    if (j < 0)
        return fail(c, "%s: '%s' is not a link (want torso%s or a joint's link, %s ... %s)", c->kw, s,
                    legs_ok ? ", legs" : "", c->r->joint[0].name,
                    c->r->joint[STRIDE_NUM_JOINTS - 1u].name);
    *out = 1 + j;
    return 0;
}

/* The links with a length: thigh (moved by hip pitch) and shank (moved by the knee). */
static int has_length(unsigned link)
{
    if (link == 0) return 0;
    unsigned k = (link - 1u) % STRIDE_JOINTS_PER_LEG;
    return k == ROBOT_HIP_PITCH || k == ROBOT_KNEE;
}

/* ---- directives --------------------------------------------------------------------------- */
#define TRY(x)                  \
    do {                        \
        int e_ = (x);           \
        if (e_ < 0) return e_;  \
    } while (0)

static int need_some(ctx_t *c, unsigned ignore)
{
    if (c->nf <= ignore) return fail(c, "%s: nothing to set (no field given)", c->kw);
    return 0;
}

static int do_seed(ctx_t *c, sim_worldfile_t *w, const char *arg)
{
    char *end;
    if (c->seen_seed) return fail(c, "seed: given twice");
    if (!arg || c->nf) return fail(c, "seed: want 'seed N' (one whole number)");
    errno = 0;
    unsigned long long v = strtoull(arg, &end, 10);
    if (arg[0] < '0' || arg[0] > '9' || *end || errno)
        return fail(c, "seed %s: want a whole number in 0..18446744073709551615", arg);
    w->seed = (uint64_t)v;
    c->seen_seed = 1;
    return 0;
}

static int do_push(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"body", "t", "step", "phase", "at", "impulse", "force",
                                       "duration", "dir", "frame", "up", NULL};
    static const char *const phases[] = {"ss", "ds", NULL};
    static const char *const frames[] = {"body", "world", NULL};
    sim_push_t p;
    double impulse = 0.0, dir_deg = 0.0, up_deg = 0.0;
    unsigned long step = 0;
    int ph = 0, fr = 0;
    TRY(check_keys(c, keys));
    if (w->n_push >= SIM_WF_MAX_PUSHES) return fail(c, "push: more than %u pushes", SIM_WF_MAX_PUSHES);
    memset(&p, 0, sizeof p);
    p.at = 0.5;
    p.duration_s = 0.1;
    const char *body = field(c, "body");
    if (body) {
        int b = 0;
        TRY(link_by_name(c, body, 0, &b));
        p.body = (unsigned)b;
    }
    int has_t = field(c, "t") != NULL, has_step = field(c, "step") != NULL;
    if (has_t == has_step) return fail(c, "push: give one of t=S and step=N");
    if (has_t) {
        if (field(c, "phase") || field(c, "at")) return fail(c, "push: phase= and at= go with step=, not t=");
        p.when = SIM_PUSH_AT_TIME;
        TRY(num(c, "t", 0.0, WF_TIME_MAX_S, &p.t_s));
    } else {
        p.when = SIM_PUSH_AT_PHASE;
        TRY(whole(c, "step", 1, 10000, &step));
        p.step = (unsigned)step;
        if (!field(c, "phase")) return fail(c, "push: step= needs phase=ss or phase=ds");
        TRY(choice(c, "phase", phases, &ph));
        p.phase = ph ? SIM_PHASE_DS : SIM_PHASE_SS;
        TRY(num(c, "at", 0.0, 1.0, &p.at));
    }
    int has_imp = field(c, "impulse") != NULL, has_force = field(c, "force") != NULL;
    if (has_imp == has_force) return fail(c, "push: give one of impulse=NS and force=N");
    TRY(num(c, "duration", 0.001, 10.0, &p.duration_s));
    if (has_force) {
        TRY(num(c, "force", 0.0, 2000.0, &p.force_N));
    } else {
        TRY(num(c, "impulse", 0.0, 200.0, &impulse));
        p.force_N = impulse / p.duration_s;
        if (p.force_N > 2000.0)
            return fail(c, "push: impulse %g N s over %g s is %g N, more than 2000 N", impulse,
                        p.duration_s, p.force_N);
    }
    TRY(num(c, "dir", -360.0, 360.0, &dir_deg));
    TRY(num(c, "up", -90.0, 90.0, &up_deg));
    TRY(choice(c, "frame", frames, &fr));
    p.dir_rad = dir_deg * WF_DEG;
    p.up_rad = up_deg * WF_DEG;
    p.world_frame = fr == 1;
    w->push[w->n_push++] = p;
    return 0;
}

static int do_link(ctx_t *c, sim_worldfile_t *w, const char *arg)
{
    static const char *const keys[] = {"mass", "com", "inertia", "length", NULL};
    int which = 0;
    double mass = 1.0, inertia = 1.0, length = 1.0, com[3] = {0, 0, 0};
    if (!arg) return fail(c, "link: want 'link NAME field=value ...'");
    TRY(check_keys(c, keys));
    TRY(link_by_name(c, arg, 1, &which));
    TRY(need_some(c, 0));
    int gm = num(c, "mass", 0.2, 5.0, &mass);
    TRY(gm);
    int gi = num(c, "inertia", 0.2, 5.0, &inertia);
    TRY(gi);
    int gc = tuple(c, "com", 3, -0.1, 0.1, com);
    TRY(gc);
    int gl = num(c, "length", 0.9, 1.1, &length);
    TRY(gl);
    if (gl && which >= 0 && !has_length((unsigned)which))
        return fail(c, "link %s: length= is for thigh and shank links only (%s, %s, %s, %s) or legs",
                    arg, c->r->joint[ROBOT_HIP_PITCH].name, c->r->joint[ROBOT_KNEE].name,
                    c->r->joint[STRIDE_JOINTS_PER_LEG + ROBOT_HIP_PITCH].name,
                    c->r->joint[STRIDE_JOINTS_PER_LEG + ROBOT_KNEE].name);
    for (unsigned i = 0; i < SIM_WF_NUM_LINKS; ++i) {
        if (which == -2 ? i == 0 : (int)i != which) continue;
        sim_link_error_t *e = &w->link[i];
        if (gm) e->mass_scale = mass;
        if (gi) e->inertia_scale = inertia;
        if (gc) memcpy(e->com_offset_m, com, sizeof com);
        if (gl && has_length(i)) e->length_scale = length;
    }
    return 0;
}

static int do_harness(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"lift", NULL};
    double lift = 0.0;
    TRY(check_keys(c, keys));
    if (w->harness_lift_m > 0.0) return fail(c, "harness: one harness line at most");
    int g = num(c, "lift", 0.01, 1.0, &lift);
    TRY(g);
    if (!g) return fail(c, "harness: want lift=M");
    w->harness_lift_m = lift;
    return 0;
}

static int do_ground(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"mu", "erp", "cfm", "bounce", NULL};
    sim_ground_t g = w->ground;
    TRY(check_keys(c, keys));
    TRY(need_some(c, 0));
    TRY(num(c, "mu", 0.05, 3.0, &g.mu));
    TRY(num(c, "erp", 0.01, 0.9, &g.erp));
    TRY(num(c, "cfm", 1e-9, 1e-2, &g.cfm));
    TRY(num(c, "bounce", 0.0, 1.0, &g.bounce));
    w->ground = g;
    return 0;
}

static int do_encoder(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"joint", "noise", "offset", NULL};
    uint32_t mask = 0;
    double noise = 0.0, offset = 0.0;
    TRY(check_keys(c, keys));
    TRY(joint_mask(c, &mask));
    TRY(need_some(c, field(c, "joint") ? 1u : 0u));
    int gn = num(c, "noise", 0.0, 0.05, &noise);
    TRY(gn);
    int go = num(c, "offset", -0.1, 0.1, &offset);
    TRY(go);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        if (!(mask & (1u << j))) continue;
        if (gn) w->encoder[j].noise_rad = noise;
        if (go) w->encoder[j].offset_rad = offset;
    }
    return 0;
}

static int do_imu(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"noise", "rate_noise", "bias", "drift", "latency", "period", NULL};
    sim_imu_err_t m = w->imu;
    TRY(check_keys(c, keys));
    TRY(need_some(c, 0));
    TRY(num(c, "noise", 0.0, 0.1, &m.noise_rad));
    TRY(num(c, "rate_noise", 0.0, 1.0, &m.rate_noise_rad_s));
    TRY(num(c, "bias", -0.5, 0.5, &m.bias_rad_s));
    TRY(num(c, "drift", 0.0, 0.1, &m.drift_rad_s_sqrt_s));
    TRY(ticks(c, "latency", 50, &m.latency_ticks));
    unsigned long period = 0;
    int gp = whole(c, "period", 1, 50, &period);
    TRY(gp);
    if (gp) m.period_ticks = (uint32_t)period;
    w->imu = m;
    return 0;
}

static int do_drive(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"joint", "bandwidth", "delay", "viscous", "coulomb",
                                       "backlash", "ripple", "silent", "late", "zero",
                                       "reply_id", "duplicate", NULL};
    uint32_t mask = 0;
    sim_drive_err_t d;
    memset(&d, 0, sizeof d);
    TRY(check_keys(c, keys));
    TRY(joint_mask(c, &mask));
    TRY(need_some(c, field(c, "joint") ? 1u : 0u));
    int g[11];
    unsigned long rid = 0, dup = 0;
    TRY(g[0] = num(c, "bandwidth", 1.0, 5000.0, &d.bandwidth_hz));
    TRY(g[1] = ticks(c, "delay", 20, &d.delay_ticks));
    TRY(g[2] = num(c, "viscous", 0.0, 10.0, &d.viscous_Nms));
    TRY(g[3] = num(c, "coulomb", 0.0, 20.0, &d.coulomb_Nm));
    TRY(g[4] = num(c, "backlash", 0.0, 0.05, &d.backlash_rad));
    TRY(g[5] = num(c, "ripple", 0.0, 0.5, &d.ripple));
    TRY(g[6] = num(c, "silent", 0.0, WF_TIME_MAX_S, &d.silent_t_s));
    TRY(g[7] = ticks(c, "late", 20, &d.late_ticks));
    TRY(g[8] = num(c, "zero", -3.2, 3.2, &d.zero_rad));
    TRY(g[9] = whole(c, "reply_id", 0, 0x7FF, &rid));
    TRY(g[10] = whole(c, "duplicate", 0, 1, &dup));
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        if (!(mask & (1u << j))) continue;
        sim_drive_err_t *e = &w->drive[j];
        if (g[0]) e->bandwidth_hz = d.bandwidth_hz;
        if (g[1]) e->delay_ticks = d.delay_ticks;
        if (g[2]) e->viscous_Nms = d.viscous_Nms;
        if (g[3]) e->coulomb_Nm = d.coulomb_Nm;
        if (g[4]) e->backlash_rad = d.backlash_rad;
        if (g[5]) e->ripple = d.ripple;
        if (g[6]) e->silent_t_s = d.silent_t_s;
        if (g[7]) e->late_ticks = d.late_ticks;
        if (g[8]) e->zero_rad = d.zero_rad;
        if (g[9]) {
            e->reply_id_on = 1u;
            e->reply_id = (uint32_t)rid;
        }
        if (g[10]) e->duplicate = (uint32_t)dup;
    }
    return 0;
}

static int do_can(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"bus", "drop", "delay", "reorder", "corrupt", "error",
                                       "busoff", NULL};
    sim_can_err_t e;
    double bo[2] = {0.0, 0.0};
    unsigned lo = 0, hi = STRIDE_MAX_BUSES - 1u;
    memset(&e, 0, sizeof e);
    TRY(check_keys(c, keys));
    const char *bus = field(c, "bus");
    if (bus && strcmp(bus, "all")) {
        unsigned long b = 0;
        TRY(whole(c, "bus", 0, STRIDE_MAX_BUSES - 1u, &b));
        lo = hi = (unsigned)b;
    }
    TRY(need_some(c, bus ? 1u : 0u));
    int g[6];
    TRY(g[0] = num(c, "drop", 0.0, 1.0, &e.drop_p));
    TRY(g[1] = ticks(c, "delay", 20, &e.delay_ticks));
    TRY(g[2] = num(c, "reorder", 0.0, 1.0, &e.reorder_p));
    TRY(g[3] = num(c, "corrupt", 0.0, 1.0, &e.corrupt_p));
    TRY(g[4] = num(c, "error", 0.0, 1.0, &e.error_p));
    TRY(g[5] = tuple(c, "busoff", 2, 0.0, WF_TIME_MAX_S, bo));
    if (g[5] && !(bo[1] > 0.0))
        return fail(c, "can: busoff=%s: want T0,DURATION with DURATION > 0", field(c, "busoff"));
    for (unsigned b = lo; b <= hi; ++b) {
        sim_can_err_t *d = &w->can[b];
        if (g[0]) d->drop_p = e.drop_p;
        if (g[1]) d->delay_ticks = e.delay_ticks;
        if (g[2]) d->reorder_p = e.reorder_p;
        if (g[3]) d->corrupt_p = e.corrupt_p;
        if (g[4]) d->error_p = e.error_p;
        if (g[5]) {
            d->busoff_t_s = bo[0];
            d->busoff_dur_s = bo[1];
        }
    }
    return 0;
}

static int do_slope(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"angle", "dir", "x", NULL};
    double angle = 0.0, dir = 0.0, x = 0.5;
    TRY(check_keys(c, keys));
    if (c->seen_slope) return fail(c, "slope: given twice (one slope at most)");
    if (!field(c, "angle")) return fail(c, "slope: angle= is needed");
    TRY(num(c, "angle", -30.0, 30.0, &angle));
    TRY(num(c, "dir", -360.0, 360.0, &dir));
    TRY(num(c, "x", -100.0, 100.0, &x));
    w->slope.angle_rad = angle * WF_DEG;
    w->slope.dir_rad = dir * WF_DEG;
    w->slope.x_m = x;
    c->seen_slope = 1;
    return 0;
}

static int do_box(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"x", "y", "lx", "ly", "h", "yaw", NULL};
    static const char *const need[] = {"x", "y", "lx", "ly", "h", NULL};
    sim_box_spec_t b;
    double yaw = 0.0;
    memset(&b, 0, sizeof b);
    TRY(check_keys(c, keys));
    for (const char *const *k = need; *k; ++k)
        if (!field(c, *k)) return fail(c, "box: %s= is needed (x, y, lx, ly, h)", *k);
    if (w->n_box >= SIM_WF_MAX_BOXES) return fail(c, "box: more than %u boxes", SIM_WF_MAX_BOXES);
    TRY(num(c, "x", -100.0, 100.0, &b.x_m));
    TRY(num(c, "y", -100.0, 100.0, &b.y_m));
    TRY(num(c, "lx", 0.001, 20.0, &b.lx_m));
    TRY(num(c, "ly", 0.001, 20.0, &b.ly_m));
    TRY(num(c, "h", 0.001, 2.0, &b.h_m));
    TRY(num(c, "yaw", -360.0, 360.0, &yaw));
    b.yaw_rad = yaw * WF_DEG;
    w->box[w->n_box++] = b;
    return 0;
}

/* The line through x along dir, offset y to its left: the point at distance s along dir. */
static void along(double x_m, double y_m, double dir_rad, double s_m, double *px, double *py)
{
    double c = cos(dir_rad), sn = sin(dir_rad);
    *px = (x_m + s_m) * c - y_m * sn;
    *py = (x_m + s_m) * sn + y_m * c;
}

static int do_stairs(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"x", "n", "rise", "tread", "y", "dir", "width", "top",
                                       "down", NULL};
    static const char *const need[] = {"x", "n", "rise", "tread", NULL};
    double x = 0.0, y = 0.0, dir = 0.0, width = 1.0, top = 0.0, rise = 0.0, tread = 0.0;
    unsigned long n = 0, down = 0;
    TRY(check_keys(c, keys));
    for (const char *const *k = need; *k; ++k)
        if (!field(c, *k)) return fail(c, "stairs: %s= is needed (x, n, rise, tread)", *k);
    TRY(num(c, "x", -100.0, 100.0, &x));
    TRY(whole(c, "n", 1, 16, &n));
    TRY(num(c, "rise", 0.005, 0.5, &rise));
    TRY(num(c, "tread", 0.05, 2.0, &tread));
    TRY(num(c, "y", -100.0, 100.0, &y));
    TRY(num(c, "dir", -360.0, 360.0, &dir));
    TRY(num(c, "width", 0.1, 20.0, &width));
    TRY(num(c, "top", 0.05, 20.0, &top));
    TRY(whole(c, "down", 0, n, &down));
    if (!field(c, "top")) top = tread;
    else if (top < tread) return fail(c, "stairs: top=%g: want at least the tread (%g)", top, tread);
    unsigned need_boxes = (unsigned)n + (down == n ? (unsigned)down - 1u : (unsigned)down);
    if (w->n_box + need_boxes > SIM_WF_MAX_BOXES)
        return fail(c, "stairs: %u steps with the %u boxes before make more than %u boxes", need_boxes,
                    w->n_box, SIM_WF_MAX_BOXES);
    double d = dir * WF_DEG;
    for (unsigned i = 0; i < (unsigned)n + (unsigned)down; ++i) {
        sim_box_spec_t *b = &w->box[w->n_box];
        double s0, len, h;
        if (i < n) { /* step i + 1 up; the last one's tread is the landing, top long */
            s0 = (double)i * tread;
            len = i + 1u == n ? top : tread;
            h = (double)(i + 1u) * rise;
        } else { /* step k down: n - k - 1 rises high */
            unsigned k = i - (unsigned)n;
            s0 = (double)(n - 1u + k) * tread + top;
            len = tread;
            h = (double)(n - k - 1u) * rise;
            if (!(h > 0.0)) continue;
        }
        along(x, y, d, s0 + 0.5 * len, &b->x_m, &b->y_m);
        b->lx_m = len;
        b->ly_m = width;
        b->h_m = h;
        b->yaw_rad = d;
        w->n_box++;
    }
    return 0;
}

static int do_ramp(ctx_t *c, sim_worldfile_t *w)
{
    static const char *const keys[] = {"x", "angle", "up", "top", "down", "y", "dir", "width", NULL};
    static const char *const need[] = {"x", "angle", "up", NULL};
    sim_ramp_spec_t r;
    double angle = 0.0, dir = 0.0;
    memset(&r, 0, sizeof r);
    r.width_m = 1.0;
    TRY(check_keys(c, keys));
    for (const char *const *k = need; *k; ++k)
        if (!field(c, *k)) return fail(c, "ramp: %s= is needed (x, angle, up)", *k);
    if (w->n_ramp >= SIM_WF_MAX_RAMPS) return fail(c, "ramp: more than %u ramps", SIM_WF_MAX_RAMPS);
    TRY(num(c, "x", -100.0, 100.0, &r.x_m));
    TRY(num(c, "angle", 0.5, 30.0, &angle));
    TRY(num(c, "up", 0.05, 20.0, &r.up_m));
    TRY(num(c, "top", 0.0, 20.0, &r.top_m));
    r.down_m = r.up_m;
    TRY(num(c, "down", 0.0, r.up_m, &r.down_m));
    TRY(num(c, "y", -100.0, 100.0, &r.y_m));
    TRY(num(c, "dir", -360.0, 360.0, &dir));
    TRY(num(c, "width", 0.1, 20.0, &r.width_m));
    r.angle_rad = angle * WF_DEG;
    r.dir_rad = dir * WF_DEG;
    w->ramp[w->n_ramp++] = r;
    return 0;
}

/* One line (comment already cut off): split into words and run its directive. */
static int do_line(ctx_t *c, sim_worldfile_t *w, char *s)
{
    char *word[WF_MAX_WORDS];
    unsigned nw = 0;
    for (char *p = s; *p;) {
        while (*p && strchr(" \t\r\v\f", *p)) *p++ = '\0';
        if (!*p) break;
        if (nw == WF_MAX_WORDS) return fail(c, "more than %u words", WF_MAX_WORDS);
        word[nw++] = p;
        while (*p && !strchr(" \t\r\v\f", *p)) p++;
    }
    if (nw == 0) return 0;
    c->kw = word[0];
    static const char *const known[] = {"seed", "push", "link", "ground", "encoder", "imu",
                                        "drive", "can", "slope", "box", "harness", "stairs", "ramp", NULL};
    int is_known = 0;
    for (const char *const *k = known; *k; ++k) is_known |= !strcmp(*k, c->kw);
    if (!is_known)
        return fail(c, "unknown directive '%s' (seed push link ground encoder imu drive can slope box harness stairs ramp)",
                    c->kw);
    if (!strcmp(c->kw, "seed")) {
        c->nf = 0;
        return do_seed(c, w, nw == 2 && !strchr(word[1], '=') ? word[1] : NULL);
    }
    unsigned first = 1;
    const char *arg = NULL;
    if (!strcmp(c->kw, "link") && nw > 1 && !strchr(word[1], '=')) {
        arg = word[1];
        first = 2;
    }
    c->nf = 0;
    for (unsigned i = first; i < nw; ++i) {
        char *eq = strchr(word[i], '=');
        if (!eq || eq == word[i] || eq[1] == '\0')
            return fail(c, "%s: '%s': want key=value", c->kw, word[i]);
        *eq = '\0';
        c->f[c->nf].key = word[i];
        c->f[c->nf].val = eq + 1;
        c->nf++;
    }
    if (!strcmp(c->kw, "push")) return do_push(c, w);
    if (!strcmp(c->kw, "link")) return do_link(c, w, arg);
    if (!strcmp(c->kw, "ground")) return do_ground(c, w);
    if (!strcmp(c->kw, "encoder")) return do_encoder(c, w);
    if (!strcmp(c->kw, "imu")) return do_imu(c, w);
    if (!strcmp(c->kw, "drive")) return do_drive(c, w);
    if (!strcmp(c->kw, "can")) return do_can(c, w);
    if (!strcmp(c->kw, "slope")) return do_slope(c, w);
    if (!strcmp(c->kw, "harness")) return do_harness(c, w);
    if (!strcmp(c->kw, "stairs")) return do_stairs(c, w);
    if (!strcmp(c->kw, "ramp")) return do_ramp(c, w);
    return do_box(c, w);
}

int sim_worldfile_parse(sim_worldfile_t *w, const robot_t *r, const char *name, const char *text,
                        char *err, size_t n)
{
    sim_worldfile_t tmp;
    ctx_t c;
    memset(&c, 0, sizeof c);
    c.name = name ? name : "world";
    c.err = err;
    c.n = n;
    c.r = r;
    if (err && n) err[0] = '\0';
    if (!w || !r || !text) return -EINVAL;
    sim_worldfile_default(&tmp);
    const char *p = text;
    while (*p) {
        char line[WF_LINE_MAX + 1u];
        const char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p) : strlen(p);
        c.line++;
        if (len > WF_LINE_MAX) return fail(&c, "line longer than %u characters", WF_LINE_MAX);
        memcpy(line, p, len);
        line[len] = '\0';
        char *hash = strchr(line, '#');
        if (hash) *hash = '\0';
        int e = do_line(&c, &tmp, line);
        if (e) return e;
        p += len;
        if (*p == '\n') p++;
    }
    snprintf(tmp.name, sizeof tmp.name, "%s", c.name);
    *w = tmp;
    return 0;
}

int sim_worldfile_add_terrain(sim_worldfile_t *dst, const sim_worldfile_t *src)
{
    if (dst->n_box + src->n_box > SIM_WF_MAX_BOXES || dst->n_ramp + src->n_ramp > SIM_WF_MAX_RAMPS)
        return -ENOSPC;
    memcpy(&dst->box[dst->n_box], src->box, sizeof src->box[0] * src->n_box);
    dst->n_box += src->n_box;
    memcpy(&dst->ramp[dst->n_ramp], src->ramp, sizeof src->ramp[0] * src->n_ramp);
    dst->n_ramp += src->n_ramp;
    return 0;
}

int sim_worldfile_has_terrain(const sim_worldfile_t *w)
{
    return w->n_box > 0 || w->n_ramp > 0 || w->slope.angle_rad > 0.0 || w->slope.angle_rad < 0.0;
}

int sim_worldfile_load(sim_worldfile_t *w, const robot_t *r, const char *path, char *err, size_t n)
{
    if (err && n) err[0] = '\0';
    if (!w || !r || !path) return -EINVAL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        if (err && n) snprintf(err, n, "%s: cannot open: %s", path, strerror(e));
        return -ENOENT;
    }
    char *text = malloc(WF_TEXT_MAX + 1u);
    if (!text) {
        fclose(f);
        if (err && n) snprintf(err, n, "%s: out of memory", path);
        return -EIO;
    }
    size_t got = fread(text, 1, WF_TEXT_MAX + 1u, f);
    int rerr = ferror(f);
    fclose(f);
    int ret = 0;
    if (rerr) {
        if (err && n) snprintf(err, n, "%s: read error", path);
        ret = -EIO;
    } else if (got > WF_TEXT_MAX) {
        if (err && n) snprintf(err, n, "%s: longer than %u bytes", path, WF_TEXT_MAX);
        ret = -EINVAL;
    } else if (memchr(text, '\0', got)) {
        if (err && n) snprintf(err, n, "%s: a NUL byte (not a text file)", path);
        ret = -EINVAL;
    } else {
        text[got] = '\0';
        ret = sim_worldfile_parse(w, r, path, text, err, n);
    }
    free(text);
    return ret;
}
