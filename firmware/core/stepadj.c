/* stride — step adjustment (contract in stepadj.h).
 *
 * Choices made here:
 *  - The trigger is the stabiliser's law (stab.h, the same t_conv_s 0.15 s and margin 0.01 m):
 *    the step is adjusted exactly when the ankles could not take the DCM error back, whether or
 *    not the stabiliser runs. e_min_m 0.015 m keeps the estimate's own error (est.h: a few mm
 *    of COM, a few cm/s of velocity, so about 1 cm of DCM) from re-planning nominal walks.
 *  - max_u 0.6: later in the swing there is too little time left to move the foot (the path is
 *    redrawn from where the foot is, gait_replan), and the landing's effect is small anyway;
 *    min_gap_s 0.1 s: after an adjustment the pattern is the measured state, and a second one
 *    is only worth making for a push still going on (pushes last 0.1 s).
 *  - Limits: max_dx_m 0.35 and reach_m 0.42 (the legs are 0.60 m, hip to ankle 0.55 m when
 *    standing, so each foot reaches about 0.24 m ahead of or behind its hip); max_sep_m 0.35
 *    (the soles 0.18 m apart when standing, the hips 0.12); margin_coll_m 0.01.
 */
#include "stepadj.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

static int fin(double x)
{
    return isfinite(x) ? 1 : 0;
}

int stepadj_default_config(stepadj_config_t *cfg, const gait_params_t *gp)
{
    if (cfg == NULL || gp == NULL) return -EINVAL;
    if (!fin(gp->z_c_m) || gp->z_c_m <= 0.0 || !fin(gp->g_mps2) || gp->g_mps2 <= 0.0 ||
        !fin(gp->foot_length_m) || gp->foot_length_m <= 0.0 || !fin(gp->foot_width_m) ||
        gp->foot_width_m <= 0.0)
        return -EINVAL;
    cfg->omega_per_s = sqrt(gp->g_mps2 / gp->z_c_m);
    cfg->t_conv_s = 0.15;
    cfg->margin_m = 0.01;
    cfg->e_min_m = 0.005;
    cfg->max_u = 0.6;
    cfg->min_gap_s = 0.1;
    cfg->max_dx_m = 0.35;
    cfg->max_sep_m = 0.35;
    cfg->margin_coll_m = 0.01;
    cfg->reach_m = 0.42;
    cfg->foot_length_m = gp->foot_length_m;
    cfg->foot_width_m = gp->foot_width_m;
    return 0;
}

static int config_ok(const stepadj_config_t *c)
{
    double min_sep;
    if (!(fin(c->omega_per_s) && c->omega_per_s > 0.0 && fin(c->t_conv_s) && c->t_conv_s > 0.0 &&
          fin(c->margin_m) && c->margin_m >= 0.0 && fin(c->e_min_m) && c->e_min_m >= 0.0 &&
          fin(c->max_u) && c->max_u >= 0.0 && c->max_u <= 0.75 && fin(c->min_gap_s) &&
          c->min_gap_s >= 0.0 && fin(c->max_dx_m) && c->max_dx_m > 0.0 && fin(c->max_sep_m) &&
          fin(c->margin_coll_m) && c->margin_coll_m >= 0.0 && fin(c->reach_m) &&
          fin(c->foot_length_m) && c->foot_length_m > 0.0 && fin(c->foot_width_m) &&
          c->foot_width_m > 0.0))
        return 0;
    min_sep = c->foot_width_m + c->margin_coll_m;
    return c->max_sep_m > min_sep && c->reach_m > min_sep;
}

int stepadj_init(stepadj_t *s, const stepadj_config_t *cfg, const gait_params_t *gp)
{
    if (s == NULL || cfg == NULL || gp == NULL || !config_ok(cfg)) return -EINVAL;
    s->cfg = *cfg;
    s->gp = *gp;
    s->gp.foot_length_m = cfg->foot_length_m;
    s->gp.foot_width_m = cfg->foot_width_m;
    s->k = 1.0 + 1.0 / (cfg->omega_per_s * cfg->t_conv_s);
    s->t_last_s = -DBL_MAX;
    s->last_flags = 0u;
    s->cnt.replans = 0u;
    s->cnt.refused = 0u;
    s->cnt.limited = 0u;
    return 0;
}

