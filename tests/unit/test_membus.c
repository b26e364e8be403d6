/* Check suite: the in-memory CAN bus (hal/mem/hal_membus.h) and the shared frame rules of
 * hal_can.h it uses. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <string.h>

#include "can_test_frames.h"
#include "check_main.h"
#include "hal_membus.h"
#include "hal_socketcan.h"
#include "hal_time.h"

static void open_ep(hal_membus_ep_t *ep, hal_membus_t *m, const uint32_t *ids, size_t n)
{
    hal_membus_ep_init(ep, m);
    hal_can_config_t cfg = {"mem", ids, n, 1000000u};
    ck_assert_int_eq(hal_membus_ops.open(ep, &cfg), 0);
}

static hal_can_stats_t stats_of(hal_membus_ep_t *ep)
{
    hal_can_stats_t st;
    ck_assert_int_eq(hal_membus_ops.stats(ep, &st), 0);
    return st;
}

START_TEST(test_delivery_to_every_other_endpoint)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a, b, c;
    open_ep(&a, &m, NULL, 0);
    open_ep(&b, &m, NULL, 0);
    open_ep(&c, &m, NULL, 0);
    hal_can_frame_t f = test_data_frame(0x105, 6, 0x10), g;
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    /* Not back to the sender. */
    ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 0), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
    ck_assert_uint_eq(g.id, 0x105u);
    ck_assert_uint_eq(g.len, 6u);
    ck_assert_mem_eq(g.data, f.data, 6);
    ck_assert_int_eq(hal_membus_ops.recv(&c, &g, 0), 1);
    ck_assert_uint_eq(g.id, 0x105u);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 0);
    /* Order is kept. */
    for (uint8_t i = 0; i < 5; i++) {
        hal_can_frame_t h = test_data_frame(0x100u + i, i, i);
        ck_assert_int_eq(hal_membus_ops.send(&b, &h), 0);
    }
    ck_assert_uint_eq(hal_membus_pending(&a), 5u);
    for (uint8_t i = 0; i < 5; i++) {
        ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 0), 1);
        ck_assert_uint_eq(g.id, 0x100u + i);
        ck_assert_uint_eq(g.len, i);
    }
    hal_can_stats_t sa = stats_of(&a), sb = stats_of(&b);
    ck_assert_uint_eq(sa.tx_frames, 1u);
    ck_assert_uint_eq(sa.rx_frames, 5u);
    ck_assert_uint_eq(sb.tx_frames, 5u);
    ck_assert_uint_eq(sb.rx_frames, 1u);
    /* Bytes beyond len never travel. */
    hal_can_frame_t dirty = test_data_frame(0x7, 2, 0xA0);
    dirty.data[5] = 0xEE;
    ck_assert_int_eq(hal_membus_ops.send(&a, &dirty), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&c, &g, 0), 1);
    ck_assert_uint_eq(g.data[5], 0u);
}
END_TEST

START_TEST(test_filters)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t ctl, drv;
    const uint32_t replies[3] = {0x101, 0x102, 0x103};
    const uint32_t cmd[1] = {0x002};
    open_ep(&ctl, &m, replies, 3);
    open_ep(&drv, &m, cmd, 1);
    hal_can_frame_t g;
    hal_can_frame_t f = test_data_frame(0x102, 6, 0);
    ck_assert_int_eq(hal_membus_ops.send(&drv, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&ctl, &g, 0), 1);
    ck_assert_uint_eq(g.id, 0x102u);
    f = test_data_frame(0x104, 6, 0); /* not listed */
    ck_assert_int_eq(hal_membus_ops.send(&drv, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&ctl, &g, 0), 0);
    f = test_data_frame(0x101, 0, 0); /* listed id, but a remote request */
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(hal_membus_ops.send(&drv, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&ctl, &g, 0), 0);
    f = test_data_frame(0x101, 6, 0); /* listed id, but 29-bit */
    f.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(hal_membus_ops.send(&drv, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&ctl, &g, 0), 0);
    /* The drive only hears its command id. */
    f = test_data_frame(0x003, 8, 0);
    ck_assert_int_eq(hal_membus_ops.send(&ctl, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&drv, &g, 0), 0);
    f = test_data_frame(0x002, 8, 0);
    ck_assert_int_eq(hal_membus_ops.send(&ctl, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&drv, &g, 0), 1);
    /* The shared rule, directly. */
    ck_assert_int_eq(hal_can_filter_admits(replies, 3, &f), 0);
    ck_assert_int_eq(hal_can_filter_admits(NULL, 0, &f), 1);
    hal_can_frame_t e = test_data_frame(HAL_CAN_ERR_BUSOFF, 8, 0);
    e.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(hal_can_filter_admits(replies, 3, &e), 1);
}
END_TEST

