/* stride simulator — pushes (see sim_push.h). */
#include "sim_push.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define PUSH_SCAN_S 1e-3      /* the pattern is scanned at this step for a phase, then bisected */
#define PUSH_BISECT_S 1e-10
#define PUSH_SCAN_MAX 2000000u /* 2000 s of pattern at most */
/* the world file's limits (sim_worldfile.h) */
#define PUSH_FORCE_MAX_N 2000.0
#define PUSH_DURATION_MAX_S 10.0
#define PUSH_T_MAX_S 86400.0

/* The pattern's phase at t (t0: the walk's start). gait_sample's error otherwise. */
static int where_at(gait_t *g, double t0, double t, sim_push_where_t *w, uint32_t *step, double *at)
{
    gait_sample_t smp;
    *step = 0;
    *at = 0.0;
    if (t < t0) {
        *w = SIM_PUSH_IN_STAND;
        return 0;
    }
    int err = gait_sample(g, t, &smp);
    if (err) return err;
    *at = smp.phase;
    if (!smp.walking) {
        *w = smp.step_index == 0 ? SIM_PUSH_IN_STAND : SIM_PUSH_IN_REST;
        *at = 0.0;
    } else if (smp.support == GAIT_DOUBLE) {
        *w = SIM_PUSH_IN_DS;
        *step = smp.step_index;
    } else {
        *w = SIM_PUSH_IN_SS;
        *step = smp.step_index + 1u;
    }
    return 0;
}

/* 1 when the pattern at t is push spec's phase, 0 when not, < 0 an error of the pattern;
 * *w (may be NULL) gets the phase there. */
static int in_phase(gait_t *g, double t0, double t, const sim_push_t *sp, sim_push_where_t *w)
{
    sim_push_where_t here;
    uint32_t step;
    double at;
    int err = where_at(g, t0, t, &here, &step, &at);
    if (err) return err;
    if (w) *w = here;
    sim_push_where_t want = sp->phase == SIM_PHASE_SS ? SIM_PUSH_IN_SS : SIM_PUSH_IN_DS;
    return here == want && step == sp->step;
}

/* The boundary between lo (in_phase == inside_lo) and hi (the other) to PUSH_BISECT_S. */
static int bisect(gait_t *g, double t0, const sim_push_t *sp, double lo, double hi, int inside_lo,
                  double *out)
{
    while (hi - lo > PUSH_BISECT_S) {
        double mid = 0.5 * (lo + hi);
        int in = in_phase(g, t0, mid, sp, NULL);
        if (in < 0) return in;
        if (in == inside_lo) lo = mid;
        else hi = mid;
    }
    *out = 0.5 * (lo + hi);
    return 0;
}

/* Start instant of a phase-timed push on a fresh copy of the pattern. */
static int resolve_phase(sim_pushes_t *ps, const gait_t *g, double t0, const sim_push_t *sp, double *t_out)
{
    gait_t *sc = &ps->scratch;
    *sc = *g;
    double prev = t0, t_start = 0.0, t_end = 0.0;
    int found = 0, in;
    for (uint32_t i = 0; i < PUSH_SCAN_MAX; ++i) {
        double t = t0 + (double)i * PUSH_SCAN_S;
        sim_push_where_t w = SIM_PUSH_IN_STAND;
        in = in_phase(sc, t0, t, sp, &w);
        if (in < 0) return -ERANGE;
        if (!found && in) {
            found = 1;
            if (i == 0) t_start = t;
            else if (bisect(sc, t0, sp, prev, t, 0, &t_start) != 0) return -ERANGE;
        } else if (found && !in) {
            if (bisect(sc, t0, sp, prev, t, 1, &t_end) != 0) return -ERANGE;
            *t_out = t_start + sp->at * (t_end - t_start);
            return 0;
        }
        if (w == SIM_PUSH_IN_REST) return -ERANGE; /* the walk ended without the phase */
        prev = t;
    }
    return -ERANGE;
}

