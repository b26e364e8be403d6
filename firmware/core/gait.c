/* stride — the walking pattern generator (contract in gait.h).
 *
 * The plan is a ring of pieces. In each piece the ZMP moves linearly (a point in single
 * support, the COM itself in the paper's constant-velocity double support, a fixed point in
 * the start and stop pieces) and the COM follows the LIPM exactly from the piece's initial
 * state (lipm_axis_zmp), so position, velocity and acceleration at any t are closed forms.
 *
 * Planning happens when a sample reaches the end of the plan, at boundaries fixed by the step
 * sequence. Support phase j stands on foothold F_j for T_s; step j's swing foot lands at G_j
 * at its end. When phase j is planned, its start state is known, so its end state (x_f, v_f)
 * is too; the body then crosses double support at v_f for T_dbl (43), and G_j is chosen per
 * axis of the next step's rotated frame by the control law (42), aiming phase j+1 at the end
 * state (x_d, v_d) of the walk primitive (below) of the step from G_j to step j+1's nominal
 * foothold. That aim depends on G_j linearly, so the self-consistent G_j is solved in closed
 * form; it walks a foothold that landed off its nominal place back to the nominal chain, which
 * is what closes the circle. So step j+1 is committed one support phase before it begins; the
 * queue holds the steps not yet committed.
 *
 * Walk primitive of a step (the symmetric steady gait, in the step's rotated frame): with the
 * nominal offset (s, w) from the support foot to the step's nominal foothold,
 *   x: ends at  x_bar = s / (2 + (1 + C) T_dbl / (T_c S)),  v = x_bar (1 + C) / (T_c S),
 *   y: ends at  y_bar = w / (2 + (C - 1) T_dbl / (T_c S)),  v = y_bar (C - 1) / (T_c S),
 * C = cosh(T_s / T_c), S = sinh(T_s / T_c): the motion that is symmetric in time about the
 * middle of single support and lands the next support after the double-support travel.
 *
 * Nominal step chain (paper, section 4.3): step k rotates the frame by turn_k, moves its origin (on
 * the walking line, midway between the feet) by (length_k, lateral_k) in the rotated frame,
 * and the swing foot's nominal place is foot_sep / 2 to its side of the origin, yawed with
 * the frame. Only differences of nominal places enter the plan.
 *
 * Start (from rest, COM between the feet): double support in two pieces, the ZMP first at a
 * point p, then at the first support foot's centre for T_dbl, then lift-off. In terms of the
 * divergent component xi = c + T_c c' (xi - p grows as e^{t/T_c} about a fixed ZMP) the
 * lift-off xi is the first support's aim (the primitive's end xi of step 1) propagated back
 * over T_s, so the first support ends on the primitive's xi; back over the second piece, and
 * one piece from rest solves p = m - (xi_b - m) / (e^{t1/T_c} - 1) exactly: the ZMP steps
 * toward the swing foot (and behind), which pushes the body over the support foot and
 * forward. t1 is the longest (gentlest) of (2 .. 0.5) x (T_s + T_dbl) / 2 that keeps p 0.2
 * foot widths inside the hull of the feet. The convergent component zeta = c - T_c c' is left free; (42)
 * absorbs its small error in the next steps.
 *
 * Stop: the last queued step is aimed as if one more step like it followed; then a closing
 * step sets the trailing foot beside the leading one (the nominal foot separation). In the
 * closing support a constant ZMP offset inside the foot (at most 0.3 of its length / width
 * from the centre) brings xi to the midpoint of the final stance at touchdown; then two ZMP
 * pieces (durations (1 .. 3) x (T_s + T_dbl) / 2, solved as a 2 x 2 linear problem in the
 * two ZMP values) bring xi and zeta, hence the COM, to rest exactly at that midpoint.
 *
 * The instant of lift-off belongs to the double support before it (both feet still down),
 * the instant of touchdown to the one after it (both feet down again), each within 1 ns.
 *
 * An empty queue with no stop asked for walks in place (zero steps) until steps come.
 *
 * Swing foot: horizontal position and yaw on the quintic s(u) = 10u^3 - 15u^4 + 6u^5, height
 * lift 16 u^2 (1 - u)^2 (u = phase in single support): zero velocity at lift-off and
 * touchdown, apex lift_m at mid-swing. (A u^3 (1 - u)^3 lift, zero acceleration too, rises so
 * slowly that a stiffly position-controlled robot keeps the swing foot loaded at the start of
 * single support: the simulated robot fell at its first step with it.)
 * Body yaw: keys at the middle of each single support, the yaw of the frame the support's
 * motion is aimed in (the walking direction), joined by the same quintic (C2, zero rate at the
 * keys). Yaws are continuous (not wrapped): a full circle ends at start yaw + 2 pi.
 */
#include "gait.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "geom2.h"
#include "lipm.h"
#include "posture.h"
#include "robot.h"

enum { GAIT_PH_REST = 0, GAIT_PH_START = 1, GAIT_PH_SINGLE = 2, GAIT_PH_DOUBLE = 3, GAIT_PH_STOP = 4 };
enum { GAIT_ST_NONE = 0, GAIT_ST_STEP = 1, GAIT_ST_CLOSE = 2 };
enum { GAIT_Q_STEP = 0, GAIT_Q_PAUSE = 1 };

/* Plannings one gait_sample() may do before it gives up (-ERANGE): t far past the plan. */
#define GAIT_MAX_PLANS_PER_SAMPLE (4u * STRIDE_MAX_STEPS)

static int fin(double v)
{
    return isfinite(v) ? 1 : 0;
}

static void rot(double th, const double v[2], double out[2])
{
    double c = cos(th), s = sin(th);
    double x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
    out[0] = x;
    out[1] = y;
}

void gait_default_params(gait_params_t *p)
{
    const robot_t *r = robot_table();
    p->z_c_m = r->stand_com_z_m;
    p->g_mps2 = STRIDE_GRAVITY_MPS2;
    p->t_single_s = 0.4;
    p->t_double_s = 0.1;
    p->weight_a = 10.0;
    p->weight_b = 1.0;
    p->foot_sep_m = 2.0 * r->stand_foot_y_m;
    /* scaled by the leg (posture.h): the paper's 0.04 m apex and 0.3 m steps of its 0.6 m leg */
    p->lift_m = posture_lift_m(r);
    p->max_length_m = posture_max_step_m(r);
    /* Body travel per step sideways: the feet alternately come closer by this much. */
    p->max_lateral_m = 0.5 * (p->foot_sep_m - r->foot_width_m);
    if (p->max_lateral_m < 0.0) p->max_lateral_m = 0.0;
    /* to the micrometre, so the limit as written (0.04 m) is inside it, not 4e-2 - 1 ulp */
    p->max_lateral_m = floor(p->max_lateral_m * 1e6 + 0.5) / 1e6;
    p->max_turn_rad = 0.4;
    p->foot_length_m = r->foot_length_m;
    p->foot_width_m = r->foot_width_m;
    /* Terrain: the reach check (gait_check_step) is what limits a stair at the walking
     * height; these bound what a command may ask at all. */
    p->max_step_up_m = 0.15;
    p->max_step_down_m = 0.15;
    p->max_slope_rad = 0.3;
}

static int params_ok(const gait_params_t *p)
{
    return fin(p->z_c_m) && p->z_c_m > 0.0 && fin(p->g_mps2) && p->g_mps2 > 0.0 &&
           fin(p->t_single_s) && p->t_single_s > 0.0 && fin(p->t_double_s) &&
           p->t_double_s > 0.0 && fin(p->weight_a) && p->weight_a > 0.0 && fin(p->weight_b) &&
           p->weight_b > 0.0 && fin(p->foot_sep_m) && p->foot_sep_m > 0.0 && fin(p->lift_m) &&
           p->lift_m >= 0.0 && fin(p->max_length_m) && p->max_length_m >= 0.0 &&
           fin(p->max_lateral_m) && p->max_lateral_m >= 0.0 && fin(p->max_turn_rad) &&
           p->max_turn_rad >= 0.0 && fin(p->foot_length_m) && p->foot_length_m > 0.0 &&
           fin(p->foot_width_m) && p->foot_width_m > 0.0 && fin(p->max_step_up_m) &&
           p->max_step_up_m >= 0.0 && fin(p->max_step_down_m) && p->max_step_down_m >= 0.0 &&
           fin(p->max_slope_rad) && p->max_slope_rad >= 0.0 && p->max_slope_rad < 0.5;
}

/* ---- rings ------------------------------------------------------------------------------- */

static gait_phase_t *ph_at(gait_t *g, uint32_t i)
{
    return &g->ph[(g->ph_head + i) % GAIT_MAX_PHASES];
}

static gait_phase_t *ph_last(gait_t *g)
{
    return ph_at(g, g->ph_count - 1u);
}

static void ph_push(gait_t *g, const gait_phase_t *ph)
{
    if (g->ph_count == GAIT_MAX_PHASES) {
        g->ph_head = (g->ph_head + 1u) % GAIT_MAX_PHASES;
        g->ph_count--;
    }
    g->ph[(g->ph_head + g->ph_count) % GAIT_MAX_PHASES] = *ph;
    g->ph_count++;
}

