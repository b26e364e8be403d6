/* Check suite: probing the drives (firmware/core/probe.h).
 *
 * Replies are packed by hand from firmware/DESIGN.md section 4.2 for the paper's profile
 * (p +-12.5 rad in 16 bits, v +-30 rad/s and t +-1.25 x the joint limit in 12): raw values
 * worked out below, independently of the codec. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "can_test_frames.h"
#include "check_main.h"
#include "probe.h"

/* A reply of motor `id` with position raw p (v and t raw 0x800: about zero). */
static hal_can_frame_t reply(uint32_t arb, uint8_t id, uint16_t p)
{
    const uint8_t b[6] = {id, (uint8_t)(p >> 8), (uint8_t)(p & 0xFFu), 0x80, 0x08, 0x00};
    return test_frame(arb, 6, b);
}

/* p raw for 1.0 rad: 13.5 / 25 * 65535 = 35388.9 -> 35389 = 0x8A3D;
 * for -0.5 rad: 12 / 25 * 65535 = 31456.8 -> 31457 = 0x7AE1;
 * for 0.0 rad: 32767.5 -> 32768 = 0x8000 (0.00019 rad) */
#define P_1 0x8A3Du
#define P_M05 0x7AE1u
#define P_0 0x8000u

static probe_t P;

/* Every drive answers once at 0 rad but the knee (joint 3) and the right knee (joint 9) at 1.0
 * (0 is the knee's lower limit, and 0.00019 is inside it). */
static void all_answer(void)
{
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &r->joint[j].drive;
        hal_can_frame_t f = reply(0x100u + j + 1u, (uint8_t)(j + 1u), (j % 6u) == 3u ? P_1 : P_0);
        ck_assert_int_eq(probe_rx(&P, d->bus, &f), (int)j);
    }
}

START_TEST(test_queries_are_exit_motor_mode)
{
    hal_can_frame_t f[STRIDE_NUM_JOINTS];
    uint8_t bus[STRIDE_NUM_JOINTS];
    const uint8_t fd[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD};
    ck_assert_int_eq(probe_init(&P, robot_table()), 0);
    ck_assert_int_eq(probe_queries(&P, f, bus), (int)STRIDE_NUM_JOINTS);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        ck_assert_uint_eq(f[j].id, j + 1u);
        ck_assert_uint_eq(f[j].len, 8u);
        ck_assert_mem_eq(f[j].data, fd, 8);
        ck_assert_uint_eq(bus[j], j / 3u); /* DESIGN 4.1 */
    }
}
END_TEST

START_TEST(test_all_fine)
{
    ck_assert_int_eq(probe_init(&P, robot_table()), 0);
    all_answer();
    const uint8_t imu[8] = {0x7F, 0xFF, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t q = test_frame(0x0A1, 8, imu);
    ck_assert_int_eq(probe_rx(&P, 1, &q), -ENOENT);
    ck_assert_uint_eq(probe_finish(&P), 0u);
    ck_assert_uint_eq(P.foreign, 1u);
    ck_assert_double_eq_tol(P.joint[3].q_rad, -12.5 + 35389.0 * 25.0 / 65535.0, 1e-12);
    ck_assert_double_eq_tol(P.joint[0].q_rad, -12.5 + 32768.0 * 25.0 / 65535.0, 1e-12);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        ck_assert_uint_eq(P.joint[j].flags, 0u);
        ck_assert_uint_eq(P.joint[j].replies, 1u);
    }
}
END_TEST

START_TEST(test_each_fault)
{
    const robot_t *r = robot_table();
    ck_assert_int_eq(probe_init(&P, r), 0);
    /* joint 0 silent, joint 1 twice (two drives set to id 2), joint 3 (knee 0..2.2) at -0.5,
     * joint 4 on 0x123 instead of 0x105, joint 6 on bus 3 instead of 2 */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const uint8_t id = (uint8_t)(j + 1u);
        hal_can_frame_t f;
        switch (j) {
        case 0: continue;
        case 3: f = reply(0x104, id, P_M05); break;
        case 4: f = reply(0x123, id, P_0); break;
        default: f = reply(0x100u + id, id, (j % 6u) == 3u ? P_1 : P_0); break;
        }
        ck_assert_int_eq(probe_rx(&P, j == 6u ? 3u : r->joint[j].drive.bus, &f), (int)j);
        if (j == 1u) ck_assert_int_eq(probe_rx(&P, 0, &f), 1);
    }
    ck_assert_uint_eq(probe_finish(&P), 5u);
    ck_assert_uint_eq(P.joint[0].flags, PROBE_SILENT);
    ck_assert_uint_eq(P.joint[1].flags, PROBE_DUPLICATE);
    ck_assert_uint_eq(P.joint[1].replies, 2u);
    ck_assert_uint_eq(P.joint[3].flags, PROBE_OUT_OF_LIMITS);
    ck_assert_double_eq_tol(P.joint[3].q_rad, -12.5 + 31457.0 * 25.0 / 65535.0, 1e-12);
    ck_assert_uint_eq(P.joint[4].flags, PROBE_WRONG_ID | PROBE_SILENT);
    ck_assert_uint_eq(P.joint[4].wrong_id_seen, 0x123u);
    ck_assert_uint_eq(P.joint[6].flags, PROBE_WRONG_BUS | PROBE_SILENT);
    ck_assert_uint_eq(P.joint[6].wrong_bus_seen, 3u);
    ck_assert_uint_eq(P.joint[2].flags, 0u);
    ck_assert_str_eq(probe_flag_name(PROBE_DUPLICATE), "duplicate id");
    ck_assert_str_eq(probe_flag_name(0x80u), "?");
}
END_TEST

