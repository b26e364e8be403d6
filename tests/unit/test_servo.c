/* Check suite: the MIT-mode codec (firmware/core/servo.h).
 *
 * Golden frames are packed by hand below: each raw value is worked out from the linear map
 * raw = round((x - min) / (max - min) * (2^bits - 1)) for the numbers of the test profile, and
 * the bytes from the bit layout of firmware/DESIGN.md section 4.2, independently of the code
 * under test. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "can_test_frames.h"
#include "check_main.h"
#include "servo.h"

/* The test profile: an AK80-6-like drive. p +-12.5 rad, v +-30 rad/s, kp 0..500, kd 0..5,
 * t +-18 Nm. */
static robot_drive_t profile(uint8_t motor_id, uint8_t bus)
{
    robot_drive_t d;
    memset(&d, 0, sizeof d);
    d.motor_id = motor_id;
    d.bus = bus;
    d.cmd_id = motor_id;
    d.reply_id = (uint16_t)(0x100u + motor_id);
    d.p_min_rad = -12.5;
    d.p_max_rad = 12.5;
    d.v_min_rad_s = -30.0;
    d.v_max_rad_s = 30.0;
    d.kp_min = 0.0;
    d.kp_max = 500.0;
    d.kd_min = 0.0;
    d.kd_max = 5.0;
    d.t_min_Nm = -18.0;
    d.t_max_Nm = 18.0;
    d.direction = 1;
    d.gear_ratio = 1.0;
    d.zero_offset_rad = 0.0;
    return d;
}

/* A geared, reversed, offset drive: the test profile behind `gear`, direction dir, zero at
 * joint angle off. */
static robot_drive_t calibrated(int8_t dir, double gear, double off)
{
    robot_drive_t d = profile(4, 1);
    d.direction = dir;
    d.gear_ratio = gear;
    d.zero_offset_rad = off;
    return d;
}

START_TEST(test_calib_golden)
{
    /* Direction -1, gear 9, zero at 0.3 rad. The joint command q 0.4, qd 1, kp 8100, kd 162,
     * tau 90 is on the shaft, by hand: p = -9 (0.4 - 0.3) = -0.9, v = -9, kp = 8100 / 81 = 100,
     * kd = 162 / 81 = 2, t = 90 / -9 = -10. Raw values (the profile above):
     * p: 11.6 / 25 * 65535 = 30408.24 -> 30408 = 0x76C8
     * v: 21 / 60 * 4095 = 1433.25 -> 1433 = 0x599
     * kp: 819 = 0x333, kd: 1638 = 0x666, t: 8 / 36 * 4095 = 910 = 0x38E
     * bytes: 76 C8 | 59 | 9<<4|3 = 93 | 33 | 66 | 63 | 8E */
    const uint8_t golden[8] = {0x76, 0xC8, 0x59, 0x93, 0x33, 0x66, 0x63, 0x8E};
    robot_drive_t d = calibrated(-1, 9.0, 0.3);
    servo_cmd_t c = {0.4, 1.0, 8100.0, 162.0, 90.0};
    hal_can_frame_t f;
    unsigned clamped = 99u;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 0u);
    ck_assert_mem_eq(f.data, golden, 8);
    ck_assert_int_eq(servo_encode_cmd_checked(&d, &c, &f, &clamped), 0);
    ck_assert_mem_eq(f.data, golden, 8);

    /* The reply of a shaft at p raw 0x76C8, v raw 0x599, t raw 0x38E (the values above) reads
     * as the joint: q = 0.3 + (-0.9 + e_p) / -9, qd = 1 - e_v / 9, tau = -9 (-10 + e_t), with
     * e the quantisation: p raw 30408 is -0.900092 rad (q 0.400010), v raw 1433 is -9.00366 rad/s
     * (qd 1.000407), t raw 910 is -10.0000 Nm. */
    const uint8_t rb[6] = {4, 0x76, 0xC8, 0x59, 0x93, 0x8E};
    hal_can_frame_t r = test_frame(0x104, 6, rb);
    servo_reply_t out;
    ck_assert_int_eq(servo_decode_reply_for(&d, &r, &out), 0);
    const double p_sh = -12.5 + 30408.0 * 25.0 / 65535.0, v_sh = -30.0 + 1433.0 * 60.0 / 4095.0;
    const double t_sh = -18.0 + ((0x3u << 8) | 0x8Eu) * 36.0 / 4095.0;
    ck_assert_double_eq_tol(out.p_rad, 0.3 - p_sh / 9.0, 1e-12);
    ck_assert_double_eq_tol(out.p_rad, 0.400010, 1e-6);
    ck_assert_double_eq_tol(out.v_rad_s, -v_sh / 9.0, 1e-12);
    ck_assert_double_eq_tol(out.v_rad_s, 1.000407, 1e-6);
    ck_assert_double_eq_tol(out.t_Nm, -9.0 * t_sh, 1e-9);
    ck_assert_double_eq_tol(out.t_Nm, 90.0, 0.05);
}
END_TEST

