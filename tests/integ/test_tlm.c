/* Check suite for the telemetry ring and publisher (firmware/linux/tlm_ring.c, tlm.c).
 * Runs without a network: LCM's in-process "memq://" provider. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "../unit/check_main.h"
#include "tlm.h"
#include "tlm_ring.h"

/* ---- counting allocations per thread --------------------------------------------------------
 * Normally the test program's own malloc family (calling glibc's) counts; under Address- or
 * ThreadSanitizer (which owns malloc) the sanitizer's allocation hook counts instead. */
static __thread volatile unsigned long n_alloc; /* volatile: the compiler assumes malloc touches no globals */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
/* from the sanitizer runtime (GCC does not install its header) */
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void *, size_t),
                                              void (*free_hook)(const volatile void *));
static void on_malloc(const volatile void *p, size_t n)
{
    (void)p;
    (void)n;
    n_alloc++;
}
static void on_free(const volatile void *p)
{
    (void)p;
}
__attribute__((constructor)) static void install_hooks(void)
{
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}
#else
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t m);
extern void *__libc_realloc(void *p, size_t n);
extern void __libc_free(void *p);
void *malloc(size_t n)
{
    n_alloc++;
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t m)
{
    n_alloc++;
    return __libc_calloc(n, m);
}
void *realloc(void *p, size_t n)
{
    n_alloc++;
    return __libc_realloc(p, n);
}
void free(void *p)
{
    __libc_free(p);
}
#endif

