/* stride — LCM telemetry ring, publisher and command subscriber (tlm.h). */
#define _GNU_SOURCE
#include "tlm.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#define TLM_CH_CMD_STATUS_NAME "STRIDE_CMD_STATUS"

static const char *const channel_names[TLM_CH_COUNT] = {
    "STRIDE_JOINTS", "STRIDE_WALK",       "STRIDE_TIMING",     "STRIDE_CAN",       "STRIDE_EVENT",
    "STRIDE_CMD_STATUS", "STRIDE_SIM_TRUTH", "STRIDE_SIM_TIMING", "STRIDE_SIM_EVENT",
};

const char *tlm_channel_name(tlm_channel_t ch)
{
    if ((unsigned)ch >= (unsigned)TLM_CH_COUNT)
        return NULL;
    return channel_names[ch];
}

int64_t tlm_utime_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

void tlm_default_config(tlm_config_t *c, double loop_rate_hz)
{
    memset(c, 0, sizeof *c);
    c->url = NULL;
    c->loop_rate_hz = loop_rate_hz;
    c->loop_cpu = -1;
    c->rate_hz[TLM_CH_JOINTS] = loop_rate_hz;
    c->rate_hz[TLM_CH_WALK] = 100.0;
    c->rate_hz[TLM_CH_TIMING] = 10.0;
    c->rate_hz[TLM_CH_CAN] = 10.0;
    c->rate_hz[TLM_CH_EVENT] = loop_rate_hz;
    c->rate_hz[TLM_CH_CMD_STATUS] = loop_rate_hz;
    c->rate_hz[TLM_CH_SIM_TRUTH] = loop_rate_hz;
    c->rate_hz[TLM_CH_SIM_TIMING] = 10.0;
    c->rate_hz[TLM_CH_SIM_EVENT] = loop_rate_hz;
    c->commands = 0;
}

static int name_is(const char *a, size_t n, const char *b)
{
    for (size_t i = 0; i < n; i++) {
        char x = a[i], y = b[i];
        if (x >= 'a' && x <= 'z')
            x = (char)(x - 'a' + 'A');
        if (y == '\0' || x != y)
            return 0;
    }
    return b[n] == '\0';
}

int tlm_config_rates(tlm_config_t *c, const char *spec)
{
    if (c == NULL)
        return -EINVAL;
    if (spec == NULL)
        return 0;
    double rate[TLM_CH_COUNT];
    memcpy(rate, c->rate_hz, sizeof rate);
    const char *p = spec;
    while (*p != '\0') {
        const char *eq = strchr(p, '=');
        if (eq == NULL || eq == p)
            return -EINVAL;
        size_t n = (size_t)(eq - p);
        int ch = -1;
        for (unsigned i = 0; i < TLM_CH_COUNT; i++)
            if (name_is(p, n, channel_names[i]) || name_is(p, n, channel_names[i] + 7))
                ch = (int)i;
        if (ch < 0)
            return -EINVAL;
        char *end;
        errno = 0;
        double hz = strtod(eq + 1, &end);
        if (errno != 0 || end == eq + 1 || !isfinite(hz) || hz < 0.0 || (*end != ',' && *end != '\0'))
            return -EINVAL;
        rate[ch] = hz;
        p = *end == ',' ? end + 1 : end;
    }
    memcpy(c->rate_hz, rate, sizeof rate);
    return 0;
}

/* Encoders with one signature, so the put path is one function. */
typedef int (*enc_fn)(void *buf, int maxlen, const void *msg);
#define ENC(type)                                                          \
    static int enc_##type(void *buf, int maxlen, const void *msg)          \
    {                                                                      \
        return stride_##type##_encode(buf, 0, maxlen, (const stride_##type *)msg); \
    }
ENC(joint_state)
ENC(walk_state)
ENC(loop_timing)
ENC(can_stats)
ENC(event)
ENC(sim_truth)

/* Compute every type hash once, outside the loop (the generated code caches it in a plain
 * static, which is not safe to fill from two threads at once). */