START_TEST(test_calib_round_trips)
{
    /* Joint -> shaft -> joint, for direction +-1, gears 6..50 and offsets, exactly (1e-12) for
     * the conversions and within half a shaft step over the gear through the wire. */
    const int8_t dirs[2] = {1, -1};
    const double gears[4] = {6.0, 9.0, 23.4, 50.0};
    const double offs[3] = {0.0, 0.3, -1.1};
    for (unsigned a = 0; a < 2u; a++) {
        for (unsigned b = 0; b < 4u; b++) {
            for (unsigned k = 0; k < 3u; k++) {
                const double g = gears[b];
                robot_drive_t d = calibrated(dirs[a], g, offs[k]);
                ck_assert_int_eq(servo_profile_check(&d), 0);
                /* inside the shaft's ranges: |p| <= 12.5 means |q - off| <= 12.5 / g */
                const servo_cmd_t jc = {offs[k] + 0.2 / g, 0.5 / g, 3.0 * g * g, 0.02 * g * g, 1.5 * g};
                servo_cmd_t dc, back;
                ck_assert_int_eq(servo_cmd_to_drive(&d, &jc, &dc), 0);
                ck_assert_double_eq_tol(dc.p_rad, (double)dirs[a] * 0.2, 1e-12);
                ck_assert_double_eq_tol(dc.v_rad_s, (double)dirs[a] * 0.5, 1e-12);
                ck_assert_double_eq_tol(dc.kp_Nm_per_rad, 3.0, 1e-12);
                ck_assert_double_eq_tol(dc.kd_Nms_per_rad, 0.02, 1e-12);
                ck_assert_double_eq_tol(dc.t_Nm, (double)dirs[a] * 1.5, 1e-12);
                ck_assert_int_eq(servo_cmd_to_joint(&d, &dc, &back), 0);
                ck_assert_double_eq_tol(back.p_rad, jc.p_rad, 1e-12);
                ck_assert_double_eq_tol(back.v_rad_s, jc.v_rad_s, 1e-12);
                ck_assert_double_eq_tol(back.kp_Nm_per_rad, jc.kp_Nm_per_rad, 1e-9);
                ck_assert_double_eq_tol(back.kd_Nms_per_rad, jc.kd_Nms_per_rad, 1e-12);
                ck_assert_double_eq_tol(back.t_Nm, jc.t_Nm, 1e-12);

                /* through the wire: the controller encodes, the drive decodes (shaft units) */
                hal_can_frame_t f;
                servo_drive_msg_t m;
                unsigned cl = 99u;
                ck_assert_int_eq(servo_encode_cmd(&d, &jc, &f, &cl), 0);
                ck_assert_uint_eq(cl, 0u);
                ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
                ck_assert_double_le(fabs(m.cmd.p_rad - dc.p_rad), servo_step(&d, SERVO_FIELD_P) / 2 + 1e-12);
                ck_assert_double_le(fabs(m.cmd.t_Nm - dc.t_Nm), servo_step(&d, SERVO_FIELD_T) / 2 + 1e-12);

                /* the drive replies at that shaft state; the controller reads the joint */
                servo_reply_t jr = {4, offs[k] - 0.7 / g, -1.0 / g, -2.0 * g}, dr, out;
                ck_assert_int_eq(servo_reply_to_drive(&d, &jr, &dr), 0);
                ck_assert_double_eq_tol(dr.p_rad, -(double)dirs[a] * 0.7, 1e-12);
                ck_assert_double_eq_tol(dr.t_Nm, -(double)dirs[a] * 2.0, 1e-12);
                ck_assert_int_eq(servo_encode_reply(&d, &dr, &f, &cl), 0);
                ck_assert_uint_eq(cl, 0u);
                ck_assert_int_eq(servo_decode_reply_for(&d, &f, &out), 0);
                ck_assert_double_le(fabs(out.p_rad - jr.p_rad), servo_step(&d, SERVO_FIELD_P) / 2 / g + 1e-12);
                ck_assert_double_le(fabs(out.v_rad_s - jr.v_rad_s), servo_step(&d, SERVO_FIELD_V) / 2 / g + 1e-12);
                ck_assert_double_le(fabs(out.t_Nm - jr.t_Nm), servo_step(&d, SERVO_FIELD_T) / 2 * g + 1e-9);
                servo_reply_t jback;
                ck_assert_int_eq(servo_reply_to_joint(&d, &dr, &jback), 0);
                ck_assert_double_eq_tol(jback.p_rad, jr.p_rad, 1e-12);
                ck_assert_double_eq_tol(jback.t_Nm, jr.t_Nm, 1e-12);
            }
        }
    }
}
END_TEST

