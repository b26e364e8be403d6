/* stride — state estimation (contract in est.h).
 *
 * Choices made here:
 *  - One FK of both legs per tick, in the pelvis frame (pelvis at the origin, unrotated): the
 *    soles, the pitch axes for the loads and the body COM all come from it; the pelvis
 *    orientation then turns the few vectors that need to be in the world (a sole, the COM
 *    offset), which is cheaper than an FK per leg in the world.
 *  - Default noise levels (est_default_config), chosen on the SIL walks (walksim --inproc,
 *    circle and straight, against the simulator's ground truth): sigma_pos_m 0.5 mm (the
 *    odometry COM's tick-to-tick wander: the soles rock a little), sigma_zmp_m 0.5 m over a
 *    second (the legs' ZMP offset moves by centimetres within a step), sigma_acc_mps2 0.05 m/s^2
 *    per tick (it hardly matters: the offset's wander already stands for the model's
 *    acceleration error, omega^2 b). Gains at 1 kHz, z_c 0.542 m: c 0.153, cdot 12.98 /s,
 *    b -29.1 /s (vertical: 0.0140, 0.0993 /s). A step in velocity is followed to 2% in 0.1 s
 *    and 0.1% in 0.15 s (23% overshoot at 50 ms: the offset state settles with it). The raw
 *    odometry differentiated tick by tick is off by 139 mm/s RMS (straight) and 212 mm/s
 *    (circle); sigma_zmp_m 0.1 or 2, sigma_pos_m 1 or 3 mm were worse on both walks.
 *  - Orientation filter, orient_tau_s 0.2 s: with the perfect IMU any time constant gives the
 *    same; with 0.5 deg of orientation noise per frame (sim_worldfile.h's `imu noise=0.0087`)
 *    the velocity error falls from 0.39 m/s RMS taken as it comes to 0.05 m/s at 0.2 s and
 *    0.03 m/s at 1 s; longer ones leave more of the gyro's bias in (0.005 rad/s x tau).
 *  - Stance hand-over in double support: once per double-support phase, when the other foot
 *    carries 10% of the weight more (load_hyst_N). Handing over at every crossing let the anchor
 *    hop dozens of times per phase onto feet that rock a little on the ground, each hop a
 *    fraction of a millimetre (circle: 6 mm RMS with no hysteresis); once per phase the walks
 *    give 0.2 to 0.5 mm RMS (straight) and 0.5 to 1.7 mm (circle) for hysteresis from 0 to 25%
 *    of the weight; never handing over in double support (only at the single support's start,
 *    from the pattern) 2.0 mm on the circle. The new anchor is the other sole's mean over the
 *    double support: with 1 mrad of encoder noise (`encoder joint=all noise=0.001`) one tick's
 *    reading gave 5.2 mm RMS on the straight walk (seed 1), the mean 2.8 mm.
 *  - The load reading counts the leg's own links (their weight's moment about each pitch joint,
 *    from the same FK); statically it is exact (tests/unit/test_est.c against
 *    kin_gravity_torques). Walking, a swing leg reads within about +-170 N of zero (its
 *    accelerations), a loaded stance leg 20 to 35 N RMS off the simulator's contact force (its
 *    impacts apart); contact[] (load_min_N 15% of the weight) agrees with the simulator's foot
 *    contact on 98% (straight) and 96% (circle) of the leg-ticks, the rest at touchdown and
 *    lift-off.
 */
#include "est.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#define EST_PI 3.14159265358979323846
#define EST_DET_MIN_M2 2e-3 /* |thigh x shank| sin(knee) below this: the load is not readable */

static int fin(double x)
{
    return isfinite(x) ? 1 : 0;
}

int est_default_config(est_config_t *cfg, const robot_t *rb, double period_s, double z_c_m)
{
    if (cfg == NULL || rb == NULL || !fin(period_s) || !(period_s > 0.0) || !fin(z_c_m) ||
        !(z_c_m > 0.0))
        return -EINVAL;
    cfg->period_s = period_s;
    cfg->omega2_per_s2 = STRIDE_GRAVITY_MPS2 / z_c_m;
    cfg->sigma_acc_mps2 = 0.05;
    cfg->sigma_zmp_m = 0.5;
    cfg->sigma_pos_m = 5e-4;
    cfg->load_min_N = 0.15 * rb->total_mass_kg * STRIDE_GRAVITY_MPS2;
    cfg->load_hyst_N = 0.10 * rb->total_mass_kg * STRIDE_GRAVITY_MPS2;
    cfg->orient_tau_s = 0.2;
    return 0;
}