static void sleep_us(long us)
{
    struct timespec ts = {us / 1000000, (us % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

/* ---- the ring ----------------------------------------------------------------------------- */

START_TEST(ring_init_rejects_bad_shapes)
{
    static uint64_t mem[64];
    tlm_ring_t r;
    ck_assert_int_eq(tlm_ring_init(&r, mem, 3, 64), -EINVAL);  /* not a power of two */
    ck_assert_int_eq(tlm_ring_init(&r, mem, 1, 64), -EINVAL);
    ck_assert_int_eq(tlm_ring_init(&r, mem, 4, 8), -EINVAL);   /* no room for a payload */
    ck_assert_int_eq(tlm_ring_init(&r, mem, 4, 60), -EINVAL);  /* not a multiple of 8 */
    ck_assert_int_eq(tlm_ring_init(&r, (uint8_t *)mem + 4, 4, 64), -EINVAL); /* misaligned */
    ck_assert_int_eq(tlm_ring_init(&r, NULL, 4, 64), -EINVAL);
    ck_assert_int_eq(tlm_ring_init(&r, mem, 8, 64), 0);
}
END_TEST

START_TEST(ring_full_drops_and_counts)
{
    static uint64_t mem[8 * 32 / 8];
    tlm_ring_t r;
    ck_assert_int_eq(tlm_ring_init(&r, mem, 8, 32), 0); /* 24-byte payloads */
    uint8_t big[25] = {0};
    ck_assert_int_eq(tlm_ring_push(&r, 1, big, 25), -EMSGSIZE);
    for (uint32_t i = 0; i < 8; i++)
        ck_assert_int_eq(tlm_ring_push(&r, i, &i, sizeof i), 0);
    for (uint32_t i = 0; i < 5; i++)
        ck_assert_int_eq(tlm_ring_push(&r, 99, &i, sizeof i), -ENOSPC);
    ck_assert_ptr_null(tlm_ring_reserve(&r));
    ck_assert_uint_eq(tlm_ring_dropped(&r), 6);
    ck_assert_uint_eq(tlm_ring_pushed(&r), 8);
    ck_assert_uint_eq(tlm_ring_count(&r), 8);
    uint8_t small[2];
    uint32_t tag, v;
    ck_assert_int_eq(tlm_ring_pop(&r, &tag, small, sizeof small), -EMSGSIZE); /* stays */
    for (uint32_t i = 0; i < 8; i++) {
        ck_assert_int_eq(tlm_ring_pop(&r, &tag, &v, sizeof v), (int)sizeof v);
        ck_assert_uint_eq(tag, i);
        ck_assert_uint_eq(v, i);
    }
    ck_assert_int_eq(tlm_ring_pop(&r, &tag, &v, sizeof v), -EAGAIN);
    /* wraps around cleanly */
    for (uint32_t i = 100; i < 120; i++) {
        ck_assert_int_eq(tlm_ring_push(&r, i, &i, sizeof i), 0);
        ck_assert_int_eq(tlm_ring_pop(&r, &tag, &v, sizeof v), (int)sizeof v);
        ck_assert_uint_eq(v, i);
    }
}
END_TEST

#define CONC_N 400000u
#define CONC_SLOTS 64u
#define CONC_SLOT_BYTES 64u
typedef struct {
    tlm_ring_t ring;
    uint64_t mem[CONC_SLOTS * CONC_SLOT_BYTES / 8];
    int done;                 /* atomic */
    uint64_t refused;         /* producer's own count of refusals */
    uint64_t lost;            /* records it gave up on */
    uint64_t received, torn, out_of_order;
} conc_t;

static uint8_t pattern_byte(uint64_t i, uint32_t k)
{
    return (uint8_t)((i * 131u + k * 7u + (i >> 8)) & 0xFFu);
}

static void *producer(void *arg)
{
    conc_t *c = arg;
    uint8_t rec[CONC_SLOT_BYTES];
    for (uint64_t i = 0; i < CONC_N; i++) {
        uint32_t len = 8u + (uint32_t)(i % 49u); /* 8..56 bytes: the whole payload */
        memcpy(rec, &i, 8);
        for (uint32_t k = 8; k < len; k++)
            rec[k] = pattern_byte(i, k);
        /* Most records wait a little for room (so plenty get through); every 4th gives up at
         * once (so the drop path runs). Every refusal is counted by the ring as a drop. */
        int tries = i % 4u == 0u ? 1 : 200;
        if (i % 3u == 0u) {
            int err = -ENOSPC;
            /* cppcheck-suppress redundantInitialization ; err keeps -ENOSPC if no push ran */
            while (tries-- > 0 && (err = tlm_ring_push(&c->ring, (uint32_t)(i & 0xFFFFu), rec, len)) != 0) {
                c->refused++;
                sched_yield();
            }
            if (err != 0)
                c->lost++;
        } else { /* the zero-copy path */
            uint8_t *p = NULL;
            while (tries-- > 0 && (p = tlm_ring_reserve(&c->ring)) == NULL) {
                c->refused++;
                sched_yield();
            }
            if (p == NULL) {
                c->lost++;
                continue;
            }
            memcpy(p, rec, len);
            ck_assert_int_eq(tlm_ring_commit(&c->ring, (uint32_t)(i & 0xFFFFu), len), 0);
        }
    }
    __atomic_store_n(&c->done, 1, __ATOMIC_RELEASE);
    return NULL;
}

static void *consumer(void *arg)
{
    conc_t *c = arg;
    uint8_t rec[CONC_SLOT_BYTES];
    int64_t last = -1;
    for (;;) {
        uint32_t tag;
        int n = tlm_ring_pop(&c->ring, &tag, rec, sizeof rec);
        if (n == -EAGAIN) {
            if (__atomic_load_n(&c->done, __ATOMIC_ACQUIRE) && tlm_ring_count(&c->ring) == 0u)
                break;
            continue;
        }
        uint64_t i;
        memcpy(&i, rec, 8);
        int bad = n != (int)(8u + (uint32_t)(i % 49u)) || tag != (uint32_t)(i & 0xFFFFu);
        for (int k = 8; !bad && k < n; k++)
            bad = rec[k] != pattern_byte(i, (uint32_t)k);
        if (bad)
            c->torn++;
        if ((int64_t)i <= last)
            c->out_of_order++;
        last = (int64_t)i;
        c->received++;
        if (c->received % 2000u == 0u)
            sleep_us(200); /* fall behind now and then so the ring fills */
    }
    return NULL;
}

START_TEST(ring_concurrent_no_torn_records)
{
    static conc_t c;
    memset(&c, 0, sizeof c);
    ck_assert_int_eq(tlm_ring_init(&c.ring, c.mem, CONC_SLOTS, CONC_SLOT_BYTES), 0);
    pthread_t p, q;
    ck_assert_int_eq(pthread_create(&q, NULL, consumer, &c), 0);
    ck_assert_int_eq(pthread_create(&p, NULL, producer, &c), 0);
    pthread_join(p, NULL);
    pthread_join(q, NULL);
    ck_assert_uint_eq(c.torn, 0);
    ck_assert_uint_eq(c.out_of_order, 0);
    ck_assert_uint_eq(c.received, tlm_ring_pushed(&c.ring));
    ck_assert_uint_eq(c.received + c.lost, CONC_N);
    ck_assert_uint_eq(tlm_ring_dropped(&c.ring), c.refused);
    ck_assert_msg(c.refused > 0u, "the ring never filled: the drop path was not exercised");
    ck_assert_msg(c.lost > 0u, "no record was ever lost: the give-up path was not exercised");
    ck_assert_msg(c.received > CONC_N / 2u, "only %lu records got through",
                  (unsigned long)c.received);
}
END_TEST

/* ---- the telemetry context ---------------------------------------------------------------- */

static tlm_t tlm; /* large: static */

static void fill_joints(stride_joint_state *m, int64_t i)
{
    memset(m, 0, sizeof *m);
    m->utime = 1000000 + i;
    m->tick = i;
    m->t_s = (double)i * 0.001;
    for (int j = 0; j < 12; j++) {
        m->q_rad[j] = (double)i + 0.01 * j;
        m->tau_Nm[j] = -(double)j;
        m->mode[j] = (int8_t)(j % 4);
        m->fault[j] = j;
    }
}

START_TEST(put_path_does_not_allocate_and_counts_drops)
{
    tlm_config_t cfg;
    tlm_default_config(&cfg, 1000.0);
    cfg.url = "memq://";
    ck_assert_int_eq(tlm_open(&tlm, &cfg), 0);
    /* not started: nothing drains, so the ring fills */
    stride_joint_state js;
    stride_walk_state ws;
    stride_loop_timing lt;
    stride_can_stats cs;
    stride_sim_truth st;
    memset(&ws, 0, sizeof ws);
    memset(&lt, 0, sizeof lt);
    memset(&cs, 0, sizeof cs);
    memset(&st, 0, sizeof st);
    fill_joints(&js, 1);
    /* the counter sees allocations (else the check below would prove nothing) */
    unsigned long before = n_alloc;
    /* cppcheck-suppress unusedAllocatedMemory ; allocated only to see the counter count it */
    void *volatile probe = malloc(16);
    ck_assert_uint_eq(n_alloc, before + 1u);
    free(probe);
    before = n_alloc;
    int ok = 0, full = 0;
    for (int i = 0; i < 200; i++) {
        int r[6];
        r[0] = tlm_put_joint_state(&tlm, &js);
        r[1] = tlm_put_walk_state(&tlm, &ws);
        r[2] = tlm_put_loop_timing(&tlm, TLM_CH_TIMING, &lt);
        r[3] = tlm_put_can_stats(&tlm, &cs);
        r[4] = tlm_put_sim_truth(&tlm, &st);
        r[5] = tlm_put_event(&tlm, TLM_CH_EVENT, i, 0.001 * i, 1, 2, 3, -1, 0.5,
                             "a text longer than the limit of sixty-three bytes is cut, not refused");
        for (int k = 0; k < 6; k++) {
            if (r[k] == 0)
                ok++;
            else if (r[k] == -ENOSPC)
                full++;
            else
                ck_abort_msg("put %d returned %d", k, r[k]);
        }
    }
    ck_assert_uint_eq(n_alloc, before); /* 1200 encodes, no allocation */
    ck_assert_int_eq(ok, (int)TLM_RING_SLOTS);
    ck_assert_int_eq(full, 1200 - (int)TLM_RING_SLOTS);
    tlm_stats_t s;
    tlm_get_stats(&tlm, &s);
    ck_assert_uint_eq(s.dropped, (uint64_t)full);
    ck_assert_uint_eq(s.put, (uint64_t)ok);
    ck_assert_uint_eq(s.encode_errors, 0);
    ck_assert_int_eq(tlm_put_loop_timing(&tlm, TLM_CH_WALK, &lt), -EINVAL);
    /* due: joints every tick, walk every 10th, timing every 100th */
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_JOINTS, 7), 1);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_WALK, 7), 0);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_WALK, 70), 1);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_TIMING, 150), 0);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_TIMING, 300), 1);
    ck_assert_int_eq(tlm_cmd_poll(&tlm, NULL), -ENODEV); /* commands off */
    tlm_close(&tlm);
    /* a channel switched off refuses */
    cfg.rate_hz[TLM_CH_JOINTS] = 0.0;
    ck_assert_int_eq(tlm_open(&tlm, &cfg), 0);
    ck_assert_int_eq(tlm_put_joint_state(&tlm, &js), -ENODEV);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_JOINTS, 0), 0);
    tlm_close(&tlm);
    cfg.loop_rate_hz = (double)NAN;
    ck_assert_int_eq(tlm_open(&tlm, &cfg), -EINVAL);
    tlm_default_config(&cfg, 1000.0);
    cfg.url = "memq://";
    cfg.commands = 1; /* without limits */
    ck_assert_int_eq(tlm_open(&tlm, &cfg), -EINVAL);
}
END_TEST