START_TEST(test_calib_limits_both_sides)
{
    /* Direction -1, gear 10, zero at 0.5: the shaft's +-12.5 rad is the joint's 0.5 -+ 1.25. */
    robot_drive_t d = calibrated(-1, 10.0, 0.5);
    hal_can_frame_t f;
    servo_drive_msg_t m;
    unsigned cl;
    /* joint 1.75 is shaft -12.5 exactly: raw 0, not clamped; 1.76 is past it: raw 0, clamped */
    servo_cmd_t c = {1.75, 0.0, 0.0, 0.0, 0.0};
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &cl), 0);
    ck_assert_uint_eq(cl & SERVO_CLAMP_P, 0u);
    ck_assert_uint_eq(f.data[0], 0x00u);
    ck_assert_uint_eq(f.data[1], 0x00u);
    c.p_rad = 1.76;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &cl), 0);
    ck_assert_uint_eq(cl, SERVO_CLAMP_P);
    ck_assert_uint_eq(f.data[0], 0x00u);
    /* joint -0.75 is shaft +12.5: raw 0xFFFF; -0.8 clamps there */
    c.p_rad = -0.8;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &cl), 0);
    ck_assert_uint_eq(cl, SERVO_CLAMP_P);
    ck_assert_uint_eq(f.data[0], 0xFFu);
    ck_assert_uint_eq(f.data[1], 0xFFu);
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
    ck_assert_double_eq_tol(m.cmd.p_rad, 12.5, 1e-12);
    /* torque: the shaft's +-18 Nm is the joint's -+180; a joint 200 Nm clamps to shaft -18 */
    c.p_rad = 0.5;
    c.t_Nm = 200.0;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &cl), 0);
    ck_assert_uint_eq(cl, SERVO_CLAMP_T);
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
    ck_assert_double_eq_tol(m.cmd.t_Nm, -18.0, 1e-12);
    /* gains: kp_drive 500 is the joint's 50 000; the joint's 60 000 clamps */
    c.t_Nm = 0.0;
    c.kp_Nm_per_rad = 60000.0;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &cl), 0);
    ck_assert_uint_eq(cl, SERVO_CLAMP_KP);
    /* the reply at the shaft's ends reads as the joint's ends of the range */
    servo_reply_t out;
    const uint8_t lo[6] = {4, 0x00, 0x00, 0x00, 0x00, 0x00}, hi[6] = {4, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    hal_can_frame_t r = test_frame(0x104, 6, lo);
    ck_assert_int_eq(servo_decode_reply_for(&d, &r, &out), 0);
    ck_assert_double_eq_tol(out.p_rad, 1.75, 1e-12);
    ck_assert_double_eq_tol(out.v_rad_s, 3.0, 1e-12);
    ck_assert_double_eq_tol(out.t_Nm, 180.0, 1e-9);
    r = test_frame(0x104, 6, hi);
    ck_assert_int_eq(servo_decode_reply_for(&d, &r, &out), 0);
    ck_assert_double_eq_tol(out.p_rad, -0.75, 1e-12);
    ck_assert_double_eq_tol(out.t_Nm, -180.0, 1e-9);
}
END_TEST

START_TEST(test_calib_checks)
{
    /* A bad calibration is a bad profile; a joint whose limits its drive cannot carry is -ERANGE. */
    robot_drive_t d = calibrated(0, 9.0, 0.0);
    servo_cmd_t c = {0.0, 0.0, 0.0, 0.0, 0.0}, o = {9.0, 9.0, 9.0, 9.0, 9.0};
    hal_can_frame_t f;
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, NULL), -EINVAL);
    ck_assert_int_eq(servo_cmd_to_drive(&d, &c, &o), -EINVAL);
    ck_assert_double_eq(o.p_rad, 9.0); /* untouched */
    d = calibrated(2, 9.0, 0.0);
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    d = calibrated(1, 0.0, 0.0);
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    d = calibrated(1, -9.0, 0.0);
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    d = calibrated(1, NAN, 0.0);
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    d = calibrated(1, 9.0, INFINITY);
    ck_assert_int_eq(servo_profile_check(&d), -EINVAL);
    d = calibrated(1, 9.0, 0.0);
    c.t_Nm = NAN;
    ck_assert_int_eq(servo_cmd_to_drive(&d, &c, &o), -EINVAL);

    robot_joint_t j = robot_table()->joint[3]; /* knee 0..2.2, 20 rad/s, 200 Nm */
    j.drive = calibrated(-1, 6.0, 1.1);
    /* shaft -+6.6 rad, 120 rad/s (> 30), 33.3 Nm (> 18) */
    ck_assert_int_eq(servo_joint_check(&j), -ERANGE);
    j.qd_max_rad_s = 5.0;
    j.tau_max_Nm = 108.0;
    ck_assert_int_eq(servo_joint_check(&j), 0); /* 30 rad/s and 18 Nm on the shaft exactly */
    j.tau_max_Nm = 108.1;
    ck_assert_int_eq(servo_joint_check(&j), -ERANGE);
    j.tau_max_Nm = 100.0;
    j.drive.zero_offset_rad = -1.0; /* the knee's 2.2 is shaft -19.2 */
    ck_assert_int_eq(servo_joint_check(&j), -ERANGE);
    j.drive.direction = 0;
    ck_assert_int_eq(servo_joint_check(&j), -EINVAL);
    for (unsigned k = 0; k < STRIDE_NUM_JOINTS; k++) {
        ck_assert_int_eq(servo_joint_check(&robot_table()->joint[k]), 0);
    }
}
END_TEST

/* The robot table with the contract's bus layout and the test profile on every drive:
 * ids 1..12, buses 0,0,0 1,1,1 2,2,2 3,3,3, replies on 0x100 + id. */
static robot_t test_robot(void)
{
    robot_t r = *robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        r.joint[j].drive = profile((uint8_t)(j + 1u), (uint8_t)(j / 3u));
    }
    return r;
}