START_TEST(test_full_ring_drops)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a, b;
    open_ep(&a, &m, NULL, 0);
    open_ep(&b, &m, NULL, 0);
    const unsigned extra = 7;
    for (unsigned i = 0; i < HAL_MEMBUS_RING_LEN + extra; i++) {
        hal_can_frame_t f = test_data_frame(0x100u + (i & 0xFFu), 1, (uint8_t)i);
        ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0); /* the sender does not see the drop */
    }
    ck_assert_uint_eq(hal_membus_pending(&b), HAL_MEMBUS_RING_LEN);
    hal_can_stats_t sb = stats_of(&b);
    ck_assert_uint_eq(sb.rx_dropped, extra);
    /* The oldest frames are kept, the late ones dropped. */
    hal_can_frame_t g;
    for (unsigned i = 0; i < HAL_MEMBUS_RING_LEN; i++) {
        ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
        ck_assert_uint_eq(g.data[0], (uint8_t)i);
    }
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 0);
    /* Room again after draining. */
    hal_can_frame_t f = test_data_frame(0x55, 1, 1);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
    ck_assert_uint_eq(stats_of(&b).rx_dropped, extra);
    ck_assert_uint_eq(stats_of(&b).rx_frames, HAL_MEMBUS_RING_LEN + 1u);
}
END_TEST

START_TEST(test_error_injection)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a, b;
    const uint32_t ids[1] = {0x101};
    open_ep(&a, &m, ids, 1);
    open_ep(&b, &m, NULL, 0);
    ck_assert_int_eq(hal_membus_inject_error(&a, HAL_CAN_ERR_PASSIVE), 0);
    ck_assert_int_eq(hal_membus_inject_error(&a, HAL_CAN_ERR_BUSOFF), 0);
    hal_can_frame_t g;
    ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 0), 1);
    ck_assert_uint_eq(g.flags, HAL_CAN_FLAG_ERR);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_PASSIVE);
    ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 0), 1);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_BUSOFF);
    hal_can_stats_t sa = stats_of(&a);
    ck_assert_uint_eq(sa.err_frames, 2u);
    ck_assert_uint_eq(sa.bus_off, 1u);
    ck_assert_uint_eq(sa.err_passive, 1u);
    ck_assert_uint_eq(sa.rx_frames, 0u);
    ck_assert_uint_eq(sa.state, HAL_CAN_ERR_PASSIVE | HAL_CAN_ERR_BUSOFF);
    /* Bus-off: sends fail and nothing reaches the others. */
    hal_can_frame_t f = test_data_frame(0x001, 8, 0);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EIO);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 0);
    ck_assert_uint_eq(stats_of(&a).tx_errors, 1u);
    ck_assert_uint_eq(stats_of(&a).tx_frames, 0u);
    /* Only a's controller is off: b is unaffected. */
    ck_assert_int_eq(hal_membus_ops.send(&b, &f), 0);
    ck_assert_uint_eq(stats_of(&b).err_frames, 0u);
    /* Restart: sends work again, BUSOFF and PASSIVE leave the state, RESTARTED is latched. */
    ck_assert_int_eq(hal_membus_inject_error(&a, HAL_CAN_ERR_RESTARTED), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 0), 1);
    ck_assert_uint_eq(stats_of(&a).state, HAL_CAN_ERR_RESTARTED);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
    ck_assert_int_eq(hal_membus_inject_error(&a, 0u), -EINVAL);
    /* An injected error into a full ring is dropped and counted, bus-off still latched. */
    hal_membus_ep_t c;
    open_ep(&c, &m, NULL, 0);
    for (unsigned i = 0; i < HAL_MEMBUS_RING_LEN; i++) {
        ck_assert_int_eq(hal_membus_ops.send(&b, &f), 0);
    }
    ck_assert_int_eq(hal_membus_inject_error(&c, HAL_CAN_ERR_BUSOFF), -ENOBUFS);
    ck_assert_uint_eq(stats_of(&c).rx_dropped, 1u);
    ck_assert_int_eq(hal_membus_ops.send(&c, &f), -EIO);
}
END_TEST

