/* Check suite for est.h: the state estimate from postures built by inverse kinematics (the pelvis
 * and the soles placed by hand, the angles from kin_leg_ik), the IMU quaternion written from
 * roll, pitch and yaw by the half-angle product (not from a rotation matrix), the torques of a
 * loaded leg from kin_gravity_torques (the ground force on one foot), the true COM where
 * kin_body_com puts it and its velocity by finite differences of it. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "est.h"
#include "kin.h"
#include "robot.h"

#define DT 1e-3
#define ZC 0.542

static const robot_t *R_;
static const double ZERO3[3] = {0.0, 0.0, 0.0};

/* A posture: the pelvis at (x, y, z) with roll, pitch, yaw; both soles flat on the floor at
 * (x_l, y_l) and (x_r, y_r), yawed foot_yaw. */
typedef struct {
    double p[3], rpy[3];
    double foot[2][2], foot_yaw;
} pose_in_t;

typedef struct {
    kin_pose_t pelvis;
    double q[STRIDE_NUM_JOINTS];
    double quat[4];
    double com[3];
    kin_pose_t sole[2];
} posture_t;

/* q = qz(yaw) qy(pitch) qx(roll) */
static void quat_rpy(double r, double p, double y, double q[4])
{
    double cr = cos(r / 2), sr = sin(r / 2), cp = cos(p / 2), sp = sin(p / 2), cy = cos(y / 2),
           sy = sin(y / 2);
    q[0] = cy * cp * cr + sy * sp * sr;
    q[1] = cy * cp * sr - sy * sp * cr;
    q[2] = cy * sp * cr + sy * cp * sr;
    q[3] = sy * cp * cr - cy * sp * sr;
}

static void make_posture(const pose_in_t *in, posture_t *out)
{
    unsigned l;
    memset(out, 0, sizeof *out);
    memcpy(out->pelvis.p_m, in->p, sizeof in->p);
    kin_rot_rpy(in->rpy[0], in->rpy[1], in->rpy[2], &out->pelvis.R);
    quat_rpy(in->rpy[0], in->rpy[1], in->rpy[2], out->quat);
    for (l = 0; l < 2u; l++) {
        unsigned flags = 0u;
        out->sole[l].p_m[0] = in->foot[l][0];
        out->sole[l].p_m[1] = in->foot[l][1];
        out->sole[l].p_m[2] = 0.0;
        kin_rot_rpy(0.0, 0.0, in->foot_yaw, &out->sole[l].R);
        ck_assert_int_eq(kin_leg_ik(R_, (robot_leg_t)l, &out->pelvis, &out->sole[l],
                                    &out->q[l * STRIDE_JOINTS_PER_LEG], &flags, NULL),
                         0);
        ck_assert_uint_eq(flags, 0u);
    }
    ck_assert_int_eq(kin_body_com(R_, &out->pelvis, out->q, out->com), 0);
}

static void pattern_of(const posture_t *ps, gait_support_t sup, double yaw, gait_sample_t *p)
{
    unsigned l;
    memset(p, 0, sizeof *p);
    p->support = sup;
    for (l = 0; l < 2u; l++) {
        p->foot[l].x_m = ps->sole[l].p_m[0];
        p->foot[l].y_m = ps->sole[l].p_m[1];
        p->foot[l].z_m = 0.0;
        p->foot[l].yaw_rad = yaw;
    }
    p->zmp_m[0] = ps->com[0];
    p->zmp_m[1] = ps->com[1];
    p->com_m[2] = ZC;
}

static void init_est(est_t *e)
{
    est_config_t c;
    ck_assert_int_eq(est_default_config(&c, R_, DT, ZC), 0);
    ck_assert_int_eq(est_init(e, &c), 0);
}

static const pose_in_t STAND = {{0.02, -0.01, 0.66}, {0.0, 0.0, 0.0}, {{0.0, 0.09}, {0.0, -0.09}}, 0.0};

/* the walking posture seen from above: pelvis yawed 0.4 rad and a little tilted, soles yawed */
static pose_in_t turned(void)
{
    pose_in_t in;
    double c = cos(0.4), s = sin(0.4);
    in.p[0] = 1.0;
    in.p[1] = 0.5;
    in.p[2] = 0.66;
    in.rpy[0] = 0.01;
    in.rpy[1] = -0.02;
    in.rpy[2] = 0.4;
    in.foot_yaw = 0.4;
    in.foot[0][0] = 1.0 + 0.01 * c - 0.09 * s;
    in.foot[0][1] = 0.5 + 0.01 * s + 0.09 * c;
    in.foot[1][0] = 1.0 + 0.01 * c + 0.09 * s;
    in.foot[1][1] = 0.5 + 0.01 * s - 0.09 * c;
    return in;
}