START_TEST(rates_from_a_spec)
{
    tlm_config_t c, before;
    tlm_default_config(&c, 1000.0);
    ck_assert_int_eq(tlm_config_rates(&c, "joints=100,STRIDE_WALK=25,Timing=0"), 0);
    ck_assert_double_eq_tol(c.rate_hz[TLM_CH_JOINTS], 100.0, 1e-12);
    ck_assert_double_eq_tol(c.rate_hz[TLM_CH_WALK], 25.0, 1e-12);
    ck_assert_double_eq_tol(c.rate_hz[TLM_CH_TIMING], 0.0, 1e-12);
    ck_assert_double_eq_tol(c.rate_hz[TLM_CH_CAN], 10.0, 1e-12);
    before = c;
    const char *bad[] = {"JOINT=5", "JOINTS", "=5", "JOINTS=-1", "JOINTS=nan", "JOINTS=5x",
                         "JOINTS=5,,WALK=1", "WALK=1,BOGUS=2", "JOINTS=inf", "STRIDE_=1"};
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ck_assert_msg(tlm_config_rates(&c, bad[i]) == -EINVAL, "accepted '%s'", bad[i]);
        ck_assert_int_eq(memcmp(&c, &before, sizeof c), 0);
    }
    ck_assert_int_eq(tlm_config_rates(&c, NULL), 0);
    ck_assert_int_eq(tlm_config_rates(&c, ""), 0);
    ck_assert_int_eq(memcmp(&c, &before, sizeof c), 0);
    /* the rates take effect: joints every 10th tick, walk every 40th, timing off */
    c.url = "memq://";
    ck_assert_int_eq(tlm_open(&tlm, &c), 0);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_JOINTS, 20), 1);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_JOINTS, 21), 0);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_WALK, 80), 1);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_WALK, 60), 0);
    ck_assert_int_eq(tlm_due(&tlm, TLM_CH_TIMING, 0), 0);
    tlm_close(&tlm);
}
END_TEST