START_TEST(test_tx_busy)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a, b;
    open_ep(&a, &m, NULL, 0);
    open_ep(&b, &m, NULL, 0);
    ck_assert_int_eq(hal_membus_inject_tx_busy(&a, 2), 0);
    hal_can_frame_t f = test_data_frame(0x1, 8, 0), g;
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EAGAIN);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EAGAIN);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 0);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
    hal_can_stats_t sa = stats_of(&a);
    ck_assert_uint_eq(sa.tx_busy, 2u);
    ck_assert_uint_eq(sa.tx_frames, 1u);
}
END_TEST

START_TEST(test_bad_frames_and_config)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a, b;
    open_ep(&a, &m, NULL, 0);
    open_ep(&b, &m, NULL, 0);
    hal_can_frame_t f = test_data_frame(0x1, 8, 0), g;
    f.len = 9;
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EINVAL);
    f = test_data_frame(0x800, 8, 0); /* 12 bits without EXT */
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EINVAL);
    f.flags = HAL_CAN_FLAG_EXT; /* fine as a 29-bit id */
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 1);
    ck_assert_uint_eq(g.flags, HAL_CAN_FLAG_EXT);
    f.id = 0x20000000u; /* 30 bits */
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EINVAL);
    f = test_data_frame(HAL_CAN_ERR_BUSOFF, 8, 0); /* error frames are not sent */
    f.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EINVAL);
    f = test_data_frame(0x1, 8, 0);
    f.flags = 0x80u; /* unknown flag */
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), -EINVAL);
    ck_assert_int_eq(hal_membus_ops.send(&a, NULL), -EINVAL);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), 0);
    ck_assert_uint_eq(stats_of(&a).tx_frames, 1u);
    ck_assert_uint_eq(stats_of(&a).tx_errors, 6u); /* the six refused above */

    /* Config: too many ids, an id beyond 11 bits, ids missing, open twice, medium full. */
    hal_membus_ep_t c;
    hal_membus_ep_init(&c, &m);
    uint32_t many[HAL_CAN_MAX_FILTERS + 1u];
    for (unsigned i = 0; i <= HAL_CAN_MAX_FILTERS; i++) {
        many[i] = i;
    }
    hal_can_config_t cfg = {"mem", many, HAL_CAN_MAX_FILTERS + 1u, 0u};
    ck_assert_int_eq(hal_membus_ops.open(&c, &cfg), -EINVAL);
    const uint32_t wide[1] = {0x800};
    cfg.rx_ids = wide;
    cfg.n_rx_ids = 1;
    ck_assert_int_eq(hal_membus_ops.open(&c, &cfg), -EINVAL);
    cfg.rx_ids = NULL;
    ck_assert_int_eq(hal_membus_ops.open(&c, &cfg), -EINVAL);
    ck_assert_int_eq(hal_membus_ops.open(&c, NULL), -EINVAL);
    cfg.n_rx_ids = 0;
    ck_assert_int_eq(hal_membus_ops.open(&c, &cfg), 0);
    ck_assert_int_eq(hal_membus_ops.open(&c, &cfg), -EBUSY);
    hal_membus_ep_t orphan;
    hal_membus_ep_init(&orphan, NULL);
    ck_assert_int_eq(hal_membus_ops.open(&orphan, &cfg), -EINVAL);
    static hal_membus_ep_t more[HAL_MEMBUS_MAX_ENDPOINTS];
    unsigned opened = 0;
    for (unsigned i = 0; i < HAL_MEMBUS_MAX_ENDPOINTS; i++) {
        hal_membus_ep_init(&more[i], &m);
        if (hal_membus_ops.open(&more[i], &cfg) == 0) {
            opened++;
        } else {
            ck_assert_int_eq(hal_membus_ops.open(&more[i], &cfg), -ENOSPC);
        }
    }
    ck_assert_uint_eq(opened, HAL_MEMBUS_MAX_ENDPOINTS - 3u);
    /* A closed endpoint no longer receives; closing twice or never-opened is harmless. */
    hal_membus_ops.close(&b);
    hal_membus_ops.close(&b);
    hal_membus_ops.close(&orphan);
    f = test_data_frame(0x1, 1, 0);
    ck_assert_int_eq(hal_membus_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_membus_ops.recv(&b, &g, 0), -EBADF);
    ck_assert_int_eq(hal_membus_ops.recv(&c, &g, 0), 1);
    ck_assert_uint_eq(m.n_ep, HAL_MEMBUS_MAX_ENDPOINTS - 1u);
}
END_TEST