static void yaw_push(gait_t *g, double t_s, double yaw_rad)
{
    if (g->yaw_count == GAIT_MAX_YAW_KEYS) {
        g->yaw_head = (g->yaw_head + 1u) % GAIT_MAX_YAW_KEYS;
        g->yaw_count--;
    }
    g->yaw[(g->yaw_head + g->yaw_count) % GAIT_MAX_YAW_KEYS].t_s = t_s;
    g->yaw[(g->yaw_head + g->yaw_count) % GAIT_MAX_YAW_KEYS].yaw_rad = yaw_rad;
    g->yaw_count++;
}

static double yaw_last(const gait_t *g)
{
    return g->yaw[(g->yaw_head + g->yaw_count - 1u) % GAIT_MAX_YAW_KEYS].yaw_rad;
}

static void hold_push(gait_t *g, double t_s, const gait_foot_t *f, uint8_t leg)
{
    gait_foothold_t *h;
    if (g->hold_count == STRIDE_MAX_FOOTHOLDS) {
        g->hold_head = (g->hold_head + 1u) % STRIDE_MAX_FOOTHOLDS;
        g->hold_count--;
    }
    h = &g->hold[(g->hold_head + g->hold_count) % STRIDE_MAX_FOOTHOLDS];
    h->t_touchdown_s = t_s;
    h->foot = *f;
    h->leg = leg;
    g->hold_count++;
}

static const gait_entry_t *q_peek(const gait_t *g)
{
    return g->q_count > 0u ? &g->queue[g->q_head] : 0;
}

static void q_pop(gait_t *g)
{
    g->q_head = (g->q_head + 1u) % STRIDE_MAX_STEPS;
    g->q_count--;
}

/* ---- planning ---------------------------------------------------------------------------- */

/* Commit a step to the nominal chain for leg; returns the step's frame yaw. */
static double commit(gait_t *g, const gait_step_cmd_t *c, uint8_t leg)
{
    double d[2], off[2], th = g->nom_theta_rad + c->turn_rad;
    d[0] = c->length_m;
    d[1] = c->lateral_m;
    rot(th, d, off);
    g->nom_o_m[0] += off[0];
    g->nom_o_m[1] += off[1];
    d[0] = 0.0;
    d[1] = (leg == ROBOT_LEFT ? 0.5 : -0.5) * g->p.foot_sep_m;
    rot(th, d, off);
    g->nom_foot[leg].x_m = g->nom_o_m[0] + off[0];
    g->nom_foot[leg].y_m = g->nom_o_m[1] + off[1];
    g->nom_foot[leg].z_m = g->nom_foot[1u - leg].z_m + c->dz_m;
    g->nom_foot[leg].yaw_rad = th;
    g->nom_foot[leg].pitch_rad = c->pitch_rad;
    g->nom_foot[leg].roll_rad = c->roll_rad;
    g->nom_theta_rad = th;
    return th;
}

/* The COM plane of a support on foot f (nominally at fn) whose step lands at the nominal
 * foothold n: z_c above f, rising by the step's height change over the nominal forward travel
 * fn -> n along n's frame x (the step's walking direction: length_m without a turn); flat when
 * the two are level or (a refused command only) less than half GAIT_MIN_CLIMB_LENGTH_M apart. */
static gait_plane_t plane_through(const gait_t *g, const gait_foot_t *f, const gait_foot_t *fn,
                                  const gait_foot_t *n)
{
    gait_plane_t pl;
    double ex = cos(n->yaw_rad), ey = sin(n->yaw_rad), dz = n->z_m - fn->z_m;
    double dxf = (n->x_m - fn->x_m) * ex + (n->y_m - fn->y_m) * ey;
    pl.o_m[0] = f->x_m;
    pl.o_m[1] = f->y_m;
    pl.z0_m = f->z_m + g->p.z_c_m;
    pl.k[0] = pl.k[1] = 0.0;
    if (fabs(dz) > 1e-12 && fabs(dxf) >= 0.5 * GAIT_MIN_CLIMB_LENGTH_M) {
        pl.k[0] = dz / dxf * ex;
        pl.k[1] = dz / dxf * ey;
    }
    return pl;
}

/* The walk primitive's end state, relative to the support foot, in the frame yawed by th:
 * out = {x_bar, y_bar, vx_bar, vy_bar}. nf: the support foot's nominal place, ng: the step's. */
static void primitive(const gait_t *g, const gait_foot_t *nf, const gait_foot_t *ng, double th,
                      double out[4])
{
    double ct = cosh(g->p.t_single_s / g->t_c_s), st = sinh(g->p.t_single_s / g->t_c_s);
    double d[2], loc[2];
    double kx = 2.0 + (1.0 + ct) * g->p.t_double_s / (g->t_c_s * st);
    double ky = 2.0 + (ct - 1.0) * g->p.t_double_s / (g->t_c_s * st);
    d[0] = ng->x_m - nf->x_m;
    d[1] = ng->y_m - nf->y_m;
    rot(-th, d, loc);
    out[0] = loc[0] / kx;
    out[1] = loc[1] / ky;
    out[2] = out[0] * (1.0 + ct) / (g->t_c_s * st);
    out[3] = out[1] * (ct - 1.0) / (g->t_c_s * st);
}

/* ZMP values p1 (for t1) then p2 (for t2) that take (xi0, zeta0) to (xib, zetab), one axis. */
static void reach(double tc, double t1, double t2, double xi0, double zeta0, double xib,
                  double zetab, double *p1, double *p2)
{
    double e1 = exp(t1 / tc), e2 = exp(t2 / tc);
    double a11 = (1.0 - e1) * e2, a12 = 1.0 - e2;
    double a21 = (1.0 - 1.0 / e1) / e2, a22 = 1.0 - 1.0 / e2;
    double r1 = xib - xi0 * e1 * e2, r2 = zetab - zeta0 / (e1 * e2);
    double det = a11 * a22 - a12 * a21; /* -(e1-1)(e2-1)(1-1/(e1 e2)) < 0 */
    *p1 = (r1 * a22 - a12 * r2) / det;
    *p2 = (a11 * r2 - a21 * r1) / det;
}

/* The COM of piece ph at tau after its start: c, v (and a, may be NULL). 0, or -EDOM when the
 * piece's state is not finite (lipm_axis_zmp refused it, or it overflowed to a non-finite
 * result): c, v, a are then NaN, so a plan built on them stays visibly broken. */
static int propagate(const gait_t *g, const gait_phase_t *ph, double tau, double c[2],
                     double v[2], double a[2])
{
    unsigned k;
    int bad = 0;
    for (k = 0; k < 2u; k++) {
        double r[3];
        double e0 = ph->c0_m[k] - ph->p0_m[k], ed0 = ph->v0_mps[k] - ph->pv_mps[k];
        /* (a NaN offset takes this branch too, and is refused there) */
        if (!(fabs(e0) <= 0.0 && fabs(ed0) <= 0.0)) {
            if (lipm_axis_zmp(g->t_c_s, tau, ph->c0_m[k], ph->v0_mps[k], ph->p0_m[k],
                              ph->pv_mps[k], r) != 0 ||
                !fin(r[0]) || !fin(r[1]) || !fin(r[2])) {
                r[0] = r[1] = r[2] = NAN;
                bad = 1;
            }
        } else { /* the COM rides on the ZMP: exact, and safe for an open-ended rest */
            r[0] = ph->p0_m[k] + ph->pv_mps[k] * tau;
            r[1] = ph->pv_mps[k];
            r[2] = 0.0;
        }
        c[k] = r[0];
        v[k] = r[1];
        if (a) a[k] = r[2];
    }
    return bad ? -EDOM : 0;
}

static void phase_init(gait_t *g, gait_phase_t *ph, uint8_t kind, double t0, double t1)
{
    memset(ph, 0, sizeof *ph);
    ph->kind = kind;
    ph->t0_s = t0;
    ph->t1_s = t1;
    ph->ph_t0_s = t0;
    ph->ph_t1_s = t1;
    ph->foot[0] = g->h_foot[0];
    ph->foot[1] = g->h_foot[1];
    ph->support = GAIT_DOUBLE;
    ph->step_index = g->steps_done;
    ph->walking = 1u;
    ph->pl_a = g->pl_cur;
    ph->pl_b = g->pl_next;
    ph->pl_c = g->pl_next;
    ph->bl_t0_s = t0;
    ph->bl_t1_s = t1;
    ph->bl2_t0_s = ph->bl2_t1_s = t1;
}

/* Do planes a and b differ in slope (the blend reaches into the single supports)? */
static int slope_changes(const gait_plane_t *a, const gait_plane_t *b)
{
    return fabs(a->k[0] - b->k[0]) > 1e-12 || fabs(a->k[1] - b->k[1]) > 1e-12;
}

/* Append a piece of kind `kind` over [t0, t1] of the span [span_t0, span_t1] whose ZMP rests
 * at p0, the COM starting at (c0, v0); the horizon COM is moved to its end, tau after t0. */