/* ---- standing still -------------------------------------------------------------------- */

START_TEST(test_still_com_where_fk_puts_it)
{
    const pose_in_t ins[2] = {STAND, turned()};
    unsigned k, i, n;
    for (n = 0; n < 2u; n++) {
        est_t e;
        posture_t ps;
        gait_sample_t p;
        make_posture(&ins[n], &ps);
        pattern_of(&ps, GAIT_DOUBLE, ins[n].foot_yaw, &p);
        init_est(&e);
        for (k = 0; k < 500u; k++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, ZERO3, &p), 0);
        ck_assert_uint_eq(e.valid, 1u);
        for (i = 0; i < 3u; i++) {
            ck_assert_double_eq_tol(e.com_m[i], ps.com[i], 1e-9);
            ck_assert_double_eq_tol(e.com_odo_m[i], ps.com[i], 1e-9);
            ck_assert_double_eq_tol(e.com_vel_mps[i], 0.0, 1e-9);
            ck_assert_double_eq_tol(e.pelvis.p_m[i], ps.pelvis.p_m[i], 1e-9);
        }
        ck_assert_double_eq_tol(e.pelvis.R.m[0][1], ps.pelvis.R.m[0][1], 1e-9);
        ck_assert_double_eq_tol(e.pelvis.R.m[2][0], ps.pelvis.R.m[2][0], 1e-9);
        ck_assert_double_eq_tol(e.yaw_off_rad, 0.0, 1e-9);
        ck_assert_uint_eq(e.flags & (EST_FLAGS_HELD | EST_FLAG_SWITCH), 0u);
        ck_assert_uint_eq(e.stance, 0u); /* double support from the start: the left */
    }
}
END_TEST

START_TEST(test_imu_heading_offset_taken_out)
{
    /* an IMU whose heading is 0.5 rad off the pattern's world gives the same estimate */
    const pose_in_t in = turned();
    posture_t ps;
    gait_sample_t p;
    est_t e;
    double q[4];
    unsigned i;
    make_posture(&in, &ps);
    pattern_of(&ps, GAIT_DOUBLE, in.foot_yaw, &p);
    quat_rpy(in.rpy[0], in.rpy[1], in.rpy[2] - 0.5, q);
    init_est(&e);
    for (i = 0; i < 50u; i++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, q, NULL, &p), 0);
    ck_assert_double_eq_tol(e.yaw_off_rad, 0.5, 1e-9);
    for (i = 0; i < 3u; i++) ck_assert_double_eq_tol(e.com_m[i], ps.com[i], 1e-9);
}
END_TEST

START_TEST(test_no_imu_orientation_from_the_stance_sole)
{
    /* an upright pelvis over flat soles: the same estimate without the IMU, flagged */
    const pose_in_t in = {{1.0, 0.5, 0.66}, {0.0, 0.0, 0.4}, {{1.0 - 0.09 * 0.389418342, 0.5 + 0.09 * 0.921060994},
                                                             {1.0 + 0.09 * 0.389418342, 0.5 - 0.09 * 0.921060994}}, 0.4};
    posture_t ps;
    gait_sample_t p;
    est_t e;
    unsigned i;
    make_posture(&in, &ps);
    pattern_of(&ps, GAIT_LEFT, in.foot_yaw, &p);
    init_est(&e);
    for (i = 0; i < 20u; i++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, NULL, NULL, &p), 0);
    ck_assert_uint_ne(e.flags & EST_FLAG_NO_IMU, 0u);
    for (i = 0; i < 3u; i++) ck_assert_double_eq_tol(e.com_m[i], ps.com[i], 1e-9);
    ck_assert_double_eq_tol(e.pelvis.R.m[1][0], sin(0.4), 1e-9);
}
END_TEST

