/* The simulator's physics, in process, without the controller: the robot built from the robot
 * table stands in its walking posture under joint PD on the true joint state.
 *
 * Golden values come from the table's own documented numbers (56 kg, pelvis 0.66 m, COM
 * 0.542 m worked out by hand in firmware/robots/paper/drives.txt) and from physics (weight =
 * m g), not from the simulator's formulas. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "robot.h"
#include "sim_world.h"

static void pd_hold(const robot_t *r, const double q0[STRIDE_NUM_JOINTS],
                    const double q[STRIDE_NUM_JOINTS], const double qd[STRIDE_NUM_JOINTS],
                    double tau[STRIDE_NUM_JOINTS])
{
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        const robot_joint_t *jt = &r->joint[j];
        double t = jt->kp_Nm_per_rad * (q0[j] - q[j]) - jt->kd_Nms_per_rad * qd[j];
        tau[j] = fmax(-jt->tau_max_Nm, fmin(jt->tau_max_Nm, t));
    }
}

START_TEST(test_mass_equals_table)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    sim_world_default_params(r, &p);
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    sim_world_truth(&w, &t);
    ck_assert_double_eq_tol(t.mass_kg, 56.0, 1e-9);
    ck_assert_double_eq_tol(t.mass_kg, r->total_mass_kg, 1e-9);
    sim_world_destroy(&w);
}
END_TEST

START_TEST(test_initial_pose_is_walking_posture)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    double q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS];
    sim_world_default_params(r, &p);
    /* the table's posture by hand: the ankle h = 0.66 - 0.11 = 0.55 m below the hip and
     * w = stand_foot_y - 0.06 outside it (hips at +-0.06 m), so the leg is rolled outward by
     * phi = atan(w / h) at the hip and back at the ankle (feet flat), the hip-ankle distance is
     * sqrt(h^2 + w^2) and the knee 2 acos(that / 0.6), hip pitch = ankle pitch = -half of it */
    double h = 0.55, wy = r->stand_foot_y_m - 0.06;
    double phi = atan2(wy, h);
    double knee = 2.0 * acos(sqrt(h * h + wy * wy) / 0.60);
    ck_assert_double_eq_tol(knee, r->stand_knee_rad, 1e-12);
    for (unsigned l = 0; l < 2; ++l) {
        double side = l == 0 ? 1.0 : -1.0;
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 0], 0.0, 1e-12);
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 3], knee, 1e-12);
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 2], -0.5 * knee, 1e-12);
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 4], -0.5 * knee, 1e-12);
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 1], side * phi, 1e-12);
        ck_assert_double_eq_tol(p.q0_rad[l * 6 + 5], -side * phi, 1e-12);
    }
    p.x_m = 0.3;
    p.y_m = -0.2;
    p.yaw_rad = 0.5;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    sim_world_joints(&w, q, qd);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        ck_assert_double_eq_tol(q[j], p.q0_rad[j], 1e-9);
        ck_assert_double_eq_tol(qd[j], 0.0, 1e-12);
    }
    sim_world_truth(&w, &t);
    ck_assert_double_eq_tol(t.pelvis_m[0], 0.3, 1e-9);
    ck_assert_double_eq_tol(t.pelvis_m[1], -0.2, 1e-9);
    ck_assert_double_eq_tol(t.pelvis_m[2], 0.66, 1e-9);
    ck_assert_double_eq_tol(t.pelvis_yaw_rad, 0.5, 1e-9);
    ck_assert_double_eq_tol(t.tilt_rad, 0.0, 1e-9);
    /* firmware/robots/paper/drives.txt: (2 x 6.0425 + 20 x 0.9135) / 56 = 0.54205 m. Rolling
     * the leg plane leaves the link heights as they were: a point s along thigh or shank is
     * s cos(a) cos(phi) below
     * its joint, and cos(a) cos(phi) = (d / 0.6) (h / d) = h / 0.6, as with the ankle under
     * the hip; the roll stage and ankle cross have their COMs on their joints. */
    ck_assert_double_eq_tol(t.com_m[2], 0.54205, 2e-5);
    for (unsigned l = 0; l < 2; ++l) {
        double side = l == 0 ? 1.0 : -1.0;
        /* soles flat on the floor, stand_foot_y_m to the side in the heading's frame */
        double fy = r->stand_foot_y_m;
        ck_assert_double_eq_tol(t.sole_m[l][2], 0.0, 1e-9);
        ck_assert_double_eq_tol(t.foot_R[l][8], 1.0, 1e-9);
        ck_assert_double_eq_tol(t.sole_m[l][0], 0.3 - side * fy * sin(0.5), 1e-9);
        ck_assert_double_eq_tol(t.sole_m[l][1], -0.2 + side * fy * cos(0.5), 1e-9);
        ck_assert_double_eq_tol(t.foot_yaw_rad[l], 0.5, 1e-9);
    }
    sim_world_destroy(&w);
}
END_TEST

