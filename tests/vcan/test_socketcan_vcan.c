/* Check suite: the SocketCAN backend (hal/linux/hal_socketcan.h) on real vcan devices.
 *
 * NEEDS vcan0 and vcan1 (a kernel with CAN): run it through `sil/run exec -- ...` (a private
 * network namespace with native vcan, or the qemu VM); tests/sil/test_vcan_suites.sh does.
 * Without them every test fails at open, as it should: nothing here is skipped.
 *
 * What vcan cannot show: tx_busy. vcan has no transmit queue (frames are echoed at once), so
 * ENOBUFS cannot be provoked here; the in-memory bus tests the -EAGAIN path. Error frames are
 * injected from a raw socket with CAN_ERR_FLAG set, which vcan delivers to error-filtered
 * sockets as a controller would. */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <net/if.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "../unit/can_test_frames.h"
#include "../unit/check_main.h"
#include "hal_socketcan.h"
#include "hal_time.h"

static const int64_t MS = 1000000;

static void open_bus(hal_socketcan_t *b, const char *ifname, const uint32_t *ids, size_t n)
{
    memset(b, 0, sizeof *b);
    hal_can_config_t cfg = {ifname, ids, n, 1000000u};
    const int err = hal_socketcan_ops.open(b, &cfg);
    ck_assert_msg(err == 0, "open %s: %s (this suite needs vcan0 and vcan1)", ifname, strerror(-err));
}

static hal_can_stats_t stats_of(hal_socketcan_t *b)
{
    hal_can_stats_t st;
    ck_assert_int_eq(hal_socketcan_ops.stats(b, &st), 0);
    return st;
}

/* A plain raw socket on ifname, for injecting what the HAL will not send (error frames). */
static int raw_socket(const char *ifname)
{
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    ck_assert_int_ge(fd, 0);
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)if_nametoindex(ifname);
    ck_assert_int_gt(addr.can_ifindex, 0);
    ck_assert_int_eq(bind(fd, (struct sockaddr *)&addr, sizeof addr), 0);
    return fd;
}

static void inject_error(int fd, uint32_t cls, uint8_t d1)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = CAN_ERR_FLAG | cls;
    cf.len = CAN_ERR_DLC;
    cf.data[1] = d1;
    ck_assert_int_eq((int)write(fd, &cf, sizeof cf), (int)sizeof cf);
}

START_TEST(test_vcan_send_recv_two_sockets)
{
    hal_socketcan_t a, b;
    open_bus(&a, "vcan0", NULL, 0);
    open_bus(&b, "vcan0", NULL, 0);
    ck_assert_int_ge(hal_socketcan_fd(&a), 0);
    hal_can_frame_t f = test_data_frame(0x105, 6, 0x20), g;
    ck_assert_int_eq(hal_socketcan_ops.send(&a, &f), 0);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, 0x105u);
    ck_assert_uint_eq(g.flags, 0u);
    ck_assert_uint_eq(g.len, 6u);
    ck_assert_mem_eq(g.data, f.data, 6);
    /* Own frames are not received. */
    ck_assert_int_eq(hal_socketcan_ops.recv(&a, &g, 20 * MS), 0);
    /* 29-bit and remote frames keep their kind; order is kept. */
    hal_can_frame_t e = test_data_frame(0x1ABCDE0u, 8, 1);
    e.flags = HAL_CAN_FLAG_EXT;
    hal_can_frame_t r = test_data_frame(0x123, 0, 0);
    r.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(hal_socketcan_ops.send(&a, &e), 0);
    ck_assert_int_eq(hal_socketcan_ops.send(&a, &r), 0);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, 0x1ABCDE0u);
    ck_assert_uint_eq(g.flags, HAL_CAN_FLAG_EXT);
    ck_assert_mem_eq(g.data, e.data, 8);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, 0x123u);
    ck_assert_uint_eq(g.flags, HAL_CAN_FLAG_RTR);
    hal_can_stats_t sa = stats_of(&a), sb = stats_of(&b);
    ck_assert_uint_eq(sa.tx_frames, 3u);
    ck_assert_uint_eq(sb.rx_frames, 3u);
    ck_assert_uint_eq(sb.rx_dropped, 0u);
    /* Bad frames never reach the bus. */
    hal_can_frame_t bad = test_data_frame(0x800, 8, 0);
    ck_assert_int_eq(hal_socketcan_ops.send(&a, &bad), -EINVAL);
    bad = test_data_frame(0x1, 8, 0);
    bad.len = 9;
    ck_assert_int_eq(hal_socketcan_ops.send(&a, &bad), -EINVAL);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 20 * MS), 0);
    hal_socketcan_ops.close(&a);
    hal_socketcan_ops.close(&b);
}
END_TEST

