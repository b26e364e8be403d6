/* The simulated drive: hand-packed MIT-mode frames in, torques and reply bytes out. Expected
 * values are worked out by hand from the linear field maps (raw 0 = min, raw 2^bits-1 = max)
 * and the knee drive's profile in the robot table (p +-12.5 rad, v +-30 rad/s, kp 0..4000,
 * kd 0..50, t +-250 Nm; motor id 4, commands on id 4, replies on 0x104). */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "sim_drive.h"

#define KNEE 3u

static hal_can_frame_t frame8(uint32_t id, const uint8_t b[8])
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.len = 8;
    memcpy(f.data, b, 8);
    return f;
}

static const uint8_t ENTER[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC};
static const uint8_t EXIT[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
static const uint8_t ZERO[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE};
/* p raw 0x9C40 = 40000, v raw 0x800, kp raw 0xFFF (4000), kd raw 0x000, t raw 0x800 */
static const uint8_t CMD_KP[8] = {0x9C, 0x40, 0x80, 0x0F, 0xFF, 0x00, 0x08, 0x00};
/* p raw 0x8000, v raw 0x800, kp 0, kd raw 0xFFF (50), t raw 0xC00 = 3072 */
static const uint8_t CMD_KD[8] = {0x80, 0x00, 0x80, 0x00, 0x00, 0xFF, 0xFC, 0x00};

static double lin(double mn, double mx, double raw, double bits)
{
    return mn + (mx - mn) * raw / (pow(2.0, bits) - 1.0);
}

static void setup(sim_drive_t *d)
{
    ck_assert_int_eq(sim_drive_init(d, robot_table(), KNEE, 50), 0);
}

START_TEST(test_off_answers_without_torque)
{
    sim_drive_t d;
    hal_can_frame_t f = frame8(4, CMD_KP), r;
    setup(&d);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), 0);
    ck_assert_uint_eq(d.st.rx_off, 1);
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    ck_assert_int_eq(sim_drive_reply(&d, 0.0, 0.0, &r), 1);
    ck_assert_uint_eq(r.id, 0x104);
    ck_assert_uint_eq(r.len, 6);
    ck_assert_uint_eq(r.data[0], 4);
    /* one reply per tick with frames: none due now */
    ck_assert_int_eq(sim_drive_reply(&d, 0.0, 0.0, &r), 0);
}
END_TEST

START_TEST(test_pd_law_and_limit)
{
    sim_drive_t d;
    hal_can_frame_t f = frame8(4, ENTER);
    setup(&d);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), 0);
    ck_assert_int_eq(d.motor_mode, 1);
    /* entered, no command yet: no torque */
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    f = frame8(4, CMD_KP);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), 0);
    double p = lin(-12.5, 12.5, 40000, 16), t = lin(-250, 250, 2048, 12), v = lin(-30, 30, 2048, 12);
    (void)v;
    /* the profile these hand values assume: kp 0..4000 Nm/rad, torque +-250 Nm */
    const robot_drive_t *dr = &robot_table()->joint[KNEE].drive;
    ck_assert_double_eq(dr->kp_min, 0.0);
    ck_assert_double_eq(dr->kp_max, 4000.0);
    ck_assert_double_eq(dr->t_max_Nm, 250.0);
    /* kd = 0: tau = 4000 (p - q) + t, 40 Nm + t, inside the limit */
    ck_assert_double_eq_tol(sim_drive_torque(&d, p - 0.01, 5.0), 4000.0 * 0.01 + t, 1e-9);
    /* far from p: the drive's own limit, 250 Nm */
    ck_assert_double_eq_tol(sim_drive_torque(&d, p - 1.0, 0.0), 250.0, 1e-12);
    ck_assert_double_eq_tol(sim_drive_torque(&d, p + 1.0, 0.0), -250.0, 1e-12);
    ck_assert_uint_eq(d.st.tau_saturated, 2);
    /* a damping-like command: tau = 50 (v - qd) + t */
    f = frame8(4, CMD_KD);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), 0);
    double v2 = lin(-30, 30, 2048, 12), t2 = lin(-250, 250, 3072, 12);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.7, 0.5), 50.0 * (v2 - 0.5) + t2, 1e-9);
    /* exit: limp */
    f = frame8(4, EXIT);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), 0);
    ck_assert_double_eq(sim_drive_torque(&d, 0.7, 0.5), 0.0);
}
END_TEST