START_TEST(test_orientation_noise_averaged)
{
    /* a still robot whose IMU frames (every 4 ticks) read its roll 10 mrad off, alternately to
     * either side: taken as they come (orient_tau_s 0) the COM swings by about 10 mrad x its
     * 0.54 m height; through the orientation filter (0.2 s) by under a tenth of that */
    posture_t ps;
    gait_sample_t p;
    est_config_t c;
    double qa[4], qb[4], swing[2] = {0.0, 0.0};
    unsigned n, k;
    make_posture(&STAND, &ps);
    pattern_of(&ps, GAIT_DOUBLE, 0.0, &p);
    quat_rpy(0.01, 0.0, 0.0, qa);
    quat_rpy(-0.01, 0.0, 0.0, qb);
    for (n = 0; n < 2u; n++) {
        est_t e;
        ck_assert_int_eq(est_default_config(&c, R_, DT, ZC), 0);
        if (n == 0u) c.orient_tau_s = 0.0;
        ck_assert_int_eq(est_init(&e, &c), 0);
        ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, ZERO3, &p), 0);
        for (k = 1; k < 2000u; k++) {
            ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, (k / 4u) % 2u ? qa : qb, ZERO3, &p), 0);
            if (k >= 1000u) swing[n] = fmax(swing[n], fabs(e.com_odo_m[1] - ps.com[1]));
        }
        /* and it follows a steady reading: 1 s (5 time constants) of roll 10 mrad */
        for (k = 0; k < 1000u; k++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, qa, ZERO3, &p), 0);
        ck_assert_double_eq_tol(e.pelvis.R.m[2][1], sin(0.01), 1e-4);
    }
    ck_assert_double_gt(swing[0], 0.8 * 0.01 * 0.54);
    ck_assert_double_lt(swing[1], 0.1 * swing[0]);
    /* a non-finite rate is refused like a bad quaternion */
    {
        est_t e;
        const double bad[3] = {0.0, NAN, 0.0};
        ck_assert_int_eq(est_init(&e, &c), 0);
        ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, bad, &p), -EINVAL);
        ck_assert_uint_ne(e.flags & EST_FLAG_BAD_IMU, 0u);
        ck_assert_uint_eq(e.valid, 0u);
    }
}
END_TEST

/* ---- a pure translation ------------------------------------------------------------------ */

START_TEST(test_translation_velocity_settles)
{
    /* the pelvis glides at (0.3, -0.1) m/s over soles that stay put (single support on the
     * left, the pattern's ZMP under the true COM so that the LIPM expects no acceleration): the
     * estimated velocity is within 1% of the COM's (finite differences of kin_body_com) 0.15 s
     * after the start from rest, and stays there */
    const double v[2] = {0.3, -0.1};
    pose_in_t in = STAND;
    est_t e;
    double prev[3] = {0.0, 0.0, 0.0}, err_20ms = 0.0;
    unsigned k;
    init_est(&e);
    for (k = 0; k <= 300u; k++) {
        posture_t ps;
        gait_sample_t p;
        double t = (double)k * DT, vt[2], ev;
        in.p[0] = STAND.p[0] - 0.04 + v[0] * t;
        in.p[1] = STAND.p[1] + 0.01 + v[1] * t;
        make_posture(&in, &ps);
        pattern_of(&ps, GAIT_LEFT, 0.0, &p);
        ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
        vt[0] = (ps.com[0] - prev[0]) / DT;
        vt[1] = (ps.com[1] - prev[1]) / DT;
        memcpy(prev, ps.com, sizeof prev);
        if (k == 0u) continue;
        ev = hypot(e.com_vel_mps[0] - vt[0], e.com_vel_mps[1] - vt[1]);
        if (k == 20u) err_20ms = ev;
        if (k >= 150u) {
            ck_assert_msg(ev < 0.01 * hypot(vt[0], vt[1]), "t %.3f s: velocity error %.5f m/s of %.3f",
                          t, ev, hypot(vt[0], vt[1]));
            ck_assert_double_eq_tol(e.com_m[0], ps.com[0], 1e-4);
            ck_assert_double_eq_tol(e.com_m[1], ps.com[1], 1e-4);
        }
        ck_assert_double_eq_tol(e.com_odo_m[0], ps.com[0], 1e-9); /* odometry itself: exact */
        ck_assert_double_eq_tol(e.com_odo_m[1], ps.com[1], 1e-9);
    }
    /* from rest, it is not there at once */
    ck_assert_double_gt(err_20ms, 0.01 * hypot(v[0], v[1]));
}
END_TEST

/* ---- support changes --------------------------------------------------------------------- */