START_TEST(test_vcan_filter_drops_unlisted)
{
    hal_socketcan_t tx, rx;
    const uint32_t ids[3] = {0x101, 0x102, 0x0A1};
    open_bus(&tx, "vcan0", NULL, 0);
    open_bus(&rx, "vcan0", ids, 3);
    const uint32_t sent[6] = {0x101, 0x103, 0x001, 0x0A1, 0x7FF, 0x102};
    for (unsigned i = 0; i < 6; i++) {
        hal_can_frame_t f = test_data_frame(sent[i], 6, (uint8_t)i);
        ck_assert_int_eq(hal_socketcan_ops.send(&tx, &f), 0);
    }
    hal_can_frame_t rtr = test_data_frame(0x101, 0, 0); /* a listed id, but a remote request */
    rtr.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(hal_socketcan_ops.send(&tx, &rtr), 0);
    hal_can_frame_t ext = test_data_frame(0x101, 6, 0); /* a listed id, but 29-bit */
    ext.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(hal_socketcan_ops.send(&tx, &ext), 0);
    const uint32_t want[3] = {0x101, 0x0A1, 0x102};
    hal_can_frame_t g;
    for (unsigned i = 0; i < 3; i++) {
        ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
        ck_assert_uint_eq(g.id, want[i]);
        ck_assert_uint_eq(g.flags, 0u);
    }
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 50 * MS), 0);
    ck_assert_uint_eq(stats_of(&rx).rx_frames, 3u);
    hal_socketcan_ops.close(&tx);
    hal_socketcan_ops.close(&rx);
}
END_TEST

START_TEST(test_vcan_wrong_interface)
{
    hal_socketcan_t b;
    memset(&b, 0, sizeof b);
    hal_can_config_t cfg = {"nosuchcan9", NULL, 0, 1000000u};
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -ENODEV);
    cfg.ifname = "lo"; /* exists, but is not a CAN interface */
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -ENODEV);
    cfg.ifname = "a_name_far_too_long_for_ifnamsiz";
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    cfg.ifname = "";
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    cfg.ifname = NULL;
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    const uint32_t wide[1] = {0x800};
    cfg.ifname = "vcan0";
    cfg.rx_ids = wide;
    cfg.n_rx_ids = 1;
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EINVAL);
    ck_assert_int_eq(b.is_open, 0);
    /* A bus that never opened: send and recv give the in-memory bus's code for it
     * (HAL_CAN_ENOTOPEN, -EBADF: test_membus checks the same value), close is harmless, fd
     * is -1. */
    hal_can_frame_t f = test_data_frame(1, 1, 0), g;
    ck_assert_int_eq(HAL_CAN_ENOTOPEN, -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.send(&b, &f), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 0), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.send(NULL, &f), -EINVAL);
    ck_assert_int_eq(hal_socketcan_fd(&b), -1);
    hal_socketcan_ops.close(&b);
    /* Open twice. */
    open_bus(&b, "vcan1", NULL, 0);
    cfg.rx_ids = NULL;
    cfg.n_rx_ids = 0;
    ck_assert_int_eq(hal_socketcan_ops.open(&b, &cfg), -EBUSY);
    hal_socketcan_ops.close(&b);
    hal_socketcan_ops.close(&b);
    ck_assert_int_eq(hal_socketcan_fd(&b), -1);
    /* closed after use: the same code */
    ck_assert_int_eq(hal_socketcan_ops.send(&b, &f), -EBADF);
    ck_assert_int_eq(hal_socketcan_ops.recv(&b, &g, 0), -EBADF);
}
END_TEST

