/* stride — the stabiliser (contract in stab.h).
 *
 * Choices made here:
 *  - t_conv_s 0.15 s: k = 1 + 1 / (omega 0.15) = 2.9 for the paper's z_c 0.8 m (omega 3.5 /s).
 *    The DCM error then decays twice as fast as the pendulum diverges (1 / omega = 0.29 s),
 *    slow enough for the ZMP the joints realise (the PD's stiffness through the feed-forward)
 *    to follow. In the SIL, pushes at mid single support survived less with 0.08 s (the ZMP
 *    saturates at the sole's edge at once and the correction chatters) and with 0.3 s.
 *  - margin_m 0.01 m: the ZMP kept a centimetre inside the sole's edge, where the foot is still
 *    flat on the ground with the contact's compliance.
 *  - hip_max_Nm 0 by default: the torso torque fights the torso feedback that keeps the torso
 *    upright (ctrl.h's torso_k); in the SIL a cap of 50 or 150 N m made no push survivable
 *    that was not survived without it.
 *  - The polygon: corners of the shrunk rectangles, their convex hull (geom2.h: Andrew's
 *    monotone chain, the same as the pattern's ZMP margin); a point outside goes to the nearest
 *    point of the hull's edges.
 */
#include "stab.h"

#include "geom2.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

static int fin(double x)
{
    return isfinite(x) ? 1 : 0;
}

int stab_default_config(stab_config_t *cfg, const gait_params_t *gp, double mass_kg)
{
    if (cfg == NULL || gp == NULL) return -EINVAL;
    if (!fin(gp->z_c_m) || gp->z_c_m <= 0.0 || !fin(gp->g_mps2) || gp->g_mps2 <= 0.0 ||
        !fin(mass_kg) || mass_kg <= 0.0)
        return -EINVAL;
    cfg->omega_per_s = sqrt(gp->g_mps2 / gp->z_c_m);
    cfg->t_conv_s = 0.15;
    cfg->margin_m = 0.01;
    cfg->foot_length_m = gp->foot_length_m;
    cfg->foot_width_m = gp->foot_width_m;
    cfg->mass_kg = mass_kg;
    cfg->g_mps2 = gp->g_mps2;
    cfg->hip_max_Nm = 0.0;
    return 0;
}

static int config_ok(const stab_config_t *c)
{
    return fin(c->omega_per_s) && c->omega_per_s > 0.0 && fin(c->t_conv_s) && c->t_conv_s > 0.0 &&
           fin(c->foot_length_m) && c->foot_length_m > 0.0 && fin(c->foot_width_m) &&
           c->foot_width_m > 0.0 && fin(c->margin_m) && c->margin_m >= 0.0 &&
           c->margin_m < 0.5 * c->foot_width_m && c->margin_m < 0.5 * c->foot_length_m &&
           fin(c->mass_kg) && c->mass_kg > 0.0 && fin(c->g_mps2) && c->g_mps2 > 0.0 &&
           fin(c->hip_max_Nm) && c->hip_max_Nm >= 0.0;
}

int stab_init(stab_t *s, const stab_config_t *cfg)
{
    if (s == NULL || cfg == NULL || !config_ok(cfg)) return -EINVAL;
    s->cfg = *cfg;
    s->k = 1.0 + 1.0 / (cfg->omega_per_s * cfg->t_conv_s);
    s->cnt.updates = 0u;
    s->cnt.bad_input = 0u;
    s->cnt.clamped = 0u;
    s->cnt.saturated = 0u;
    s->poly_ok = 0;
    return 0;
}

/* Corners of one foot's shrunk rectangle into xy[0..4). */
static void foot_corners(const stab_config_t *cfg, const gait_foot_t *f, double xy[][2])
{
    const double hl = 0.5 * cfg->foot_length_m - cfg->margin_m;
    const double hw = 0.5 * cfg->foot_width_m - cfg->margin_m;
    const double cs = cos(f->yaw_rad), sn = sin(f->yaw_rad);
    static const double sx[4] = {-1.0, 1.0, 1.0, -1.0}, sy[4] = {-1.0, -1.0, 1.0, 1.0};
    unsigned i;
    for (i = 0; i < 4u; i++) {
        const double lx = sx[i] * hl, ly = sy[i] * hw;
        xy[i][0] = f->x_m + cs * lx - sn * ly;
        xy[i][1] = f->y_m + sn * lx + cs * ly;
    }
}

int stab_support_polygon(const stab_config_t *cfg, const gait_sample_t *p, double xy[8][2])
{
    double pt[8][2], h[16][2];
    unsigned i, k;
    if (cfg == NULL || p == NULL || xy == NULL) return -EINVAL;
    if (p->support == GAIT_LEFT || p->support == GAIT_RIGHT) {
        foot_corners(cfg, &p->foot[p->support == GAIT_LEFT ? 0 : 1], xy); /* already CCW */
        return 4;
    }
    if (p->support != GAIT_DOUBLE) return -EINVAL;
    foot_corners(cfg, &p->foot[0], pt);
    foot_corners(cfg, &p->foot[1], pt + 4);
    k = geom2_hull8(pt, h);
    if (k > 8u) k = 8u; /* cannot happen: a hull of eight points */
    for (i = 0; i < k; i++) {
        xy[i][0] = h[i][0];
        xy[i][1] = h[i][1];
    }
    return (int)k;
}

/* The support polygon of p (stab_support_polygon), kept in s while the support and the
 * supporting feet stay the same to the bit; its corner count, copied into poly. */
