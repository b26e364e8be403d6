/* Check suite for the walking posture from geometry: the paper's robot gives the paper's
 * posture (numbers worked out by hand in firmware/robots/paper/ and Kajita et al. 2002), a leg
 * of unequal segments stands with its sole where the rule puts it (checked by the forward
 * kinematics), and bad geometry is refused. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "kin.h"
#include "posture.h"
#include "robot.h"

/* The paper's posture: pelvis 0.66 m, COM 0.542 m (the posture's own 0.54205), soles +-0.09 m,
 * knee 2 acos(|(0, 0.03, -0.55)| / 0.6) = 0.81543 rad, reach 0.595 m. */
START_TEST(test_paper_posture)
{
    posture_t p;
    ck_assert_int_eq(posture_from_geometry(robot_table(), &p), 0);
    ck_assert_double_eq_tol(p.pelvis_z_m, 0.66, 1e-12);
    ck_assert_double_eq_tol(p.com_z_m, 0.542, 2e-4);
    ck_assert_double_eq_tol(p.foot_y_m, 0.09, 1e-12);
    ck_assert_double_eq_tol(p.knee_rad, 0.8154, 2e-4);
    ck_assert_double_eq_tol(p.max_hip_ankle_m, 0.595, 1e-9);
    ck_assert_double_eq_tol(p.hip_pitch_rad, -0.4077, 2e-4);
    ck_assert_double_eq_tol(p.ankle_pitch_rad, -0.4077, 2e-4);
    ck_assert_double_eq_tol(p.hip_roll_rad, 0.0545, 2e-4);
    /* the 0.3 m step at constant height: sqrt(0.55^2 + 0.15^2 + 0.03^2) */
    ck_assert_double_eq_tol(p.step_reach_m, 0.5709, 1e-4);
    ck_assert_double_eq_tol(posture_max_step_m(robot_table()), 0.3, 1e-12);
    ck_assert_double_eq_tol(posture_lift_m(robot_table()), 0.04, 1e-12);
}
END_TEST

/* The table in use carries the posture its geometry gives. */
START_TEST(test_table_matches_rule)
{
    const robot_t *rb = robot_table();
    posture_t p;
    ck_assert_int_eq(posture_from_geometry(rb, &p), 0);
    ck_assert_double_eq_tol(rb->stand_pelvis_z_m, p.pelvis_z_m, 1e-9);
    ck_assert_double_eq_tol(rb->stand_com_z_m, p.com_z_m, 2e-4);
    ck_assert_double_eq_tol(rb->stand_foot_y_m, p.foot_y_m, 1e-4);
    ck_assert_double_eq_tol(rb->stand_knee_rad, p.knee_rad, 2e-4);
    ck_assert_double_eq_tol(rb->max_hip_ankle_m, p.max_hip_ankle_m, 1e-9);
}
END_TEST

/* Thigh 0.24 m, shank 0.32 m (the shank longer): the posture's angles put each sole flat at
 * (0, +-foot_y, 0) under the pelvis at pelvis_z, by the forward kinematics. By hand: pelvis
 * 11/12 0.56 + 0.11 = 0.62333, to the millimetre 0.623 m, so h = 0.513; dy = 0.09 - 0.06 = 0.03,
 * d = 0.51388, knee = pi - acos((0.24^2 + 0.32^2 - d^2) / (2 0.24 0.32)) = 0.8264 rad. */
