/* Check suite: the in-memory CAN bus used across two threads (hal/hal_membus.h: each endpoint
 * owned by one thread, rings single-producer / single-consumer).
 *
 * In tests/integ rather than tests/unit because the unit suites also run under qemu-aarch64,
 * where qemu-user 7.2 on this machine hangs in pthread_create (seen with a bare five-line
 * pthread program); natively it runs here, and under ThreadSanitizer without a report. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <string.h>

#include "../unit/can_test_frames.h"
#include "../unit/check_main.h"
#include "hal_membus.h"

static void open_ep(hal_membus_ep_t *ep, hal_membus_t *m)
{
    hal_membus_ep_init(ep, m);
    hal_can_config_t cfg = {"mem", NULL, 0, 1000000u};
    ck_assert_int_eq(hal_membus_ops.open(ep, &cfg), 0);
}

/* Two threads: the "drives" thread answers every command; the main thread is the controller. */
typedef struct {
    hal_membus_ep_t *ep;
    unsigned n;
    unsigned answered;
} echo_arg_t;

static void *echo_thread(void *p)
{
    echo_arg_t *e = p;
    hal_can_frame_t f;
    while (e->answered < e->n) {
        int r = hal_membus_ops.recv(e->ep, &f, 1000000000);
        if (r == 1) {
            f.id = 0x100u + f.id;
            while (hal_membus_ops.send(e->ep, &f) != 0) {
            }
            e->answered++;
        } else if (r < 0) {
            break;
        }
    }
    return NULL;
}

START_TEST(test_two_threads)
{
    hal_membus_t m;
    hal_membus_init(&m);
    static hal_membus_ep_t ctl, drv;
    open_ep(&ctl, &m);
    open_ep(&drv, &m);
    echo_arg_t arg = {&drv, 5000u, 0u};
    pthread_t th;
    ck_assert_int_eq(pthread_create(&th, NULL, echo_thread, &arg), 0);
    unsigned got = 0;
    for (unsigned i = 0; i < arg.n; i++) {
        hal_can_frame_t f = test_data_frame(1u + (i % 12u), 8, (uint8_t)i), g;
        f.data[7] = (uint8_t)(i >> 8);
        ck_assert_int_eq(hal_membus_ops.send(&ctl, &f), 0);
        ck_assert_int_eq(hal_membus_ops.recv(&ctl, &g, 2000000000), 1);
        ck_assert_uint_eq(g.id, 0x101u + (i % 12u));
        ck_assert_uint_eq(g.data[0], (uint8_t)i);
        ck_assert_uint_eq(g.data[7], (uint8_t)(i >> 8));
        got++;
    }
    pthread_join(th, NULL);
    ck_assert_uint_eq(got, arg.n);
    ck_assert_uint_eq(arg.answered, arg.n);
    hal_can_stats_t st;
    ck_assert_int_eq(hal_membus_ops.stats(&ctl, &st), 0);
    ck_assert_uint_eq(st.rx_dropped, 0u);
    ck_assert_uint_eq(st.rx_frames, arg.n);
}
END_TEST

static Suite *membus_threads_suite(void)
{
    Suite *s = suite_create("membus_threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_two_threads);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(membus_threads_suite)
