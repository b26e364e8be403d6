/* Check suite for the robot table: Table 1 of the paper, the walking posture's COM worked out by
 * hand, joint limits, drives, bus layout and load, the IMU frames. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check_main.h"
#include "kin.h"
#include "robot.h"

START_TEST(test_table1)
{
    const robot_t *rb = robot_table();
    ck_assert_ptr_nonnull(rb);
    ck_assert_double_eq_tol(rb->pelvis_width_m, 0.12, 1e-12);
    ck_assert_double_eq_tol(rb->thigh_m, 0.30, 1e-12);
    ck_assert_double_eq_tol(rb->shank_m, 0.30, 1e-12);
    ck_assert_double_eq_tol(rb->ankle_to_sole_m, 0.11, 1e-12);
    ck_assert_double_eq_tol(rb->foot_length_m, 0.21, 1e-12);
    ck_assert_double_eq_tol(rb->foot_width_m, 0.10, 1e-12);
    /* hips 0.12 m apart, left at +y */
    ck_assert_double_eq_tol(rb->hip_offset_m[0][1] - rb->hip_offset_m[1][1], 0.12, 1e-12);
    ck_assert_double_gt(rb->hip_offset_m[0][1], 0.0);
    ck_assert_double_eq_tol(rb->body.mass_kg, 20.0, 1e-12);
    const double m[6] = { 1.0, 2.0, 5.0, 4.0, 3.0, 3.0 };
    for (int k = 0; k < 6; k++) {
        ck_assert_double_eq_tol(rb->leg[k].mass_kg, m[k], 1e-12);
    }
    ck_assert_double_eq_tol(rb->body.inertia_kgm2[0], 0.5548, 1e-4);
    ck_assert_double_eq_tol(rb->body.inertia_kgm2[1], 0.4882, 1e-4);
    ck_assert_double_eq_tol(rb->body.inertia_kgm2[2], 0.1417, 1e-4);
}
END_TEST

START_TEST(test_masses_sum)
{
    const robot_t *rb = robot_table();
    double sum = rb->body.mass_kg;
    for (int k = 0; k < 6; k++) {
        sum += 2.0 * rb->leg[k].mass_kg;
    }
    ck_assert_double_eq_tol(sum, 56.0, 1e-12);
    ck_assert_double_eq_tol(rb->total_mass_kg, 56.0, 1e-12);
}
END_TEST

/* Links: positive masses, finite COMs, inertias of a real body (positive, triangle
 * inequality), the box inertia the table claims (m/12 (b^2 + c^2)), names given. */
START_TEST(test_links_physical)
{
    const robot_t *rb = robot_table();
    for (int k = -1; k < 6; k++) {
        const robot_link_t *l = (k < 0) ? &rb->body : &rb->leg[k];
        ck_assert_ptr_nonnull(l->name);
        ck_assert_double_gt(l->mass_kg, 0.0);
        const double *I = l->inertia_kgm2, *b = l->box_m;
        for (int i = 0; i < 3; i++) {
            ck_assert(isfinite(l->com_m[i]));
            ck_assert_double_gt(I[i], 0.0);
            ck_assert_double_gt(b[i], 0.0);
        }
        ck_assert_double_le(I[0], I[1] + I[2]);
        ck_assert_double_le(I[1], I[0] + I[2]);
        ck_assert_double_le(I[2], I[0] + I[1]);
        ck_assert_double_eq_tol(I[0], l->mass_kg / 12.0 * (b[1] * b[1] + b[2] * b[2]), 1e-12);
        ck_assert_double_eq_tol(I[1], l->mass_kg / 12.0 * (b[0] * b[0] + b[2] * b[2]), 1e-12);
        ck_assert_double_eq_tol(I[2], l->mass_kg / 12.0 * (b[0] * b[0] + b[1] * b[1]), 1e-12);
    }
    /* the foot box's bottom is the sole */
    ck_assert_double_eq_tol(rb->leg[5].com_m[2] - 0.5 * rb->leg[5].box_m[2], -rb->ankle_to_sole_m,
                            1e-12);
    ck_assert_double_eq_tol(rb->leg[5].box_m[0], rb->foot_length_m, 1e-12);
    ck_assert_double_eq_tol(rb->leg[5].box_m[1], rb->foot_width_m, 1e-12);
}
END_TEST

