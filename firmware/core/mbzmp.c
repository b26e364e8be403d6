/* stride — compensation of the legs' dynamics in the COM reference (contract in mbzmp.h). */
#include "mbzmp.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

static int fin(double x)
{
    return isfinite(x);
}

/* The height at which a sideways shift of the COM acts: moving the pelvis with the feet held
 * moves the high links (the body) more than the low ones, so the links' sum of m z dx per
 * unit of m dx lies above the COM. Measured in the walking posture by a 1 mm pelvis shift. */
static int effective_height(const robot_t *r, double *z_eff)
{
    kin_pose_t pelvis, sole;
    double q[STRIDE_NUM_JOINTS], num = 0.0, den = 0.0, mass[INVDYN_LINKS];
    invdyn_links_t a, b;
    unsigned l, i, step;
    const double eps = 1e-3;
    mass[0] = r->body.mass_kg;
    for (i = 0; i < STRIDE_NUM_JOINTS; i++) mass[1u + i] = r->leg[i % STRIDE_JOINTS_PER_LEG].mass_kg;
    for (step = 0; step < 2u; step++) {
        /* cppcheck-suppress uninitvar ; out is where this step writes its links: a and b are not read here */
        invdyn_links_t *out = step ? &b : &a;
        int err;
        pelvis.p_m[0] = step ? eps : 0.0;
        pelvis.p_m[1] = 0.0;
        pelvis.p_m[2] = r->stand_pelvis_z_m;
        kin_rot_rpy(0.0, 0.0, 0.0, &pelvis.R);
        for (l = 0; l < STRIDE_NUM_LEGS; l++) {
            sole.p_m[0] = 0.0;
            sole.p_m[1] = l == 0u ? r->stand_foot_y_m : -r->stand_foot_y_m;
            sole.p_m[2] = 0.0;
            kin_rot_rpy(0.0, 0.0, 0.0, &sole.R);
            err = kin_leg_ik(r, (robot_leg_t)l, &pelvis, &sole, &q[STRIDE_JOINTS_PER_LEG * l], NULL, NULL);
            if (err) return err;
        }
        err = invdyn_link_coms(r, &pelvis, q, out);
        if (err) return err;
    }
    for (i = 0; i < INVDYN_LINKS; i++) {
        double dx = b.v[i][0] - a.v[i][0];
        num += mass[i] * a.v[i][2] * dx;
        den += mass[i] * dx;
    }
    if (!(den > 0.0) || !(num > 0.0)) return -EINVAL;
    *z_eff = num / den;
    return 0;
}

int mbzmp_init(mbzmp_t *m, const robot_t *robot, gait_t *g, double t0_s)
{
    unsigned j;
    double z_eff;
    int err;
    if (!m || !robot || !g || !fin(t0_s) || !(g->p.z_c_m > 0.0) || !(g->p.g_mps2 > 0.0))
        return -EINVAL;
    memset(m, 0, sizeof *m);
    m->robot = robot;
    m->look = g;
    m->t0_s = t0_s;
    err = effective_height(robot, &z_eff);
    if (err) return err;
    m->z_eff_m = z_eff;
    m->w_rad_s = sqrt(g->p.g_mps2 / z_eff);
    m->mass_kg[0] = robot->body.mass_kg;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        m->mass_kg[1u + j] = robot->leg[j % STRIDE_JOINTS_PER_LEG].mass_kg;
    for (j = 0; j <= MBZMP_WIN_BEHIND; j++)
        m->weight[j] = exp(-m->w_rad_s * (double)j * MBZMP_DT_S);
    err = kin_tracker_init(&m->kin, robot);
    return err;
}

void mbzmp_track_target(const robot_t *r, const gait_sample_t *p, const double off_m[2],
                        kin_track_target_t *tgt)
{
    unsigned l;
    tgt->com_m[0] = p->com_m[0] + (off_m ? off_m[0] : 0.0);
    tgt->com_m[1] = p->com_m[1] + (off_m ? off_m[1] : 0.0);
    tgt->pelvis_z_m = r->stand_pelvis_z_m;
    tgt->pelvis_rpy_rad[0] = 0.0;
    tgt->pelvis_rpy_rad[1] = 0.0;
    tgt->pelvis_rpy_rad[2] = p->body_yaw_rad;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        tgt->sole[l].p_m[0] = p->foot[l].x_m;
        tgt->sole[l].p_m[1] = p->foot[l].y_m;
        tgt->sole[l].p_m[2] = p->foot[l].z_m;
        kin_rot_rpy(0.0, 0.0, p->foot[l].yaw_rad, &tgt->sole[l].R);
    }
}