static void push_piece(gait_t *g, uint8_t kind, double t0, double t1, double span_t0,
                       double span_t1, const double c0[2], const double v0[2], const double p0[2],
                       double tau)
{
    gait_phase_t ph;
    double c[2], v[2];
    unsigned k;
    phase_init(g, &ph, kind, t0, t1);
    ph.ph_t0_s = span_t0;
    ph.ph_t1_s = span_t1;
    ph.bl_t0_s = span_t0;
    ph.bl_t1_s = span_t1;
    for (k = 0; k < 2u; k++) {
        ph.c0_m[k] = c0[k];
        ph.v0_mps[k] = v0[k];
        ph.p0_m[k] = p0[k];
        ph.pv_mps[k] = 0.0;
    }
    ph_push(g, &ph);
    (void)propagate(g, &ph, tau, c, v, 0); /* a failure leaves NaN: refused when sampled */
    for (k = 0; k < 2u; k++) {
        g->h_c_m[k] = c[k];
        g->h_v_mps[k] = v[k];
    }
}

/* Append two double-support ZMP pieces (durations t1, t2) that take the horizon COM to the
 * components (xib, zetab); the candidates' durations are scaled to keep the ZMP inside.
 * Returns the total duration; the horizon COM is moved to the end. */
static double two_pieces(gait_t *g, uint8_t kind, double t0, double span_extra, double base,
                         const double xib[2], const double zetab[2], double *t_pieces)
{
    static const double scales[4] = {1.0, 1.5, 2.0, 3.0};
    double best_margin = -DBL_MAX, best_p[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, best_t = base;
    double xi0[2], zeta0[2];
    unsigned i, k;
    for (k = 0; k < 2u; k++) {
        xi0[k] = g->h_c_m[k] + g->t_c_s * g->h_v_mps[k];
        zeta0[k] = g->h_c_m[k] - g->t_c_s * g->h_v_mps[k];
    }
    for (i = 0; i < 4u; i++) {
        double t = base * scales[i], p[2][2], m;
        for (k = 0; k < 2u; k++) reach(g->t_c_s, t, t, xi0[k], zeta0[k], xib[k], zetab[k], &p[0][k], &p[1][k]);
        m = gait_zmp_margin(&g->p, GAIT_DOUBLE, g->h_foot, p[0]);
        {
            double m2 = gait_zmp_margin(&g->p, GAIT_DOUBLE, g->h_foot, p[1]);
            if (m2 < m) m = m2;
        }
        if (m > best_margin + 1e-12) {
            best_margin = m;
            best_t = t;
            memcpy(best_p, p, sizeof p);
        }
        if (m >= 0.2 * g->p.foot_width_m) break; /* well inside: keep the shortest */
    }
    for (i = 0; i < 2u; i++) {
        push_piece(g, kind, t0 + best_t * (double)i, t0 + best_t * (double)(i + 1u), t0,
                   t0 + 2.0 * best_t + span_extra, g->h_c_m, g->h_v_mps, best_p[i], best_t);
    }
    *t_pieces = best_t;
    return 2.0 * best_t;
}

/* Rest at the horizon COM from t0: until t0 + pause (pause > 0) or open-ended. */
static void plan_rest(gait_t *g, double t0)
{
    gait_phase_t ph;
    const gait_entry_t *e = q_peek(g);
    phase_init(g, &ph, GAIT_PH_REST, t0, DBL_MAX);
    ph.c0_m[0] = ph.p0_m[0] = g->h_c_m[0];
    ph.c0_m[1] = ph.p0_m[1] = g->h_c_m[1];
    g->h_v_mps[0] = g->h_v_mps[1] = 0.0;
    if (e != 0 && e->kind == GAIT_Q_PAUSE) {
        ph.t1_s = t0 + e->pause_s;
        ph.ph_t1_s = ph.t1_s;
        q_pop(g);
    } else {
        ph.walking = 0u;
        g->stop_req = 0u;
    }
    g->cur_kind = GAIT_ST_NONE;
    ph_push(g, &ph);
}

static void plan_stop(gait_t *g, double t0)
{
    double m[2], base = 0.5 * (g->p.t_single_s + g->p.t_double_s), tp, dur;
    m[0] = 0.5 * (g->h_foot[0].x_m + g->h_foot[1].x_m);
    m[1] = 0.5 * (g->h_foot[0].y_m + g->h_foot[1].y_m);
    dur = two_pieces(g, GAIT_PH_STOP, t0, 0.0, base, m, m, &tp);
    (void)tp;
    /* At rest exactly at the midpoint (the pieces end there to rounding). */
    g->h_c_m[0] = m[0];
    g->h_c_m[1] = m[1];
    plan_rest(g, t0 + dur);
}

/* The length of the step between the nominal feet sl -> sw, in the current step's frame. */
static double step_length(const gait_t *g, uint8_t sl, uint8_t sw)
{
    double d[2], loc[2];
    d[0] = g->nom_foot[sw].x_m - g->nom_foot[sl].x_m;
    d[1] = g->nom_foot[sw].y_m - g->nom_foot[sl].y_m;
    rot(-g->cur_theta_rad, d, loc);
    return loc[0];
}

/* Commit step j+1, whose swing leg is the current support leg sl: the next queued step, a
 * closing step (a pause or a stop asked for), or a step in place; none after a closing step. */
static void commit_next(gait_t *g, uint8_t sl)
{
    const gait_entry_t *e;
    if (g->cur_kind == GAIT_ST_CLOSE) {
        g->next_kind = GAIT_ST_NONE;
        return;
    }
    e = q_peek(g);
    memset(&g->next_cmd, 0, sizeof g->next_cmd);
    if (e != 0 && e->kind == GAIT_Q_STEP) {
        g->next_cmd = e->cmd;
        g->next_kind = GAIT_ST_STEP;
        q_pop(g);
    } else if ((e != 0 && e->kind == GAIT_Q_PAUSE) || g->stop_req) {
        g->next_kind = GAIT_ST_CLOSE;
    } else {
        g->next_kind = GAIT_ST_STEP; /* walk in place until steps come */
    }
    if (g->next_kind != GAIT_ST_STEP || e == 0 || e->kind != GAIT_Q_STEP) {
        /* a closing step or a step in place stays on the support foot's level and slope */
        g->next_cmd.pitch_rad = g->nom_foot[1u - sl].pitch_rad;
        g->next_cmd.roll_rad = g->nom_foot[1u - sl].roll_rad;
    }
    g->next_theta_rad = commit(g, &g->next_cmd, sl);
}

/* The closing support's ZMP on the support foot f: a constant offset inside the foot that
 * brings the divergent component xi to the midpoint of the final stance at touchdown
 * (xi_end = p + (xi_0 - p) e^{T_s/T_c}); the stop pieces then only settle zeta. */
static void closing_zmp(const gait_t *g, const gait_foot_t *f, uint8_t sl, uint8_t sw,
                        double p0[2])
{
    double e = exp(g->p.t_single_s / g->t_c_s), mid[2], pz[2], d[2], loc[2];
    unsigned k;
    mid[0] = f->x_m + 0.5 * (g->nom_foot[sw].x_m - g->nom_foot[sl].x_m);
    mid[1] = f->y_m + 0.5 * (g->nom_foot[sw].y_m - g->nom_foot[sl].y_m);
    for (k = 0; k < 2u; k++) {
        double xi0 = g->h_c_m[k] + g->t_c_s * g->h_v_mps[k];
        pz[k] = (xi0 * e - mid[k]) / (e - 1.0);
    }
    d[0] = pz[0] - f->x_m;
    d[1] = pz[1] - f->y_m;
    rot(-f->yaw_rad, d, loc);
    if (loc[0] > 0.3 * g->p.foot_length_m) loc[0] = 0.3 * g->p.foot_length_m;
    if (loc[0] < -0.3 * g->p.foot_length_m) loc[0] = -0.3 * g->p.foot_length_m;
    if (loc[1] > 0.3 * g->p.foot_width_m) loc[1] = 0.3 * g->p.foot_width_m;
    if (loc[1] < -0.3 * g->p.foot_width_m) loc[1] = -0.3 * g->p.foot_width_m;
    rot(f->yaw_rad, loc, d);
    p0[0] = f->x_m + d[0];
    p0[1] = f->y_m + d[1];
}

/* Step j's foothold G_j (x, y) by (42), per axis of the next step's frame, from the support
 * phase's end state (cf, vf). The aim of phase j+1 is the primitive of the step from G_j itself
 * to the next nominal foothold, so a foothold that lands off its nominal place is walked back
 * to the nominal chain; x_i is linear in that aim, and the self-consistent G_j is solved in
 * closed form. aim: the support piece's aim (the next step's nominal foothold and frame yaw;
 * before a closing step the aim repeats the current step, of length aim_s_m). */
static void foothold_42(const gait_t *g, const gait_phase_t *aim, const double cf[2],
                        const double vf[2], gait_foot_t *land)
{
    double cp[2], cl[2], nl[2], vloc[2], gl[2], d[2], cpl[2];
    double th = aim->aim_theta_rad;
    double ct = cosh(g->p.t_single_s / g->t_c_s), st = sinh(g->p.t_single_s / g->t_c_s);
    double kk[2], qq[2];
    unsigned k;
    kk[0] = 2.0 + (1.0 + ct) * g->p.t_double_s / (g->t_c_s * st);
    kk[1] = 2.0 + (ct - 1.0) * g->p.t_double_s / (g->t_c_s * st);
    qq[0] = (1.0 + ct) / (g->t_c_s * st);
    qq[1] = (ct - 1.0) / (g->t_c_s * st);
    for (k = 0; k < 2u; k++) cp[k] = cf[k] + vf[k] * g->p.t_double_s; /* (43) */
    rot(-th, cp, cl);
    d[0] = aim->aim_nom.x_m;
    d[1] = aim->aim_nom.y_m;
    rot(-th, d, nl);
    /* before the closing step, aim as if the walk went on with one more step like this
     * one: the closing support's ZMP offset does the braking */
    if (aim->aim_close) nl[0] += aim->aim_s_m;
    rot(-th, vf, vloc);
    for (k = 0; k < 2u; k++) {
        double beta = 0.0, gamma = 0.0;
        (void)lipm_control_law(g->t_c_s, g->p.t_single_s, g->p.weight_a, g->p.weight_b, 0.0,
                               0.0, vloc[k], &gamma);
        (void)lipm_control_law(g->t_c_s, g->p.t_single_s, g->p.weight_a, g->p.weight_b, 1.0,
                               qq[k], 0.0, &beta);
        gl[k] = (cl[k] - gamma - beta * nl[k] / kk[k]) / (1.0 - beta / kk[k]);
    }
    rot(th, gl, cpl);
    land->x_m = cpl[0];
    land->y_m = cpl[1];
}

/* The double support after support phase j (from tend, the COM at cf moving at vf), then
 * the turn to the next support: leg sw, the committed step j+1. */
static void plan_double(gait_t *g, double tend, const double cf[2], const double vf[2],
                        uint8_t sw)
{
    gait_phase_t ph;
    unsigned k;
    phase_init(g, &ph, GAIT_PH_DOUBLE, tend, tend + g->p.t_double_s); /* pl_cur -> pl_next */
    if (slope_changes(&g->pl_cur, &g->pl_next)) {
        /* into the single supports either side; the one before (planned last) blends out */
        gait_phase_t *prev = ph_last(g);
        ph.bl_t0_s = tend - GAIT_SLOPE_BLEND * g->p.t_single_s;
        ph.bl_t1_s = tend + g->p.t_double_s + GAIT_SLOPE_BLEND * g->p.t_single_s;
        if (prev->kind == GAIT_PH_SINGLE && prev->t1_s <= tend + 1e-12 &&
            prev->t1_s > ph.bl_t0_s) {
            prev->pl_c = g->pl_next;
            prev->bl2_t0_s = ph.bl_t0_s;
            prev->bl2_t1_s = ph.bl_t1_s;
        }
        g->pl_prev = g->pl_cur;
        g->bl_in_t0_s = ph.bl_t0_s;
        g->bl_in_t1_s = ph.bl_t1_s;
    }
    for (k = 0; k < 2u; k++) {
        ph.c0_m[k] = ph.p0_m[k] = cf[k];
        ph.v0_mps[k] = ph.pv_mps[k] = vf[k];
        g->h_c_m[k] = cf[k] + vf[k] * g->p.t_double_s;
    }
    ph_push(g, &ph);
    g->pl_cur = g->pl_next;
    yaw_push(g, tend + g->p.t_double_s + 0.5 * g->p.t_single_s, g->next_theta_rad);
    g->h_support_leg = sw;
    g->cur_kind = g->next_kind;
    g->cur_theta_rad = g->next_theta_rad;
}

/* A foothold (42) placed off its nominal place n on a tilted sole: its height moved along the
 * sole's plane through n (normal R(roll, pitch, yaw) e_z), so the sole lies on the ground the
 * nominal foothold stands on. */
static void land_on_slope(const gait_foot_t *n, gait_foot_t *land)
{
    double cr = cos(n->roll_rad), sr = sin(n->roll_rad), cp = cos(n->pitch_rad), sp = sin(n->pitch_rad);
    double cy = cos(n->yaw_rad), sy = sin(n->yaw_rad);
    double ax = cr * sp, ay = -sr, nz = cr * cp; /* R e_z before the yaw */
    double nx = cy * ax - sy * ay, ny = sy * ax + cy * ay;
    land->z_m = n->z_m - (nx * (land->x_m - n->x_m) + ny * (land->y_m - n->y_m)) / nz;
}

/* Plan support phase j from the horizon (t_j), and what follows it up to the next support:
 * commit step j+1, the support piece (its ZMP on the foot, or the closing offset), step j's
 * landing, then the double support (or, after a closing step, the stop). */
static void plan_single(gait_t *g, double tj)
{
    uint8_t sl = g->h_support_leg, sw = (uint8_t)(1u - sl);
    const gait_foot_t f = g->h_foot[sl];
    gait_foot_t land;
    gait_phase_t ph;
    double cf[2], vf[2], tend = tj + g->p.t_single_s, s_cur = step_length(g, sl, sw);
    unsigned k;

    commit_next(g, sl);
    phase_init(g, &ph, GAIT_PH_SINGLE, tj, tend);
    if (g->bl_in_t1_s > tj + 1e-12 && g->bl_in_t0_s < tj) {
        /* the end of the blend from the plane before a change of slope */
        ph.pl_a = g->pl_prev;
        ph.bl_t0_s = g->bl_in_t0_s;
        ph.bl_t1_s = g->bl_in_t1_s;
    }
    ph.support = sl == ROBOT_LEFT ? GAIT_LEFT : GAIT_RIGHT;
    ph.swing_leg = sw;
    for (k = 0; k < 2u; k++) {
        ph.c0_m[k] = g->h_c_m[k];
        ph.v0_mps[k] = g->h_v_mps[k];
        ph.pv_mps[k] = 0.0;
    }
    ph.p0_m[0] = f.x_m;
    ph.p0_m[1] = f.y_m;
    ph.aim_nom = g->nom_foot[sl];
    ph.aim_theta_rad = g->next_theta_rad;
    ph.aim_s_m = s_cur;
    ph.aim_close = g->next_kind == GAIT_ST_CLOSE ? 1u : 0u;
    ph.closing = g->cur_kind == GAIT_ST_CLOSE ? 1u : 0u;
    if (g->cur_kind == GAIT_ST_CLOSE) closing_zmp(g, &f, sl, sw, ph.p0_m);
    (void)propagate(g, &ph, g->p.t_single_s, cf, vf, 0); /* NaN on failure, as above */

    memset(&land, 0, sizeof land);
    land.yaw_rad = g->nom_foot[sw].yaw_rad;
    land.z_m = g->nom_foot[sw].z_m;
    land.pitch_rad = g->nom_foot[sw].pitch_rad;
    land.roll_rad = g->nom_foot[sw].roll_rad;
    if (g->cur_kind == GAIT_ST_CLOSE) {
        /* beside the support foot, at the nominal separation */
        land.x_m = f.x_m + (g->nom_foot[sw].x_m - g->nom_foot[sl].x_m);
        land.y_m = f.y_m + (g->nom_foot[sw].y_m - g->nom_foot[sl].y_m);
    } else {
        foothold_42(g, &ph, cf, vf, &land);
    }
    if (g->cur_kind != GAIT_ST_CLOSE) land_on_slope(&g->nom_foot[sw], &land);
    ph.swing_to = land;
    ph_push(g, &ph);
    hold_push(g, tend, &land, sw);
    g->steps_done++;
    g->h_foot[sw] = land;
    for (k = 0; k < 2u; k++) {
        g->h_c_m[k] = cf[k];
        g->h_v_mps[k] = vf[k];
    }

    if (g->cur_kind == GAIT_ST_CLOSE) {
        plan_stop(g, tend); /* on the closing support's (flat) plane */
        return;
    }
    /* the next support stands on land; its step is the one just committed (leg sl) */
    g->pl_next = plane_through(g, &land, &g->nom_foot[sw], &g->nom_foot[sl]);
    plan_double(g, tend, cf, vf, sw);
}

/* The first swing leg of a walk from rest: toward a sideways step, else toward the turn, else
 * the right. */
static uint8_t first_swing(const gait_step_cmd_t *c)
{
    if (c->lateral_m > 1e-9 || (fabs(c->lateral_m) <= 1e-9 && c->turn_rad > 1e-9))
        return ROBOT_LEFT;
    return ROBOT_RIGHT;
}

/* The divergent component xi_b the first start piece must end on: the first support's aim
 * (the primitive's end state of step 1, frame yaw th) propagated back over T_s, then over the
 * second start piece (t3, the ZMP at the support foot f). */
static void start_xi(const gait_t *g, const gait_foot_t *f, uint8_t sl, uint8_t sw, double th,
                     double t3, double xib[2])
{
    double tgt[4], off[2], xd[2], vd[2], fp[2], xi0[2], et, e3;
    unsigned k;
    primitive(g, &g->nom_foot[sl], &g->nom_foot[sw], th, tgt);
    rot(th, tgt, off);
    xd[0] = f->x_m + off[0];
    xd[1] = f->y_m + off[1];
    rot(th, tgt + 2, vd);
    et = exp(g->p.t_single_s / g->t_c_s);
    e3 = exp(t3 / g->t_c_s);
    fp[0] = f->x_m;
    fp[1] = f->y_m;
    for (k = 0; k < 2u; k++) {
        double xit = xd[k] + g->t_c_s * vd[k];
        xi0[k] = fp[k] + (xit - fp[k]) / et;
    }
    /* back over the last piece (ZMP at the support foot) */
    for (k = 0; k < 2u; k++) xib[k] = fp[k] + (xi0[k] - fp[k]) / e3;
}

/* One ZMP piece p from rest at m for t1: xi - p grows by e = e^{t1/T_c} from m - p, so
 * xi_b = p + (m - p) e gives p = m - (xi_b - m) / (e - 1): the ZMP steps to the side away
 * from the first support foot (under the swing foot) and behind, which pushes the body
 * over the support foot and forward. zeta follows (p + (m - p) / e). The first t1 of a
 * few that keeps p well inside the feet's hull is used (tried longest first); returns it, the
 * ZMP in p. */
static double start_zmp(const gait_t *g, const double m[2], const double xib[2], double base,
                        double p[2])
{
    static const double scales[5] = {2.0, 1.5, 1.0, 0.75, 0.5};
    double best = -DBL_MAX, tbest = base;
    unsigned i, k;
    p[0] = m[0];
    p[1] = m[1];
    for (i = 0; i < 5u; i++) {
        double t1 = base * scales[i], e = exp(t1 / g->t_c_s), pz[2], mg;
        for (k = 0; k < 2u; k++) pz[k] = m[k] - (xib[k] - m[k]) / (e - 1.0);
        mg = gait_zmp_margin(&g->p, GAIT_DOUBLE, g->h_foot, pz);
        if (mg > best + 1e-12) {
            best = mg;
            tbest = t1;
            p[0] = pz[0];
            p[1] = pz[1];
        }
        if (mg >= 0.2 * g->p.foot_width_m) break;
    }
    return tbest;
}

/* From rest at ts: take the first queued step, plan the start pieces (the ZMP toward the swing
 * foot for dur, then at the support foot for T_dbl) and the first support. */
static void plan_start(gait_t *g, double ts)
{
    const gait_entry_t *e = q_peek(g);
    gait_step_cmd_t c = e->cmd;
    uint8_t sw, sl;
    double xib[2], m[2], pz[2], fp[2], rest_v[2] = {0.0, 0.0};
    double t3 = g->p.t_double_s, base = 0.5 * (g->p.t_single_s + g->p.t_double_s);
    double th, dur;
    gait_foot_t f;

    q_pop(g);
    sw = first_swing(&c);
    sl = (uint8_t)(1u - sw);
    th = commit(g, &c, sw);
    g->cur_kind = GAIT_ST_STEP;
    g->cur_theta_rad = th;
    f = g->h_foot[sl];

    start_xi(g, &f, sl, sw, th, t3, xib);
    m[0] = g->h_c_m[0];
    m[1] = g->h_c_m[1];
    dur = start_zmp(g, m, xib, base, pz);
    g->pl_next = plane_through(g, &f, &g->nom_foot[sl], &g->nom_foot[sw]); /* the start blends into it */
    yaw_push(g, ts, yaw_last(g));
    push_piece(g, GAIT_PH_START, ts, ts + dur, ts, ts + dur + t3, m, rest_v, pz, dur);
    fp[0] = f.x_m;
    fp[1] = f.y_m;
    push_piece(g, GAIT_PH_START, ts + dur, ts + dur + t3, ts, ts + dur + t3, g->h_c_m, g->h_v_mps,
               fp, t3);
    g->pl_cur = g->pl_next;
    g->h_support_leg = sl;
    yaw_push(g, ts + dur + t3 + 0.5 * g->p.t_single_s, th);
    plan_single(g, ts + dur + t3);
}

/* Extend the plan until it covers t. */
static int extend(gait_t *g, double t)
{
    uint32_t n;
    for (n = 0; n < GAIT_MAX_PLANS_PER_SAMPLE; n++) {
        gait_phase_t *last = ph_last(g);
        const gait_entry_t *e = q_peek(g);
        if (last->kind == GAIT_PH_REST && !(last->t1_s < DBL_MAX)) {
            if (e == 0 || t < last->t0_s) return 0;
            /* steps (or a pause) came while at rest: go from the latest instant already
             * answered as rest (or the rest's start if none was), so no answer changes, even
             * when t is earlier than that instant (a caller sampling both now and ahead) */
            {
                double ts = g->t_last_s;
                if (ts < last->t0_s) ts = last->t0_s;
                last->t1_s = ts;
                last->ph_t1_s = ts;
                if (e->kind == GAIT_Q_PAUSE) {
                    last->walking = 1u;
                    plan_rest(g, ts);
                } else {
                    plan_start(g, ts);
                }
            }
            continue;
        }
        if (t < last->t1_s) return 0;
        switch (last->kind) {
        case GAIT_PH_DOUBLE:
            plan_single(g, last->t1_s);
            break;
        case GAIT_PH_REST:
            if (e != 0 && e->kind == GAIT_Q_STEP)
                plan_start(g, last->t1_s);
            else
                plan_rest(g, last->t1_s);
            break;
        case GAIT_PH_START:
        case GAIT_PH_SINGLE:
        case GAIT_PH_STOP:
        default:
            return -EFAULT; /* cannot happen: these are always followed by a planned piece */
        }
    }
    return -ERANGE;
}

/* ---- API --------------------------------------------------------------------------------- */

int gait_init(gait_t *g, const gait_params_t *p, double x_m, double y_m, double yaw_rad, double t0_s)
{
    double t_c, d[2], off[2];
    gait_phase_t ph;
    unsigned l;
    if (g == 0 || p == 0 || !params_ok(p) || !fin(x_m) || !fin(y_m) || !fin(yaw_rad) || !fin(t0_s))
        return -EINVAL;
    if (lipm_time_constant(p->z_c_m, p->g_mps2, &t_c) != 0) return -EINVAL;
    memset(g, 0, sizeof *g);
    g->p = *p;
    g->t_c_s = t_c;
    g->nom_o_m[0] = x_m;
    g->nom_o_m[1] = y_m;
    g->nom_theta_rad = yaw_rad;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        d[0] = 0.0;
        d[1] = (l == ROBOT_LEFT ? 0.5 : -0.5) * p->foot_sep_m;
        rot(yaw_rad, d, off);
        g->h_foot[l].x_m = x_m + off[0];
        g->h_foot[l].y_m = y_m + off[1];
        g->h_foot[l].z_m = 0.0;
        g->h_foot[l].yaw_rad = yaw_rad;
        g->nom_foot[l] = g->h_foot[l];
        hold_push(g, t0_s, &g->h_foot[l], (uint8_t)l);
    }
    g->h_c_m[0] = x_m;
    g->h_c_m[1] = y_m;
    g->pl_cur.o_m[0] = x_m;
    g->pl_cur.o_m[1] = y_m;
    g->pl_cur.z0_m = p->z_c_m;
    g->pl_next = g->pl_cur;
    yaw_push(g, t0_s, yaw_rad);
    phase_init(g, &ph, GAIT_PH_REST, t0_s, DBL_MAX);
    ph.c0_m[0] = ph.p0_m[0] = x_m;
    ph.c0_m[1] = ph.p0_m[1] = y_m;
    ph.walking = 0u;
    ph_push(g, &ph);
    g->t_last_s = -DBL_MAX;
    return 0;
}