static int spec_ok(const sim_push_t *sp)
{
    if (sp->body >= SIM_WF_NUM_LINKS) return 0;
    if (!isfinite(sp->force_N) || sp->force_N < 0.0 || sp->force_N > PUSH_FORCE_MAX_N ||
        !isfinite(sp->duration_s) || !(sp->duration_s > 0.0) || sp->duration_s > PUSH_DURATION_MAX_S ||
        !isfinite(sp->dir_rad) || !isfinite(sp->up_rad))
        return 0;
    if (sp->when == SIM_PUSH_AT_TIME) return isfinite(sp->t_s) && sp->t_s >= 0.0 && sp->t_s <= PUSH_T_MAX_S;
    if (sp->when != SIM_PUSH_AT_PHASE) return 0;
    return sp->step >= 1u && (sp->phase == SIM_PHASE_SS || sp->phase == SIM_PHASE_DS) &&
           isfinite(sp->at) && sp->at >= 0.0 && sp->at <= 1.0;
}

int sim_pushes_init(sim_pushes_t *ps, const sim_worldfile_t *wf, const gait_t *g, int pattern_ok,
                    double t_walk_s, double substep_s)
{
    if (!ps) return -EINVAL;
    ps->bad = -1;
    if (!g || !isfinite(substep_s) || !(substep_s > 0.0) || !isfinite(t_walk_s)) return -EINVAL;
    unsigned n = wf ? wf->n_push : 0u;
    if (n > SIM_WF_MAX_PUSHES) return -EINVAL;
    for (unsigned i = 0; i < n; ++i) {
        if (!spec_ok(&wf->push[i])) {
            ps->bad = (int)i;
            return -EINVAL;
        }
    }
    memset(ps->p, 0, sizeof ps->p);
    ps->n = 0;
    for (unsigned i = 0; i < n; ++i) {
        sim_push_run_t *p = &ps->p[i];
        memset(p, 0, sizeof *p);
        p->spec = wf->push[i];
        if (p->spec.when == SIM_PUSH_AT_TIME) {
            p->t_want_s = p->spec.t_s;
        } else {
            int err = pattern_ok ? resolve_phase(ps, g, t_walk_s, &p->spec, &p->t_want_s) : -ERANGE;
            if (err) {
                ps->bad = (int)i;
                return err;
            }
        }
        /* the first substep at or after the start (a rounding error below a grid instant is
         * that instant), for the whole number of substeps nearest the duration */
        double k = ceil(p->t_want_s / substep_s - 1e-6);
        p->k0 = k > 0.0 ? (uint64_t)k : 0u;
        double ns = floor(p->spec.duration_s / substep_s + 0.5);
        p->n_sub = ns >= 1.0 ? (uint64_t)ns : 1u;
        p->start_t_s = (double)p->k0 * substep_s;
        p->duration_s = (double)p->n_sub * substep_s;
        p->state = SIM_PUSH_PENDING;
        p->where = SIM_PUSH_IN_STAND;
        if (pattern_ok) {
            ps->scratch = *g;
            /* the phase the force acts in: just after its first substep begins (a start on a
             * phase boundary belongs to the phase it opens) */
            if (where_at(&ps->scratch, t_walk_s, p->start_t_s + 1e-9, &p->where, &p->step, &p->at) != 0)
                p->where = SIM_PUSH_IN_REST;
        } else if (p->start_t_s >= t_walk_s) {
            p->where = SIM_PUSH_IN_REST;
        }
    }
    ps->n = n;
    ps->substep_s = substep_s;
    memset(ps->tick_force_N, 0, sizeof ps->tick_force_N);
    memset(ps->acc_N, 0, sizeof ps->acc_N);
    ps->tick_impulse_Ns = 0.0;
    ps->acc_imp_Ns = 0.0;
    ps->tick_started = ps->acc_started = 0;
    ps->acc_n = 0;
    return 0;
}

static void start_push(sim_push_run_t *p, const sim_world_t *w)
{
    sim_truth_t t;
    sim_world_truth(w, &t);
    p->heading_rad = t.pelvis_yaw_rad;
    memcpy(p->pelvis_m, t.pelvis_m, sizeof p->pelvis_m);
    double a = p->spec.dir_rad + (p->spec.world_frame ? 0.0 : p->heading_rad);
    double h = p->spec.force_N * cos(p->spec.up_rad);
    p->force_N[0] = h * cos(a);
    p->force_N[1] = h * sin(a);
    p->force_N[2] = p->spec.force_N * sin(p->spec.up_rad);
    p->state = SIM_PUSH_ACTIVE;
}