START_TEST(test_watchdog)
{
    sim_drive_t d;
    hal_can_frame_t f = frame8(4, ENTER);
    setup(&d);
    sim_drive_rx(&d, &f, 0.0);
    f = frame8(4, CMD_KP);
    sim_drive_rx(&d, &f, 0.0);
    for (int i = 0; i < 49; ++i) sim_drive_end_tick(&d);
    ck_assert_double_ne(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    sim_drive_end_tick(&d); /* 50 ticks without a command */
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    for (int i = 0; i < 10; ++i) sim_drive_end_tick(&d);
    ck_assert_uint_eq(d.st.watchdog_trips, 1);
    /* a fresh command re-arms it */
    sim_drive_rx(&d, &f, 0.0);
    ck_assert_double_ne(sim_drive_torque(&d, 0.0, 0.0), 0.0);
}
END_TEST

START_TEST(test_zero_and_reply_bytes)
{
    sim_drive_t d;
    hal_can_frame_t f = frame8(4, ZERO), r;
    setup(&d);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.3), 0);
    /* the true angle 0.3 + p(40000) reads as p(40000) = 0x9C40 on the wire */
    double p = lin(-12.5, 12.5, 40000, 16);
    /* v raw 3000 -> byte 3 = 0xBB, byte 4 high nibble 8; torque 0 -> raw 2047.5: 0 Nm sits
     * between raw 2047 and 2048, so encode a torque exactly on raw 1024 instead */
    double v = lin(-30, 30, 3000, 12);
    d.tau_Nm = 0.0;
    ck_assert_int_eq(sim_drive_reply(&d, 0.3 + p, v, &r), 1);
    ck_assert_uint_eq(r.id, 0x104);
    ck_assert_uint_eq(r.len, 6);
    ck_assert_uint_eq(r.data[0], 0x04);
    ck_assert_uint_eq(r.data[1], 0x9C);
    ck_assert_uint_eq(r.data[2], 0x40);
    ck_assert_uint_eq(r.data[3], 0xBB);
    ck_assert_uint_eq(r.data[4] >> 4, 0x8);
    /* and the PD works in the zeroed frame: command p(40000), true angle 0.3 + p -> no error */
    f = frame8(4, ENTER);
    sim_drive_rx(&d, &f, 0.0);
    f = frame8(4, CMD_KP);
    sim_drive_rx(&d, &f, 0.0);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.3 + p, 0.0), lin(-250, 250, 2048, 12), 1e-9);
}
END_TEST

START_TEST(test_evil_frames_change_nothing)
{
    sim_drive_t d;
    hal_can_frame_t f = frame8(4, ENTER);
    setup(&d);
    sim_drive_rx(&d, &f, 0.0);
    f = frame8(4, CMD_KP);
    sim_drive_rx(&d, &f, 0.0);
    double tau0 = sim_drive_torque(&d, 0.1, 0.0);
    hal_can_frame_t r;
    sim_drive_reply(&d, 0.0, 0.0, &r);
    /* truncated */
    f = frame8(4, EXIT);
    f.len = 7;
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), -EINVAL);
    /* another drive's id, an extended id, an RTR, an error frame */
    f = frame8(5, EXIT);
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), -ENOENT);
    f = frame8(4, EXIT);
    f.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), -ENOENT);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_lt(sim_drive_rx(&d, &f, 0.0), 0);
    f.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(sim_drive_rx(&d, &f, 0.0), -ENOENT);
    ck_assert_int_eq(d.motor_mode, 1);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.1, 0.0), tau0, 1e-12);
    ck_assert_uint_eq(d.st.rx_bad, 2);
    ck_assert_int_eq(sim_drive_reply(&d, 0.0, 0.0, &r), 0);
    /* a non-finite state is not encoded */
    f = frame8(4, CMD_KP);
    sim_drive_rx(&d, &f, 0.0);
    ck_assert_int_eq(sim_drive_reply(&d, NAN, 0.0, &r), -EINVAL);
    ck_assert_int_eq(sim_drive_init(&d, robot_table(), 12, 50), -EINVAL);
    ck_assert_int_eq(sim_drive_init(&d, robot_table(), 0, 0), -EINVAL);
}
END_TEST

static Suite *sim_drive_suite(void)
{
    Suite *s = suite_create("sim_drive");
    TCase *tc = tcase_create("drive");
    tcase_add_test(tc, test_off_answers_without_torque);
    tcase_add_test(tc, test_pd_law_and_limit);
    tcase_add_test(tc, test_watchdog);
    tcase_add_test(tc, test_zero_and_reply_bytes);
    tcase_add_test(tc, test_evil_frames_change_nothing);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_drive_suite)