static int config_ok(const est_config_t *c)
{
    return fin(c->period_s) && c->period_s > 0.0 && fin(c->omega2_per_s2) && c->omega2_per_s2 > 0.0 &&
           fin(c->sigma_acc_mps2) && c->sigma_acc_mps2 > 0.0 && fin(c->sigma_zmp_m) &&
           c->sigma_zmp_m >= 0.0 && fin(c->sigma_pos_m) && c->sigma_pos_m > 0.0 &&
           fin(c->load_min_N) && c->load_min_N > 0.0 && fin(c->load_hyst_N) && c->load_hyst_N >= 0.0 &&
           fin(c->orient_tau_s) && c->orient_tau_s >= 0.0 &&
           (c->orient_tau_s <= 0.0 || c->orient_tau_s >= c->period_s);
}

/* Steady-state Kalman gain of [c, cdot, b] with cddot = w2 (c - p - b), measured c. Returns 0,
 * or -EINVAL when the gains have not settled to 1e-12 over the last 100 steps. */
static int riccati_gain(double w2, double dt, double s_acc, double s_b, double s_pos, double k[3])
{
    double P[3][3] = {{s_pos * s_pos, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 0.0025}};
    const double F[3][3] = {{1.0, dt, 0.0}, {w2 * dt, 1.0, -w2 * dt}, {0.0, 0.0, 1.0}};
    const double q_v = (s_acc * dt) * (s_acc * dt), q_b = s_b * s_b * dt, r = s_pos * s_pos;
    double k_old[3] = {0.0, 0.0, 0.0};
    unsigned n, i, j, m;
    if (!(s_b > 0.0)) P[2][2] = 0.0; /* no offset state: it stays 0 with a zero gain */
    for (n = 0; n < EST_RICCATI_ITERS; n++) {
        double FP[3][3], Pp[3][3], s;
        for (i = 0; i < 3u; i++)
            for (j = 0; j < 3u; j++) {
                FP[i][j] = 0.0;
                for (m = 0; m < 3u; m++) FP[i][j] += F[i][m] * P[m][j];
            }
        for (i = 0; i < 3u; i++)
            for (j = 0; j < 3u; j++) {
                Pp[i][j] = 0.0;
                for (m = 0; m < 3u; m++) Pp[i][j] += FP[i][m] * F[j][m];
            }
        Pp[1][1] += q_v;
        Pp[2][2] += q_b;
        s = Pp[0][0] + r;
        for (i = 0; i < 3u; i++) k[i] = Pp[i][0] / s;
        for (i = 0; i < 3u; i++)
            for (j = 0; j < 3u; j++) P[i][j] = Pp[i][j] - k[i] * Pp[0][j];
        if (n == EST_RICCATI_ITERS - 101u) memcpy(k_old, k, sizeof k_old);
    }
    for (i = 0; i < 3u; i++)
        if (!fin(k[i]) || fabs(k[i] - k_old[i]) > 1e-12 * (1.0 + fabs(k[i]))) return -EINVAL;
    return 0;
}

int est_init(est_t *e, const est_config_t *cfg)
{
    double kxy[3], kz[3];
    if (e == NULL || cfg == NULL || !config_ok(cfg)) return -EINVAL;
    if (riccati_gain(cfg->omega2_per_s2, cfg->period_s, cfg->sigma_acc_mps2, cfg->sigma_zmp_m,
                     cfg->sigma_pos_m, kxy) != 0)
        return -EINVAL;
    if (riccati_gain(0.0, cfg->period_s, cfg->sigma_acc_mps2, 0.0, cfg->sigma_pos_m, kz) != 0)
        return -EINVAL;
    memset(e, 0, sizeof *e);
    e->cfg = *cfg;
    memcpy(e->k_xy, kxy, sizeof e->k_xy);
    e->k_z[0] = kz[0];
    e->k_z[1] = kz[1];
    e->pelvis.R.m[0][0] = e->pelvis.R.m[1][1] = e->pelvis.R.m[2][2] = 1.0;
    return 0;
}

void est_pin(est_t *e)
{
    if (e != NULL) e->pin = 1u;
}