void sim_pushes_substep(sim_pushes_t *ps, sim_world_t *w, uint64_t k)
{
    for (unsigned i = 0; i < ps->n; ++i) {
        sim_push_run_t *p = &ps->p[i];
        if (p->state == SIM_PUSH_PENDING && k >= p->k0) {
            start_push(p, w);
            ps->acc_started = 1;
        }
        if (p->state != SIM_PUSH_ACTIVE) continue;
        if (k >= p->k0 + p->n_sub) {
            p->state = SIM_PUSH_DONE;
            continue;
        }
        dBodyAddForce(w->body[p->spec.body], (dReal)p->force_N[0], (dReal)p->force_N[1],
                      (dReal)p->force_N[2]);
        for (int c = 0; c < 3; ++c) ps->acc_N[c] += p->force_N[c];
        double imp = p->spec.force_N * p->duration_s;
        if (imp > ps->acc_imp_Ns) ps->acc_imp_Ns = imp;
    }
    ps->acc_n++;
}

void sim_pushes_end_tick(sim_pushes_t *ps)
{
    for (int c = 0; c < 3; ++c) {
        ps->tick_force_N[c] = ps->acc_n ? ps->acc_N[c] / (double)ps->acc_n : 0.0;
        ps->acc_N[c] = 0.0;
    }
    ps->tick_impulse_Ns = ps->acc_imp_Ns;
    ps->tick_started = ps->acc_started;
    ps->acc_imp_Ns = 0.0;
    ps->acc_started = 0;
    ps->acc_n = 0;
}

const char *sim_push_where_name(sim_push_where_t w)
{
    switch (w) {
    case SIM_PUSH_IN_STAND: return "stand";
    case SIM_PUSH_IN_DS: return "ds";
    case SIM_PUSH_IN_SS: return "ss";
    case SIM_PUSH_IN_REST: return "rest";
    }
    return "?";
}

void sim_pushes_write_json(const sim_pushes_t *ps, const robot_t *r, FILE *f)
{
    if (ps->n == 0) {
        fprintf(f, "  \"pushes\": [],\n");
        return;
    }
    fprintf(f, "  \"pushes\": [\n");
    for (unsigned i = 0; i < ps->n; ++i) {
        const sim_push_run_t *p = &ps->p[i];
        const sim_push_t *sp = &p->spec;
        int started = p->state != SIM_PUSH_PENDING;
        const char *body = sp->body == 0 ? "torso" : r->joint[sp->body - 1u].name;
        char when[64];
        if (sp->when == SIM_PUSH_AT_TIME)
            snprintf(when, sizeof when, "t %.6f", sp->t_s);
        else
            snprintf(when, sizeof when, "step %u %s at %.3f", sp->step, sp->phase == SIM_PHASE_SS ? "ss" : "ds", sp->at);
        fprintf(f,
                "    {\"body\": \"%s\", \"when\": \"%s\", \"frame\": \"%s\", \"started\": %d, "
                "\"t_want_s\": %.9f, \"start_t_s\": %.6f, \"duration_s\": %.6f, "
                "\"force_N\": [%.6f, %.6f, %.6f], \"force_abs_N\": %.6f, \"impulse_Ns\": %.6f, "
                "\"phase\": \"%s\", \"step\": %u, \"phase_at\": %.4f, "
                "\"pelvis_m\": [%.6f, %.6f, %.6f], \"heading_rad\": %.6f}%s\n",
                body, when, sp->world_frame ? "world" : "body", started, p->t_want_s, p->start_t_s,
                p->duration_s, p->force_N[0], p->force_N[1], p->force_N[2], sp->force_N,
                sp->force_N * p->duration_s, sim_push_where_name(p->where), p->step, p->at,
                p->pelvis_m[0], p->pelvis_m[1], p->pelvis_m[2], p->heading_rad,
                i + 1u < ps->n ? "," : "");
    }
    fprintf(f, "  ],\n");
}