START_TEST(test_unequal_segments)
{
    robot_t rb = *robot_table();
    rb.thigh_m = 0.24;
    rb.shank_m = 0.32;
    posture_t p;
    ck_assert_int_eq(posture_from_geometry(&rb, &p), 0);
    ck_assert_double_eq_tol(p.pelvis_z_m, 0.623, 1e-12);
    ck_assert_double_eq_tol(p.knee_rad, 0.8264, 1e-4);
    ck_assert_double_eq_tol(p.max_hip_ankle_m, 0.56 * 119.0 / 120.0, 1e-9);
    ck_assert_double_lt(p.hip_pitch_rad, 0.0);
    ck_assert_double_lt(p.ankle_pitch_rad, 0.0);
    ck_assert_double_gt(-p.hip_pitch_rad, -p.ankle_pitch_rad); /* the shorter thigh leans more */
    double q[STRIDE_NUM_JOINTS];
    for (unsigned l = 0; l < 2u; l++) {
        double s = l == 0u ? 1.0 : -1.0;
        double *ql = &q[6u * l];
        ql[0] = 0.0;
        ql[1] = s * p.hip_roll_rad;
        ql[2] = p.hip_pitch_rad;
        ql[3] = p.knee_rad;
        ql[4] = p.ankle_pitch_rad;
        ql[5] = -s * p.hip_roll_rad;
    }
    kin_pose_t pelvis;
    kin_rot_rpy(0.0, 0.0, 0.0, &pelvis.R);
    pelvis.p_m[0] = 0.0;
    pelvis.p_m[1] = 0.0;
    pelvis.p_m[2] = p.pelvis_z_m;
    kin_leg_frames_t fr[2];
    ck_assert_int_eq(kin_legs_fk(&rb, &pelvis, q, fr), 0);
    for (unsigned l = 0; l < 2u; l++) {
        double s = l == 0u ? 1.0 : -1.0;
        ck_assert_double_eq_tol(fr[l].sole.p_m[0], 0.0, 1e-9);
        ck_assert_double_eq_tol(fr[l].sole.p_m[1], s * p.foot_y_m, 1e-9);
        ck_assert_double_eq_tol(fr[l].sole.p_m[2], 0.0, 1e-9);
        ck_assert_double_eq_tol(fr[l].sole.R.m[2][2], 1.0, 1e-9); /* flat */
    }
    /* the COM of those frames is the posture's */
    double com[3];
    ck_assert_int_eq(kin_body_com(&rb, &pelvis, q, com), 0);
    ck_assert_double_eq_tol(com[2], p.com_z_m, 1e-12);
}
END_TEST

/* Wide feet: the sole centres stay at least under the hips. */
START_TEST(test_feet_not_inside_hips)
{
    robot_t rb = *robot_table();
    rb.hip_offset_m[0][1] = 0.12;
    rb.hip_offset_m[1][1] = -0.12;
    posture_t p;
    ck_assert_int_eq(posture_from_geometry(&rb, &p), 0);
    ck_assert_double_eq_tol(p.foot_y_m, 0.12, 1e-12);
    ck_assert_double_eq_tol(p.hip_roll_rad, 0.0, 1e-12);
}
END_TEST

START_TEST(test_refusals)
{
    posture_t p, keep;
    memset(&keep, 0x5a, sizeof keep);
    p = keep;
    ck_assert_int_eq(posture_from_geometry(0, &p), -EINVAL);
    ck_assert_int_eq(posture_from_geometry(robot_table(), 0), -EINVAL);
    robot_t rb = *robot_table();
    rb.shank_m = -0.3;
    ck_assert_int_eq(posture_from_geometry(&rb, &p), -EINVAL);
    rb = *robot_table();
    rb.thigh_m = NAN;
    ck_assert_int_eq(posture_from_geometry(&rb, &p), -EINVAL);
    rb = *robot_table();
    rb.hip_offset_m[0][1] = -0.06; /* left hip on the right */
    ck_assert_int_eq(posture_from_geometry(&rb, &p), -EINVAL);
    /* a knee that cannot bend to the posture's 0.815 rad */
    rb = *robot_table();
    rb.joint[robot_joint_index(ROBOT_RIGHT, ROBOT_KNEE)].q_max_rad = 0.7;
    ck_assert_int_eq(posture_from_geometry(&rb, &p), -ERANGE);
    /* feet so wide that the rolled leg's hip-ankle distance, sqrt(0.55^2 + 0.289^2) = 0.621 m,
     * is beyond the 0.595 m reach */
    rb = *robot_table();
    rb.hip_offset_m[0][1] = 0.001;
    rb.hip_offset_m[1][1] = -0.001;
    rb.foot_width_m = 0.5; /* sole centres 0.29 m out: the leg rolled too far for the reach */
    ck_assert_int_eq(posture_from_geometry(&rb, &p), -ERANGE);
    ck_assert_mem_eq(&p, &keep, sizeof p);
}
END_TEST

static Suite *posture_suite(void)
{
    Suite *s = suite_create("posture");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_paper_posture);
    tcase_add_test(tc, test_table_matches_rule);
    tcase_add_test(tc, test_unequal_segments);
    tcase_add_test(tc, test_feet_not_inside_hips);
    tcase_add_test(tc, test_refusals);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(posture_suite)