START_TEST(test_recv_timeout)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t a;
    open_ep(&a, &m, NULL, 0);
    hal_can_frame_t g;
    const int64_t t0 = hal_time_posix_now_ns();
    ck_assert_int_eq(hal_membus_ops.recv(&a, &g, 3000000), 0);
    const int64_t dt = hal_time_posix_now_ns() - t0;
    ck_assert_int_ge(dt, 3000000);
    ck_assert_int_lt(dt, 2000000000); /* generous: qemu-user and a loaded machine */
}
END_TEST

/* A bus that is not open (never opened, or closed), in-memory or SocketCAN, answers send and recv with the one code
 * every backend gives for it, -EBADF (hal_can.h), whatever the frame: not -EINVAL (a bad frame
 * or config) nor -EIO (a bus failure). tests/vcan checks an opened-then-closed SocketCAN bus
 * against the same value. */
START_TEST(test_closed_bus_code)
{
    hal_membus_t m;
    hal_membus_init(&m);
    hal_membus_ep_t never, was;
    hal_membus_ep_init(&never, &m);
    open_ep(&was, &m, NULL, 0);
    hal_membus_ops.close(&was);
    hal_can_frame_t f = test_data_frame(0x10, 2, 0), g;
    hal_can_frame_t bad = f;
    bad.len = 9;
    ck_assert_int_eq(HAL_CAN_ENOTOPEN, -EBADF);
    ck_assert_int_eq(hal_membus_ops.send(&never, &f), -EBADF);
    ck_assert_int_eq(hal_membus_ops.send(&was, &f), -EBADF);
    ck_assert_int_eq(hal_membus_ops.send(&was, &bad), -EBADF);
    ck_assert_int_eq(hal_membus_ops.recv(&never, &g, 0), -EBADF);
    ck_assert_int_eq(hal_membus_ops.recv(&was, &g, 0), -EBADF);
    /* programmer errors stay -EINVAL */
    ck_assert_int_eq(hal_membus_ops.send(NULL, &f), -EINVAL);
    ck_assert_int_eq(hal_membus_ops.recv(NULL, &g, 0), -EINVAL);
    /* SocketCAN's closed bus needs no socket to check (a zeroed context is a closed bus):
     * the same codes */
    hal_socketcan_t sc;
    memset(&sc, 0, sizeof sc);
    ck_assert_int_eq(hal_socketcan_ops.send(&sc, &f), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.send(&sc, &bad), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.recv(&sc, &g, 0), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.send(NULL, &f), -EINVAL);
    ck_assert_int_eq(hal_socketcan_ops.recv(NULL, &g, 0), -EINVAL);
}
END_TEST

static Suite *membus_suite(void)
{
    Suite *s = suite_create("membus");
    TCase *tc = tcase_create("bus");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_delivery_to_every_other_endpoint);
    tcase_add_test(tc, test_filters);
    tcase_add_test(tc, test_full_ring_drops);
    tcase_add_test(tc, test_error_injection);
    tcase_add_test(tc, test_tx_busy);
    tcase_add_test(tc, test_bad_frames_and_config);
    tcase_add_test(tc, test_recv_timeout);
    tcase_add_test(tc, test_closed_bus_code);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(membus_suite)