static void prime_hashes(void)
{
    (void)__stride_joint_state_get_hash();
    (void)__stride_walk_state_get_hash();
    (void)__stride_loop_timing_get_hash();
    (void)__stride_can_stats_get_hash();
    (void)__stride_event_get_hash();
    (void)__stride_sim_truth_get_hash();
    (void)__stride_command_get_hash();
    (void)__stride_command_status_get_hash();
}

static int valid_limits(const cmd_limits_t *l)
{
    return isfinite(l->max_length_m) && isfinite(l->max_lateral_m) && isfinite(l->max_turn_rad) &&
           isfinite(l->step_period_s) && isfinite(l->rate_per_s) && isfinite(l->burst) &&
           l->max_length_m >= 0.0 && l->max_lateral_m >= 0.0 && l->max_turn_rad >= 0.0 &&
           l->step_period_s > 0.0 && l->rate_per_s > 0.0 && l->burst >= 1.0;
}

int tlm_open(tlm_t *t, const tlm_config_t *cfg)
{
    if (t == NULL || cfg == NULL || !isfinite(cfg->loop_rate_hz) || cfg->loop_rate_hz <= 0.0)
        return -EINVAL;
    uint32_t every[TLM_CH_COUNT];
    for (unsigned i = 0; i < TLM_CH_COUNT; i++) {
        double r = cfg->rate_hz[i];
        if (isnan(r))
            return -EINVAL;
        if (r <= 0.0) {
            every[i] = 0;
        } else if (r >= cfg->loop_rate_hz) {
            every[i] = 1;
        } else {
            double n = floor(cfg->loop_rate_hz / r + 0.5);
            every[i] = n > 4e9 ? 4000000000u : (uint32_t)n;
        }
    }
    if (cfg->commands && !valid_limits(&cfg->cmd_limits))
        return -EINVAL;
    if (cfg->commands && tlm_cmd_policy(cfg->url, cfg->auth, 1) != 0)
        return -EPERM;

    memset(t, 0, sizeof *t);
    t->cfg = *cfg;
    memcpy(t->every, every, sizeof every);
    if (tlm_ring_init(&t->ring, t->ring_mem, TLM_RING_SLOTS, TLM_SLOT_BYTES) != 0 ||
        tlm_ring_init(&t->cmd_ring, t->cmd_mem, TLM_CMD_SLOTS, TLM_CMD_SLOT_BYTES) != 0)
        return -EINVAL;
    prime_hashes();
    cmd_validator_init(&t->validator, &cfg->cmd_limits, 0.0);
    const char *url = cfg->url != NULL ? cfg->url : TLM_DEFAULT_URL;
    lcm_t *lcm = lcm_create(url);
    if (lcm == NULL) {
        tlm_key_wipe(&t->cfg.key);
        return -EIO;
    }
    t->lcm = lcm;
    t->lcm_sub = lcm;
    /* Commands over udpm get their own instance with a large receive buffer: its socket sees
     * every packet of the multicast group (our own 1 kHz telemetry included), and a busy machine
     * may not run the reader for a while. Other providers (memq) share the one instance. */
    if (cfg->commands && strncmp(url, "udpm://", 7) == 0 && strstr(url, "recv_buf_size") == NULL) {
        char sub_url[512];
        int n = snprintf(sub_url, sizeof sub_url, "%s%crecv_buf_size=%u", url,
                         strchr(url, '?') != NULL ? '&' : '?', TLM_CMD_RECV_BUF_BYTES);
        lcm_t *sub = (n > 0 && (size_t)n < sizeof sub_url) ? lcm_create(sub_url) : NULL;
        if (sub == NULL) {
            lcm_destroy(lcm);
            t->lcm = t->lcm_sub = NULL;
            tlm_key_wipe(&t->cfg.key);
            return -EIO;
        }
        t->lcm_sub = sub;
    }
    t->open = 1;
    return 0;
}