START_TEST(test_cmd_golden)
{
    /* p = 1.0:   13.5/25 * 65535 = 35388.9 -> 35389 = 0x8A3D
     * v = 2.0:   32/60 * 4095    = 2184    = 0x888
     * kp = 100:  100/500 * 4095  = 819     = 0x333
     * kd = 2.0:  2/5 * 4095      = 1638    = 0x666
     * t = -10:   8/36 * 4095     = 910     = 0x38E
     * bytes: 8A 3D | 88 | 8<<4|3 = 83 | 33 | 66 | 6<<4|3 = 63 | 8E */
    const uint8_t golden[8] = {0x8A, 0x3D, 0x88, 0x83, 0x33, 0x66, 0x63, 0x8E};
    robot_drive_t d = profile(4, 1);
    servo_cmd_t c = {1.0, 2.0, 100.0, 2.0, -10.0};
    hal_can_frame_t f;
    unsigned clamped = 99u;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 0u);
    ck_assert_uint_eq(f.id, 4u);
    ck_assert_uint_eq(f.flags, 0u);
    ck_assert_uint_eq(f.len, 8u);
    ck_assert_mem_eq(f.data, golden, 8);

    /* The drive reads the same frame back to the raw points. */
    servo_drive_msg_t m;
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
    ck_assert_int_eq(m.kind, SERVO_MSG_CMD);
    ck_assert_double_eq_tol(m.cmd.p_rad, -12.5 + 35389.0 * 25.0 / 65535.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.v_rad_s, 2.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.kp_Nm_per_rad, 100.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.kd_Nms_per_rad, 2.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.t_Nm, -10.0, 1e-12);
}
END_TEST

START_TEST(test_cmd_golden_ends)
{
    /* Range ends exactly: p = -12.5 -> 0x0000, v = 30 -> 0xFFF, kp = 0 -> 0x000,
     * kd = 5 -> 0xFFF, t = -18 -> 0x000: 00 00 FF F0 00 FF F0 00. Not clamped. */
    const uint8_t golden[8] = {0x00, 0x00, 0xFF, 0xF0, 0x00, 0xFF, 0xF0, 0x00};
    robot_drive_t d = profile(1, 0);
    servo_cmd_t c = {-12.5, 30.0, 0.0, 5.0, -18.0};
    hal_can_frame_t f;
    unsigned clamped = 99u;
    ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 0u);
    ck_assert_mem_eq(f.data, golden, 8);
}
END_TEST