/* Sample the pattern at grid index k: posture, link COMs, and the pattern's own ZMP. */
static int sample(mbzmp_t *m, uint32_t k, invdyn_links_t *pos, double zmp[2])
{
    const robot_t *r = m->robot;
    gait_sample_t p;
    kin_track_target_t tgt;
    kin_track_solution_t sol;
    double t = m->t0_s + (double)k * MBZMP_DT_S, w2 = m->look->p.g_mps2 / m->look->p.z_c_m;
    int err = gait_sample(m->look, t, &p);
    if (err) return err;
    mbzmp_track_target(r, &p, NULL, &tgt);
    err = kin_track_com(&m->kin, r, &tgt, &sol);
    if (err) return err;
    /* sol is the look-ahead tracker's last solution: the frames its IK built (the tracker's
     * last_frames, what kin_tracker_fk gives for sol; frames_ok after a successful call), no FK
     * and no copy of them */
    if (!m->kin.frames_ok) return -EINVAL;
    err = invdyn_link_coms_from_frames(r, &sol.pelvis, m->kin.last_frames, pos);
    if (err) return err;
    zmp[0] = p.com_m[0] - p.com_acc_mps2[0] / w2;
    zmp[1] = p.com_m[1] - p.com_acc_mps2[1] / w2;
    return 0;
}

/* Dp at grid index k-1 from the link COMs at k-2, k-1, k (pos[0..2]). */
static void store_dp(mbzmp_t *m, uint32_t k_mid, const double zmp_mid[2])
{
    const double dt2 = MBZMP_DT_S * MBZMP_DT_S, g = m->look->p.g_mps2;
    double nx = 0.0, ny = 0.0, d = 0.0, *dp = m->dp[k_mid % MBZMP_RING], mag;
    unsigned i, a;
    for (i = 0; i < INVDYN_LINKS; i++) {
        double acc[3];
        for (a = 0; a < 3u; a++)
            acc[a] = (m->pos[2].v[i][a] - 2.0 * m->pos[1].v[i][a] + m->pos[0].v[i][a]) / dt2;
        nx += m->mass_kg[i] * (m->pos[1].v[i][0] * (acc[2] + g) - m->pos[1].v[i][2] * acc[0]);
        ny += m->mass_kg[i] * (m->pos[1].v[i][1] * (acc[2] + g) - m->pos[1].v[i][2] * acc[1]);
        d += m->mass_kg[i] * (acc[2] + g);
    }
    if (!(d > 0.0) || !fin(nx) || !fin(ny)) {
        dp[0] = dp[1] = 0.0;
    } else {
        dp[0] = nx / d - zmp_mid[0];
        dp[1] = ny / d - zmp_mid[1];
    }
    mag = sqrt(dp[0] * dp[0] + dp[1] * dp[1]);
    if (mag > m->max_dp_m) m->max_dp_m = mag;
    m->n_dp = k_mid + 1u;
}

int mbzmp_update(mbzmp_t *m, double t_s)
{
    unsigned n;
    int ret = 0;
    if (!m || !fin(t_s)) return -EINVAL;
    for (n = 0; n < MBZMP_MAX_SAMPLES_PER_CALL; n++) {
        uint32_t k = m->k_next;
        invdyn_links_t pos;
        double zmp[2];
        int err;
        if (m->t0_s + (double)k * MBZMP_DT_S > t_s + MBZMP_AHEAD_S) break;
        err = sample(m, k, &pos, zmp);
        if (err) {
            /* keep the grid going: repeat the last posture (Dp of a still body) */
            ret = err;
            if (k == 0u) return err;
            pos = m->pos[2];
            zmp[0] = m->lipm_zmp[1][0];
            zmp[1] = m->lipm_zmp[1][1];
        }
        if (k == 0u) {
            /* the walk starts from rest: the samples before t0 are the same still posture */
            m->pos[0] = pos;
            m->pos[1] = pos;
            memcpy(m->lipm_zmp[0], zmp, sizeof zmp);
        } else {
            m->pos[0] = m->pos[1];
            m->pos[1] = m->pos[2];
            memcpy(m->lipm_zmp[0], m->lipm_zmp[1], sizeof m->lipm_zmp[0]);
        }
        m->pos[2] = pos;
        memcpy(m->lipm_zmp[1], zmp, sizeof zmp);
        if (k >= 1u) store_dp(m, k - 1u, m->lipm_zmp[0]);
        m->k_next = k + 1u;
    }
    return ret;
}

