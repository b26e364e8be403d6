/* Check suite: the time contract's POSIX backend (hal/hal_time.h), and the SocketCAN error
 * mapping and config checks that need no CAN socket (hal/linux/hal_socketcan.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <string.h>
#include <sys/time.h>
#include <time.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "check_main.h"
#include "hal_socketcan.h"
#include "hal_time.h"

static int64_t ref_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

START_TEST(test_now_is_monotonic_clock)
{
    const hal_time_t clk = {&hal_time_posix_ops, NULL};
    const int64_t a = ref_now_ns();
    const int64_t b = clk.ops->now_ns(clk.ctx);
    const int64_t c = ref_now_ns();
    ck_assert_int_le(a, b);
    ck_assert_int_le(b, c);
    int64_t prev = hal_time_posix_now_ns();
    for (int i = 0; i < 10000; i++) {
        const int64_t t = hal_time_posix_now_ns();
        ck_assert_int_ge(t, prev);
        prev = t;
    }
}
END_TEST

START_TEST(test_sleep_until)
{
    const int64_t t0 = hal_time_posix_now_ns();
    const int64_t target = t0 + 5000000; /* 5 ms */
    ck_assert_int_eq(hal_time_posix_ops.sleep_until_ns(NULL, target), 0);
    const int64_t t1 = hal_time_posix_now_ns();
    ck_assert_int_ge(t1, target);
    ck_assert_int_lt(t1 - target, 1000000000); /* generous: a loaded machine, qemu-user */
    /* A deadline in the past returns at once. */
    ck_assert_int_eq(hal_time_posix_sleep_until_ns(t0), 0);
    ck_assert_int_lt(hal_time_posix_now_ns() - t1, 500000000);
    ck_assert_int_eq(hal_time_posix_sleep_until_ns(-1), -EINVAL);
}
END_TEST

static volatile sig_atomic_t alarms;

static void on_alarm(int sig)
{
    (void)sig;
    alarms++;
}

START_TEST(test_sleep_survives_signals)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: clock_nanosleep returns EINTR */
    ck_assert_int_eq(sigaction(SIGALRM, &sa, NULL), 0);
    alarms = 0;
    struct itimerval it = {{0, 5000}, {0, 5000}}; /* every 5 ms */
    ck_assert_int_eq(setitimer(ITIMER_REAL, &it, NULL), 0);
    const int64_t target = hal_time_posix_now_ns() + 60000000; /* 60 ms */
    const int r = hal_time_posix_sleep_until_ns(target);
    const int64_t t1 = hal_time_posix_now_ns();
    struct itimerval off;
    memset(&off, 0, sizeof off);
    setitimer(ITIMER_REAL, &off, NULL);
    ck_assert_int_eq(r, 0);
    ck_assert_int_ge(t1, target);
    ck_assert_int_gt(alarms, 0); /* it was interrupted, and slept on */
}
END_TEST

START_TEST(test_socketcan_error_mapping)
{
    uint8_t d[8];
    memset(d, 0, sizeof d);
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_BUSOFF, d), HAL_CAN_ERR_BUSOFF);
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_RESTARTED, d), HAL_CAN_ERR_RESTARTED);
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_TX_TIMEOUT, d), HAL_CAN_ERR_TX_TIMEOUT);
    d[1] = CAN_ERR_CRTL_RX_PASSIVE;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_CRTL, d), HAL_CAN_ERR_PASSIVE);
    d[1] = CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_TX_PASSIVE;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_CRTL, d),
                      HAL_CAN_ERR_PASSIVE | HAL_CAN_ERR_WARNING);
    d[1] = CAN_ERR_CRTL_RX_OVERFLOW;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_CRTL, d), HAL_CAN_ERR_CTRL);
    d[1] = CAN_ERR_CRTL_UNSPEC;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_CRTL, d), HAL_CAN_ERR_CTRL);
    d[1] = CAN_ERR_CRTL_ACTIVE;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_CRTL, d), HAL_CAN_ERR_OTHER);
    d[1] = 0;
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_PROT, d), HAL_CAN_ERR_OTHER);
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG, d), HAL_CAN_ERR_OTHER);
    ck_assert_uint_eq(hal_socketcan_map_error(CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_ACK, d),
                      HAL_CAN_ERR_BUSOFF | HAL_CAN_ERR_OTHER);
}
END_TEST

START_TEST(test_socketcan_bad_config_before_socket)
{
    /* Checked before any socket is made, so the same on every kernel. */
    hal_socketcan_t b;
    memset(&b, 0, sizeof b);
    hal_can_config_t cfg = {NULL, NULL, 0, 0};
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    cfg.ifname = "";
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    cfg.ifname = "sixteen_chars_xx";
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    cfg.ifname = "can0";
    cfg.n_rx_ids = 3;
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    ck_assert_int_eq(hal_socketcan_ops.open(NULL, &cfg), -EINVAL);
    ck_assert_int_eq(b.is_open, 0);
    /* A closed context: no fd, send and recv refused with the closed-bus code of every backend
     * (HAL_CAN_ENOTOPEN), close harmless, stats readable. */
    ck_assert_int_eq(hal_socketcan_fd(&b), -1);
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    ck_assert_int_eq(hal_socketcan_ops.send(&b, &f), -EBADF);
    hal_can_frame_t g;
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 0), -EBADF);
    hal_socketcan_ops.close(&b);
    hal_can_stats_t st;
    ck_assert_int_eq(hal_socketcan_ops.stats(&b, &st), 0);
    ck_assert_uint_eq(st.tx_frames, 0u);
    uint32_t ready;
    hal_socketcan_t *const one[1] = {&b};
    ck_assert_int_eq(hal_socketcan_wait(one, 1, 0, &ready), -EINVAL);
    ck_assert_int_eq(hal_socketcan_wait(one, 0, 0, &ready), -EINVAL);
}
END_TEST

static Suite *hal_time_suite(void)
{
    Suite *s = suite_create("hal_time");
    TCase *tc = tcase_create("posix");
    tcase_add_test(tc, test_now_is_monotonic_clock);
    tcase_add_test(tc, test_sleep_until);
    tcase_add_test(tc, test_sleep_survives_signals);
    tcase_add_test(tc, test_socketcan_error_mapping);
    tcase_add_test(tc, test_socketcan_bad_config_before_socket);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(hal_time_suite)