/* The walking posture by hand: feet flat, each sole w = stand_foot_y - hip_offset_y outside its
 * hip, so each leg lies in a plane rolled by phi = atan(w / h) (h the hip height above the
 * ankle) and its hip-ankle distance is d = sqrt(h^2 + w^2). In that plane thigh and shank tilt
 * by a = acos(d / 0.6) from the hip-ankle line, so a point s along them sits s cos(a) cos(phi)
 * lower; the yaw stage is upright, the roll stage and the ankle pitch link are rolled by phi,
 * the foot is flat. */
START_TEST(test_walking_posture_com)
{
    const robot_t *rb = robot_table();
    double P = rb->stand_pelvis_z_m;
    double h = P - 0.11, w = rb->stand_foot_y_m - rb->hip_offset_m[0][1];
    double d = sqrt(h * h + w * w), phi = atan2(w, h);
    double a = acos(d / 0.6);
    double z_knee = P - 0.3 * cos(a) * cos(phi);
    double z_ankle = 0.11;
    double zl[6] = {
        P + rb->leg[0].com_m[2],
        P + rb->leg[1].com_m[2] * cos(phi),
        P + rb->leg[2].com_m[2] * cos(a) * cos(phi),
        z_knee + rb->leg[3].com_m[2] * cos(a) * cos(phi),
        z_ankle + rb->leg[4].com_m[2] * cos(phi),
        z_ankle + rb->leg[5].com_m[2],
    };
    double num = 20.0 * (P + rb->body.com_m[2]);
    for (int k = 0; k < 6; k++) {
        num += 2.0 * rb->leg[k].mass_kg * zl[k];
    }
    double z_com = num / 56.0;
    printf("robot: walking-posture COM by hand %.5f m (paper 0.542), knee %.4f rad\n", z_com,
           2.0 * a);
    ck_assert_double_eq_tol(z_com, 0.542, 1e-4);
    ck_assert_double_eq_tol(rb->stand_com_z_m, z_com, 1e-12);
    ck_assert_double_eq_tol(rb->stand_knee_rad, 2.0 * a, 1e-12);
    ck_assert_double_ge(w, 0.0);
    ck_assert_double_eq_tol(rb->hip_offset_m[1][1], -rb->hip_offset_m[0][1], 1e-12);

    /* the same through the kinematics: IK of the posture, then the whole-body COM */
    kin_pose_t pelvis;
    kin_rot_rpy(0.0, 0.0, 0.0, &pelvis.R);
    pelvis.p_m[0] = 0.0;
    pelvis.p_m[1] = 0.0;
    pelvis.p_m[2] = P;
    /* left leg rolled +phi at the hip (foot out to +y), back -phi at the ankle; right mirrored */
    double q[12] = { 0.0, phi, -a, 2.0 * a, -a, -phi, 0.0, -phi, -a, 2.0 * a, -a, phi };
    double com[3];
    ck_assert_int_eq(kin_body_com(rb, &pelvis, q, com), 0);
    ck_assert_double_eq_tol(com[2], z_com, 1e-12);
    ck_assert_double_eq_tol(com[1], 0.0, 1e-12);
    /* the legs lean forward of the hips, so the COM is ahead of the pelvis, by under 3 cm */
    ck_assert_double_gt(com[0], 0.0);
    ck_assert_double_lt(com[0], 0.03);
    /* reach: the posture is inside the IK's clamp */
    ck_assert_double_lt(d, rb->max_hip_ankle_m);
    ck_assert_double_lt(rb->max_hip_ankle_m, rb->thigh_m + rb->shank_m);
}
END_TEST

static const char *const joint_names[12] = {
    "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee", "l_ankle_pitch", "l_ankle_roll",
    "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee", "r_ankle_pitch", "r_ankle_roll",
};