/* A positive torque on a joint must accelerate its angle positively (the firmware's sign). */
START_TEST(test_torque_sign)
{
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        sim_world_t w;
        sim_world_params_t p;
        double q0[STRIDE_NUM_JOINTS], q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS];
        double tau[STRIDE_NUM_JOINTS];
        sim_world_default_params(r, &p);
        p.harness = 1;
        memcpy(q0, p.q0_rad, sizeof q0);
        ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
        for (int s = 0; s < 2; ++s) {
            sim_world_joints(&w, q, qd);
            pd_hold(r, q0, q, qd, tau);
            tau[j] = 20.0;
            sim_world_step(&w, tau);
        }
        sim_world_joints(&w, q, qd);
        ck_assert_msg(q[j] > q0[j] && qd[j] > 1e-3, "joint %u: q %g -> %g, qd %g", j, q0[j],
                      q[j], qd[j]);
        sim_world_destroy(&w);
    }
}
END_TEST

START_TEST(test_harness_holds_limp_robot)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    double tau[STRIDE_NUM_JOINTS] = {0};
    sim_world_default_params(r, &p);
    p.harness = 1;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    for (int s = 0; s < 400; ++s) sim_world_step(&w, tau);
    sim_world_truth(&w, &t);
    ck_assert_double_eq_tol(t.pelvis_m[2], 0.66, 1e-4);
    ck_assert_double_eq_tol(t.tilt_rad, 0.0, 1e-3);
    /* released, a limp robot falls */
    sim_world_release(&w);
    for (int s = 0; s < 2000; ++s) sim_world_step(&w, tau);
    sim_world_truth(&w, &t);
    ck_assert_double_lt(t.pelvis_m[2], 0.5);
    sim_world_destroy(&w);
}
END_TEST

START_TEST(test_pd_stand_2s)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    double q0[STRIDE_NUM_JOINTS], q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS];
    double tau[STRIDE_NUM_JOINTS];
    sim_world_default_params(r, &p);
    memcpy(q0, p.q0_rad, sizeof q0);
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    double zmin = 1e9, zmax = -1e9, tilt_max = 0.0, fz_sum = 0.0, slide = 0.0;
    sim_truth_t t0;
    sim_world_truth(&w, &t0);
    unsigned n = 0;
    /* 2 s at 0.5 ms: joint PD on the true state every substep */
    for (unsigned s = 0; s < 4000; ++s) {
        sim_world_joints(&w, q, qd);
        pd_hold(r, q0, q, qd, tau);
        sim_world_step(&w, tau);
        sim_world_truth(&w, &t);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) ck_assert(isfinite(q[j]) && isfinite(qd[j]));
        zmin = fmin(zmin, t.pelvis_m[2]);
        zmax = fmax(zmax, t.pelvis_m[2]);
        tilt_max = fmax(tilt_max, t.tilt_rad);
        for (unsigned l = 0; l < 2; ++l)
            slide = fmax(slide, hypot(t.sole_m[l][0] - t0.sole_m[l][0], t.sole_m[l][1] - t0.sole_m[l][1]));
        if (s >= 2000) { /* the second second: settled */
            ck_assert_int_gt(t.foot_contact[0], 0);
            ck_assert_int_gt(t.foot_contact[1], 0);
            ck_assert_int_eq(t.body_contact, 0);
            fz_sum += t.foot_force_N[0][2] + t.foot_force_N[1][2];
            n++;
        }
    }
    /* stays up: pelvis within 1 cm of 0.66 m, torso upright, feet where they were */
    ck_assert_double_gt(zmin, 0.65);
    ck_assert_double_lt(zmax, 0.67);
    ck_assert_double_lt(tilt_max, 0.02);
    ck_assert_double_lt(slide, 1e-3);
    /* the ground carries the weight: 56 kg x g */
    ck_assert_double_eq_tol(fz_sum / n, 56.0 * 9.80665, 0.01 * 56.0 * 9.80665);
    /* split evenly between the feet */
    ck_assert_double_eq_tol(t.foot_force_N[0][2], t.foot_force_N[1][2], 0.1 * 56.0 * 9.80665);
    /* the contact does not sink: soles within 0.5 mm of the floor */
    ck_assert_double_lt(fabs(t.sole_m[0][2]), 5e-4);
    ck_assert_double_lt(fabs(t.sole_m[1][2]), 5e-4);
    sim_world_destroy(&w);
}
END_TEST