/* The correction at grid point kc from the Dp known now, V = -(w/2) DT sum_k exp(-w |kc - k| DT) Dp_k
 * over the windows. */
static void grid_value(const mbzmp_t *m, int64_t kc, double v[2])
{
    double sx = 0.0, sy = 0.0, c = -0.5 * m->w_rad_s * MBZMP_DT_S;
    int64_t k, k_lo = kc - (int64_t)MBZMP_WIN_BEHIND, k_hi = kc + (int64_t)MBZMP_WIN_AHEAD;
    if (k_lo < 0) k_lo = 0;
    if (k_lo < (int64_t)m->n_dp - (int64_t)MBZMP_RING) k_lo = (int64_t)m->n_dp - (int64_t)MBZMP_RING;
    if (k_hi > (int64_t)m->n_dp - 1) k_hi = (int64_t)m->n_dp - 1;
    for (k = k_lo; k <= k_hi; k++) {
        const double *dp = m->dp[(uint64_t)k % MBZMP_RING];
        double e = m->weight[k <= kc ? kc - k : k - kc];
        sx += e * dp[0];
        sy += e * dp[1];
    }
    v[0] = c * sx;
    v[1] = c * sy;
}

void mbzmp_offset(mbzmp_t *m, double t_s, double off_m[2])
{
    /* Catmull-Rom through the grid values around t (V at kc-1 .. kc+2), each computed once,
     * when t first comes near it, and then kept: the correction is continuous with a
     * continuous rate, and the data arriving at the far end of the window never moves it. */
    double s, s2, s3;
    int64_t kc, k;
    unsigned a, i;
    off_m[0] = off_m[1] = 0.0;
    if (!m || !isfinite(t_s) || m->n_dp == 0u) return;
    kc = (int64_t)floor((t_s - m->t0_s) / MBZMP_DT_S);
    if (!m->cache_valid || kc != m->cache_k) {
        if (m->cache_valid && kc == m->cache_k + 1) {
            for (i = 0; i < 3u; i++) memcpy(m->cache_v[i], m->cache_v[i + 1u], sizeof m->cache_v[0]);
            grid_value(m, kc + 2, m->cache_v[3]);
        } else {
            for (i = 0, k = kc - 1; i < 4u; i++, k++) grid_value(m, k, m->cache_v[i]);
        }
        m->cache_k = kc;
        m->cache_valid = 1;
    }
    s = (t_s - (m->t0_s + (double)kc * MBZMP_DT_S)) / MBZMP_DT_S;
    s2 = s * s;
    s3 = s2 * s;
    for (a = 0; a < 2u; a++) {
        const double p0 = m->cache_v[0][a], p1 = m->cache_v[1][a], p2 = m->cache_v[2][a],
                     p3 = m->cache_v[3][a];
        off_m[a] = 0.5 * (2.0 * p1 + (p2 - p0) * s + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * s2 +
                          (3.0 * p1 - p0 - 3.0 * p2 + p3) * s3);
    }
}

int mbzmp_dp_at(const mbzmp_t *m, double t_s, double dp_m[2])
{
    int64_t k;
    if (!m || !fin(t_s) || !dp_m) return -EINVAL;
    k = (int64_t)floor((t_s - m->t0_s) / MBZMP_DT_S + 0.5);
    if (k < 0 || k >= (int64_t)m->n_dp || k < (int64_t)m->n_dp - (int64_t)MBZMP_RING) return -EAGAIN;
    dp_m[0] = m->dp[(uint64_t)k % MBZMP_RING][0];
    dp_m[1] = m->dp[(uint64_t)k % MBZMP_RING][1];
    return 0;
}