START_TEST(test_joints_and_drives)
{
    const robot_t *rb = robot_table();
    /* axes: hip yaw z, hip roll x, hip pitch y, knee y, ankle pitch y, ankle roll x */
    const int axis_of[6] = { 2, 0, 1, 1, 1, 0 };
    /* firmware/DESIGN.md section 4.1: bus 0 left hip, 1 left knee + ankle, 2 right hip,
     * 3 right knee + ankle */
    const unsigned bus_of[12] = { 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3 };
    unsigned seen_ids = 0;
    for (unsigned j = 0; j < 12u; j++) {
        const robot_joint_t *jt = &rb->joint[j];
        const robot_drive_t *dr = &jt->drive;
        ck_assert_str_eq(jt->name, joint_names[j]);
        for (int i = 0; i < 3; i++) {
            ck_assert_double_eq(jt->axis[i], (i == axis_of[j % 6u]) ? 1.0 : 0.0);
        }
        ck_assert(isfinite(jt->q_min_rad) && isfinite(jt->q_max_rad));
        ck_assert_double_lt(jt->q_min_rad, jt->q_max_rad);
        ck_assert_double_gt(jt->qd_max_rad_s, 0.0);
        ck_assert_double_gt(jt->tau_max_Nm, 0.0);
        ck_assert(isfinite(jt->tau_max_Nm) && isfinite(jt->qd_max_rad_s));
        /* the walking posture is inside the limits */
        double qs[6] = { 0, 0, -0.5 * rb->stand_knee_rad, rb->stand_knee_rad,
                         -0.5 * rb->stand_knee_rad, 0 };
        ck_assert_double_gt(qs[j % 6u], jt->q_min_rad);
        ck_assert_double_lt(qs[j % 6u], jt->q_max_rad);
        /* same limits on both legs (the roll ranges are symmetric, so mirroring is moot) */
        const robot_joint_t *other = &rb->joint[(j + 6u) % 12u];
        ck_assert_double_eq(jt->q_min_rad, other->q_min_rad);
        ck_assert_double_eq(jt->q_max_rad, other->q_max_rad);
        ck_assert_double_eq(jt->tau_max_Nm, other->tau_max_Nm);

        /* drive: id j + 1, its bus, commands on the id, replies on 0x100 + id, 11-bit */
        ck_assert_uint_eq(dr->motor_id, j + 1u);
        ck_assert_uint_eq(dr->bus, bus_of[j]);
        ck_assert_uint_eq(dr->cmd_id, j + 1u);
        ck_assert_uint_eq(dr->reply_id, 0x100u + j + 1u);
        ck_assert_uint_le(dr->reply_id, 0x7FFu);
        ck_assert_uint_eq(seen_ids & (1u << dr->motor_id), 0u);
        seen_ids |= 1u << dr->motor_id;
        /* ranges wide enough for the limits and gains */
        ck_assert_double_le(dr->p_min_rad, jt->q_min_rad);
        ck_assert_double_ge(dr->p_max_rad, jt->q_max_rad);
        ck_assert_double_le(dr->v_min_rad_s, -jt->qd_max_rad_s);
        ck_assert_double_ge(dr->v_max_rad_s, jt->qd_max_rad_s);
        ck_assert_double_gt(dr->t_max_Nm, jt->tau_max_Nm);
        ck_assert_double_lt(dr->t_min_Nm, -jt->tau_max_Nm);
        ck_assert_double_le(dr->kp_min, 0.0);
        ck_assert_double_ge(dr->kp_max, jt->kp_Nm_per_rad);
        ck_assert_double_le(dr->kd_min, 0.0);
        ck_assert_double_ge(dr->kd_max, jt->kd_Nms_per_rad);
        ck_assert_double_ge(dr->kd_max, rb->damping_kd_Nms_per_rad);
        ck_assert_double_gt(jt->kp_Nm_per_rad, 0.0);
        ck_assert_double_gt(jt->kd_Nms_per_rad, 0.0);
        ck_assert_double_le(dr->p_max_rad - dr->p_min_rad, 25.0 + 1e-9);
    }
    ck_assert_uint_eq(seen_ids, 0x1FFEu); /* ids 1..12 */
}
END_TEST

/* Torque limits: standing on one leg in the walking posture, the knee and the hip pitch hold
 * the whole weight at the shank's / thigh's horizontal lever 0.3 sin(a); the limit is at least
 * twice that, and the default kp sags the knee by under 0.1 rad under it. */