START_TEST(test_support_change_does_not_jump)
{
    /* standing still, the pattern goes left -> double -> right: the anchor passes to the right
     * sole where it is, and the estimate does not move */
    posture_t ps;
    gait_sample_t p;
    est_t e;
    double com0[3], pel0[3];
    unsigned k, i;
    make_posture(&STAND, &ps);
    init_est(&e);
    pattern_of(&ps, GAIT_LEFT, 0.0, &p);
    for (k = 0; k < 100u; k++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 0u);
    memcpy(com0, e.com_m, sizeof com0);
    memcpy(pel0, e.pelvis.p_m, sizeof pel0);
    pattern_of(&ps, GAIT_DOUBLE, 0.0, &p);
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 0u); /* no load reading: double support keeps the stance */
    pattern_of(&ps, GAIT_RIGHT, 0.0, &p);
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 1u);
    ck_assert_uint_ne(e.flags & EST_FLAG_SWITCH, 0u);
    ck_assert_uint_ne(e.flags & EST_FLAG_NO_LOAD, 0u);
    for (i = 0; i < 3u; i++) ck_assert_double_eq_tol(e.anchor_m[i], ps.sole[1].p_m[i], 1e-9);
    for (k = 0; k < 100u; k++) {
        ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
        for (i = 0; i < 3u; i++) {
            ck_assert_double_eq_tol(e.com_m[i], com0[i], 1e-12);
            ck_assert_double_eq_tol(e.pelvis.p_m[i], pel0[i], 1e-12);
        }
    }
    ck_assert_uint_eq(e.cnt.switches, 1u);
}
END_TEST

START_TEST(test_pin_anchors_at_the_pattern)
{
    /* the pattern's feet 1 cm further forward: ignored while walking (the feet stay where they
     * are), taken after est_pin */
    posture_t ps;
    gait_sample_t p;
    est_t e;
    make_posture(&STAND, &ps);
    pattern_of(&ps, GAIT_DOUBLE, 0.0, &p);
    init_est(&e);
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    p.foot[0].x_m += 0.01;
    p.foot[1].x_m += 0.01;
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    ck_assert_double_eq_tol(e.com_odo_m[0], ps.com[0], 1e-12);
    est_pin(&e);
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    ck_assert_double_eq_tol(e.com_odo_m[0], ps.com[0] + 0.01, 1e-12);
    ck_assert_double_eq_tol(e.pelvis.p_m[0], ps.pelvis.p_m[0] + 0.01, 1e-12);
    ck_assert_uint_eq(e.pin, 0u);
    ck_assert_double_eq_tol(e.anchor_m[0], ps.sole[0].p_m[0] + 0.01, 1e-12);
}
END_TEST

/* the torques of posture ps holding the whole weight on leg `leg`, the ground force at its sole */
static void loaded_torques(const posture_t *ps, unsigned leg, double tau[STRIDE_NUM_JOINTS])
{
    const double zmp[2] = {ps->sole[leg].p_m[0], ps->sole[leg].p_m[1]};
    ck_assert_int_eq(kin_gravity_torques(R_, &ps->pelvis, ps->q, leg == 0u ? 1u : 2u, zmp, NULL, tau), 0);
}