START_TEST(test_cmd_saturates_both_ends)
{
    robot_drive_t d = profile(1, 0);
    hal_can_frame_t f;
    unsigned clamped = 0u;

    /* Everything below its range: all raw values 0. */
    servo_cmd_t lo = {-100.0, -1e6, -5.0, -0.1, -1e9};
    const uint8_t golden_lo[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    ck_assert_int_eq(servo_encode_cmd(&d, &lo, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, SERVO_CLAMP_P | SERVO_CLAMP_V | SERVO_CLAMP_KP | SERVO_CLAMP_KD | SERVO_CLAMP_T);
    ck_assert_mem_eq(f.data, golden_lo, 8);

    /* Only the torque above: t raw 0xFFF, the rest as in the first golden. */
    servo_cmd_t hi_t = {1.0, 2.0, 100.0, 2.0, 18.0001};
    const uint8_t golden_hi_t[8] = {0x8A, 0x3D, 0x88, 0x83, 0x33, 0x66, 0x6F, 0xFF};
    ck_assert_int_eq(servo_encode_cmd(&d, &hi_t, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, SERVO_CLAMP_T);
    ck_assert_mem_eq(f.data, golden_hi_t, 8);

    /* Everything above: that would be FF x 8, which reads as a special frame; the torque is
     * lowered to raw 0xFFB instead. */
    servo_cmd_t hi = {13.0, 31.0, 501.0, 6.0, 19.0};
    const uint8_t golden_hi[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB};
    ck_assert_int_eq(servo_encode_cmd(&d, &hi, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, SERVO_CLAMP_P | SERVO_CLAMP_V | SERVO_CLAMP_KP | SERVO_CLAMP_KD | SERVO_CLAMP_T);
    ck_assert_mem_eq(f.data, golden_hi, 8);
    servo_drive_msg_t m;
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
    ck_assert_int_eq(m.kind, SERVO_MSG_CMD);
    ck_assert_double_eq_tol(m.cmd.t_Nm, -18.0 + 4091.0 * 36.0 / 4095.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.p_rad, 12.5, 1e-12);
}
END_TEST

START_TEST(test_cmd_rejects_nan_and_bad_profile)
{
    robot_drive_t d = profile(1, 0);
    hal_can_frame_t f;
    memset(&f, 0xA5, sizeof f);
    hal_can_frame_t before = f;
    unsigned clamped = 77u;
    servo_cmd_t c = {0.0, 0.0, 0.0, 0.0, 0.0};
    const double bad[3] = {NAN, INFINITY, -INFINITY};
    for (unsigned i = 0; i < 3; i++) {
        for (unsigned field = 0; field < 5; field++) {
            servo_cmd_t x = c;
            double *slot = field == 0 ? &x.p_rad : field == 1 ? &x.v_rad_s : field == 2 ? &x.kp_Nm_per_rad
                         : field == 3 ? &x.kd_Nms_per_rad : &x.t_Nm;
            *slot = bad[i];
            ck_assert_int_eq(servo_encode_cmd(&d, &x, &f, &clamped), -EINVAL);
            ck_assert_mem_eq(&f, &before, sizeof f);
            ck_assert_uint_eq(clamped, 77u);
        }
    }
    robot_drive_t e = d;
    e.t_max_Nm = e.t_min_Nm; /* empty range */
    ck_assert_int_eq(servo_encode_cmd(&e, &c, &f, NULL), -EINVAL);
    e = d;
    e.kp_max = NAN;
    ck_assert_int_eq(servo_encode_cmd(&e, &c, &f, NULL), -EINVAL);
    e = d;
    e.cmd_id = 0x800u; /* beyond 11 bits */
    ck_assert_int_eq(servo_encode_cmd(&e, &c, &f, NULL), -EINVAL);
    ck_assert_mem_eq(&f, &before, sizeof f);
    ck_assert_int_eq(servo_encode_cmd(NULL, &c, &f, NULL), -EINVAL);
    ck_assert_double_eq(servo_step(&e, SERVO_FIELD_P), 0.0);
}
END_TEST

START_TEST(test_special_frames)
{
    robot_drive_t d = profile(9, 2);
    hal_can_frame_t f;
    const servo_msg_kind_t kinds[3] = {SERVO_MSG_ENTER, SERVO_MSG_EXIT, SERVO_MSG_ZERO};
    const uint8_t last[3] = {0xFC, 0xFD, 0xFE};
    for (unsigned i = 0; i < 3; i++) {
        const uint8_t golden[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last[i]};
        ck_assert_int_eq(servo_encode_special(&d, kinds[i], &f), 0);
        ck_assert_uint_eq(f.id, 9u);
        ck_assert_uint_eq(f.len, 8u);
        ck_assert_mem_eq(f.data, golden, 8);
        servo_drive_msg_t m;
        ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
        ck_assert_int_eq(m.kind, kinds[i]);
    }
    ck_assert_int_eq(servo_encode_special(&d, SERVO_MSG_CMD, &f), -EINVAL);
    /* FF x 8 is a command with every field at its maximum, not a special frame. */
    const uint8_t ff[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    hal_can_frame_t g = test_frame(9, 8, ff);
    servo_drive_msg_t m;
    ck_assert_int_eq(servo_drive_decode(&d, &g, &m), 0);
    ck_assert_int_eq(m.kind, SERVO_MSG_CMD);
    ck_assert_double_eq_tol(m.cmd.t_Nm, 18.0, 1e-12);
    ck_assert_double_eq_tol(m.cmd.kp_Nm_per_rad, 500.0, 1e-12);
}
END_TEST

START_TEST(test_drive_decode_rejects)
{
    robot_drive_t d = profile(9, 2);
    const uint8_t b[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    servo_drive_msg_t m;
    hal_can_frame_t f = test_frame(10, 8, b);
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), -ENOENT);
    f = test_frame(9, 7, b);
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), -EINVAL);
    f = test_frame(9, 8, b);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), -EPROTO);
    f.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), -EPROTO);
    f.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(servo_drive_decode(&d, &f, &m), -EIO);
}
END_TEST