/* What the test's own subscriptions saw (handlers run in tlm's subscriber thread). */
static pthread_mutex_t seen_mu = PTHREAD_MUTEX_INITIALIZER;
static int n_joints, joints_bad;
static int64_t last_tick;
static int n_status;
static stride_command_status statuses[16];
static char status_text[16][64];

static void on_joints(const lcm_recv_buf_t *rb, const char *ch, const stride_joint_state *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    pthread_mutex_lock(&seen_mu);
    int64_t i = m->tick;
    int bad = i != last_tick + 1 || fabs(m->t_s - (double)i * 0.001) > 1e-12;
    for (int j = 0; j < 12; j++)
        bad |= fabs(m->q_rad[j] - ((double)i + 0.01 * j)) > 1e-12 || m->fault[j] != j;
    joints_bad += bad;
    last_tick = i;
    n_joints++;
    pthread_mutex_unlock(&seen_mu);
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const stride_command_status *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    pthread_mutex_lock(&seen_mu);
    if (n_status < 16) {
        statuses[n_status] = *m;
        snprintf(status_text[n_status], 64, "%s", m->reason_text);
        statuses[n_status].reason_text = status_text[n_status];
    }
    n_status++;
    pthread_mutex_unlock(&seen_mu);
}

static int wait_for(int *counter, int want)
{
    for (int k = 0; k < 500; k++) {
        pthread_mutex_lock(&seen_mu);
        int n = *counter;
        pthread_mutex_unlock(&seen_mu);
        if (n >= want)
            return n;
        sleep_us(10000);
    }
    return -1;
}