/* ---- angles -------------------------------------------------------------------------------- */

static double wrap_pi(double a)
{
    if (a > EST_PI) a -= 2.0 * EST_PI;
    if (a < -EST_PI) a += 2.0 * EST_PI;
    return a;
}

/* The unit quaternion q (w, x, y, z) normalised into out; 0, or -EINVAL when not finite or off
 * unit norm by more than 0.01 (out untouched). */
static int quat_unit(const double q[4], double out[4])
{
    double n;
    unsigned i;
    if (!fin(q[0]) || !fin(q[1]) || !fin(q[2]) || !fin(q[3])) return -EINVAL;
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(fabs(n - 1.0) <= 0.01)) return -EINVAL;
    for (i = 0; i < 4u; i++) out[i] = q[i] / n;
    return 0;
}

/* The complementary filter's step: qf turned by the body rate w over dt, then moved a of the
 * way to the measured qm (both unit; a = 0: no measurement), renormalised. */
static void quat_blend(double qf[4], const double w[3], double dt, const double qm[4], double a)
{
    const double h = 0.5 * dt, bx = h * w[0], by = h * w[1], bz = h * w[2];
    double q[4], s, n;
    unsigned i;
    q[0] = qf[0] - qf[1] * bx - qf[2] * by - qf[3] * bz;
    q[1] = qf[1] + qf[0] * bx + qf[2] * bz - qf[3] * by;
    q[2] = qf[2] + qf[0] * by - qf[1] * bz + qf[3] * bx;
    q[3] = qf[3] + qf[0] * bz + qf[1] * by - qf[2] * bx;
    s = q[0] * qm[0] + q[1] * qm[1] + q[2] * qm[2] + q[3] * qm[3] < 0.0 ? -1.0 : 1.0;
    for (i = 0; i < 4u; i++) q[i] += a * (s * qm[i] - q[i]);
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (i = 0; i < 4u; i++) qf[i] = q[i] / n;
}

/* Rotation of a unit quaternion (w, x, y, z). */
static void quat_rot(const double q[4], kin_rot_t *R)
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    R->m[0][0] = 1.0 - 2.0 * (y * y + z * z);
    R->m[0][1] = 2.0 * (x * y - w * z);
    R->m[0][2] = 2.0 * (x * z + w * y);
    R->m[1][0] = 2.0 * (x * y + w * z);
    R->m[1][1] = 1.0 - 2.0 * (x * x + z * z);
    R->m[1][2] = 2.0 * (y * z - w * x);
    R->m[2][0] = 2.0 * (x * z - w * y);
    R->m[2][1] = 2.0 * (y * z + w * x);
    R->m[2][2] = 1.0 - 2.0 * (x * x + y * y);
}

/* D = Rz(yaw) S, c = cos(yaw), s = sin(yaw) */
static void turn_z(double c, double s, const kin_rot_t *S, kin_rot_t *D)
{
    unsigned j;
    for (j = 0; j < 3u; j++) {
        double a = S->m[0][j], b = S->m[1][j];
        D->m[0][j] = c * a - s * b;
        D->m[1][j] = s * a + c * b;
        D->m[2][j] = S->m[2][j];
    }
}

/* ---- pieces of the tick -------------------------------------------------------------------- */

static int pattern_ok(const gait_sample_t *p)
{
    unsigned l;
    if (!fin(p->zmp_m[0]) || !fin(p->zmp_m[1])) return 0;
    if (p->support != GAIT_DOUBLE && p->support != GAIT_LEFT && p->support != GAIT_RIGHT) return 0;
    for (l = 0; l < STRIDE_NUM_LEGS; l++)
        if (!fin(p->foot[l].x_m) || !fin(p->foot[l].y_m) || !fin(p->foot[l].z_m) ||
            !fin(p->foot[l].yaw_rad))
            return 0;
    return 1;
}

/* Vertical load (N) on leg `leg` from its pitch torques (tau3: hip pitch, knee, ankle pitch),
 * frames in the pelvis frame, ez_b the world's up in the pelvis frame. The joints hold the
 * ground force F and the weight of the links below them: tau_j + G_j = -((r - p_j) x F + M) . a,
 * G_j the moment of those links' weight about joint j's axis a; the difference between two
 * joints leaves M out. 0, or -ERANGE when the knee is too straight to tell. */