static int push_entry(gait_t *g, const gait_entry_t *e)
{
    if (g->q_count >= STRIDE_MAX_STEPS) return -ENOSPC;
    if (g->stop_req) return -EPIPE;
    g->queue[(g->q_head + g->q_count) % STRIDE_MAX_STEPS] = *e;
    g->q_count++;
    return 0;
}

/* The hip-ankle distance bound of gait_check_step (its contract says what it assumes). */
static double reach_bound(const gait_params_t *p, const gait_step_cmd_t *c, double t_c)
{
    const robot_t *rb = robot_table();
    double ct = cosh(p->t_single_s / t_c), st = sinh(p->t_single_s / t_c);
    double kx = 2.0 + (1.0 + ct) * p->t_double_s / (t_c * st);
    double len = fabs(c->length_m), a = rb->ankle_to_sole_m;
    double h = fin(kx) ? len - len / kx : len; /* (a pendulum whose cosh overflows: x_bar 0) */
    double hip_z = rb->stand_pelvis_z_m + (p->z_c_m - rb->stand_com_z_m) + fabs(c->dz_m) +
                   rb->hip_offset_m[0][2];
    /* the ankle above the sole centre: Ry(pitch) Rx(roll) (0, 0, a) */
    double ax = a * cos(c->roll_rad) * sin(c->pitch_rad), ay = -a * sin(c->roll_rad);
    double az = a * cos(c->roll_rad) * cos(c->pitch_rad);
    double dx = h + fabs(ax) + fabs(rb->sole_offset_m[0]);
    double dy = fabs(0.5 * p->foot_sep_m - fabs(rb->hip_offset_m[0][1])) + 0.5 * fabs(c->lateral_m) +
                fabs(ay) + fabs(rb->sole_offset_m[1]);
    double dz = hip_z - az;
    return sqrt(dx * dx + dy * dy + dz * dz);
}