START_TEST(test_load_from_torques)
{
    /* the weight on the left foot (torques from the gravity model, which holds the links' own
     * weight too): the left reads the whole weight, the right nothing */
    const double W = R_->total_mass_kg * STRIDE_GRAVITY_MPS2;
    posture_t ps;
    gait_sample_t p;
    est_t e;
    double tau[STRIDE_NUM_JOINTS];
    make_posture(&STAND, &ps);
    loaded_torques(&ps, 0u, tau);
    pattern_of(&ps, GAIT_DOUBLE, 0.0, &p);
    init_est(&e);
    ck_assert_int_eq(est_update(&e, R_, ps.q, tau, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.flags & EST_FLAG_NO_LOAD, 0u);
    ck_assert_double_eq_tol(e.load_N[0], W, 1e-6 * W);
    ck_assert_double_eq_tol(e.load_N[1], 0.0, 1e-6 * W);
    ck_assert_uint_eq(e.contact[0], 1u);
    ck_assert_uint_eq(e.contact[1], 0u);
}
END_TEST

START_TEST(test_double_support_hands_over_on_load)
{
    /* double support, the weight moves to the right foot: the anchor follows, without a jump */
    posture_t ps;
    gait_sample_t p;
    est_t e;
    double tl[STRIDE_NUM_JOINTS], tr[STRIDE_NUM_JOINTS], com0[3];
    unsigned i, k;
    make_posture(&STAND, &ps);
    loaded_torques(&ps, 0u, tl);
    loaded_torques(&ps, 1u, tr);
    pattern_of(&ps, GAIT_DOUBLE, 0.0, &p);
    init_est(&e);
    for (i = 0; i < 10u; i++) ck_assert_int_eq(est_update(&e, R_, ps.q, tl, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 0u);
    memcpy(com0, e.com_m, sizeof com0);
    ck_assert_int_eq(est_update(&e, R_, ps.q, tr, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 1u);
    ck_assert_uint_ne(e.flags & EST_FLAG_SWITCH, 0u);
    /* the weight back on the left within the same double support: no second hand-over */
    for (k = 0; k < 10u; k++) {
        ck_assert_int_eq(est_update(&e, R_, ps.q, k < 5u ? tr : tl, ps.quat, NULL, &p), 0);
        ck_assert_uint_eq(e.stance, 1u);
        for (i = 0; i < 3u; i++) ck_assert_double_eq_tol(e.com_m[i], com0[i], 1e-12);
    }
    ck_assert_uint_eq(e.cnt.switches, 1u);
}
END_TEST

START_TEST(test_single_support_measured_disagrees)
{
    /* the pattern says left support but the right foot carries the robot: the right is taken */
    posture_t ps;
    gait_sample_t p;
    est_t e;
    double tr[STRIDE_NUM_JOINTS];
    make_posture(&STAND, &ps);
    loaded_torques(&ps, 1u, tr);
    pattern_of(&ps, GAIT_LEFT, 0.0, &p);
    init_est(&e);
    ck_assert_int_eq(est_update(&e, R_, ps.q, tr, ps.quat, NULL, &p), 0); /* first: the pattern's */
    ck_assert_uint_eq(e.stance, 0u);
    ck_assert_int_eq(est_update(&e, R_, ps.q, tr, ps.quat, NULL, &p), 0);
    ck_assert_uint_eq(e.stance, 1u);
    ck_assert_uint_ne(e.flags & EST_FLAG_CONTACT_DISAGREE, 0u);
    ck_assert_uint_eq(e.cnt.disagree, 1u);
}
END_TEST

/* ---- bad input --------------------------------------------------------------------------- */

static void same_estimate(const est_t *a, const est_t *b)
{
    ck_assert_mem_eq(a->com_m, b->com_m, sizeof a->com_m);
    ck_assert_mem_eq(a->com_vel_mps, b->com_vel_mps, sizeof a->com_vel_mps);
    ck_assert_mem_eq(a->com_odo_m, b->com_odo_m, sizeof a->com_odo_m);
    ck_assert_mem_eq(&a->pelvis, &b->pelvis, sizeof a->pelvis);
    ck_assert_mem_eq(a->anchor_m, b->anchor_m, sizeof a->anchor_m);
    ck_assert_mem_eq(a->zmp_off_m, b->zmp_off_m, sizeof a->zmp_off_m);
    ck_assert_uint_eq(a->stance, b->stance);
    ck_assert_uint_eq(a->valid, b->valid);
}

START_TEST(test_bad_input_holds_and_flags)
{
    posture_t ps;
    gait_sample_t p, bad_p;
    est_t e, before;
    double q[STRIDE_NUM_JOINTS], quat[4], tau[STRIDE_NUM_JOINTS];
    unsigned i;
    make_posture(&STAND, &ps);
    pattern_of(&ps, GAIT_LEFT, 0.0, &p);
    init_est(&e);
    /* nothing yet: absent input leaves it invalid */
    ck_assert_int_eq(est_update(&e, R_, NULL, NULL, ps.quat, NULL, &p), -ENODATA);
    ck_assert_uint_eq(e.valid, 0u);
    for (i = 0; i < 30u; i++) ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &p), 0);
    before = e;

    ck_assert_int_eq(est_update(&e, R_, NULL, NULL, ps.quat, NULL, &p), -ENODATA);
    ck_assert_uint_eq(e.flags, EST_FLAG_NO_INPUT);
    same_estimate(&e, &before);

    memcpy(q, ps.q, sizeof q);
    q[7] = NAN;
    ck_assert_int_eq(est_update(&e, R_, q, NULL, ps.quat, NULL, &p), -EINVAL);
    ck_assert_uint_ne(e.flags & EST_FLAG_NO_INPUT, 0u);
    same_estimate(&e, &before);

    memcpy(quat, ps.quat, sizeof quat);
    quat[2] = INFINITY;
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, quat, NULL, &p), -EINVAL);
    ck_assert_uint_ne(e.flags & EST_FLAG_BAD_IMU, 0u);
    same_estimate(&e, &before);
    for (i = 0; i < 4u; i++) quat[i] = 2.0 * ps.quat[i]; /* not a unit quaternion */
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, quat, NULL, &p), -EINVAL);
    ck_assert_uint_ne(e.flags & EST_FLAG_BAD_IMU, 0u);
    same_estimate(&e, &before);

    bad_p = p;
    bad_p.zmp_m[1] = NAN;
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &bad_p), -EINVAL);
    ck_assert_uint_ne(e.flags & EST_FLAG_BAD_PATTERN, 0u);
    same_estimate(&e, &before);
    bad_p = p;
    bad_p.support = (gait_support_t)7;
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, &bad_p), -EINVAL);
    same_estimate(&e, &before);
    ck_assert_uint_eq(e.cnt.held, 7u); /* the first refusal, before any estimate, counts too */
    ck_assert_int_eq(est_update(NULL, R_, ps.q, NULL, ps.quat, NULL, &p), -EINVAL);
    ck_assert_int_eq(est_update(&e, R_, ps.q, NULL, ps.quat, NULL, NULL), -EINVAL);

    /* a non-finite torque: the estimate goes on from the pattern's support, flagged */
    memset(tau, 0, sizeof tau);
    tau[3] = NAN;
    ck_assert_int_eq(est_update(&e, R_, ps.q, tau, ps.quat, NULL, &p), 0);
    ck_assert_uint_ne(e.flags & EST_FLAG_NO_LOAD, 0u);
    ck_assert_uint_eq(e.stance, 0u);
    for (i = 0; i < 3u; i++) ck_assert_double_eq_tol(e.com_m[i], ps.com[i], 1e-9);
}
END_TEST