static int leg_load(const robot_t *rb, unsigned leg, const kin_leg_frames_t *fr,
                    const double *tau3, const double ez_b[3], double *fz)
{
    const double a[3] = {fr->link[2].R.m[0][1], fr->link[2].R.m[1][1], fr->link[2].R.m[2][1]};
    const double side = leg == (unsigned)ROBOT_RIGHT ? -1.0 : 1.0;
    double d1[3], d2[3], u1[3], u2[3], hb[3], g_b[3], mc[3] = {0.0, 0.0, 0.0}, m = 0.0, G[3];
    double det, dl1, dl2;
    unsigned i, k, j;
    static const unsigned joint_link[3] = {2u, 3u, 4u}; /* hip pitch, knee, ankle pitch */
    for (i = 0; i < 3u; i++) g_b[i] = -STRIDE_GRAVITY_MPS2 * ez_b[i];
    /* from the foot up: the mass moment of the links below each joint */
    for (j = 3u; j-- > 0u;) {
        const unsigned k0 = joint_link[j], k1 = j == 2u ? STRIDE_JOINTS_PER_LEG : joint_link[j + 1u];
        double r[3], t[3];
        for (k = k0; k < k1; k++) {
            const robot_link_t *ln = &rb->leg[k];
            const double c[3] = {ln->com_m[0], side * ln->com_m[1], ln->com_m[2]};
            double w[3];
            kin_rot_apply(&fr->link[k].R, c, w);
            for (i = 0; i < 3u; i++) mc[i] += ln->mass_kg * (fr->link[k].p_m[i] + w[i]);
            m += ln->mass_kg;
        }
        for (i = 0; i < 3u; i++) r[i] = mc[i] - m * fr->link[k0].p_m[i];
        kin_cross(r, g_b, t);
        G[j] = kin_dot(t, a);
    }
    dl1 = (tau3[1] + G[1]) - (tau3[2] + G[2]);
    dl2 = (tau3[0] + G[0]) - (tau3[1] + G[1]);
    for (i = 0; i < 3u; i++) {
        d1[i] = fr->link[4].p_m[i] - fr->link[3].p_m[i]; /* knee -> ankle */
        d2[i] = fr->link[3].p_m[i] - fr->link[2].p_m[i]; /* hip -> knee */
    }
    kin_cross(a, d1, u1);
    kin_cross(a, d2, u2);
    kin_cross(a, ez_b, hb);
    det = kin_dot(hb, u1) * kin_dot(ez_b, u2) - kin_dot(hb, u2) * kin_dot(ez_b, u1);
    if (!(fabs(det) >= EST_DET_MIN_M2)) return -ERANGE;
    /* dl1 = -F . u1, dl2 = -F . u2, F = fh hb + fz ez_b */
    *fz = (kin_dot(hb, u1) * (-dl2) - kin_dot(hb, u2) * (-dl1)) / det;
    return 0;
}

/* One axis of the LIPM filter: predict with the ZMP p (w2 = 0: constant velocity), update with
 * the measured position z. x = [c, cdot, b]. */
static void filter_axis(double w2, double dt, const double *k, unsigned n, double p, double z,
                        double x[3])
{
    double c = x[0] + dt * x[1];
    double v = x[1] + dt * w2 * (x[0] - p - x[2]);
    double y = z - c;
    x[0] = c + k[0] * y;
    x[1] = v + k[1] * y;
    if (n > 2u) x[2] += k[2] * y;
}

/* The checks of one update's inputs: EST_FLAG_NO_INPUT, _BAD_IMU, _BAD_PATTERN as they apply;
 * the IMU's unit quaternion into qm. */
static unsigned input_flags(const double *q_rad, const double *imu_quat,
                            const double *imu_rate_rad_s, const gait_sample_t *p, double qm[4])
{
    unsigned flags = 0u, i;
    const int have_imu = imu_quat != NULL;
    for (i = 0; i < STRIDE_NUM_JOINTS; i++)
        if (!fin(q_rad[i])) flags |= EST_FLAG_NO_INPUT;
    if (have_imu && quat_unit(imu_quat, qm) != 0) flags |= EST_FLAG_BAD_IMU;
    if (have_imu && imu_rate_rad_s != NULL &&
        (!fin(imu_rate_rad_s[0]) || !fin(imu_rate_rad_s[1]) || !fin(imu_rate_rad_s[2])))
        flags |= EST_FLAG_BAD_IMU;
    if (!pattern_ok(p)) flags |= EST_FLAG_BAD_PATTERN;
    return flags;
}