static int support_polygon(stab_t *s, const gait_sample_t *p, double poly[8][2])
{
    double feet[STRIDE_NUM_LEGS][3];
    unsigned l;
    memset(feet, 0, sizeof feet);
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        if ((p->support == GAIT_LEFT && l != 0u) || (p->support == GAIT_RIGHT && l != 1u)) continue;
        feet[l][0] = p->foot[l].x_m;
        feet[l][1] = p->foot[l].y_m;
        feet[l][2] = p->foot[l].yaw_rad;
    }
    if (!s->poly_ok || s->poly_support != p->support || memcmp(feet, s->poly_feet, sizeof feet) != 0) {
        s->poly_n = stab_support_polygon(&s->cfg, p, s->poly);
        s->poly_support = p->support;
        memcpy(s->poly_feet, feet, sizeof feet);
        s->poly_ok = 1;
    }
    memcpy(poly, s->poly, sizeof s->poly);
    return s->poly_n;
}

/* q into the convex CCW polygon poly[0..n): unchanged if inside, else the nearest point of
 * its edges. Returns 1 if it was moved. */
static int clamp_polygon(double poly[8][2], unsigned n, double q[2])
{
    double best[2] = {q[0], q[1]}, best_d2 = -1.0;
    unsigned i, outside = 0u;
    for (i = 0; i < n; i++)
        if (geom2_cross(poly[i], poly[(i + 1u) % n], q) < 0.0) outside = 1u;
    if (!outside) return 0;
    for (i = 0; i < n; i++) {
        const double *a = poly[i], *b = poly[(i + 1u) % n];
        const double ex = b[0] - a[0], ey = b[1] - a[1];
        const double l2 = ex * ex + ey * ey;
        double u = l2 > 0.0 ? ((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / l2 : 0.0, x, y, d2;
        u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
        x = a[0] + u * ex;
        y = a[1] + u * ey;
        d2 = (q[0] - x) * (q[0] - x) + (q[1] - y) * (q[1] - y);
        if (best_d2 < 0.0 || d2 < best_d2) {
            best_d2 = d2;
            best[0] = x;
            best[1] = y;
        }
    }
    q[0] = best[0];
    q[1] = best[1];
    return 1;
}

static int sample_finite(const gait_sample_t *p)
{
    unsigned l;
    if (!fin(p->zmp_m[0]) || !fin(p->zmp_m[1])) return 0;
    for (l = 0; l < STRIDE_NUM_LEGS; l++)
        if (!fin(p->foot[l].x_m) || !fin(p->foot[l].y_m) || !fin(p->foot[l].yaw_rad)) return 0;
    return 1;
}

int stab_update(stab_t *s, const double c_m[2], const double cdot_mps[2], const double c_ref_m[2],
                const double cdot_ref_mps[2], const gait_sample_t *p, stab_out_t *out)
{
    const stab_config_t *cfg;
    double poly[8][2], r[2], mg;
    unsigned a;
    int n;
    if (s == NULL || c_m == NULL || cdot_mps == NULL || c_ref_m == NULL || cdot_ref_mps == NULL ||
        p == NULL || out == NULL)
        return -EINVAL;
    if (p->support != GAIT_DOUBLE && p->support != GAIT_LEFT && p->support != GAIT_RIGHT)
        return -EINVAL;
    cfg = &s->cfg;
    out->flags = 0u;
    for (a = 0; a < 2u; a++) {
        out->zmp_m[a] = p->zmp_m[a];
        out->dp_m[a] = 0.0;
        out->dp_want_m[a] = 0.0;
        out->ldot_Nm[a] = 0.0;
        out->xi_m[a] = c_m[a] + cdot_mps[a] / cfg->omega_per_s;
        out->xi_ref_m[a] = c_ref_m[a] + cdot_ref_mps[a] / cfg->omega_per_s;
    }
    if (!fin(out->xi_m[0]) || !fin(out->xi_m[1]) || !fin(out->xi_ref_m[0]) ||
        !fin(out->xi_ref_m[1]) || !sample_finite(p)) {
        out->flags = STAB_FLAG_BAD_INPUT;
        s->cnt.bad_input++;
        return -EDOM;
    }
    s->cnt.updates++;
    for (a = 0; a < 2u; a++) {
        out->dp_want_m[a] = s->k * (out->xi_m[a] - out->xi_ref_m[a]);
        out->zmp_m[a] = p->zmp_m[a] + out->dp_want_m[a];
    }
    n = support_polygon(s, p, poly);
    if (n >= 3 && clamp_polygon(poly, (unsigned)n, out->zmp_m)) {
        out->flags |= STAB_FLAG_CLAMPED;
        s->cnt.clamped++;
    }
    for (a = 0; a < 2u; a++) {
        out->dp_m[a] = out->zmp_m[a] - p->zmp_m[a];
        r[a] = out->dp_want_m[a] - out->dp_m[a];
    }
    if (out->flags & STAB_FLAG_CLAMPED) {
        mg = cfg->mass_kg * cfg->g_mps2;
        out->ldot_Nm[0] = -mg * r[1];
        out->ldot_Nm[1] = mg * r[0];
        for (a = 0; a < 2u; a++) {
            if (out->ldot_Nm[a] > cfg->hip_max_Nm) out->ldot_Nm[a] = cfg->hip_max_Nm;
            if (out->ldot_Nm[a] < -cfg->hip_max_Nm) out->ldot_Nm[a] = -cfg->hip_max_Nm;
        }
        if (cfg->hip_max_Nm > 0.0) out->flags |= STAB_FLAG_HIP;
        if (fabs(out->ldot_Nm[1] - mg * r[0]) > 1e-9 || fabs(out->ldot_Nm[0] + mg * r[1]) > 1e-9) {
            out->flags |= STAB_FLAG_SATURATED;
            s->cnt.saturated++;
        }
    }
    return 0;
}