static void send_command(lcm_t *lcm, int64_t seq, int8_t kind, double len)
{
    stride_command c;
    memset(&c, 0, sizeof c);
    c.seq = seq;
    c.kind = kind;
    c.n_steps = 2;
    c.step_length_m[0] = len;
    c.step_length_m[1] = 0.1;
    c.step_turn_rad[1] = 0.05;
    ck_assert_int_eq(stride_command_publish(lcm, TLM_CMD_CHANNEL, &c), 0);
}

START_TEST(publish_and_commands_end_to_end)
{
    tlm_config_t cfg;
    tlm_default_config(&cfg, 1000.0);
    cfg.url = "memq://";
    cfg.commands = 1;
    gait_params_t g;
    memset(&g, 0, sizeof g);
    g.t_single_s = 0.4;
    g.t_double_s = 0.1;
    g.max_length_m = 0.3;
    g.max_lateral_m = 0.1;
    g.max_turn_rad = 0.4;
    ck_assert_int_eq(cmd_limits_from_gait(&g, 20.0, 5.0, &cfg.cmd_limits), 0);
    ck_assert_int_eq(tlm_open(&tlm, &cfg), 0);
    lcm_t *lcm = tlm_lcm(&tlm);
    last_tick = -1;
    stride_joint_state_subscription_t *sub_j =
        stride_joint_state_subscribe(lcm, "STRIDE_JOINTS", on_joints, NULL);
    stride_command_status_subscription_t *sub_s =
        stride_command_status_subscribe(lcm, "STRIDE_CMD_STATUS", on_status, NULL);
    ck_assert_ptr_nonnull(sub_j);
    ck_assert_ptr_nonnull(sub_s);
    ck_assert_int_eq(tlm_start(&tlm), 0);
    ck_assert_int_eq(tlm_start(&tlm), -EINVAL);

    stride_joint_state js;
    for (int64_t i = 0; i < 300; i++) {
        fill_joints(&js, i);
        ck_assert_int_eq(tlm_put_joint_state(&tlm, &js), 0);
        if (i % 50 == 0)
            sleep_us(2000);
    }
    ck_assert_int_eq(wait_for(&n_joints, 300), 300);
    ck_assert_int_eq(joints_bad, 0);

    tlm_set_time(&tlm, 2.0);
    cmd_t got;
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 0);
    send_command(lcm, 1, 1, 0.2);                 /* good */
    ck_assert_int_eq(wait_for(&n_status, 1), 1);
    send_command(lcm, 2, 1, (double)NAN);         /* NaN */
    ck_assert_int_eq(wait_for(&n_status, 2), 2);
    send_command(lcm, 1, 1, 0.2);                 /* replay */
    ck_assert_int_eq(wait_for(&n_status, 3), 3);
    uint8_t garbage[13] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
    ck_assert_int_eq(lcm_publish(lcm, TLM_CMD_CHANNEL, garbage, sizeof garbage), 0);
    ck_assert_int_eq(wait_for(&n_status, 4), 4);
    send_command(lcm, 5, 1, 5.0);                 /* outside the envelope */
    ck_assert_int_eq(wait_for(&n_status, 5), 5);
    send_command(lcm, 7, 3, 0.0);                 /* stop, after a gap */
    ck_assert_int_eq(wait_for(&n_status, 6), 6);

    pthread_mutex_lock(&seen_mu);
    ck_assert_int_eq(statuses[0].accepted, 1);
    ck_assert_int_eq(statuses[0].seq, 1);
    ck_assert_int_eq(statuses[1].accepted, 0);
    ck_assert_int_eq(statuses[1].reason_code, CMD_R_NONFINITE);
    ck_assert_int_eq(statuses[1].reason, -EINVAL);
    ck_assert_int_eq(statuses[2].reason_code, CMD_R_REPLAY);
    ck_assert_int_eq(statuses[3].reason_code, CMD_R_MALFORMED);
    ck_assert_int_eq(statuses[3].seq, -1);
    ck_assert_int_eq(statuses[4].reason_code, CMD_R_RANGE);
    ck_assert_int_eq(statuses[5].accepted, 1);
    ck_assert_int_eq(statuses[5].seq_jump, 1);
    ck_assert_int_eq(statuses[5].last_seq, 7);
    ck_assert_int_eq(statuses[5].n_rejected, 4);
    ck_assert_int_eq(statuses[5].n_by_reason[CMD_R_MALFORMED], 1);
    ck_assert_str_eq(statuses[1].reason_text, cmd_reason_str(CMD_R_NONFINITE));
    pthread_mutex_unlock(&seen_mu);

    /* 200 more malformed messages: random bytes, and real commands cut short or padded (the
     * fingerprint is right, the length is not): each answered as malformed, none reaches the
     * loop */
    uint8_t buf[1024], good[1024];
    stride_command gc;
    memset(&gc, 0, sizeof gc);
    gc.seq = 99;
    gc.kind = 1;
    gc.n_steps = 1;
    int glen = stride_command_encode(good, 0, (int)sizeof good, &gc);
    ck_assert_int_gt(glen, 16);
    uint32_t x = 12345u;
    for (int i = 0; i < 200; i++) {
        x = x * 1103515245u + 12345u;
        unsigned len;
        if (i % 3 == 0) { /* random */
            len = 1u + (x >> 8) % 300u;
            for (unsigned k = 0; k < len; k++) {
                x = x * 1103515245u + 12345u;
                buf[k] = (uint8_t)(x >> 16);
            }
        } else if (i % 3 == 1) { /* cut short */
            len = 8u + (x >> 8) % (unsigned)(glen - 8);
            memcpy(buf, good, len);
        } else { /* padded */
            len = (unsigned)glen + 1u + (x >> 8) % 64u;
            memcpy(buf, good, (size_t)glen);
            memset(buf + glen, 0xAB, len - (unsigned)glen);
        }
        ck_assert_int_eq(lcm_publish(lcm, TLM_CMD_CHANNEL, buf, len), 0);
    }
    ck_assert_int_eq(wait_for(&n_status, 206), 206);
    pthread_mutex_lock(&seen_mu);
    ck_assert_int_eq(n_status, 206);
    pthread_mutex_unlock(&seen_mu);

    /* exactly the two accepted commands reach the loop, in order */
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 1);
    ck_assert_int_eq(got.seq, 1);
    ck_assert_int_eq(got.kind, CMD_KIND_STEPS);
    ck_assert_int_eq(got.n_steps, 2);
    ck_assert_double_eq_tol(got.steps[0].length_m, 0.2, 1e-15);
    ck_assert_double_eq_tol(got.steps[1].turn_rad, 0.05, 1e-15);
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 1);
    ck_assert_int_eq(got.seq, 7);
    ck_assert_int_eq(got.kind, CMD_KIND_STOP);
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 0);

    tlm_stats_t s;
    tlm_get_stats(&tlm, &s);
    ck_assert_uint_eq(s.cmd_received, 206);
    ck_assert_uint_eq(s.cmd_accepted, 2);
    ck_assert_uint_eq(s.cmd_rejected, 204);
    ck_assert_uint_eq(tlm.validator.n_by_reason[CMD_R_MALFORMED], 201);
    ck_assert_int_eq(tlm.validator.last_seq, 7);
    ck_assert_uint_eq(s.dropped, 0);
    ck_assert_uint_eq(s.publish_errors, 0);
    ck_assert_uint_ge(s.published, 300 + 206);
    stride_joint_state_unsubscribe(lcm, sub_j);
    stride_command_status_unsubscribe(lcm, sub_s);
    tlm_close(&tlm);
    tlm_close(&tlm); /* twice is harmless */
}
END_TEST

static Suite *tlm_suite(void)
{
    Suite *s = suite_create("tlm");
    TCase *tc = tcase_create("ring");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, ring_init_rejects_bad_shapes);
    tcase_add_test(tc, ring_full_drops_and_counts);
    tcase_add_test(tc, ring_concurrent_no_torn_records);
    suite_add_tcase(s, tc);
    tc = tcase_create("publisher");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, put_path_does_not_allocate_and_counts_drops);
    tcase_add_test(tc, rates_from_a_spec);
    tcase_add_test(tc, publish_and_commands_end_to_end);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(tlm_suite)