/* The pelvis orientation R from the IMU's quaternion qm, through the complementary filter when
 * it has the rate (the filtered quaternion into qf, *fresh: a new frame), its yaw aligned with
 * the pattern's stance sole when first seen or pinned; or, with no IMU (qm NULL), the stance
 * sole flat at the pattern's yaw. fr: the legs' frames in the pelvis frame. */
static void orientation(est_t *e, const kin_leg_frames_t fr[STRIDE_NUM_LEGS], unsigned stance,
                        const gait_sample_t *p, const double *qm, const double *imu_rate_rad_s,
                        double qf[4], int *fresh, kin_rot_t *R)
{
    kin_rot_t Ri;
    if (qm == NULL) {
        /* the stance sole flat at the pattern's yaw: R = Rz(yaw) Rs^T */
        kin_rot_t St;
        unsigned r, c2;
        for (r = 0; r < 3u; r++)
            for (c2 = 0; c2 < 3u; c2++) St.m[r][c2] = fr[stance].sole.R.m[c2][r];
        turn_z(cos(p->foot[stance].yaw_rad), sin(p->foot[stance].yaw_rad), &St, R);
        return;
    }
    /* a new frame pulls by the time since the last one over tau (one that repeats the last
     * exactly is the same frame, up to EST_IMU_SAME_TICKS ticks) */
    *fresh = memcmp(qm, e->q_meas, 4u * sizeof qm[0]) != 0 || e->q_age + 1u >= EST_IMU_SAME_TICKS;
    if (imu_rate_rad_s != NULL && e->cfg.orient_tau_s > 0.0 && e->q_ok) {
        double a = *fresh ? (double)(e->q_age + 1u) * e->cfg.period_s / e->cfg.orient_tau_s : 0.0;
        memcpy(qf, e->q_f, 4u * sizeof qf[0]);
        quat_blend(qf, imu_rate_rad_s, e->cfg.period_s, qm, a > 1.0 ? 1.0 : a);
    } else {
        memcpy(qf, qm, 4u * sizeof qf[0]);
    }
    quat_rot(qf, &Ri);
    if (!e->valid || !e->yaw_set || e->pin) {
        /* the stance sole's yaw is the pattern's */
        kin_rot_t Rs;
        unsigned r, c2, m;
        for (r = 0; r < 3u; r++)
            for (c2 = 0; c2 < 3u; c2++) {
                Rs.m[r][c2] = 0.0;
                for (m = 0; m < 3u; m++) Rs.m[r][c2] += Ri.m[r][m] * fr[stance].sole.R.m[m][c2];
            }
        e->yaw_off_rad = wrap_pi(p->foot[stance].yaw_rad - atan2(Rs.m[1][0], Rs.m[0][0]));
        e->yaw_off_cs[0] = cos(e->yaw_off_rad);
        e->yaw_off_cs[1] = sin(e->yaw_off_rad);
        e->yaw_set = 1u;
    }
    turn_z(e->yaw_off_cs[0], e->yaw_off_cs[1], &Ri, R);
}

/* Both legs' vertical loads (N) from the measured torques (tau_Nm may be NULL). Returns 1 when
 * both are known, else 0 with load zero. */
static int legs_load(const robot_t *rb, const kin_leg_frames_t fr[STRIDE_NUM_LEGS],
                     const double *tau_Nm, const double ez_b[3], double load[STRIDE_NUM_LEGS])
{
    int have_load = 0;
    unsigned i, l;
    load[0] = load[1] = 0.0;
    if (tau_Nm != NULL) {
        have_load = 1;
        for (i = 0; i < STRIDE_NUM_JOINTS; i++)
            if (!fin(tau_Nm[i])) have_load = 0;
        for (l = 0; have_load && l < STRIDE_NUM_LEGS; l++) {
            const double t3[3] = {tau_Nm[l * STRIDE_JOINTS_PER_LEG + ROBOT_HIP_PITCH],
                                  tau_Nm[l * STRIDE_JOINTS_PER_LEG + ROBOT_KNEE],
                                  tau_Nm[l * STRIDE_JOINTS_PER_LEG + ROBOT_ANKLE_PITCH]};
            if (leg_load(rb, l, &fr[l], t3, ez_b, &load[l]) != 0 || !fin(load[l])) have_load = 0;
        }
    }
    if (!have_load) load[0] = load[1] = 0.0;
    return have_load;
}