int tlm_due(const tlm_t *t, tlm_channel_t ch, uint64_t tick)
{
    if (t == NULL || !t->open || (unsigned)ch >= (unsigned)TLM_CH_COUNT || t->every[ch] == 0u)
        return 0;
    return tick % t->every[ch] == 0u;
}

static int put(tlm_t *t, tlm_channel_t ch, enc_fn enc, const void *msg)
{
    if (t == NULL || !t->open || (unsigned)ch >= (unsigned)TLM_CH_COUNT || t->every[ch] == 0u)
        return -ENODEV;
    void *slot = tlm_ring_reserve(&t->ring);
    if (slot == NULL)
        return -ENOSPC;
    int n = enc(slot, (int)TLM_RING_PAYLOAD(TLM_SLOT_BYTES), msg);
    if (n < 0) {
        __atomic_add_fetch(&t->encode_errors, 1u, __ATOMIC_RELAXED);
        return -EMSGSIZE;
    }
    int err = tlm_ring_commit(&t->ring, (uint32_t)ch, (uint32_t)n);
    if (err != 0)
        __atomic_add_fetch(&t->encode_errors, 1u, __ATOMIC_RELAXED);
    return err;
}

int tlm_put_joint_state(tlm_t *t, const stride_joint_state *m)
{
    return put(t, TLM_CH_JOINTS, enc_joint_state, m);
}

int tlm_put_walk_state(tlm_t *t, const stride_walk_state *m)
{
    return put(t, TLM_CH_WALK, enc_walk_state, m);
}

int tlm_put_loop_timing(tlm_t *t, tlm_channel_t ch, const stride_loop_timing *m)
{
    if (ch != TLM_CH_TIMING && ch != TLM_CH_SIM_TIMING)
        return -EINVAL;
    return put(t, ch, enc_loop_timing, m);
}

int tlm_put_can_stats(tlm_t *t, const stride_can_stats *m)
{
    return put(t, TLM_CH_CAN, enc_can_stats, m);
}

int tlm_put_sim_truth(tlm_t *t, const stride_sim_truth *m)
{
    return put(t, TLM_CH_SIM_TRUTH, enc_sim_truth, m);
}

int tlm_put_event(tlm_t *t, tlm_channel_t ch, int64_t tick, double t_s, int8_t severity,
                  int32_t code, int8_t joint, int8_t bus, double value, const char *text)
{
    if (ch != TLM_CH_EVENT && ch != TLM_CH_SIM_EVENT)
        return -EINVAL;
    char buf[TLM_TEXT_MAX];
    size_t n = 0;
    if (text != NULL)
        while (n < TLM_TEXT_MAX - 1u && text[n] != '\0') {
            buf[n] = text[n];
            n++;
        }
    buf[n] = '\0';
    stride_event e;
    e.utime = tlm_utime_now();
    e.tick = tick;
    e.t_s = isfinite(t_s) ? t_s : 0.0;
    e.severity = severity;
    e.code = code;
    e.joint = joint;
    e.bus = bus;
    e.value = isfinite(value) ? value : 0.0;
    e.text = buf;
    return put(t, ch, enc_event, &e);
}

void tlm_set_time(tlm_t *t, double t_s)
{
    uint64_t bits;
    memcpy(&bits, &t_s, sizeof bits);
    __atomic_store_n(&t->t_bits, bits, __ATOMIC_RELAXED);
}