START_TEST(test_reply_golden)
{
    /* Drive 5: p = -0.5:  12.0/25 * 65535 = 31456.8 -> 31457 = 0x7AE1
     *          v = -1.5:  28.5/60 * 4095  = 1945.125 -> 1945 = 0x799
     *          t = -4.0:  14/36 * 4095    = 1592.5  -> 1593 = 0x639
     * bytes: 05 | 7A E1 | 79 | 9<<4|6 = 96 | 39 */
    const uint8_t golden[6] = {0x05, 0x7A, 0xE1, 0x79, 0x96, 0x39};
    robot_t r = test_robot();
    const robot_drive_t *d = &r.joint[4].drive;
    servo_reply_t in = {0, -0.5, -1.5, -4.0};
    hal_can_frame_t f;
    unsigned clamped = 99u;
    ck_assert_int_eq(servo_encode_reply(d, &in, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 0u);
    ck_assert_uint_eq(f.id, 0x105u);
    ck_assert_uint_eq(f.len, 6u);
    ck_assert_mem_eq(f.data, golden, 6);

    hal_can_frame_t g = test_frame(0x105, 6, golden);
    servo_reply_t out;
    servo_rx_stats_t st;
    memset(&st, 0, sizeof st);
    ck_assert_int_eq(servo_decode_reply(&r, 1, &g, &out, &st), 4);
    ck_assert_uint_eq(out.motor_id, 5u);
    ck_assert_double_eq_tol(out.p_rad, -12.5 + 31457.0 * 25.0 / 65535.0, 1e-12);
    ck_assert_double_eq_tol(out.v_rad_s, -30.0 + 1945.0 * 60.0 / 4095.0, 1e-12);
    ck_assert_double_eq_tol(out.t_Nm, -18.0 + 1593.0 * 36.0 / 4095.0, 1e-12);
    ck_assert_uint_eq(st.ok, 1u);

    /* Saturation on the drive side: p beyond both ends. */
    servo_reply_t sat = {0, 20.0, -31.0, 18.0};
    const uint8_t golden_sat[6] = {0x05, 0xFF, 0xFF, 0x00, 0x0F, 0xFF};
    ck_assert_int_eq(servo_encode_reply(d, &sat, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, SERVO_CLAMP_P | SERVO_CLAMP_V);
    ck_assert_mem_eq(f.data, golden_sat, 6);
    servo_reply_t nan_in = {0, 0.0, NAN, 0.0};
    ck_assert_int_eq(servo_encode_reply(d, &nan_in, &f, NULL), -EINVAL);
    ck_assert_mem_eq(f.data, golden_sat, 6);
}
END_TEST

START_TEST(test_round_trip_half_step)
{
    robot_drive_t d = profile(3, 0);
    const double sp = servo_step(&d, SERVO_FIELD_P), sv = servo_step(&d, SERVO_FIELD_V);
    const double skp = servo_step(&d, SERVO_FIELD_KP), skd = servo_step(&d, SERVO_FIELD_KD);
    const double st = servo_step(&d, SERVO_FIELD_T);
    /* Steps by hand: 25/65535, 60/4095, 500/4095, 5/4095, 36/4095. */
    ck_assert_double_eq_tol(sp, 25.0 / 65535.0, 1e-15);
    ck_assert_double_eq_tol(sv, 60.0 / 4095.0, 1e-15);
    ck_assert_double_eq_tol(skp, 500.0 / 4095.0, 1e-15);
    ck_assert_double_eq_tol(skd, 5.0 / 4095.0, 1e-15);
    ck_assert_double_eq_tol(st, 36.0 / 4095.0, 1e-15);
    for (int i = 0; i <= 1000; i++) {
        const double a = (double)i / 1000.0; /* 0..1 across the range */
        const double b = fmod(a * 7.31, 1.0);
        servo_cmd_t c = {-12.5 + 25.0 * a, -30.0 + 60.0 * b, 500.0 * (1.0 - a), 5.0 * b, -18.0 + 36.0 * (1.0 - b)};
        hal_can_frame_t f;
        unsigned clamped;
        ck_assert_int_eq(servo_encode_cmd(&d, &c, &f, &clamped), 0);
        servo_drive_msg_t m;
        ck_assert_int_eq(servo_drive_decode(&d, &f, &m), 0);
        if (m.kind != SERVO_MSG_CMD) {
            ck_abort_msg("command %d decoded as a special frame", i);
        }
        const double eps = 1e-12;
        if (clamped == 0u) {
            ck_assert_double_le(fabs(m.cmd.p_rad - c.p_rad), sp / 2 + eps);
            ck_assert_double_le(fabs(m.cmd.t_Nm - c.t_Nm), st / 2 + eps);
        }
        ck_assert_double_le(fabs(m.cmd.v_rad_s - c.v_rad_s), sv / 2 + eps);
        ck_assert_double_le(fabs(m.cmd.kp_Nm_per_rad - c.kp_Nm_per_rad), skp / 2 + eps);
        ck_assert_double_le(fabs(m.cmd.kd_Nms_per_rad - c.kd_Nms_per_rad), skd / 2 + eps);

        servo_reply_t r = {3, c.p_rad, c.v_rad_s, c.t_Nm}, back;
        ck_assert_int_eq(servo_encode_reply(&d, &r, &f, &clamped), 0);
        ck_assert_uint_eq(clamped, 0u);
        ck_assert_int_eq(servo_decode_reply_for(&d, &f, &back), 0);
        ck_assert_double_le(fabs(back.p_rad - r.p_rad), sp / 2 + eps);
        ck_assert_double_le(fabs(back.v_rad_s - r.v_rad_s), sv / 2 + eps);
        ck_assert_double_le(fabs(back.t_Nm - r.t_Nm), st / 2 + eps);
    }
}
END_TEST

START_TEST(test_malformed_replies_counted)
{
    robot_t r = test_robot();
    const uint8_t good[6] = {0x05, 0x7A, 0xE1, 0x79, 0x96, 0x39};
    servo_rx_stats_t st;
    memset(&st, 0, sizeof st);
    servo_reply_t out;
    memset(&out, 0x5A, sizeof out);
    const servo_reply_t untouched = out;
    hal_can_frame_t f;

    f = test_frame(0x105, 5, good); /* truncated */
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EINVAL);
    const uint8_t long8[8] = {0x05, 0x7A, 0xE1, 0x79, 0x96, 0x39, 0x00, 0x00};
    f = test_frame(0x105, 8, long8); /* too long */
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EINVAL);
    f = test_frame(0x1FF, 6, good); /* no drive replies on 0x1FF */
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -ENOENT);
    f = test_frame(0x005, 6, good); /* a command id, not a reply id */
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -ENOENT);
    f = test_frame(0x105, 6, good); /* drive 5 lives on bus 1 */
    ck_assert_int_eq(servo_decode_reply(&r, 0, &f, &out, &st), -EXDEV);
    ck_assert_int_eq(servo_decode_reply(&r, 7, &f, &out, &st), -EXDEV);
    const uint8_t wrong_byte0[6] = {0x06, 0x7A, 0xE1, 0x79, 0x96, 0x39};
    f = test_frame(0x105, 6, wrong_byte0);
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EBADMSG);
    f = test_frame(0x105, 6, good);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EPROTO);
    f.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EPROTO);
    f.flags = HAL_CAN_FLAG_ERR;
    f.id = HAL_CAN_ERR_BUSOFF;
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EIO);
    f = test_frame(0x105, 6, good);
    f.id = 0x905u; /* beyond 11 bits without the EXT flag */
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, &st), -EPROTO);

    ck_assert_mem_eq(&out, &untouched, sizeof out);
    ck_assert_uint_eq(st.ok, 0u);
    ck_assert_uint_eq(st.bad_len, 2u);
    ck_assert_uint_eq(st.unknown_id, 2u);
    ck_assert_uint_eq(st.wrong_bus, 2u);
    ck_assert_uint_eq(st.id_mismatch, 1u);
    ck_assert_uint_eq(st.not_data, 3u);
    ck_assert_uint_eq(st.err_frame, 1u);

    /* A NULL counter struct is allowed. */
    f = test_frame(0x105, 6, good);
    ck_assert_int_eq(servo_decode_reply(&r, 1, &f, &out, NULL), 4);
}
END_TEST