START_TEST(test_vcan_error_frames)
{
    hal_socketcan_t rx;
    const uint32_t ids[1] = {0x101};
    open_bus(&rx, "vcan1", ids, 1); /* filters admit only 0x101: error frames still come */
    const int inj = raw_socket("vcan1");
    inject_error(inj, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
    inject_error(inj, CAN_ERR_BUSOFF, 0);
    inject_error(inj, CAN_ERR_RESTARTED, 0);
    inject_error(inj, CAN_ERR_PROT, 0); /* not subscribed: must not arrive */
    inject_error(inj, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW);
    hal_can_frame_t g;
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.flags, HAL_CAN_FLAG_ERR);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_PASSIVE);
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_BUSOFF);
    ck_assert_uint_eq(stats_of(&rx).state, HAL_CAN_ERR_PASSIVE | HAL_CAN_ERR_BUSOFF);
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_RESTARTED);
    ck_assert_uint_eq(stats_of(&rx).state, HAL_CAN_ERR_RESTARTED);
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, HAL_CAN_ERR_CTRL);
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 50 * MS), 0);
    hal_can_stats_t st = stats_of(&rx);
    ck_assert_uint_eq(st.err_frames, 4u);
    ck_assert_uint_eq(st.bus_off, 1u);
    ck_assert_uint_eq(st.err_passive, 1u);
    ck_assert_uint_eq(st.rx_frames, 0u);
    close(inj);
    hal_socketcan_ops.close(&rx);
}
END_TEST

/* Frames the kernel's per-CPU input backlog dropped so far (second column of
 * /proc/net/softnet_stat, summed): vcan loops frames back through it, so a drop there is a loss
 * no socket counts. 0 when the file cannot be read. */
static uint64_t backlog_drops(void)
{
    FILE *fp = fopen("/proc/net/softnet_stat", "r");
    uint64_t sum = 0;
    if (fp != NULL) {
        unsigned long processed, dropped;
        char rest[512];
        while (fscanf(fp, "%lx %lx", &processed, &dropped) == 2) {
            sum += dropped;
            if (fgets(rest, sizeof rest, fp) == NULL) {
                break;
            }
        }
        fclose(fp);
    }
    return sum;
}

