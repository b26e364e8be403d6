/* Check suite: bus load (firmware/core/busload.h). Expected loads worked out by hand from
 * 55 + 10 n worst-case bits per frame: command 135, reply 115, IMU quaternion 135, rate 115. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "busload.h"
#include "check_main.h"

/* One bus with n joints (command + reply per tick) and nothing else. */
static busload_layout_t joints_only(uint32_t n)
{
    busload_layout_t l;
    ck_assert_int_eq(busload_layout_init(&l, 1), 0);
    l.bus[0].n_joints = n;
    ck_assert_int_eq(busload_add_stream(&l, 0, 8, 1, 1), 0);
    ck_assert_int_eq(busload_add_stream(&l, 0, 6, 1, 1), 0);
    return l;
}

START_TEST(test_default_layout)
{
    busload_layout_t l;
    ck_assert_int_eq(busload_layout_from_robot(robot_table(), &l), 0);
    ck_assert_uint_eq(l.n_buses, 4u);
    busload_result_t r;
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), 0);
    /* 3 x (135 + 115) = 750 bits per ms of 1000 bits: 75%. */
    ck_assert_double_eq_tol(r.bus[0].load, 0.75, 1e-12);
    ck_assert_double_eq_tol(r.bus[2].load, 0.75, 1e-12);
    /* + 135 bits every 4th tick = 33.75 bits per tick: 783.75 / 1000. */
    ck_assert_double_eq_tol(r.bus[1].load, 0.78375, 1e-12);
    /* + 115 / 4 = 28.75: 778.75 / 1000. */
    ck_assert_double_eq_tol(r.bus[3].load, 0.77875, 1e-12);
    for (unsigned b = 0; b < 4; b++) {
        ck_assert_uint_eq(r.bus[b].n_joints, 3u);
        ck_assert_int_eq(r.bus[b].ok, 1);
    }
    ck_assert_int_eq(r.worst_bus, 1);
    ck_assert_double_eq_tol(r.max_load, 0.78375, 1e-12);
    char msg[BUSLOAD_MSG_MAX];
    ck_assert_int_gt(busload_message(&r, 1, msg, sizeof msg), 0);
    ck_assert_str_eq(msg, "bus 1: 3 joints at 1000 Hz = 78.4% of 1 Mbit/s (limit 80%)");
    ck_assert_int_gt(busload_message(&r, 0, msg, sizeof msg), 0);
    ck_assert_str_eq(msg, "bus 0: 3 joints at 1000 Hz = 75.0% of 1 Mbit/s (limit 80%)");
}
END_TEST

START_TEST(test_twelve_joints_refused)
{
    busload_layout_t l = joints_only(12);
    busload_result_t r;
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), -ERANGE);
    /* 12 x 250 = 3000 bits per ms: 300%. 800 / 250 = 3.2 -> 3 joints; 800000 / 3000 = 266.7 Hz. */
    ck_assert_double_eq_tol(r.bus[0].load, 3.0, 1e-12);
    ck_assert_int_eq(r.bus[0].ok, 0);
    ck_assert_uint_eq(r.bus[0].max_joints, 3u);
    ck_assert_double_eq_tol(r.bus[0].max_rate_hz, 800000.0 / 3000.0, 1e-9);
    char msg[BUSLOAD_MSG_MAX];
    const int n = busload_message(&r, 0, msg, sizeof msg);
    ck_assert_str_eq(msg, "bus 0: 12 joints at 1000 Hz = 300.0% of 1 Mbit/s; at most 3 joints fit at "
                          "1000 Hz, or 12 joints at 266 Hz");
    ck_assert_int_eq(n, (int)strlen(msg));

    /* The whole robot on one bus, IMU frames included: 3000 + 33.75 + 28.75 = 3062.5 bits per
     * tick = 306.25%; (800 - 62.5) / 250 = 2.95 -> 2 joints; 800000 / 3062.5 = 261.2 Hz. */
    robot_t one = *robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        one.joint[j].drive.bus = 0;
    }
    one.imu.quat_bus = 0;
    one.imu.rate_bus = 0;
    one.imu.period_ticks = 4;
    ck_assert_int_eq(busload_layout_from_robot(&one, &l), 0);
    ck_assert_uint_eq(l.n_buses, 1u);
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), -ERANGE);
    ck_assert_double_eq_tol(r.bus[0].load, 3.0625, 1e-12);
    busload_message(&r, 0, msg, sizeof msg);
    ck_assert_str_eq(msg, "bus 0: 12 joints at 1000 Hz = 306.3% of 1 Mbit/s; at most 2 joints fit at "
                          "1000 Hz, or 12 joints at 261 Hz");
}
END_TEST