/* The stance foot this tick should have: the pattern's in single support (the other when the
 * loads clearly say so: EST_FLAG_CONTACT_DISAGREE into *flags), the more loaded foot once per
 * double support, the pattern's when the estimate starts. pat: the pattern's support leg. */
static unsigned stance_next(est_t *e, const gait_sample_t *p, unsigned pat, unsigned stance,
                            int have_load, const double load[STRIDE_NUM_LEGS], unsigned *flags)
{
    unsigned cand = stance;
    if (!e->valid) {
        cand = pat;
    } else if (p->support != GAIT_DOUBLE) {
        cand = pat;
        if (have_load && load[pat] < e->cfg.load_min_N && load[1u - pat] >= e->cfg.load_min_N) {
            cand = 1u - pat;
            *flags |= EST_FLAG_CONTACT_DISAGREE;
            e->cnt.disagree++;
        }
    } else if (have_load && !e->ds_handed && load[1u - stance] > load[stance] + e->cfg.load_hyst_N) {
        cand = 1u - stance; /* once per double support: the weight goes over once */
    }
    e->ds_handed = (uint8_t)(p->support == GAIT_DOUBLE && (e->ds_handed || cand != stance));
    return cand;
}

/* Leg odometry: the pelvis pose from the stance sole's anchor, the other sole's position
 * averaged while it is down in double support, and the anchor handed over when the stance
 * changes to cand (EST_FLAG_SWITCH into *flags). Returns the stance after it. */
static unsigned odometry(est_t *e, const kin_rot_t *R, const kin_leg_frames_t fr[STRIDE_NUM_LEGS],
                         const gait_sample_t *p, unsigned stance, unsigned cand, int have_load,
                         const double load[STRIDE_NUM_LEGS], unsigned *flags)
{
    double sole_w[3];
    unsigned i;
    if (!e->valid || e->pin) {
        e->anchor_m[0] = p->foot[stance].x_m;
        e->anchor_m[1] = p->foot[stance].y_m;
        e->anchor_m[2] = p->foot[stance].z_m;
    }
    kin_rot_apply(R, fr[stance].sole.p_m, sole_w);
    for (i = 0; i < 3u; i++) e->pelvis.p_m[i] = e->anchor_m[i] - sole_w[i];
    e->pelvis.R = *R;
    /* the other sole's position while it is down in double support, averaged: what the next
     * anchor starts from (one tick's reading carries the sensors' noise into every step after) */
    kin_rot_apply(R, fr[1u - stance].sole.p_m, sole_w);
    if (e->valid && !e->pin && p->support == GAIT_DOUBLE &&
        (!have_load || load[1u - stance] > e->cfg.load_min_N)) {
        for (i = 0; i < 3u; i++) e->next_sum_m[i] += e->pelvis.p_m[i] + sole_w[i];
        e->next_n++;
    } else {
        e->next_sum_m[0] = e->next_sum_m[1] = e->next_sum_m[2] = 0.0;
        e->next_n = 0u;
    }
    if (cand != stance) {
        for (i = 0; i < 3u; i++)
            e->anchor_m[i] = e->next_n > 0u ? e->next_sum_m[i] / (double)e->next_n
                                            : e->pelvis.p_m[i] + sole_w[i];
        e->next_sum_m[0] = e->next_sum_m[1] = e->next_sum_m[2] = 0.0;
        e->next_n = 0u;
        stance = cand;
        *flags |= EST_FLAG_SWITCH;
        e->cnt.switches++;
    }
    return stance;
}

/* The whole-body COM by odometry (the legs' frames fr built for the pelvis at p0, turned by R
 * onto the estimated pelvis), then the LIPM filter's step with the pattern's ZMP. */