START_TEST(test_shared_reply_id_profile)
{
    /* The original firmware's profile: every drive answers on id 0, byte 0 tells them apart. */
    robot_t r = test_robot();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        r.joint[j].drive.reply_id = 0u;
    }
    servo_rx_stats_t st;
    memset(&st, 0, sizeof st);
    servo_reply_t out;
    const uint8_t b11[6] = {11, 0x80, 0x00, 0x80, 0x08, 0x00};
    hal_can_frame_t f = test_frame(0, 6, b11);
    ck_assert_int_eq(servo_decode_reply(&r, 3, &f, &out, &st), 10);
    ck_assert_uint_eq(out.motor_id, 11u);
    ck_assert_int_eq(servo_decode_reply(&r, 2, &f, &out, &st), -EXDEV);
    const uint8_t b13[6] = {13, 0x80, 0x00, 0x80, 0x08, 0x00};
    f = test_frame(0, 6, b13);
    ck_assert_int_eq(servo_decode_reply(&r, 3, &f, &out, &st), -EBADMSG);
    ck_assert_uint_eq(st.ok, 1u);
    ck_assert_uint_eq(st.wrong_bus, 1u);
    ck_assert_uint_eq(st.id_mismatch, 1u);
}
END_TEST

START_TEST(test_robot_table_profiles)
{
    /* Every drive of the real table: a usable profile, and its reply comes back as its joint
     * on its own bus only. */
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &r->joint[j].drive;
        ck_assert_int_eq(servo_profile_check(d), 0);
        servo_reply_t in = {0, 0.1, -0.2, 1.0}, out;
        hal_can_frame_t f;
        ck_assert_int_eq(servo_encode_reply(d, &in, &f, NULL), 0);
        ck_assert_int_eq(servo_decode_reply(r, d->bus, &f, &out, NULL), (int)j);
        ck_assert_int_eq(servo_decode_reply(r, (d->bus + 1u) % STRIDE_MAX_BUSES, &f, &out, NULL), -EXDEV);
        ck_assert_double_le(fabs(out.p_rad - 0.1), servo_step(d, SERVO_FIELD_P) / 2 + 1e-12);
    }
}
END_TEST