/* The standing target: with the feet under the hips, the posture's own COM is 0.019266 m ahead
 * of the pelvis (per leg thigh 5 kg and shank 4 kg at 0.15 sin(0.41114) = 0.05994 m forward:
 * 2 x 9 x 0.05994 / 56), so asking for the COM there gives the pelvis right above the feet. */
START_TEST(test_stand_target)
{
    const robot_t *r = robot_table();
    double soles[2][3] = {{0.0, 0.06, 0.0}, {0.0, -0.06, 0.0}}, p[3];
    double com_own[2] = {2.0 * 9.0 * 0.15 * sin(0.5 * 2.0 * acos(0.55 / 0.6)) / 56.0, 0.0};
    ck_assert_int_eq(sim_world_stand_target(r, soles, 0.0, com_own, 0.66, p), 0);
    ck_assert_double_eq_tol(p[0], 0.0, 1e-6);
    ck_assert_double_eq_tol(p[1], 0.0, 1e-9);
    ck_assert_double_eq_tol(p[2], 0.66, 1e-12);
    /* the COM over the middle of the feet: the pelvis goes back, further than the COM moves */
    double com_mid[2] = {0.0, 0.0};
    ck_assert_int_eq(sim_world_stand_target(r, soles, 0.0, com_mid, 0.66, p), 0);
    ck_assert_double_lt(p[0], -com_own[0]);
    ck_assert_double_gt(p[0], -3.0 * com_own[0]);
    /* turned by 90 deg with the feet turned alike: the same answer, rotated */
    double soles90[2][3] = {{-0.06, 0.0, 0.0}, {0.06, 0.0, 0.0}}, q[3];
    double com90[2] = {0.0, com_own[0]};
    ck_assert_int_eq(sim_world_stand_target(r, soles90, 1.5707963267948966, com90, 0.66, q), 0);
    ck_assert_double_eq_tol(q[0], 0.0, 1e-6);
    ck_assert_double_eq_tol(q[1], 0.0, 1e-6);
    /* out of reach */
    soles[0][0] = 1.0;
    ck_assert_int_eq(sim_world_stand_target(r, soles, 0.0, com_mid, 0.66, p), -ERANGE);
}
END_TEST

START_TEST(test_bad_params_rejected)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_world_default_params(r, &p);
    p.substep_s = NAN;
    ck_assert_int_eq(sim_world_create(&w, r, &p), -EINVAL);
    sim_world_default_params(r, &p);
    p.substep_s = 0.0;
    ck_assert_int_eq(sim_world_create(&w, r, &p), -EINVAL);
    sim_world_default_params(r, &p);
    p.q0_rad[3] = -0.5; /* knee beyond its limit (no hyperextension) */
    ck_assert_int_eq(sim_world_create(&w, r, &p), -EINVAL);
    sim_world_default_params(r, &p);
    p.yaw_rad = INFINITY;
    ck_assert_int_eq(sim_world_create(&w, r, &p), -EINVAL);
    ck_assert_int_eq(sim_world_create(&w, NULL, &p), -EINVAL);
}
END_TEST

static Suite *sim_stand_suite(void)
{
    Suite *s = suite_create("sim_stand");
    TCase *tc = tcase_create("physics");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_mass_equals_table);
    tcase_add_test(tc, test_initial_pose_is_walking_posture);
    tcase_add_test(tc, test_torque_sign);
    tcase_add_test(tc, test_harness_holds_limp_robot);
    tcase_add_test(tc, test_pd_stand_2s);
    tcase_add_test(tc, test_stand_target);
    tcase_add_test(tc, test_bad_params_rejected);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_stand_suite)