START_TEST(test_limits_at_the_edge_and_calibration)
{
    /* The knee's drive reversed, gear 2, zero at 1.0: a shaft at +2.0 rad is the joint at 0.0
     * (its lower limit: inside), at +2.2 the joint at -0.1 (out). */
    static robot_t r;
    r = *robot_table();
    r.joint[3].drive.direction = -1;
    r.joint[3].drive.gear_ratio = 2.0;
    r.joint[3].drive.zero_offset_rad = 1.0;
    ck_assert_int_eq(probe_init(&P, &r), 0);
    /* shaft 2.0: 14.5 / 25 * 65535 = 38010.3 -> 38010 = 0x947A (1.99989 rad: the joint at 0.00006) */
    hal_can_frame_t f = reply(0x104, 4, 0x947Au);
    ck_assert_int_eq(probe_rx(&P, 1, &f), 3);
    (void)probe_finish(&P);
    ck_assert_uint_eq(P.joint[3].flags, 0u);
    ck_assert_double_eq_tol(P.joint[3].q_rad, 1.0 - (-12.5 + 38010.0 * 25.0 / 65535.0) / 2.0, 1e-12);
    ck_assert_int_eq(probe_init(&P, &r), 0);
    /* shaft 2.2: 14.7 / 25 * 65535 = 38534.6 -> 38535 = 0x9687 */
    f = reply(0x104, 4, 0x9687u);
    ck_assert_int_eq(probe_rx(&P, 1, &f), 3);
    (void)probe_finish(&P);
    ck_assert_uint_eq(P.joint[3].flags & PROBE_OUT_OF_LIMITS, PROBE_OUT_OF_LIMITS);
    ck_assert_double_lt(P.joint[3].q_rad, -0.099);
}
END_TEST

START_TEST(test_evil_frames_and_busy)
{
    const robot_t *r = robot_table();
    ck_assert_int_eq(probe_init(&P, r), 0);
    const uint8_t b[8] = {4, 0x80, 0, 0x80, 0x08, 0, 0, 0};
    hal_can_frame_t f = test_frame(0x104, 5, b); /* short */
    ck_assert_int_eq(probe_rx(&P, 1, &f), -ENOENT);
    f = test_frame(0x104, 8, b); /* long */
    ck_assert_int_eq(probe_rx(&P, 1, &f), -ENOENT);
    f = test_frame(0x104, 6, b);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(probe_rx(&P, 1, &f), -ENOENT);
    f.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(probe_rx(&P, 1, &f), -ENOENT);
    f = test_frame(0x555, 6, (const uint8_t[6]){99, 0, 0, 0, 0, 0}); /* no such motor */
    ck_assert_int_eq(probe_rx(&P, 1, &f), -ENOENT);
    ck_assert_int_eq(probe_rx(NULL, 1, &f), -EINVAL);
    ck_assert_int_eq(probe_rx(&P, 1, NULL), -EINVAL);
    ck_assert_uint_eq(P.err_frames, 1u);
    ck_assert_uint_eq(P.foreign, 4u);
    ck_assert_uint_eq(probe_finish(&P), STRIDE_NUM_JOINTS); /* nobody answered */

    /* traffic before the round: a command to a drive or a reply from one is another
     * controller's; the IMU and SYNC are not */
    const uint8_t cmd[8] = {0x80, 0, 0x80, 0x00, 0, 0, 0x08, 0};
    f = test_frame(0x007, 8, cmd);
    ck_assert_int_eq(probe_busy_frame(r, &f), 1);
    f = reply(0x10C, 12, P_0);
    ck_assert_int_eq(probe_busy_frame(r, &f), 1);
    f = test_frame(0x0A1, 8, cmd);
    ck_assert_int_eq(probe_busy_frame(r, &f), 0);
    f = test_frame(0x080, 1, cmd);
    ck_assert_int_eq(probe_busy_frame(r, &f), 0);
    f.flags = HAL_CAN_FLAG_ERR;
    f.id = 0x007;
    ck_assert_int_eq(probe_busy_frame(r, &f), 0);

    static robot_t bad;
    bad = *r;
    bad.joint[5].drive.gear_ratio = 0.0;
    ck_assert_int_eq(probe_init(&P, &bad), -EINVAL);
    ck_assert_int_eq(probe_init(NULL, r), -EINVAL);
}
END_TEST

static Suite *probe_suite(void)
{
    Suite *s = suite_create("probe");
    TCase *tc = tcase_create("probe");
    tcase_add_test(tc, test_queries_are_exit_motor_mode);
    tcase_add_test(tc, test_all_fine);
    tcase_add_test(tc, test_each_fault);
    tcase_add_test(tc, test_limits_at_the_edge_and_calibration);
    tcase_add_test(tc, test_evil_frames_and_busy);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(probe_suite)