START_TEST(test_checked_entry_points_same)
{
    /* The entry points for a caller that checked the profile (ctrl.c): the hand-packed golden
     * frame, then the same frame, flags and errors as the checking ones for commands inside,
     * at and beyond the ranges, the special-frame case and non-finite fields. */
    const uint8_t golden[8] = {0x8A, 0x3D, 0x88, 0x83, 0x33, 0x66, 0x63, 0x8E};
    robot_drive_t d = profile(4, 1);
    ck_assert_int_eq(servo_profile_check(&d), 0);
    servo_cmd_t g = {1.0, 2.0, 100.0, 2.0, -10.0};
    hal_can_frame_t f, fc;
    unsigned cl = 99u, clc;
    ck_assert_int_eq(servo_encode_cmd_checked(&d, &g, &f, &cl), 0);
    ck_assert_uint_eq(cl, 0u);
    ck_assert_uint_eq(f.id, 4u);
    ck_assert_uint_eq(f.len, 8u);
    ck_assert_mem_eq(f.data, golden, 8);

    const servo_cmd_t cases[] = {
        {1.0, 2.0, 100.0, 2.0, -10.0},      {-12.5, 30.0, 0.0, 5.0, -18.0},
        {-100.0, -1e6, -5.0, -0.1, -1e9},   {1.0, 2.0, 100.0, 2.0, 18.0001},
        {13.0, 31.0, 501.0, 6.0, 19.0},     {0.3, -0.7, 55.5, 1.25, 3.3},
        {NAN, 0.0, 0.0, 0.0, 0.0},          {0.0, 0.0, 0.0, 0.0, INFINITY},
        {0.0, 0.0, -INFINITY, 0.0, 0.0},
    };
    for (unsigned i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        memset(&f, 0xA5, sizeof f);
        memset(&fc, 0xA5, sizeof fc);
        cl = 99u;
        clc = 99u;
        const int e = servo_encode_cmd(&d, &cases[i], &f, &cl);
        ck_assert_int_eq(servo_encode_cmd_checked(&d, &cases[i], &fc, &clc), e);
        ck_assert_mem_eq(&fc, &f, sizeof f);
        ck_assert_uint_eq(clc, cl);
    }
    ck_assert_int_eq(servo_encode_cmd_checked(&d, &cases[5], &fc, NULL), 0);
    ck_assert_int_eq(servo_encode_cmd_checked(NULL, &cases[5], &fc, NULL), -EINVAL);
    ck_assert_int_eq(servo_encode_cmd_checked(&d, NULL, &fc, NULL), -EINVAL);
    ck_assert_int_eq(servo_encode_cmd_checked(&d, &cases[5], NULL, NULL), -EINVAL);

    /* Replies: the good one and every malformed kind, with counters, against both. */
    robot_t r = test_robot();
    const uint8_t good[6] = {0x05, 0x7A, 0xE1, 0x79, 0x96, 0x39};
    const uint8_t long8[8] = {0x05, 0x7A, 0xE1, 0x79, 0x96, 0x39, 0x00, 0x00};
    const uint8_t wrong_byte0[6] = {0x06, 0x7A, 0xE1, 0x79, 0x96, 0x39};
    hal_can_frame_t fr[12];
    unsigned bus[12];
    unsigned n = 0;
    fr[n] = test_frame(0x105, 6, good); bus[n++] = 1;
    fr[n] = test_frame(0x105, 5, good); bus[n++] = 1;
    fr[n] = test_frame(0x105, 8, long8); bus[n++] = 1;
    fr[n] = test_frame(0x1FF, 6, good); bus[n++] = 1;
    fr[n] = test_frame(0x005, 6, good); bus[n++] = 1;
    fr[n] = test_frame(0x105, 6, good); bus[n++] = 0;
    fr[n] = test_frame(0x105, 6, good); bus[n++] = 7;
    fr[n] = test_frame(0x105, 6, wrong_byte0); bus[n++] = 1;
    fr[n] = test_frame(0x105, 6, good); fr[n].flags = HAL_CAN_FLAG_RTR; bus[n++] = 1;
    fr[n] = test_frame(0x105, 6, good); fr[n].flags = HAL_CAN_FLAG_EXT; bus[n++] = 1;
    fr[n] = test_frame(0x105, 6, good); fr[n].flags = HAL_CAN_FLAG_ERR; bus[n++] = 1;
    fr[n] = test_frame(0x105, 6, good); fr[n].id = 0x905u; bus[n++] = 1;
    servo_rx_stats_t st, stc;
    memset(&st, 0, sizeof st);
    memset(&stc, 0, sizeof stc);
    for (unsigned i = 0; i < n; i++) {
        servo_reply_t out, outc;
        memset(&out, 0x5A, sizeof out);
        memset(&outc, 0x5A, sizeof outc);
        const int e = servo_decode_reply(&r, bus[i], &fr[i], &out, &st);
        ck_assert_int_eq(servo_decode_reply_checked(&r, bus[i], &fr[i], &outc, &stc), e);
        ck_assert_mem_eq(&outc, &out, sizeof out);
        if (i == 0) {
            /* the golden reply of drive 5: joint 4 */
            ck_assert_int_eq(e, 4);
        }
    }
    ck_assert_mem_eq(&stc, &st, sizeof st);
    ck_assert_uint_eq(stc.ok, 1u);
    ck_assert_uint_eq(stc.bad_len, 2u);
    ck_assert_uint_eq(stc.unknown_id, 2u);
    ck_assert_uint_eq(stc.wrong_bus, 2u);
    ck_assert_uint_eq(stc.id_mismatch, 1u);
    ck_assert_uint_eq(stc.not_data, 3u);
    ck_assert_uint_eq(stc.err_frame, 1u);
    servo_reply_t o;
    ck_assert_int_eq(servo_decode_reply_checked(NULL, 1, &fr[0], &o, NULL), -EINVAL);
    ck_assert_int_eq(servo_decode_reply_checked(&r, 1, NULL, &o, NULL), -EINVAL);
    ck_assert_int_eq(servo_decode_reply_checked(&r, 1, &fr[0], NULL, NULL), -EINVAL);
}
END_TEST

static Suite *servo_suite(void)
{
    Suite *s = suite_create("servo");
    TCase *tc = tcase_create("codec");
    tcase_add_test(tc, test_cmd_golden);
    tcase_add_test(tc, test_cmd_golden_ends);
    tcase_add_test(tc, test_cmd_saturates_both_ends);
    tcase_add_test(tc, test_cmd_rejects_nan_and_bad_profile);
    tcase_add_test(tc, test_special_frames);
    tcase_add_test(tc, test_drive_decode_rejects);
    tcase_add_test(tc, test_reply_golden);
    tcase_add_test(tc, test_round_trip_half_step);
    tcase_add_test(tc, test_malformed_replies_counted);
    tcase_add_test(tc, test_shared_reply_id_profile);
    tcase_add_test(tc, test_robot_table_profiles);
    tcase_add_test(tc, test_checked_entry_points_same);
    tcase_add_test(tc, test_calib_golden);
    tcase_add_test(tc, test_calib_round_trips);
    tcase_add_test(tc, test_calib_limits_both_sides);
    tcase_add_test(tc, test_calib_checks);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(servo_suite)
