/* Check suite for invdyn.h: the static case against kin.h's separate gravity model, a leg
 * accelerated by hand-worked numbers, the ground force split, and bad input. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "invdyn.h"
#include "kin.h"
#include "robot.h"

static void upright(kin_pose_t *p, double x, double y, double z)
{
    p->p_m[0] = x;
    p->p_m[1] = y;
    p->p_m[2] = z;
    kin_rot_rpy(0.0, 0.0, 0.0, &p->R);
}

/* A bent-knee posture with the soles under the hips, from IK. */
static void posture(const robot_t *r, kin_pose_t *pelvis, double q[STRIDE_NUM_JOINTS])
{
    unsigned l;
    upright(pelvis, 0.0, 0.0, r->stand_pelvis_z_m);
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        kin_pose_t sole;
        upright(&sole, 0.0, r->hip_offset_m[l][1], 0.0);
        ck_assert_int_eq(kin_leg_ik(r, (robot_leg_t)l, pelvis, &sole, &q[STRIDE_JOINTS_PER_LEG * l],
                                    NULL, NULL),
                         0);
    }
}

START_TEST(test_static_equals_gravity_model)
{
    const robot_t *r = robot_table();
    kin_pose_t pelvis;
    double q[STRIDE_NUM_JOINTS], a[STRIDE_NUM_JOINTS], b[STRIDE_NUM_JOINTS];
    const double zmp_ds[2] = { 0.01, 0.02 }, zmp_ss[2] = { 0.02, 0.05 };
    unsigned j, sup;
    posture(r, &pelvis, q);
    for (sup = 0; sup <= 2u; sup++) {
        const double *z = sup == 0u ? zmp_ds : zmp_ss;
        ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, sup, z, a), 0);
        ck_assert_int_eq(kin_gravity_torques(r, &pelvis, q, sup, z, NULL, b), 0);
        for (j = 0; j < STRIDE_NUM_JOINTS; j++) ck_assert_double_eq_tol(a[j], b[j], 1e-9);
    }
}
END_TEST

/* The right leg hangs straight (q = 0) and swings: every link of it accelerates forward at
 * 10 m/s^2 while the left foot carries the robot. The right hip pitch must give the leg's links
 * m a forward at their depths h below the hip: tau_y = -sum m_i h_i a over the thigh and the
 * links below it (negative: positive hip pitch swings the thigh back). */
START_TEST(test_swing_leg_acceleration_by_hand)
{
    const robot_t *r = robot_table();
    kin_pose_t pelvis;
    double q[STRIDE_NUM_JOINTS], t0[STRIDE_NUM_JOINTS], t1[STRIDE_NUM_JOINTS];
    invdyn_links_t acc, pos;
    const double a = 10.0, zmp[2] = { 0.0, 0.06 };
    double expect = 0.0, depth[STRIDE_JOINTS_PER_LEG];
    unsigned k;
    memset(q, 0, sizeof q);
    memset(&acc, 0, sizeof acc);
    upright(&pelvis, 0.0, 0.0, 0.71);
    ck_assert_int_eq(invdyn_link_coms(r, &pelvis, q, &pos), 0);
    /* depths of the right leg's link COMs below the hip, from the table by hand: the links of
     * the hip sit at the hip point, the knee thigh_m lower, the ankle links shank_m further */
    for (k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        double origin = k < 3u ? 0.0 : (k == 3u ? r->thigh_m : r->thigh_m + r->shank_m);
        depth[k] = origin - r->leg[k].com_m[2];
        ck_assert_double_eq_tol(pos.v[7u + k][2], 0.71 - depth[k], 1e-12);
        acc.v[7u + k][0] = a;
        /* the hip pitch moves the thigh and everything below it (links 2..5) */
        if (k >= 2u) expect += -r->leg[k].mass_kg * depth[k] * a;
    }
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, 1u, zmp, t0), 0);
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, &acc, 1u, zmp, t1), 0);
    /* the hip pitch of the swinging leg takes the whole inertial moment */
    ck_assert_double_eq_tol(t1[8] - t0[8], expect, 1e-9);
    /* its hip yaw and roll see no moment from a pure x acceleration below the hip point */
    ck_assert_double_eq_tol(t1[6] - t0[6], 0.0, 1e-9);
    ck_assert_double_eq_tol(t1[7] - t0[7], 0.0, 1e-9);
    /* the knee carries the shank and foot: -(sum over links 3..5 of m (h - thigh)) a */
    {
        double knee = 0.0;
        for (k = 3u; k < STRIDE_JOINTS_PER_LEG; k++)
            knee += -r->leg[k].mass_kg * (depth[k] - r->thigh_m) * a;
        ck_assert_double_eq_tol(t1[9] - t0[9], knee, 1e-9);
    }
    /* the support leg's ankle pitch carries the extra ground force m a at the ZMP's height 0:
     * about the ankle (ankle_to_sole_m above the sole), F_x pushes with arm ankle_to_sole_m */
    {
        double m_leg = 0.0, d_ankle;
        for (k = 0; k < STRIDE_JOINTS_PER_LEG; k++) m_leg += r->leg[k].mass_kg;
        d_ankle = t1[4] - t0[4];
        ck_assert_double_eq_tol(fabs(d_ankle), m_leg * a * r->ankle_to_sole_m, 1e-9);
    }
}
END_TEST