START_TEST(test_torque_limits_carry_the_robot)
{
    const robot_t *rb = robot_table();
    double a = 0.5 * rb->stand_knee_rad;
    double tau_static = 56.0 * 9.80665 * 0.3 * sin(a);
    printf("robot: single-support knee load %.1f Nm, limit %.0f Nm, sag at kp %.0f: %.3f rad\n",
           tau_static, rb->joint[3].tau_max_Nm, rb->joint[3].kp_Nm_per_rad,
           tau_static / rb->joint[3].kp_Nm_per_rad);
    for (int l = 0; l < 2; l++) {
        ck_assert_double_ge(rb->joint[l * 6 + 3].tau_max_Nm, 2.0 * tau_static);
        ck_assert_double_ge(rb->joint[l * 6 + 2].tau_max_Nm, 2.0 * tau_static);
        ck_assert_double_lt(tau_static / rb->joint[l * 6 + 3].kp_Nm_per_rad, 0.1);
        /* hip roll: the weight at 0.1 m sideways */
        ck_assert_double_ge(rb->joint[l * 6 + 1].tau_max_Nm, 56.0 * 9.80665 * 0.1 * 2.0);
        /* ankle: the ZMP at the foot's edge */
        ck_assert_double_ge(rb->joint[l * 6 + 4].tau_max_Nm, 56.0 * 9.80665 * 0.105);
        ck_assert_double_ge(rb->joint[l * 6 + 5].tau_max_Nm, 56.0 * 9.80665 * 0.05);
    }
}
END_TEST

/* Worst-case classical frame with stuffing, 11-bit id, n data bytes: 55 + 10 n bits. */
static double frame_bits(unsigned n)
{
    return 55.0 + 10.0 * n;
}

START_TEST(test_imu_and_bus_load)
{
    const robot_t *rb = robot_table();
    ck_assert_uint_eq(rb->imu.quat_bus, 1u);
    ck_assert_uint_eq(rb->imu.quat_id, 0x0A1u);
    ck_assert_uint_eq(rb->imu.rate_bus, 3u);
    ck_assert_uint_eq(rb->imu.rate_id, 0x0A2u);
    ck_assert_uint_eq(rb->imu.period_ticks, 4u);
    /* no id of the IMU or the SYNC (0x080) collides with a drive's */
    for (unsigned j = 0; j < 12u; j++) {
        const robot_drive_t *dr = &rb->joint[j].drive;
        ck_assert_uint_ne(dr->cmd_id, rb->imu.quat_id);
        ck_assert_uint_ne(dr->reply_id, rb->imu.quat_id);
        ck_assert_uint_ne(dr->cmd_id, rb->imu.rate_id);
        ck_assert_uint_ne(dr->reply_id, rb->imu.rate_id);
        ck_assert_uint_ne(dr->cmd_id, 0x080u);
        ck_assert_uint_ne(dr->reply_id, 0x080u);
    }
    /* load per 1 ms tick at 1 Mbit/s: 8-byte command + 6-byte reply per drive, the IMU's
     * 8-byte frames every period_ticks */
    double bits[4] = { 0, 0, 0, 0 };
    for (unsigned j = 0; j < 12u; j++) {
        bits[rb->joint[j].drive.bus] += frame_bits(8) + frame_bits(6);
    }
    bits[rb->imu.quat_bus] += frame_bits(8) / rb->imu.period_ticks;
    bits[rb->imu.rate_bus] += frame_bits(8) / rb->imu.period_ticks;
    for (int b = 0; b < 4; b++) {
        printf("robot: bus %d load %.1f%% (drives and IMU)\n", b, bits[b] / 10.0);
        ck_assert_double_le(bits[b] / 1000.0, 0.80);
    }
    ck_assert_double_eq_tol(bits[1] / 1000.0, 0.75 + 0.03375, 1e-12);
}
END_TEST

START_TEST(test_safety_numbers)
{
    const robot_t *rb = robot_table();
    ck_assert_double_gt(rb->tilt_limit_rad, 0.1);
    ck_assert_double_lt(rb->tilt_limit_rad, 1.0);
    ck_assert_double_gt(rb->damping_kd_Nms_per_rad, 0.0);
    ck_assert_double_gt(rb->stand_pelvis_z_m, 0.5);
    ck_assert_double_lt(rb->stand_pelvis_z_m, 0.71);
}
END_TEST

static Suite *robot_suite(void)
{
    Suite *s = suite_create("robot");
    TCase *tc = tcase_create("table");
    tcase_add_test(tc, test_table1);
    tcase_add_test(tc, test_masses_sum);
    tcase_add_test(tc, test_links_physical);
    tcase_add_test(tc, test_walking_posture_com);
    tcase_add_test(tc, test_joints_and_drives);
    tcase_add_test(tc, test_torque_limits_carry_the_robot);
    tcase_add_test(tc, test_imu_and_bus_load);
    tcase_add_test(tc, test_safety_numbers);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(robot_suite)