static void com_filter(est_t *e, const robot_t *rb, const kin_pose_t *p0,
                       const kin_leg_frames_t fr[STRIDE_NUM_LEGS], const kin_rot_t *R,
                       const gait_sample_t *p)
{
    double com_b[3], com_w[3];
    unsigned i;
    (void)kin_body_com_frames(rb, p0, fr, com_b); /* p0 is valid */
    kin_rot_apply(R, com_b, com_w);
    for (i = 0; i < 3u; i++) e->com_odo_m[i] = e->pelvis.p_m[i] + com_w[i];
    if (!e->valid) {
        for (i = 0; i < 3u; i++) {
            e->com_m[i] = e->com_odo_m[i];
            e->com_vel_mps[i] = 0.0;
        }
        e->zmp_off_m[0] = e->zmp_off_m[1] = 0.0;
    } else {
        const double dt = e->cfg.period_s, w2 = e->cfg.omega2_per_s2;
        for (i = 0; i < 2u; i++) {
            double x[3] = {e->com_m[i], e->com_vel_mps[i], e->zmp_off_m[i]};
            filter_axis(w2, dt, e->k_xy, 3u, p->zmp_m[i], e->com_odo_m[i], x);
            e->com_m[i] = x[0];
            e->com_vel_mps[i] = x[1];
            e->zmp_off_m[i] = x[2];
        }
        {
            double x[3] = {e->com_m[2], e->com_vel_mps[2], 0.0};
            filter_axis(0.0, dt, e->k_z, 2u, 0.0, e->com_odo_m[2], x);
            e->com_m[2] = x[0];
            e->com_vel_mps[2] = x[1];
        }
    }
}

/* One update, in the order of est.h: inputs, the legs' FK in the pelvis frame, orientation,
 * loads, stance, odometry, contact, COM and its filter; then the IMU's state is kept. */
int est_update(est_t *e, const robot_t *rb, const double *q_rad, const double *tau_Nm,
               const double *imu_quat, const double *imu_rate_rad_s, const gait_sample_t *p)
{
    kin_pose_t p0;
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    kin_rot_t R;
    double ez_b[3], load[STRIDE_NUM_LEGS], qm[4], qf[4];
    unsigned flags, l, stance, cand, pat;
    int have_load, have_imu = imu_quat != NULL, fresh = 0;
    if (e == NULL || rb == NULL || p == NULL) return -EINVAL;

    if (q_rad == NULL) {
        e->flags = EST_FLAG_NO_INPUT;
        e->cnt.held++;
        return -ENODATA;
    }
    flags = input_flags(q_rad, imu_quat, imu_rate_rad_s, p, qm);
    if (flags & EST_FLAGS_HELD) {
        e->flags = flags;
        e->cnt.held++;
        return -EINVAL;
    }

    memset(&p0, 0, sizeof p0);
    p0.R.m[0][0] = p0.R.m[1][1] = p0.R.m[2][2] = 1.0;
    if (kin_legs_fk(rb, &p0, q_rad, fr) != 0) { /* cannot happen: the inputs are checked */
        e->flags = EST_FLAG_NO_INPUT;
        e->cnt.held++;
        return -EINVAL;
    }

    pat = p->support == GAIT_RIGHT ? 1u : 0u;
    stance = e->valid ? e->stance : pat;
    if (!have_imu) flags |= EST_FLAG_NO_IMU;
    orientation(e, fr, stance, p, have_imu ? qm : NULL, imu_rate_rad_s, qf, &fresh, &R);
    ez_b[0] = R.m[2][0];
    ez_b[1] = R.m[2][1];
    ez_b[2] = R.m[2][2];

    have_load = legs_load(rb, fr, tau_Nm, ez_b, load);
    if (!have_load) {
        flags |= EST_FLAG_NO_LOAD;
        e->cnt.no_load++;
    }
    cand = stance_next(e, p, pat, stance, have_load, load, &flags);
    stance = odometry(e, &R, fr, p, stance, cand, have_load, load, &flags);
    e->stance = stance;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        e->load_N[l] = load[l];
        e->contact[l] = have_load ? (uint8_t)(load[l] > e->cfg.load_min_N)
                                  : (uint8_t)(p->support == GAIT_DOUBLE || pat == l);
    }
    com_filter(e, rb, &p0, fr, &R, p);
    if (have_imu) {
        memcpy(e->q_f, qf, sizeof e->q_f);
        memcpy(e->q_meas, qm, sizeof e->q_meas);
        e->q_age = fresh ? 0u : e->q_age + 1u;
        e->q_ok = 1u;
    }
    e->valid = 1u;
    e->pin = 0u;
    e->flags = flags;
    e->cnt.updates++;
    return 0;
}