START_TEST(test_double_support_split_and_bad_input)
{
    const robot_t *r = robot_table();
    kin_pose_t pelvis;
    double q[STRIDE_NUM_JOINTS], t_mid[STRIDE_NUM_JOINTS], t_left[STRIDE_NUM_JOINTS], keep[STRIDE_NUM_JOINTS];
    const double mid[2] = { 0.0, 0.0 }, left[2] = { 0.0, 1.0 };
    invdyn_links_t acc;
    unsigned j;
    posture(r, &pelvis, q);
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, 0u, mid, t_mid), 0);
    /* symmetric posture, ZMP in the middle: mirrored legs hold mirrored torques in pitch */
    ck_assert_double_eq_tol(t_mid[3], t_mid[9], 1e-9);
    ck_assert_double_eq_tol(t_mid[2], t_mid[8], 1e-9);
    /* a ZMP beyond the left foot puts all the weight on it: the right knee then only holds
     * its own shank and foot, which is less than half the robot */
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, 0u, left, t_left), 0);
    ck_assert(fabs(t_left[9]) < fabs(t_mid[9]));
    ck_assert(fabs(t_left[3]) > fabs(t_mid[3]));

    for (j = 0; j < STRIDE_NUM_JOINTS; j++) keep[j] = t_mid[j];
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, 3u, mid, t_mid), -EINVAL);
    memset(&acc, 0, sizeof acc);
    acc.v[4][1] = NAN;
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, &acc, 0u, mid, t_mid), -EINVAL);
    q[5] = INFINITY;
    ck_assert_int_eq(invdyn_torques(r, &pelvis, q, NULL, 0u, mid, t_mid), -EINVAL);
    ck_assert_int_eq(invdyn_link_coms(r, &pelvis, q, &acc), -EINVAL);
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) ck_assert_double_eq(t_mid[j], keep[j]);
}
END_TEST

/* The entries that share one FK (invdyn_posture, invdyn_posture_from_frames,
 * invdyn_torques_posture) give what the one-call entries give, on a yawed, bent, asymmetric
 * posture with accelerations; and refuse bad input without writing. */