START_TEST(test_vcan_rx_overflow_counted)
{
    hal_socketcan_t tx, rx;
    open_bus(&tx, "vcan0", NULL, 0);
    open_bus(&rx, "vcan0", NULL, 0);
    const int small = 1; /* the kernel rounds it up to its minimum: a few frames */
    ck_assert_int_eq(setsockopt(hal_socketcan_fd(&rx), SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
    const unsigned n = 2000;
    unsigned sent = 0;
    const uint64_t backlog0 = backlog_drops();
    for (unsigned i = 0; i < n; i++) {
        hal_can_frame_t f = test_data_frame(0x200, 8, (uint8_t)i);
        if (hal_socketcan_ops.send(&tx, &f) == 0) {
            sent++;
        }
    }
    ck_assert_uint_gt(sent, 100u);
    hal_can_frame_t g;
    unsigned got = 0;
    while (hal_socketcan_ops.recv(&rx, &g, 0) == 1) {
        got++;
    }
    ck_assert_uint_gt(got, 0u);
    ck_assert_uint_lt(got, sent);
    /* SO_RXQ_OVFL reports the drops with the frames queued after them: one more frame. */
    hal_can_frame_t last = test_data_frame(0x201, 1, 0);
    ck_assert_int_eq(hal_socketcan_ops.send(&tx, &last), 0);
    ck_assert_int_eq(hal_socketcan_ops.recv(&rx, &g, 500 * MS), 1);
    ck_assert_uint_eq(g.id, 0x201u);
    hal_can_stats_t st = stats_of(&rx);
    ck_assert_uint_gt(st.rx_dropped, 0u);
    ck_assert_uint_eq(st.rx_frames, got + 1u);
    /* Every frame sent was either received or counted as dropped by this socket, unless the
     * kernel's backlog lost some on the way (then no more than it says it lost). */
    const uint64_t lost = backlog_drops() - backlog0;
    ck_assert_uint_le(st.rx_dropped + got, sent);
    ck_assert_uint_ge(st.rx_dropped + got + lost, sent);
    hal_socketcan_ops.close(&tx);
    hal_socketcan_ops.close(&rx);
}
END_TEST

START_TEST(test_vcan_wait_several_buses)
{
    hal_socketcan_t c0, c1, s1;
    open_bus(&c0, "vcan0", NULL, 0);
    open_bus(&c1, "vcan1", NULL, 0);
    open_bus(&s1, "vcan1", NULL, 0);
    hal_socketcan_t *const buses[2] = {&c0, &c1};
    uint32_t ready = 99u;
    ck_assert_int_eq(hal_socketcan_wait(buses, 2, 0, &ready), 0);
    ck_assert_uint_eq(ready, 0u);
    const int64_t t0 = hal_time_posix_now_ns();
    ck_assert_int_eq(hal_socketcan_wait(buses, 2, 30 * MS, &ready), 0);
    ck_assert_int_ge(hal_time_posix_now_ns() - t0, 30 * MS);
    hal_can_frame_t f = test_data_frame(0x080, 1, 7), g;
    ck_assert_int_eq(hal_socketcan_ops.send(&s1, &f), 0);
    ck_assert_int_eq(hal_socketcan_wait(buses, 2, 500 * MS, &ready), 1);
    ck_assert_uint_eq(ready, 2u); /* vcan1 only */
    ck_assert_int_eq(hal_socketcan_ops.recv(&c1, &g, 0), 1);
    ck_assert_uint_eq(g.id, 0x080u);
    ck_assert_uint_eq(g.data[0], 7u);
    ck_assert_int_eq(hal_socketcan_ops.recv(&c0, &g, 0), 0);
    /* recv's own timeout. */
    const int64_t t1 = hal_time_posix_now_ns();
    ck_assert_int_eq(hal_socketcan_ops.recv(&c0, &g, 25 * MS), 0);
    ck_assert_int_ge(hal_time_posix_now_ns() - t1, 25 * MS);
    hal_socketcan_t closed;
    memset(&closed, 0, sizeof closed);
    hal_socketcan_t *const bad[2] = {&c0, &closed};
    ck_assert_int_eq(hal_socketcan_wait(bad, 2, 0, &ready), -EINVAL);
    hal_socketcan_ops.close(&c0);
    hal_socketcan_ops.close(&c1);
    hal_socketcan_ops.close(&s1);
}
END_TEST

static Suite *socketcan_vcan_suite(void)
{
    Suite *s = suite_create("socketcan_vcan");
    TCase *tc = tcase_create("vcan");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_vcan_send_recv_two_sockets);
    tcase_add_test(tc, test_vcan_filter_drops_unlisted);
    tcase_add_test(tc, test_vcan_wrong_interface);
    tcase_add_test(tc, test_vcan_error_frames);
    tcase_add_test(tc, test_vcan_rx_overflow_counted);
    tcase_add_test(tc, test_vcan_wait_several_buses);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(socketcan_vcan_suite)