int gait_check_step(const gait_params_t *p, const gait_step_cmd_t *c, gait_step_check_t *why)
{
    gait_step_check_t r = GAIT_STEP_OK;
    double t_c = 0.0;
    if (why) *why = GAIT_STEP_NONFINITE;
    if (p == 0 || c == 0 || !params_ok(p) || lipm_time_constant(p->z_c_m, p->g_mps2, &t_c) != 0)
        return -EINVAL;
    if (!fin(c->length_m) || !fin(c->lateral_m) || !fin(c->turn_rad) || !fin(c->dz_m) ||
        !fin(c->pitch_rad) || !fin(c->roll_rad))
        return -EINVAL;
    if (fabs(c->length_m) > p->max_length_m) r = GAIT_STEP_LENGTH;
    else if (fabs(c->lateral_m) > p->max_lateral_m) r = GAIT_STEP_LATERAL;
    else if (fabs(c->turn_rad) > p->max_turn_rad) r = GAIT_STEP_TURN;
    else if (c->dz_m > p->max_step_up_m) r = GAIT_STEP_UP;
    else if (-c->dz_m > p->max_step_down_m) r = GAIT_STEP_DOWN;
    else if (fabs(c->pitch_rad) > p->max_slope_rad || fabs(c->roll_rad) > p->max_slope_rad)
        r = GAIT_STEP_SLOPE;
    else if (fabs(c->dz_m) > 1e-12 && fabs(c->length_m) < GAIT_MIN_CLIMB_LENGTH_M)
        r = GAIT_STEP_CLIMB;
    else if (!(reach_bound(p, c, t_c) <= robot_table()->max_hip_ankle_m))
        r = GAIT_STEP_REACH;
    if (why) *why = r;
    return r == GAIT_STEP_OK ? 0 : -ERANGE;
}