START_TEST(test_posture_entries_agree)
{
    const robot_t *r = robot_table();
    kin_pose_t pelvis;
    kin_leg_frames_t fr[STRIDE_NUM_LEGS], one;
    invdyn_posture_t ps, ps2, keep_ps;
    invdyn_links_t pos, pos2, acc, keep_pos;
    double q[STRIDE_NUM_JOINTS], ta[STRIDE_NUM_JOINTS], tb[STRIDE_NUM_JOINTS], keep[STRIDE_NUM_JOINTS];
    const double zmp[2] = { 0.03, 0.01 };
    unsigned i, j, l, a;
    pelvis.p_m[0] = 0.2;
    pelvis.p_m[1] = -0.1;
    pelvis.p_m[2] = 0.64;
    kin_rot_rpy(0.05, -0.03, 0.7, &pelvis.R);
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) q[j] = 0.1 * sin(1.0 + 1.7 * (double)j);
    q[3] = 0.6;
    q[9] = 0.9;
    for (i = 0; i < INVDYN_LINKS; i++)
        for (a = 0; a < 3u; a++) acc.v[i][a] = 0.5 * cos(0.3 * (double)(3u * i + a));

    ck_assert_int_eq(kin_legs_fk(r, &pelvis, q, fr), 0);
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        ck_assert_int_eq(kin_leg_fk(r, (robot_leg_t)l, &pelvis, &q[STRIDE_JOINTS_PER_LEG * l], &one), 0);
        ck_assert_mem_eq(&one, &fr[l], sizeof one);
    }
    ck_assert_int_eq(invdyn_posture(r, &pelvis, q, &ps), 0);
    ck_assert_int_eq(invdyn_link_coms(r, &pelvis, q, &pos), 0);
    ck_assert_mem_eq(&ps.com_m, &pos, sizeof pos);
    ck_assert_int_eq(invdyn_posture_from_frames(r, &pelvis, fr, &ps2), 0);
    ck_assert_mem_eq(&ps2.com_m, &pos, sizeof pos);
    memset(&pos2, 0x5A, sizeof pos2);
    ck_assert_int_eq(invdyn_link_coms_from_frames(r, &pelvis, fr, &pos2), 0);
    ck_assert_mem_eq(&pos2, &pos, sizeof pos);
    for (j = 0; j <= 2u; j++) {
        ck_assert_int_eq(invdyn_torques(r, &pelvis, q, &acc, j, zmp, ta), 0);
        ck_assert_int_eq(invdyn_torques_posture(r, &ps, &acc, j, zmp, tb), 0);
        ck_assert_mem_eq(ta, tb, sizeof ta);
        ck_assert_int_eq(invdyn_torques_posture(r, &ps2, &acc, j, zmp, tb), 0);
        ck_assert_mem_eq(ta, tb, sizeof ta);
    }

    /* bad input: refused, nothing written */
    memcpy(keep, tb, sizeof keep);
    ck_assert_int_eq(invdyn_torques_posture(r, &ps, &acc, 3u, zmp, tb), -EINVAL);
    ck_assert_int_eq(invdyn_torques_posture(r, NULL, &acc, 0u, zmp, tb), -EINVAL);
    acc.v[7][2] = NAN;
    ck_assert_int_eq(invdyn_torques_posture(r, &ps, &acc, 0u, zmp, tb), -EINVAL);
    ck_assert_mem_eq(keep, tb, sizeof keep);
    keep_ps = ps2;
    fr[1].link[3].R.m[2][2] = INFINITY;
    ck_assert_int_eq(invdyn_posture_from_frames(r, &pelvis, fr, &ps2), -EINVAL);
    ck_assert_mem_eq(&keep_ps, &ps2, sizeof ps2);
    keep_pos = pos2;
    ck_assert_int_eq(invdyn_link_coms_from_frames(r, &pelvis, fr, &pos2), -EINVAL);
    fr[1].link[3].R.m[2][2] = 1.0;
    fr[0].sole.p_m[1] = NAN;
    ck_assert_int_eq(invdyn_link_coms_from_frames(r, &pelvis, fr, &pos2), -EINVAL);
    ck_assert_int_eq(invdyn_link_coms_from_frames(r, &pelvis, NULL, &pos2), -EINVAL);
    ck_assert_int_eq(invdyn_link_coms_from_frames(NULL, &pelvis, fr, &pos2), -EINVAL);
    ck_assert_mem_eq(&keep_pos, &pos2, sizeof pos2);
    pelvis.R.m[0][1] += 0.1; /* not a rotation */
    ck_assert_int_eq(invdyn_posture(r, &pelvis, q, &ps2), -EINVAL);
    ck_assert_int_eq(kin_legs_fk(r, &pelvis, q, fr), -EINVAL);
    ck_assert_mem_eq(&keep_ps, &ps2, sizeof ps2);
}
END_TEST

static Suite *invdyn_suite(void)
{
    Suite *s = suite_create("invdyn");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_static_equals_gravity_model);
    tcase_add_test(tc, test_swing_leg_acceleration_by_hand);
    tcase_add_test(tc, test_double_support_split_and_bad_input);
    tcase_add_test(tc, test_posture_entries_agree);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(invdyn_suite)