static double get_time(tlm_t *t)
{
    uint64_t bits = __atomic_load_n(&t->t_bits, __ATOMIC_RELAXED);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

int tlm_cmd_poll(tlm_t *t, cmd_t *out)
{
    if (t == NULL || !t->open || !t->cfg.commands)
        return -ENODEV;
    int n = tlm_ring_pop(&t->cmd_ring, NULL, out, (uint32_t)sizeof *out);
    return n == (int)sizeof *out ? 1 : 0;
}

void tlm_get_stats(const tlm_t *t, tlm_stats_t *out)
{
    memset(out, 0, sizeof *out);
    out->put = tlm_ring_pushed(&t->ring);
    out->dropped = tlm_ring_dropped(&t->ring);
    out->encode_errors = __atomic_load_n(&t->encode_errors, __ATOMIC_RELAXED);
    out->published = __atomic_load_n(&t->published, __ATOMIC_RELAXED);
    out->publish_errors = __atomic_load_n(&t->publish_errors, __ATOMIC_RELAXED);
    out->cmd_received = __atomic_load_n(&t->cmd_received, __ATOMIC_RELAXED);
    out->cmd_accepted = __atomic_load_n(&t->cmd_accepted, __ATOMIC_RELAXED);
    out->cmd_rejected = __atomic_load_n(&t->cmd_rejected, __ATOMIC_RELAXED);
    out->cmd_ring_full = __atomic_load_n(&t->cmd_ring_full, __ATOMIC_RELAXED);
    out->cmd_unsigned = __atomic_load_n(&t->cmd_auth[0], __ATOMIC_RELAXED);
    out->cmd_other_key = __atomic_load_n(&t->cmd_auth[1], __ATOMIC_RELAXED);
    out->cmd_bad_mac = __atomic_load_n(&t->cmd_auth[2], __ATOMIC_RELAXED);
}

void *tlm_lcm(tlm_t *t)
{
    return t->lcm;
}

/* ---- the publisher thread ---------------------------------------------------------------- */

static void *publisher_main(void *arg)
{
    tlm_t *t = arg;
    lcm_t *lcm = t->lcm;
    for (;;) {
        const tlm_ring_rec_t *rec = tlm_ring_peek(&t->ring);
        if (rec == NULL) {
            if (!__atomic_load_n(&t->running, __ATOMIC_ACQUIRE)) {
                /* one last look: the producer may have put something just before stopping */
                if (tlm_ring_peek(&t->ring) == NULL)
                    break;
                continue;
            }
            struct timespec ts = {0, 500000};
            nanosleep(&ts, NULL);
            continue;
        }
        const char *name = tlm_channel_name((tlm_channel_t)rec->tag);
        if (name != NULL && lcm_publish(lcm, name, rec + 1, rec->len) == 0)
            __atomic_add_fetch(&t->published, 1u, __ATOMIC_RELAXED);
        else
            __atomic_add_fetch(&t->publish_errors, 1u, __ATOMIC_RELAXED);
        tlm_ring_release(&t->ring);
    }
    return NULL;
}

/* ---- the command subscriber -------------------------------------------------------------- */

static void answer(tlm_t *t, int64_t seq, int32_t kind, const cmd_verdict_t *vd)
{
    char text[TLM_TEXT_MAX];
    snprintf(text, sizeof text, "%s", cmd_reason_str(vd->reason));
    stride_command_status st;
    memset(&st, 0, sizeof st);
    st.utime = tlm_utime_now();
    st.seq = seq;
    st.kind = (int8_t)(kind >= -128 && kind <= 127 ? kind : -1);
    st.accepted = vd->reason == CMD_R_OK;
    st.reason = vd->err;
    st.reason_code = (int32_t)vd->reason;
    st.reason_text = text;
    st.seq_jump = (int8_t)vd->seq_jump;
    st.last_seq = t->validator.last_seq;
    st.n_accepted = (int64_t)t->validator.n_accepted;
    st.n_rejected = (int64_t)t->validator.n_rejected;
    for (unsigned i = 0; i < CMD_R_NUM && i < 16u; i++)
        st.n_by_reason[i] = (int64_t)t->validator.n_by_reason[i];
    /* Published from this (non-RT) thread: the telemetry ring has one producer, the loop. */
    uint8_t buf[TLM_SLOT_BYTES];
    int n = stride_command_status_encode(buf, 0, (int)sizeof buf, &st);
    if (n < 0) {
        __atomic_add_fetch(&t->encode_errors, 1u, __ATOMIC_RELAXED);
    } else if (t->every[TLM_CH_CMD_STATUS] != 0u) {
        if (lcm_publish(t->lcm, TLM_CH_CMD_STATUS_NAME, buf, (unsigned)n) == 0)
            __atomic_add_fetch(&t->published, 1u, __ATOMIC_RELAXED);
        else
            __atomic_add_fetch(&t->publish_errors, 1u, __ATOMIC_RELAXED);
    }
}

void tlm_cmd_from_msg(const stride_command *m, cmd_t *out)
{
    memset(out, 0, sizeof *out);
    out->seq = m->seq;
    out->kind = m->kind;
    out->n_steps = m->n_steps;
    for (unsigned i = 0; i < CMD_MAX_STEPS; i++) {
        out->steps[i].length_m = m->step_length_m[i];
        out->steps[i].lateral_m = m->step_lateral_m[i];
        out->steps[i].turn_rad = m->step_turn_rad[i];
        out->steps[i].dz_m = m->step_dz_m[i];
        out->steps[i].pitch_rad = m->step_pitch_rad[i];
        out->steps[i].roll_rad = m->step_roll_rad[i];
    }
    out->vx_mps = m->vx_mps;
    out->vy_mps = m->vy_mps;
    out->yaw_rate_rad_s = m->yaw_rate_rad_s;
}

static void on_command(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    tlm_t *t = user;
    __atomic_add_fetch(&t->cmd_received, 1u, __ATOMIC_RELAXED);
    stride_command m;
    memset(&m, 0, sizeof m);
    cmd_verdict_t vd;
    memset(&vd, 0, sizeof vd);
    if (rbuf->data_size > (uint32_t)INT32_MAX ||
        stride_command_decode(rbuf->data, 0, (int)rbuf->data_size, &m) != (int)rbuf->data_size) {
        cmd_count_malformed(&t->validator);
        vd.reason = CMD_R_MALFORMED;
        vd.err = -EBADMSG;
        __atomic_add_fetch(&t->cmd_rejected, 1u, __ATOMIC_RELAXED);
        answer(t, -1, -1, &vd);
        return;
    }
    /* The MAC before anything else looks at the command: a refusal moves only the counters. */
    if (t->cfg.auth) {
        cmd_reason_t r = tlm_cmd_verify(&t->cfg.key, &m);
        if (r != CMD_R_OK) {
            (void)cmd_count_refused(&t->validator, r);
            __atomic_add_fetch(&t->cmd_auth[r == CMD_R_UNSIGNED ? 0 : r == CMD_R_KEY ? 1 : 2], 1u,
                               __ATOMIC_RELAXED);
            __atomic_add_fetch(&t->cmd_rejected, 1u, __ATOMIC_RELAXED);
            vd.reason = r;
            vd.err = tlm_auth_errno(r);
            answer(t, m.seq, m.kind, &vd);
            stride_command_decode_cleanup(&m);
            return;
        }
    }
    cmd_t in, ok;
    tlm_cmd_from_msg(&m, &in);
    stride_command_decode_cleanup(&m);

    /* The loop must have room before the command counts as accepted: a full command ring is a
     * refusal that leaves the validator as it was. */
    if (tlm_ring_count(&t->cmd_ring) >= TLM_CMD_SLOTS) {
        __atomic_add_fetch(&t->cmd_ring_full, 1u, __ATOMIC_RELAXED);
        __atomic_add_fetch(&t->cmd_rejected, 1u, __ATOMIC_RELAXED);
        t->validator.n_seen++;
        t->validator.n_rejected++;
        t->validator.n_by_reason[CMD_R_RATE]++;
        vd.reason = CMD_R_RATE;
        vd.err = -EBUSY;
        answer(t, in.seq, in.kind, &vd);
        return;
    }
    int err = cmd_validate(&t->validator, &t->cfg.cmd_limits, &in, get_time(t), &ok, &vd);
    if (err == 0) {
        /* Cannot fail: we are the only producer and checked for room above. */
        if (tlm_ring_push(&t->cmd_ring, 0u, &ok, (uint32_t)sizeof ok) == 0)
            __atomic_add_fetch(&t->cmd_accepted, 1u, __ATOMIC_RELAXED);
    } else {
        __atomic_add_fetch(&t->cmd_rejected, 1u, __ATOMIC_RELAXED);
    }
    answer(t, in.seq, in.kind, &vd);
}

static void *subscriber_main(void *arg)
{
    tlm_t *t = arg;
    lcm_t *lcm = t->lcm_sub;
    int fd = lcm_get_fileno(lcm);
    while (__atomic_load_n(&t->running, __ATOMIC_ACQUIRE)) {
        struct pollfd p = {fd, POLLIN, 0};
        int n = poll(&p, 1, 50);
        /* dispatch everything that is waiting before sleeping again */
        while (n > 0 && (p.revents & POLLIN)) {
            lcm_handle(lcm);
            n = poll(&p, 1, 0);
        }
    }
    return NULL;
}

static int start_thread(pthread_t *th, void *(*fn)(void *), void *arg, int loop_cpu)
{
    pthread_attr_t a;
    int err = pthread_attr_init(&a);
    if (err)
        return -err;
    /* Off the loop's CPU when it has one (and there is another to go to). */
    long n_cpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (loop_cpu >= 0 && n_cpu > 1 && n_cpu <= CPU_SETSIZE) {
        cpu_set_t set;
        CPU_ZERO(&set);
        for (long c = 0; c < n_cpu; c++)
            if (c != loop_cpu)
                CPU_SET((size_t)c, &set);
        err = pthread_attr_setaffinity_np(&a, sizeof set, &set);
        if (err) {
            pthread_attr_destroy(&a);
            return -err;
        }
    }
    /* Never inherit the loop's real-time policy. */
    struct sched_param sp;
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = 0;
    pthread_attr_setinheritsched(&a, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&a, SCHED_OTHER);
    pthread_attr_setschedparam(&a, &sp);
    err = pthread_create(th, &a, fn, arg);
    pthread_attr_destroy(&a);
    return -err;
}

int tlm_start(tlm_t *t)
{
    if (t == NULL || !t->open || t->started)
        return -EINVAL;
    if (t->cfg.commands) {
        t->subscription = lcm_subscribe(t->lcm_sub, TLM_CMD_CHANNEL, on_command, t);
        if (t->subscription == NULL)
            return -EIO;
        /* liblcm queues 30 messages per subscription by default and silently drops the rest:
         * a burst of commands (an operator's script, a flood) must reach the validator to be
         * refused and counted, so the queue holds TLM_CMD_QUEUE of them */
        if (lcm_subscription_set_queue_capacity(t->subscription, TLM_CMD_QUEUE) != 0)
            return -EIO;
    }
    __atomic_store_n(&t->running, 1, __ATOMIC_RELEASE);
    int err = start_thread(&t->pub_thread, publisher_main, t, t->cfg.loop_cpu);
    if (err) {
        __atomic_store_n(&t->running, 0, __ATOMIC_RELEASE);
        return err;
    }
    t->started = 1;
    if (t->cfg.commands) {
        err = start_thread(&t->sub_thread, subscriber_main, t, t->cfg.loop_cpu);
        if (err) {
            __atomic_store_n(&t->running, 0, __ATOMIC_RELEASE);
            pthread_join(t->pub_thread, NULL);
            t->started = 0;
            return err;
        }
        t->started = 2;
    }
    return 0;
}

void tlm_close(tlm_t *t)
{
    if (t == NULL || !t->open)
        return;
    __atomic_store_n(&t->running, 0, __ATOMIC_RELEASE);
    if (t->started == 2)
        pthread_join(t->sub_thread, NULL);
    if (t->started >= 1)
        pthread_join(t->pub_thread, NULL);
    t->started = 0;
    if (t->subscription != NULL)
        lcm_unsubscribe(t->lcm_sub, t->subscription);
    t->subscription = NULL;
    if (t->lcm_sub != NULL && t->lcm_sub != t->lcm)
        lcm_destroy(t->lcm_sub);
    lcm_destroy(t->lcm);
    t->lcm = t->lcm_sub = NULL;
    tlm_key_wipe(&t->cfg.key);
    t->open = 0;
}