const char *gait_step_check_str(gait_step_check_t r)
{
    switch (r) {
    case GAIT_STEP_OK: return "ok";
    case GAIT_STEP_NONFINITE: return "not finite";
    case GAIT_STEP_LENGTH: return "step length beyond the limit";
    case GAIT_STEP_LATERAL: return "lateral travel beyond the limit";
    case GAIT_STEP_TURN: return "turn beyond the limit";
    case GAIT_STEP_UP: return "step up beyond the limit";
    case GAIT_STEP_DOWN: return "step down beyond the limit";
    case GAIT_STEP_SLOPE: return "sole tilt beyond the slope limit";
    case GAIT_STEP_CLIMB: return "a height change needs forward travel";
    case GAIT_STEP_REACH: return "beyond the legs' reach";
    case GAIT_STEP_NUM: break;
    }
    return "unknown";
}

int gait_push(gait_t *g, const gait_step_cmd_t *cmd)
{
    gait_entry_t e;
    int err;
    if (g == 0 || cmd == 0) return -EINVAL;
    err = gait_check_step(&g->p, cmd, 0);
    if (err) return err;
    memset(&e, 0, sizeof e);
    e.cmd = *cmd;
    e.kind = GAIT_Q_STEP;
    return push_entry(g, &e);
}

int gait_push_pause(gait_t *g, double pause_s)
{
    gait_entry_t e;
    if (g == 0 || !fin(pause_s) || pause_s <= 0.0) return -EINVAL;
    memset(&e, 0, sizeof e);
    e.pause_s = pause_s;
    e.kind = GAIT_Q_PAUSE;
    return push_entry(g, &e);
}

int gait_stop(gait_t *g)
{
    const gait_phase_t *last;
    if (g == 0) return -EINVAL;
    last = &g->ph[(g->ph_head + g->ph_count - 1u) % GAIT_MAX_PHASES];
    if (g->q_count == 0u && last->kind == GAIT_PH_REST && !(last->t1_s < DBL_MAX)) return 0;
    g->stop_req = 1u;
    return 0;
}

int gait_restart_at(gait_t *g, double t_s, double *t_restart_s)
{
    gait_phase_t *last;
    double ts;
    if (g == 0 || t_restart_s == 0 || !fin(t_s) || g->ph_count == 0u) return -EINVAL;
    last = &g->ph[(g->ph_head + g->ph_count - 1u) % GAIT_MAX_PHASES];
    if (last->kind != GAIT_PH_REST || last->t1_s < DBL_MAX || g->q_count == 0u) return -EAGAIN;
    /* extend() restarts at t_last_s (or the rest's start): answers after t_s are given up */
    ts = t_s < g->t_last_s ? t_s : g->t_last_s;
    if (ts < last->t0_s) ts = last->t0_s;
    g->t_last_s = ts;
    *t_restart_s = ts;
    return 0;
}

uint32_t gait_queued(const gait_t *g)
{
    uint32_t i, n = 0;
    for (i = 0; i < g->q_count; i++)
        if (g->queue[(g->q_head + i) % STRIDE_MAX_STEPS].kind == GAIT_Q_STEP) n++;
    return n;
}

uint32_t gait_footholds(const gait_t *g, gait_foothold_t *out, uint32_t max)
{
    uint32_t i, n = g->hold_count < max ? g->hold_count : max;
    for (i = 0; i < n; i++) out[i] = g->hold[(g->hold_head + i) % STRIDE_MAX_FOOTHOLDS];
    return n;
}