START_TEST(test_limit_edges)
{
    busload_layout_t l = joints_only(3);
    busload_result_t r;
    /* 750 bits per tick at 1000 Hz is exactly 80% of 937 500 bit/s: accepted. */
    ck_assert_int_eq(busload_compute(&l, 1000.0, 937500u, &r), 0);
    ck_assert_double_eq_tol(r.bus[0].load, 0.8, 1e-12);
    ck_assert_uint_eq(r.bus[0].max_joints, 3u);
    ck_assert_int_eq(busload_compute(&l, 1000.0, 937499u, &r), -ERANGE);
    /* On 1 Mbit/s the limit is 800000 / 750 = 1066.7 Hz. */
    ck_assert_int_eq(busload_compute(&l, 1066.0, 1000000u, &r), 0);
    ck_assert_int_eq(busload_compute(&l, 1067.0, 1000000u, &r), -ERANGE);
    char msg[BUSLOAD_MSG_MAX];
    busload_message(&r, 0, msg, sizeof msg);
    /* 750 x 1067 / 1e6 = 80.025%; 800000 / 1067 = 749.8 bits per tick / 250 = 2.999 -> 2. */
    ck_assert_str_eq(msg, "bus 0: 3 joints at 1067 Hz = 80.0% of 1 Mbit/s; at most 2 joints fit at "
                          "1067 Hz, or 3 joints at 1066 Hz");
    /* 500 kbit/s: 150%; 400 / 250 = 1.6 -> 1 joint; 400000 / 750 = 533.3 Hz. */
    ck_assert_int_eq(busload_compute(&l, 1000.0, 500000u, &r), -ERANGE);
    busload_message(&r, 0, msg, sizeof msg);
    ck_assert_str_eq(msg, "bus 0: 3 joints at 1000 Hz = 150.0% of 500 kbit/s; at most 1 joint fits at "
                          "1000 Hz, or 3 joints at 533 Hz");
    /* A fractional rate prints with one decimal; an odd bitrate in bit/s. */
    ck_assert_int_eq(busload_compute(&l, 250.5, 1234567u, &r), 0);
    busload_message(&r, 0, msg, sizeof msg);
    /* 750 x 250.5 / 1234567 = 15.22% */
    ck_assert_str_eq(msg, "bus 0: 3 joints at 250.5 Hz = 15.2% of 1234567 bit/s (limit 80%)");
}
END_TEST

START_TEST(test_fixed_streams_only)
{
    /* A bus whose fixed traffic alone is over the limit: no joint fits. 8 frames of 8 bytes
     * per tick = 1080 bits per ms: 108%. */
    busload_layout_t l;
    ck_assert_int_eq(busload_layout_init(&l, 2), 0);
    l.bus[1].n_joints = 1;
    ck_assert_int_eq(busload_add_stream(&l, 1, 8, 1, 1), 0);
    for (unsigned i = 0; i < 7; i++) {
        ck_assert_int_eq(busload_add_stream(&l, 1, 8, 0, 1), 0);
    }
    ck_assert_int_eq(busload_add_stream(&l, 1, 8, 0, 1), -ENOSPC);
    busload_result_t r;
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), -ERANGE);
    ck_assert_double_eq_tol(r.bus[0].load, 0.0, 1e-15);
    ck_assert_int_eq(r.bus[0].ok, 1);
    ck_assert_double_eq_tol(r.bus[1].load, 1.08, 1e-12);
    ck_assert_uint_eq(r.bus[1].max_joints, 0u);
    char msg[BUSLOAD_MSG_MAX];
    busload_message(&r, 1, msg, sizeof msg);
    /* 800000 / 1080 = 740.7 Hz */
    ck_assert_str_eq(msg, "bus 1: 1 joint at 1000 Hz = 108.0% of 1 Mbit/s; no joint fits at 1000 Hz, "
                          "or 1 joint at 740 Hz");
}
END_TEST