START_TEST(test_config_checked)
{
    est_config_t c, good;
    est_t e;
    ck_assert_int_eq(est_default_config(&good, R_, DT, ZC), 0);
    ck_assert_int_eq(est_default_config(&c, R_, 0.0, ZC), -EINVAL);
    ck_assert_int_eq(est_default_config(&c, R_, DT, -1.0), -EINVAL);
    ck_assert_int_eq(est_default_config(&c, R_, NAN, ZC), -EINVAL);
    ck_assert_int_eq(est_init(&e, NULL), -EINVAL);
    c = good;
    c.period_s = -DT;
    ck_assert_int_eq(est_init(&e, &c), -EINVAL);
    c = good;
    c.sigma_pos_m = 0.0;
    ck_assert_int_eq(est_init(&e, &c), -EINVAL);
    c = good;
    c.sigma_zmp_m = NAN;
    ck_assert_int_eq(est_init(&e, &c), -EINVAL);
    c = good;
    c.load_min_N = -1.0;
    ck_assert_int_eq(est_init(&e, &c), -EINVAL);
    c = good;
    c.orient_tau_s = 0.5 * DT; /* shorter than a tick */
    ck_assert_int_eq(est_init(&e, &c), -EINVAL);
    ck_assert_int_eq(est_init(&e, &good), 0);
    ck_assert_uint_eq(e.valid, 0u);
}
END_TEST

static Suite *est_suite(void)
{
    Suite *s = suite_create("est");
    TCase *tc = tcase_create("est");
    R_ = robot_table();
    tcase_add_test(tc, test_still_com_where_fk_puts_it);
    tcase_add_test(tc, test_imu_heading_offset_taken_out);
    tcase_add_test(tc, test_no_imu_orientation_from_the_stance_sole);
    tcase_add_test(tc, test_orientation_noise_averaged);
    tcase_add_test(tc, test_translation_velocity_settles);
    tcase_add_test(tc, test_support_change_does_not_jump);
    tcase_add_test(tc, test_pin_anchors_at_the_pattern);
    tcase_add_test(tc, test_load_from_torques);
    tcase_add_test(tc, test_double_support_hands_over_on_load);
    tcase_add_test(tc, test_single_support_measured_disagrees);
    tcase_add_test(tc, test_bad_input_holds_and_flags);
    tcase_add_test(tc, test_config_checked);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(est_suite)