static double quintic(double u, double *du)
{
    if (u <= 0.0) {
        *du = 0.0;
        return 0.0;
    }
    if (u >= 1.0) {
        *du = 0.0;
        return 1.0;
    }
    *du = 30.0 * u * u * (1.0 - u) * (1.0 - u);
    return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

static void body_yaw(const gait_t *g, double t, double *yaw, double *rate)
{
    uint32_t i;
    const gait_yaw_key_t *a = &g->yaw[g->yaw_head], *b;
    *rate = 0.0;
    if (t <= a->t_s) {
        *yaw = a->yaw_rad;
        return;
    }
    for (i = 1; i < g->yaw_count; i++) {
        b = &g->yaw[(g->yaw_head + i) % GAIT_MAX_YAW_KEYS];
        if (t < b->t_s) {
            double span = b->t_s - a->t_s, du, s;
            s = quintic((t - a->t_s) / span, &du);
            *yaw = a->yaw_rad + s * (b->yaw_rad - a->yaw_rad);
            *rate = du / span * (b->yaw_rad - a->yaw_rad);
            return;
        }
        a = b;
    }
    *yaw = a->yaw_rad;
}

/* The piece that answers for t_s (the plan covers it): the last that starts at or before t_s,
 * or its neighbour at a boundary (below). 0 when there is none. */
static const gait_phase_t *piece_at(gait_t *g, double t_s)
{
    const gait_phase_t *ph = 0;
    uint32_t i;
    for (i = g->ph_count; i-- > 0u;) {
        ph = ph_at(g, i);
        if (ph->t0_s <= t_s) break;
    }
    if (ph == 0 || t_s < ph->t0_s) return 0;
    /* The instant of lift-off belongs to the double support before it (the swing foot is
     * still down, at rest): within 1 ns of a single support's start, answer from the piece
     * before (continuous there), so a sample on the boundary is in both feet's hull. Likewise
     * the instant of touchdown belongs to the double support after it (the swing foot is down,
     * at rest): within 1 ns of a single support's end, answer from the piece after. Piece
     * boundaries are sums of durations, so a caller's grid instant meant to be the touchdown
     * can fall a rounding error before it; the ZMP jumps there (from the support foot to the
     * next double support's), and such a sample must not be labelled single support. */
    if (ph->kind == GAIT_PH_SINGLE && t_s - ph->t0_s < 1e-9 && i > 0u &&
        ph_at(g, i - 1u)->support == GAIT_DOUBLE)
        ph = ph_at(g, i - 1u);
    else if (ph->kind == GAIT_PH_SINGLE && ph->t1_s - t_s < 1e-9 && i + 1u < g->ph_count &&
             ph_at(g, i + 1u)->support == GAIT_DOUBLE)
        ph = ph_at(g, i + 1u);
    /* A walk that steps pushed at rest start begins at the latest instant answered as rest
     * (extend): that instant stays the rest's, so its answer (zero acceleration) never
     * changes. (A rest of zero length, the walk's start at t0, is skipped as before.) */
    else if (ph->kind == GAIT_PH_START && t_s - ph->t0_s < 1e-9 && i > 0u &&
             ph_at(g, i - 1u)->kind == GAIT_PH_REST && ph_at(g, i - 1u)->t0_s < ph->t0_s)
        ph = ph_at(g, i - 1u);
    return ph;
}

/* A swing between footholds of different height or tilt: up to the higher one plus lift_m
 * over u in [0, r1], down to the landing over [f0, 1]; horizontally, in yaw and tilt over
 * [h0, h1]; each on the quintic (zero velocity and acceleration at its ends). Up a stair
 * (h0, h1, r1, f0) = (0.2, 0.9, 0.45, 0.55): the foot is up before it moves on, so its toe
 * clears the edges of the tread between and the tread it lands on; down a stair (0.1, 0.65,
 * 0.35, 0.65): it is over the landing before it comes down, so its heel clears the edge of the
 * tread it leaves (with a 0.25 m tread and a 0.21 m foot, the heel passes that edge at 96% of
 * the horizontal travel, a robot's foot that lags its reference later still); the same level,
 * only a tilt changes: (0.15, 0.85, 0.45, 0.55). */
static void swing_terrain(const gait_t *g, const gait_phase_t *ph, double tau, gait_sample_t *out)
{
    const gait_foot_t *f0 = &ph->foot[ph->swing_leg], *f1 = &ph->swing_to;
    double tsw = ph->t1_s - ph->t0_s, u = tau / tsw, du, s, dh, q;
    double apex = (f0->z_m > f1->z_m ? f0->z_m : f1->z_m) + g->p.lift_m;
    double h0 = 0.15, h1 = 0.85, r1 = 0.45, fa = 0.55;
    gait_foot_t *sf = &out->foot[ph->swing_leg];
    double *v = out->foot_vel_mps[ph->swing_leg];
    if (f1->z_m > f0->z_m + 1e-6) {
        h0 = 0.2;
        h1 = 0.9;
    } else if (f1->z_m < f0->z_m - 1e-6) {
        h0 = 0.1;
        h1 = 0.65;
        r1 = 0.35;
        fa = 0.65;
    }
    s = quintic((u - h0) / (h1 - h0), &du);
    dh = du / ((h1 - h0) * tsw); /* ds/dt */
    sf->x_m = f0->x_m + s * (f1->x_m - f0->x_m);
    sf->y_m = f0->y_m + s * (f1->y_m - f0->y_m);
    sf->yaw_rad = f0->yaw_rad + s * (f1->yaw_rad - f0->yaw_rad);
    sf->pitch_rad = f0->pitch_rad + s * (f1->pitch_rad - f0->pitch_rad);
    sf->roll_rad = f0->roll_rad + s * (f1->roll_rad - f0->roll_rad);
    v[0] = dh * (f1->x_m - f0->x_m);
    v[1] = dh * (f1->y_m - f0->y_m);
    out->foot_yaw_rate_rad_s[ph->swing_leg] = dh * (f1->yaw_rad - f0->yaw_rad);
    if (u < 0.5 * (r1 + fa)) {
        q = quintic(u / r1, &du);
        sf->z_m = f0->z_m + q * (apex - f0->z_m);
        v[2] = du / (r1 * tsw) * (apex - f0->z_m);
    } else {
        q = quintic((u - fa) / (1.0 - fa), &du);
        sf->z_m = apex + q * (f1->z_m - apex);
        v[2] = du / ((1.0 - fa) * tsw) * (f1->z_m - apex);
    }
}

/* The swing foot of single-support piece ph at tau after its start, into out (its pose and
 * velocity): the quintic s(u) horizontally and in yaw, the lift 16 u^2 (1 - u)^2 high; a
 * change of height or tilt: swing_terrain. */
static void swing_foot(const gait_t *g, const gait_phase_t *ph, double tau, gait_sample_t *out)
{
    const gait_foot_t *f0 = &ph->foot[ph->swing_leg], *f1 = &ph->swing_to;
    /* u over the whole support (a re-planned piece starts inside it, gait_replan) */
    double tsw = ph->ph_t1_s - ph->ph_t0_s, u = (tau + ph->t0_s - ph->ph_t0_s) / tsw, du, s, omu;
    gait_foot_t *sf = &out->foot[ph->swing_leg];
    if (u > 1.0) u = 1.0;
    omu = 1.0 - u;
    if (fabs(f1->z_m - f0->z_m) > 1e-12 || fabs(f1->pitch_rad - f0->pitch_rad) > 1e-12 ||
        fabs(f1->roll_rad - f0->roll_rad) > 1e-12) {
        swing_terrain(g, ph, tau, out);
        return;
    }
    s = quintic(u, &du);
    sf->x_m = f0->x_m + s * (f1->x_m - f0->x_m);
    sf->y_m = f0->y_m + s * (f1->y_m - f0->y_m);
    sf->yaw_rad = f0->yaw_rad + s * (f1->yaw_rad - f0->yaw_rad);
    sf->z_m = f0->z_m + g->p.lift_m * 16.0 * u * u * omu * omu; /* (level: f0 z = f1 z) */
    out->foot_vel_mps[ph->swing_leg][0] = du / tsw * (f1->x_m - f0->x_m);
    out->foot_vel_mps[ph->swing_leg][1] = du / tsw * (f1->y_m - f0->y_m);
    out->foot_vel_mps[ph->swing_leg][2] = g->p.lift_m * 32.0 * u * omu * (1.0 - 2.0 * u) / tsw;
    out->foot_yaw_rate_rad_s[ph->swing_leg] = du / tsw * (f1->yaw_rad - f0->yaw_rad);
}

/* z, z', z'' of the COM at (c, v, a) on a plane (11), into z[3]. */
static void plane_z(const gait_plane_t *pl, const double c[2], const double v[2],
                    const double a[2], double z[3])
{
    z[0] = pl->z0_m + pl->k[0] * (c[0] - pl->o_m[0]) + pl->k[1] * (c[1] - pl->o_m[1]);
    z[1] = pl->k[0] * v[0] + pl->k[1] * v[1];
    z[2] = pl->k[0] * a[0] + pl->k[1] * a[1];
}

/* The COM height of piece ph at t: on its plane, or blended from pl_a to pl_b over the
 * piece's blend span by the quintic s (z = (1 - s) z_a + s z_b and its derivatives). */
static void blend_z(const double za[3], const double zb[3], double t0, double t1, double t_s,
                    double z[3])
{
    double span = t1 - t0, u = (t_s - t0) / span, s, ds, dds;
    if (u < 0.0) u = 0.0;
    if (u > 1.0) u = 1.0;
    s = quintic(u, &ds);
    ds /= span;
    dds = (60.0 * u - 180.0 * u * u + 120.0 * u * u * u) / (span * span);
    z[0] = za[0] + s * (zb[0] - za[0]);
    z[1] = za[1] + s * (zb[1] - za[1]) + ds * (zb[0] - za[0]);
    z[2] = za[2] + s * (zb[2] - za[2]) + 2.0 * ds * (zb[1] - za[1]) + dds * (zb[0] - za[0]);
}

/* The COM height of piece ph at t: on its plane, or blended from pl_a to pl_b over the
 * piece's blend span by the quintic s (z = (1 - s) z_a + s z_b and its derivatives), then
 * (a single support before a change of slope) from there to pl_c over the second span. */
static void com_height(const gait_phase_t *ph, double t_s, const double c[2], const double v[2],
                       const double a[2], gait_sample_t *out)
{
    double za[3], zb[3], z[3], span = ph->bl_t1_s - ph->bl_t0_s;
    plane_z(&ph->pl_a, c, v, a, za);
    if (memcmp(&ph->pl_a, &ph->pl_b, sizeof ph->pl_a) == 0 || !(span > 0.0) || !(span < DBL_MAX)) {
        z[0] = za[0];
        z[1] = za[1];
        z[2] = za[2];
    } else {
        plane_z(&ph->pl_b, c, v, a, zb);
        blend_z(za, zb, ph->bl_t0_s, ph->bl_t1_s, t_s, z);
    }
    if (ph->bl2_t1_s > ph->bl2_t0_s && t_s > ph->bl2_t0_s) {
        double zc[3], zt[3];
        plane_z(&ph->pl_c, c, v, a, zc);
        zt[0] = z[0];
        zt[1] = z[1];
        zt[2] = z[2];
        blend_z(zt, zc, ph->bl2_t0_s, ph->bl2_t1_s, t_s, z);
    }
    out->com_m[2] = z[0];
    out->com_vel_mps[2] = z[1];
    out->com_acc_mps2[2] = z[2];
}

int gait_sample(gait_t *g, double t_s, gait_sample_t *out)
{
    const gait_phase_t *ph = 0;
    double c[2], v[2], a[2], tau, span;
    int err;
    if (g == 0 || out == 0 || !fin(t_s) || g->ph_count == 0u) return -EINVAL;
    if (t_s < g->ph[g->ph_head].t0_s) return -EINVAL;
    err = extend(g, t_s);
    if (err) return err;
    ph = piece_at(g, t_s);
    if (ph == 0) return -EINVAL;
    tau = t_s - ph->t0_s;
    err = propagate(g, ph, tau, c, v, a);
    if (err) return err; /* *out untouched, t_last_s too */
    memset(out, 0, sizeof *out);
    out->t_s = t_s;
    out->com_m[0] = c[0];
    out->com_m[1] = c[1];
    com_height(ph, t_s, c, v, a, out);
    out->com_vel_mps[0] = v[0];
    out->com_vel_mps[1] = v[1];
    out->com_acc_mps2[0] = a[0];
    out->com_acc_mps2[1] = a[1];
    out->zmp_m[0] = ph->p0_m[0] + ph->pv_mps[0] * tau;
    out->zmp_m[1] = ph->p0_m[1] + ph->pv_mps[1] * tau;
    out->support = (gait_support_t)ph->support;
    out->foot[0] = ph->foot[0];
    out->foot[1] = ph->foot[1];
    if (ph->kind == GAIT_PH_SINGLE) swing_foot(g, ph, tau, out);
    body_yaw(g, t_s, &out->body_yaw_rad, &out->body_yaw_rate_rad_s);
    out->step_index = ph->step_index;
    span = ph->ph_t1_s - ph->ph_t0_s;
    if (ph->kind != GAIT_PH_REST && span > 0.0 && span < DBL_MAX) {
        out->phase = (t_s - ph->ph_t0_s) / span;
        if (out->phase > 1.0) out->phase = 1.0;
        if (out->phase < 0.0) out->phase = 0.0;
    }
    out->walking = ph->walking ? 1 : 0;
    if (t_s > g->t_last_s) g->t_last_s = t_s;
    return 0;
}

/* ---- re-planning from a measured state ---------------------------------------------------- */

/* The latest swing phase u a re-plan may start at: the swing foot's path is redrawn from its
 * pose at u to the new landing, pos(u') = f0' + s(u') (f1' - f0'), and f0' = (pos - s f1') /
 * (1 - s) grows as 1 / (1 - s(u)) (6 at 0.75). */
#define GAIT_REPLAN_MAX_U 0.75

/* The foothold ring's entry for leg's touchdown at t_s gets foot f (if it is still kept). */
static void hold_set(gait_t *g, double t_s, unsigned leg, const gait_foot_t *f)
{
    uint32_t i;
    for (i = 0; i < g->hold_count; i++) {
        gait_foothold_t *h = &g->hold[(g->hold_head + i) % STRIDE_MAX_FOOTHOLDS];
        if (h->leg == leg && fabs(h->t_touchdown_s - t_s) < 1e-9) h->foot = *f;
    }
}

/* Single-support piece ph's landing by (42) from its end state (cf, vf), through limit. */
static void replan_land(const gait_t *g, gait_phase_t *ph, const double cf[2], const double vf[2],
                        gait_land_limit_fn limit, void *ctx)
{
    gait_foot_t land = ph->swing_to;
    foothold_42(g, ph, cf, vf, &land);
    if (limit) limit(ctx, &ph->foot[ph->swing_leg == ROBOT_LEFT ? ROBOT_RIGHT : ROBOT_LEFT],
                     ph->swing_leg, &land);
    ph->swing_to = land;
}

int gait_replan(gait_t *g, double t_s, const double c_m[2], const double v_mps[2],
                gait_land_limit_fn limit, void *ctx)
{
    gait_phase_t np, *ph;
    gait_sample_t now;
    gait_foot_t feet[STRIDE_NUM_LEGS];
    double cf[2], vf[2], cp[2], vp[2], u, s, du;
    uint32_t i = 0, j;
    unsigned k, sw;
    int found = 0;
    if (g == 0 || c_m == 0 || v_mps == 0 || !fin(t_s) || g->ph_count == 0u) return -EINVAL;
    if (!fin(c_m[0]) || !fin(c_m[1]) || !fin(v_mps[0]) || !fin(v_mps[1])) return -EINVAL;
    if (t_s > g->t_last_s || t_s < g->ph[g->ph_head].t0_s) return -EINVAL;
    for (j = g->ph_count; j-- > 0u;) {
        if (ph_at(g, j)->t0_s <= t_s) {
            i = j;
            found = 1;
            break;
        }
    }
    if (!found) return -EINVAL;
    ph = ph_at(g, i);
    if (ph->kind != GAIT_PH_SINGLE || ph->closing || t_s - ph->t0_s < 1e-9 ||
        ph->t1_s - t_s < 1e-9)
        return -EBUSY;
    u = (t_s - ph->ph_t0_s) / (ph->ph_t1_s - ph->ph_t0_s);
    if (!(u < GAIT_REPLAN_MAX_U)) return -EBUSY;
    for (j = i + 1u; j < g->ph_count; j++) {
        const gait_phase_t *q = ph_at(g, j);
        if (!((q->kind == GAIT_PH_SINGLE && !q->closing) || q->kind == GAIT_PH_DOUBLE))
            return -EBUSY;
    }
    if (g->ph_count == GAIT_MAX_PHASES && i == 0u) return -EBUSY;
    /* the measured state must be one the pendulum can be propagated from over the plan ahead */
    if (propagate(g, ph, t_s - ph->t0_s, cp, vp, 0)) return -EINVAL;
    for (k = 0; k < 2u; k++)
        if (!(fabs(c_m[k] - cp[k]) <= 1.0 && fabs(v_mps[k] - vp[k]) <= 10.0)) return -EINVAL;

    /* the piece from t_s: the measured state, the same ZMP, the swing foot from where it is */
    memset(&now, 0, sizeof now);
    swing_foot(g, ph, t_s - ph->t0_s, &now);
    np = *ph;
    np.t0_s = t_s;
    np.c0_m[0] = c_m[0];
    np.c0_m[1] = c_m[1];
    np.v0_mps[0] = v_mps[0];
    np.v0_mps[1] = v_mps[1];
    (void)propagate(g, &np, np.t1_s - t_s, cf, vf, 0);
    replan_land(g, &np, cf, vf, limit, ctx);
    sw = np.swing_leg;
    s = quintic(u, &du);
    np.foot[sw].x_m = (now.foot[sw].x_m - s * np.swing_to.x_m) / (1.0 - s);
    np.foot[sw].y_m = (now.foot[sw].y_m - s * np.swing_to.y_m) / (1.0 - s);
    hold_set(g, np.t1_s, sw, &np.swing_to);
    feet[0] = np.foot[0];
    feet[1] = np.foot[1];
    feet[sw] = np.swing_to;

    /* insert it after the piece it splits (the oldest piece dropped when the ring is full) */
    if (g->ph_count == GAIT_MAX_PHASES) {
        g->ph_head = (g->ph_head + 1u) % GAIT_MAX_PHASES;
        g->ph_count--;
        i--;
    }
    ph_at(g, i)->t1_s = t_s;
    for (j = g->ph_count; j > i + 1u; j--) *ph_at(g, j) = *ph_at(g, j - 1u);
    g->ph_count++;
    *ph_at(g, i + 1u) = np;

    /* the plan after it, the same steps from the new state */
    for (k = 0; k < 2u; k++) {
        cp[k] = cf[k];
        vp[k] = vf[k];
    }
    for (j = i + 2u; j < g->ph_count; j++) {
        gait_phase_t *q = ph_at(g, j);
        q->foot[0] = feet[0];
        q->foot[1] = feet[1];
        if (q->kind == GAIT_PH_DOUBLE) {
            for (k = 0; k < 2u; k++) {
                q->c0_m[k] = q->p0_m[k] = cf[k];
                q->v0_mps[k] = q->pv_mps[k] = vf[k];
                cp[k] = cf[k] + vf[k] * (q->t1_s - q->t0_s);
                vp[k] = vf[k];
            }
        } else {
            const gait_foot_t *f = &feet[q->support == GAIT_LEFT ? ROBOT_LEFT : ROBOT_RIGHT];
            for (k = 0; k < 2u; k++) {
                q->c0_m[k] = cp[k];
                q->v0_mps[k] = vp[k];
            }
            q->p0_m[0] = f->x_m;
            q->p0_m[1] = f->y_m;
            (void)propagate(g, q, q->t1_s - q->t0_s, cf, vf, 0);
            replan_land(g, q, cf, vf, limit, ctx);
            hold_set(g, q->t1_s, q->swing_leg, &q->swing_to);
            feet[q->swing_leg] = q->swing_to;
            for (k = 0; k < 2u; k++) {
                cp[k] = cf[k];
                vp[k] = vf[k];
            }
        }
    }
    /* the horizon: the end of the last piece */
    for (k = 0; k < 2u; k++) {
        g->h_c_m[k] = cp[k];
        g->h_v_mps[k] = vp[k];
    }
    g->h_foot[0] = feet[0];
    g->h_foot[1] = feet[1];
    return 0;
}

/* ---- support polygon --------------------------------------------------------------------- */

static void foot_corners(const gait_params_t *p, const gait_foot_t *f, double out[4][2])
{
    static const double sx[4] = {1.0, -1.0, -1.0, 1.0}, sy[4] = {1.0, 1.0, -1.0, -1.0};
    unsigned i;
    for (i = 0; i < 4u; i++) {
        double d[2], w[2];
        d[0] = 0.5 * p->foot_length_m * sx[i];
        d[1] = 0.5 * p->foot_width_m * sy[i];
        rot(f->yaw_rad, d, w);
        out[i][0] = f->x_m + w[0];
        out[i][1] = f->y_m + w[1];
    }
}

/* Signed distance from the edges of a counter-clockwise convex polygon, positive inside. */
static double poly_margin(const double (*h)[2], unsigned n, const double q[2])
{
    double m = DBL_MAX;
    unsigned i;
    for (i = 0; i < n; i++) {
        const double *a = h[i], *b = h[(i + 1u) % n];
        double ex = b[0] - a[0], ey = b[1] - a[1], len = sqrt(ex * ex + ey * ey), d;
        if (!(len > 0.0)) continue;
        d = (ex * (q[1] - a[1]) - ey * (q[0] - a[0])) / len;
        if (d < m) m = d;
    }
    return m;
}

double gait_zmp_margin(const gait_params_t *p, gait_support_t support, const gait_foot_t *foot,
                       const double *zmp_m)
{
    double pts[8][2], hull[16][2], c[4][2];
    unsigned n;
    switch (support) {
    case GAIT_LEFT:
    case GAIT_RIGHT:
        foot_corners(p, &foot[support == GAIT_LEFT ? 0 : 1], c);
        return poly_margin((const double(*)[2])c, 4u, zmp_m);
    case GAIT_DOUBLE:
    default:
        break;
    }
    foot_corners(p, &foot[0], c);
    memcpy(pts, c, sizeof c);
    foot_corners(p, &foot[1], c);
    memcpy(pts + 4, c, sizeof c);
    n = geom2_hull8(pts, hull);
    return poly_margin((const double(*)[2])hull, n, zmp_m);
}