START_TEST(test_bad_input)
{
    busload_layout_t l = joints_only(3);
    busload_result_t r;
    memset(&r, 0x5C, sizeof r);
    const busload_result_t before = r;
    ck_assert_int_eq(busload_compute(&l, 0.0, 1000000u, &r), -EINVAL);
    ck_assert_int_eq(busload_compute(&l, -1000.0, 1000000u, &r), -EINVAL);
    ck_assert_int_eq(busload_compute(&l, NAN, 1000000u, &r), -EINVAL);
    ck_assert_int_eq(busload_compute(&l, INFINITY, 1000000u, &r), -EINVAL);
    ck_assert_int_eq(busload_compute(&l, 1000.0, 0u, &r), -EINVAL);
    ck_assert_int_eq(busload_compute(NULL, 1000.0, 1000000u, &r), -EINVAL);
    busload_layout_t bad = l;
    bad.bus[0].stream[1].period_ticks = 0;
    ck_assert_int_eq(busload_compute(&bad, 1000.0, 1000000u, &r), -EINVAL);
    bad = l;
    bad.n_buses = STRIDE_MAX_BUSES + 1u;
    ck_assert_int_eq(busload_compute(&bad, 1000.0, 1000000u, &r), -EINVAL);
    ck_assert_mem_eq(&r, &before, sizeof r);

    ck_assert_int_eq(busload_layout_init(&l, 0), -EINVAL);
    ck_assert_int_eq(busload_layout_init(&l, STRIDE_MAX_BUSES + 1u), -EINVAL);
    ck_assert_int_eq(busload_layout_init(&l, 2), 0);
    ck_assert_int_eq(busload_add_stream(&l, 2, 8, 1, 1), -EINVAL);
    ck_assert_int_eq(busload_add_stream(&l, 0, 9, 1, 1), -EINVAL);
    ck_assert_int_eq(busload_add_stream(&l, 0, 8, 1, 0), -EINVAL);

    robot_t rb = *robot_table();
    rb.joint[5].drive.bus = (uint8_t)STRIDE_MAX_BUSES;
    ck_assert_int_eq(busload_layout_from_robot(&rb, &l), -EINVAL);
    rb = *robot_table();
    rb.imu.period_ticks = 0;
    ck_assert_int_eq(busload_layout_from_robot(&rb, &l), -EINVAL);

    /* The message: bad bus, truncation always NUL-terminated. */
    l = joints_only(3);
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), 0);
    char msg[BUSLOAD_MSG_MAX];
    ck_assert_int_eq(busload_message(&r, 1, msg, sizeof msg), -EINVAL);
    char small[10];
    memset(small, 'x', sizeof small);
    ck_assert_int_eq(busload_message(&r, 0, small, sizeof small), 9);
    ck_assert_str_eq(small, "bus 0: 3 ");
}
END_TEST

START_TEST(test_sync_share_separate)
{
    /* SYNC (1 byte, 65 bits per tick) on bus 0 is simulation traffic, added on a copy:
     * 750 + 65 = 815 bits per ms = 81.5% (over, as the simulator's own signal). */
    busload_layout_t l;
    ck_assert_int_eq(busload_layout_from_robot(robot_table(), &l), 0);
    busload_layout_t sim = l;
    ck_assert_int_eq(busload_add_stream(&sim, 0, 1, 0, 1), 0);
    busload_result_t r;
    ck_assert_int_eq(busload_compute(&sim, 1000.0, 1000000u, &r), -ERANGE);
    ck_assert_double_eq_tol(r.bus[0].load, 0.815, 1e-12);
    ck_assert_int_eq(busload_compute(&l, 1000.0, 1000000u, &r), 0);
}
END_TEST

static Suite *busload_suite(void)
{
    Suite *s = suite_create("busload");
    TCase *tc = tcase_create("load");
    tcase_add_test(tc, test_default_layout);
    tcase_add_test(tc, test_twelve_joints_refused);
    tcase_add_test(tc, test_limit_edges);
    tcase_add_test(tc, test_fixed_streams_only);
    tcase_add_test(tc, test_bad_input);
    tcase_add_test(tc, test_sync_share_separate);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(busload_suite)
