/* Check suite: the in-memory CAN bus used across two threads (hal/mem/hal_membus.h: each endpoint
 * owned by one thread, rings single-producer / single-consumer).
 *
 * In tests/integ rather than tests/unit because the unit suites also run under qemu-aarch64,
 * where qemu-user 7.2 on this machine hangs in pthread_create (seen with a bare five-line
 * pthread program); natively it runs here, and under ThreadSanitizer without a report. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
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

/* Two threads, many frames in flight: the producer (the "drives" thread) streams N numbered
 * frames in bursts as long as its window allows; the consumer (the main thread, the controller)
 * drains them concurrently and returns a credit frame (how many it has taken) every
 * STREAM_ACK_EVERY frames. The window is the ring's length, so a correct bus never drops: the
 * consumer must see every number once, in order, with its payload intact. */
#define STREAM_N 50000u
#define STREAM_ACK_EVERY 16u
#define STREAM_ACK_ID 0x200u

typedef struct {
    hal_membus_ep_t *ep;
    uint32_t sent;  /* frames sent (producer thread only) */
    uint32_t acked; /* frames the consumer said it took (producer thread only) */
    int error;      /* a failed send or receive in the producer (its negative errno) */
} stream_arg_t;

static void put_u32(uint8_t *d, uint32_t v)
{
    for (unsigned b = 0; b < 4u; b++) {
        d[b] = (uint8_t)(v >> (8u * b));
    }
}

static uint32_t get_u32(const uint8_t *d)
{
    uint32_t v = 0;
    for (unsigned b = 0; b < 4u; b++) {
        v |= (uint32_t)d[b] << (8u * b);
    }
    return v;
}

/* Frame number seq: id 1..12, bytes 0-3 the number, 4-7 its complement. */
static hal_can_frame_t stream_frame(uint32_t seq)
{
    hal_can_frame_t f = test_data_frame(1u + (seq % 12u), 8, 0u);
    put_u32(&f.data[0], seq);
    put_u32(&f.data[4], ~seq);
    return f;
}

static void *producer_thread(void *p)
{
    stream_arg_t *a = p;
    hal_can_frame_t f;
    while (a->sent < STREAM_N) {
        /* Wait for credit only when the window is full; otherwise just collect what came. */
        int64_t wait_ns = (a->sent - a->acked >= HAL_MEMBUS_RING_LEN) ? 2000000000 : 0;
        int r;
        while ((r = hal_membus_ops.recv(a->ep, &f, wait_ns)) == 1) {
            if (f.id == STREAM_ACK_ID) {
                a->acked = get_u32(f.data);
            }
            wait_ns = 0;
        }
        if (r < 0) {
            a->error = r;
            return NULL;
        }
        if (a->sent - a->acked >= HAL_MEMBUS_RING_LEN) {
            a->error = -ETIMEDOUT; /* no credit for 2 s: the consumer stopped */
            return NULL;
        }
        while (a->sent < STREAM_N && a->sent - a->acked < HAL_MEMBUS_RING_LEN) {
            const hal_can_frame_t out = stream_frame(a->sent);
            r = hal_membus_ops.send(a->ep, &out);
            if (r != 0) {
                a->error = r;
                return NULL;
            }
            a->sent++;
        }
    }
    return NULL;
}

START_TEST(test_stream_in_order)
{
    hal_membus_t m;
    hal_membus_init(&m);
    static hal_membus_ep_t ctl, drv;
    open_ep(&ctl, &m);
    open_ep(&drv, &m);
    stream_arg_t arg = {&drv, 0u, 0u, 0};
    pthread_t th;
    ck_assert_int_eq(pthread_create(&th, NULL, producer_thread, &arg), 0);
    uint32_t got = 0;        /* frames the consumer really received */
    uint32_t max_queued = 0; /* most frames seen waiting in the ring at once */
    while (got < STREAM_N) {
        hal_can_frame_t g;
        const int r = hal_membus_ops.recv(&ctl, &g, 2000000000);
        ck_assert_msg(r == 1, "recv returned %d after %u of %u frames", r, got, STREAM_N);
        const uint32_t queued = hal_membus_pending(&ctl) + 1u;
        max_queued = queued > max_queued ? queued : max_queued;
        const uint32_t seq = get_u32(&g.data[0]);
        ck_assert_msg(seq == got, "frame %u arrived where %u was due", seq, got);
        ck_assert_uint_eq(get_u32(&g.data[4]), ~seq);
        ck_assert_uint_eq(g.id, 1u + (seq % 12u));
        ck_assert_uint_eq(g.len, 8u);
        got++;
        if (got % STREAM_ACK_EVERY == 0u || got == STREAM_N) {
            hal_can_frame_t ack = test_data_frame(STREAM_ACK_ID, 4, 0u);
            put_u32(ack.data, got);
            ck_assert_int_eq(hal_membus_ops.send(&ctl, &ack), 0);
        }
    }
    pthread_join(th, NULL);
    ck_assert_int_eq(arg.error, 0);
    ck_assert_uint_eq(arg.sent, STREAM_N);
    ck_assert_uint_eq(got, STREAM_N);
    ck_assert_uint_eq(hal_membus_pending(&ctl), 0u); /* nothing beyond the N frames */
    /* Many frames were in flight at once, not one at a time (the ring fills: 64 seen here). */
    ck_assert_msg(max_queued >= HAL_MEMBUS_RING_LEN / 4u, "at most %u frames queued at once",
                  max_queued);
    hal_can_stats_t st;
    ck_assert_int_eq(hal_membus_ops.stats(&ctl, &st), 0);
    ck_assert_uint_eq(st.rx_dropped, 0u);
    ck_assert_uint_eq(st.rx_frames, STREAM_N);
    ck_assert_uint_eq(st.tx_frames, (STREAM_N + STREAM_ACK_EVERY - 1u) / STREAM_ACK_EVERY);
    ck_assert_int_eq(hal_membus_ops.stats(&drv, &st), 0);
    ck_assert_uint_eq(st.tx_frames, STREAM_N);
    ck_assert_uint_eq(st.rx_dropped, 0u);
}
END_TEST

static Suite *membus_threads_suite(void)
{
    Suite *s = suite_create("membus_threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_stream_in_order);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(membus_threads_suite)