unsigned stepadj_limit(const stepadj_config_t *cfg, const gait_foot_t *sup, unsigned swing_leg,
                       gait_foot_t *land)
{
    const double cs = cos(sup->yaw_rad), sn = sin(sup->yaw_rad);
    const double side = swing_leg == 0u ? 1.0 : -1.0;
    const double dyaw = land->yaw_rad - sup->yaw_rad;
    const double wx = land->x_m - sup->x_m, wy = land->y_m - sup->y_m;
    double x = cs * wx + sn * wy, y = side * (-sn * wx + cs * wy);
    double y_min = 0.5 * cfg->foot_width_m + cfg->margin_coll_m +
                   0.5 * cfg->foot_length_m * fabs(sin(dyaw)) +
                   0.5 * cfg->foot_width_m * fabs(cos(dyaw));
    unsigned flags = 0u;
    if (y < y_min) {
        y = y_min;
        flags |= STEPADJ_LIM_COLLISION;
    }
    if (y > cfg->max_sep_m) {
        y = cfg->max_sep_m > y_min ? cfg->max_sep_m : y_min;
        flags |= STEPADJ_LIM_LATERAL;
    }
    if (fabs(x) > cfg->max_dx_m) {
        x = x > 0.0 ? cfg->max_dx_m : -cfg->max_dx_m;
        flags |= STEPADJ_LIM_LENGTH;
    }
    if (x * x + y * y > cfg->reach_m * cfg->reach_m) {
        double r2 = cfg->reach_m * cfg->reach_m - y * y, ax = r2 > 0.0 ? sqrt(r2) : 0.0;
        x = x > 0.0 ? ax : -ax;
        flags |= STEPADJ_LIM_REACH;
    }
    if (flags) {
        y *= side;
        land->x_m = sup->x_m + cs * x - sn * y;
        land->y_m = sup->y_m + sn * x + cs * y;
    }
    return flags;
}

/* The part of the DCM error the support foot cannot take, into ex (world x, y): the measured
 * capture point relative to the pattern's, p_ref + e, less its nearest point of the support
 * foot's rectangle shrunk by margin_m. 0 with ex set, -EDOM for a non-finite input or a sample
 * not in single support. */
static int dcm_excess(const stepadj_t *s, const gait_sample_t *p, const double c_m[2],
                      const double v_mps[2], double ex[2])
{
    const gait_foot_t *f;
    double q[2], d[2], l[2], cs, sn, hl, hw;
    unsigned a;
    if (p->support != GAIT_LEFT && p->support != GAIT_RIGHT) return -EDOM;
    for (a = 0; a < 2u; a++) {
        if (!fin(c_m[a]) || !fin(v_mps[a])) return -EDOM;
        q[a] = p->zmp_m[a] + (c_m[a] - p->com_m[a]) +
               (v_mps[a] - p->com_vel_mps[a]) / s->cfg.omega_per_s;
    }
    f = &p->foot[p->support == GAIT_LEFT ? 0 : 1];
    cs = cos(f->yaw_rad);
    sn = sin(f->yaw_rad);
    d[0] = q[0] - f->x_m;
    d[1] = q[1] - f->y_m;
    l[0] = cs * d[0] + sn * d[1];
    l[1] = -sn * d[0] + cs * d[1];
    hl = 0.5 * s->cfg.foot_length_m - s->cfg.margin_m;
    hw = 0.5 * s->cfg.foot_width_m - s->cfg.margin_m;
    l[0] = l[0] > hl ? l[0] - hl : (l[0] < -hl ? l[0] + hl : 0.0);
    l[1] = l[1] > hw ? l[1] - hw : (l[1] < -hw ? l[1] + hw : 0.0);
    ex[0] = cs * l[0] - sn * l[1];
    ex[1] = sn * l[0] + cs * l[1];
    return 0;
}

int stepadj_need(const stepadj_t *s, const gait_sample_t *p, const double c_m[2],
                 const double v_mps[2])
{
    double ex[2];
    if (s == NULL || p == NULL || c_m == NULL || v_mps == NULL) return 0;
    if (dcm_excess(s, p, c_m, v_mps, ex)) return 0;
    return sqrt(ex[0] * ex[0] + ex[1] * ex[1]) >= s->cfg.e_min_m ? 1 : 0;
}

/* gait_replan's landing limit: stepadj_limit, the flags kept. */
static void limit_cb(void *ctx, const gait_foot_t *support, unsigned swing_leg, gait_foot_t *land)
{
    stepadj_t *s = (stepadj_t *)ctx;
    unsigned f = stepadj_limit(&s->cfg, support, swing_leg, land);
    if (f) s->cnt.limited++;
    s->last_flags |= f;
}

int stepadj_update(stepadj_t *s, gait_t *g, const gait_sample_t *p, const double c_m[2],
                   const double v_mps[2])
{
    double ex[2], c[2], v[2];
    unsigned a;
    int err;
    if (s == NULL || g == NULL || p == NULL || c_m == NULL || v_mps == NULL) return -EINVAL;
    if (!p->walking || !(p->phase <= s->cfg.max_u)) return 0;
    if (s->t_last_s > -DBL_MAX && p->t_s - s->t_last_s < s->cfg.min_gap_s) return 0;
    if (dcm_excess(s, p, c_m, v_mps, ex)) return 0;
    if (!(sqrt(ex[0] * ex[0] + ex[1] * ex[1]) >= s->cfg.e_min_m)) return 0;
    for (a = 0; a < 2u; a++) {
        c[a] = p->com_m[a];
        v[a] = p->com_vel_mps[a] + s->cfg.omega_per_s * ex[a];
    }
    s->last_flags = 0u;
    err = gait_replan(g, p->t_s, c, v, limit_cb, s);
    if (err == -EBUSY) {
        s->cnt.refused++;
        return 0;
    }
    if (err) return err;
    s->t_last_s = p->t_s;
    s->cnt.replans++;
    return 1;
}
