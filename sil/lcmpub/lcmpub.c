/* lcmpub — a test publisher of every stride LCM type, with values known in advance.
 *
 *   build/lcmpub [--url URL] [--log FILE] [--count N] [--rate HZ]
 *   build/lcmpub [--url URL] --commands FILE [--key KEYFILE [--flip-byte N]] [--gap-ms MS]
 *                [--date-offset S] [--answers LOG [--wait-s S]]
 *
 * --commands: publish one stride.command on STRIDE_CMD per line of FILE, MS milliseconds apart
 * (default 10; 0 = as fast as possible), then exit. A line is
 *   seq kind n_steps length_m lateral_m turn_rad vx_mps vy_mps yaw_rate_rad_s
 * (kind 1 steps, 2 velocity, 3 stop, 4 damp; numbers as strtod reads them, "nan" and "inf"
 * included; every step of a steps command gets the same length, lateral and turn); '#' starts a
 * comment. Values are sent as written, without any check: this is the hostile sender.
 * --key KEYFILE: sign every command with the key in KEYFILE (firmware/linux/tlm_auth.h, the
 * format walkctl --key reads); without it commands go out unsigned (mac_len 0).
 * --flip-byte N: after signing, flip the lowest bit of byte N of each encoded message (0 is the
 * first byte of the type fingerprint; the sequence number's last byte is 23): a message
 * modified on the way.
 * Each command is dated (utime) by this machine's wall clock when it is sent, plus S seconds
 * with --date-offset S (|S| <= 1e6; a negative S is a command recorded S seconds ago: walkctl
 * --key refuses one dated before its start, tlm_auth.h: Dates).
 * --answers LOG: listen on STRIDE_CMD_STATUS from before the first command, write every answer
 * that arrives into the LCM event log LOG (as lcm-logger would, but this listener drains its
 * queue between sends, so a burst's answers are not dropped on a busy machine), and after the
 * last command wait until as many answers as commands have come, or S seconds (default 5)
 * without one; then print how many came.
 *
 * Publishes N rounds (default 100; 0 = until killed) at HZ rounds per second (default 50), or
 * with --log writes them straight into an LCM event log (no network, no pacing). Round i
 * (0-based) carries, on the standard channels (firmware/linux/tlm.h):
 *   every message   utime = 1700000000000000 + 10000 i (also the log timestamp), tick = i,
 *                   t_s = 0.01 i
 *   STRIDE_JOINTS   q_rad[j] = 0.1 j + 0.001 i, qd_rad_s[j] = -0.5 j, tau_Nm[j] = i - j,
 *                   q_ref_rad[j] = q_rad[j] + 0.01, tau_cmd_Nm[j] = 2 j, mode[j] = j % 4,
 *                   fault[j] = 1 << (j % 4), age_ticks[j] = i % 3
 *   STRIDE_WALK     com_pattern_m = (0.01 i, 0.05 sin(0.1 i), 0.5), com_est_m = pattern + 0.002,
 *                   support = i % 3, step_index = i / 10, phase = (i % 10) / 10,
 *                   n_planned = n_placed = min(i / 10 + 1, 16),
 *                   planned_m[k] = (0.1 k, +0.1 for even k else -0.1, 0), planned_leg[k] = k % 2,
 *                   placed_m[k] = planned_m[k] + (0.005, -0.003, 0)
 *   STRIDE_TIMING   latency_ns = 1000 + i, compute_ns = 20000 + 3 i, latency_hist[k] = k + i
 *   STRIDE_CAN      n_buses = 4, tx_frames[b] = 1000 i + b, load_worst[b] = 0.75 + 0.01 b
 *   STRIDE_EVENT    severity = i % 3, code = i, joint = i % 12, bus = i % 4, value = 0.5 i,
 *                   text = "event <i>"
 *   STRIDE_CMD_STATUS seq = i + 1, accepted = i % 2, reason_text = "status <i>"
 *   STRIDE_SIM_TRUTH pelvis_m = (0.01 i, 0.001 i, 0.6), pelvis_quat = (1, 0, 0, 0),
 *                   com_m = (0.01 i + 0.001, 0.0, 0.54), contact = (i % 2, 1 - i % 2),
 *                   force_N[l] = (0, 0, 274.6 l), q_rad[j] = 0.1 j + 0.001 i
 *   STRIDE_CMD      seq = i + 1, kind = 1, n_steps = 1, step_length_m[0] = 0.1
 * Fields not listed are zero. Exit 0, or 1 when LCM or the log fails, 2 for a bad option.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "parse.h"
#include "stride_can_stats.h"
#include "stride_command.h"
#include "stride_command_status.h"
#include "stride_event.h"
#include "stride_joint_state.h"
#include "stride_loop_timing.h"
#include "stride_sim_truth.h"
#include "stride_walk_state.h"
#include "tlm.h"
#include "tlm_auth.h"

typedef struct {
    lcm_t *lcm;
    lcm_eventlog_t *log;
    int64_t utime;
    int failed;
} out_t;

static void emit(out_t *o, const char *channel, const void *buf, int len)
{
    if (len < 0) {
        o->failed = 1;
        return;
    }
    if (o->log != NULL) {
        lcm_eventlog_event_t ev;
        memset(&ev, 0, sizeof ev);
        ev.timestamp = o->utime;
        ev.channellen = (int32_t)strlen(channel);
        ev.datalen = len;
        ev.channel = (char *)(uintptr_t)channel;
        ev.data = (void *)(uintptr_t)buf;
        if (lcm_eventlog_write_event(o->log, &ev) != 0)
            o->failed = 1;
    } else if (lcm_publish(o->lcm, channel, buf, (unsigned)len) != 0) {
        o->failed = 1;
    }
}

#define EMIT(o, ch, T, m)                                                         \
    do {                                                                          \
        static uint8_t buf_[4096];                                                \
        emit(o, ch, buf_, stride_##T##_encode(buf_, 0, (int)sizeof buf_, m));     \
    } while (0)

static void round_i(out_t *o, int64_t i)
{
    const int64_t utime = 1700000000000000LL + 10000LL * i;
    const double t_s = 0.01 * (double)i;
    o->utime = utime;

    stride_joint_state js;
    memset(&js, 0, sizeof js);
    js.utime = utime;
    js.tick = i;
    js.t_s = t_s;
    for (int j = 0; j < 12; j++) {
        js.q_rad[j] = 0.1 * j + 0.001 * (double)i;
        js.qd_rad_s[j] = -0.5 * j;
        js.tau_Nm[j] = (double)(i - j);
        js.q_ref_rad[j] = js.q_rad[j] + 0.01;
        js.tau_cmd_Nm[j] = 2.0 * j;
        js.mode[j] = (int8_t)(j % 4);
        js.fault[j] = 1 << (j % 4);
        js.age_ticks[j] = (int32_t)(i % 3);
    }
    EMIT(o, "STRIDE_JOINTS", joint_state, &js);

    stride_walk_state ws;
    memset(&ws, 0, sizeof ws);
    ws.utime = utime;
    ws.tick = i;
    ws.t_s = t_s;
    ws.ctrl_mode = 3;
    ws.walking = 1;
    ws.support = (int8_t)(i % 3);
    ws.step_index = (int32_t)(i / 10);
    ws.phase = (double)(i % 10) / 10.0;
    ws.com_pattern_m[0] = 0.01 * (double)i;
    ws.com_pattern_m[1] = 0.05 * sin(0.1 * (double)i);
    ws.com_pattern_m[2] = 0.5;
    for (int k = 0; k < 3; k++)
        ws.com_est_m[k] = ws.com_pattern_m[k] + 0.002;
    int n = (int)(i / 10 + 1 < 16 ? i / 10 + 1 : 16);
    ws.n_planned = ws.n_placed = n;
    for (int k = 0; k < n; k++) {
        ws.planned_m[k][0] = 0.1 * k;
        ws.planned_m[k][1] = (k % 2 == 0) ? 0.1 : -0.1;
        ws.planned_leg[k] = (int8_t)(k % 2);
        ws.placed_m[k][0] = ws.planned_m[k][0] + 0.005;
        ws.placed_m[k][1] = ws.planned_m[k][1] - 0.003;
        ws.placed_leg[k] = (int8_t)(k % 2);
    }
    EMIT(o, "STRIDE_WALK", walk_state, &ws);

    stride_loop_timing lt;
    memset(&lt, 0, sizeof lt);
    lt.utime = utime;
    lt.tick = i;
    lt.period_ns = 1000000;
    lt.latency_ns = 1000 + i;
    lt.compute_ns = 20000 + 3 * i;
    lt.hist_bin_ns = 1000;
    for (int k = 0; k < 32; k++)
        lt.latency_hist[k] = k + i;
    EMIT(o, "STRIDE_TIMING", loop_timing, &lt);

    stride_can_stats cs;
    memset(&cs, 0, sizeof cs);
    cs.utime = utime;
    cs.tick = i;
    cs.n_buses = 4;
    for (int b = 0; b < 4; b++) {
        cs.tx_frames[b] = 1000 * i + b;
        cs.load_worst[b] = 0.75 + 0.01 * b;
    }
    EMIT(o, "STRIDE_CAN", can_stats, &cs);

    char text[64];
    stride_event ev;
    memset(&ev, 0, sizeof ev);
    ev.utime = utime;
    ev.tick = i;
    ev.t_s = t_s;
    ev.severity = (int8_t)(i % 3);
    ev.code = (int32_t)i;
    ev.joint = (int8_t)(i % 12);
    ev.bus = (int8_t)(i % 4);
    ev.value = 0.5 * (double)i;
    snprintf(text, sizeof text, "event %lld", (long long)i);
    ev.text = text;
    EMIT(o, "STRIDE_EVENT", event, &ev);

    char rtext[64];
    stride_command_status st;
    memset(&st, 0, sizeof st);
    st.utime = utime;
    st.seq = i + 1;
    st.kind = 1;
    st.accepted = (int8_t)(i % 2);
    snprintf(rtext, sizeof rtext, "status %lld", (long long)i);
    st.reason_text = rtext;
    EMIT(o, "STRIDE_CMD_STATUS", command_status, &st);

    stride_sim_truth tr;
    memset(&tr, 0, sizeof tr);
    tr.utime = utime;
    tr.tick = i;
    tr.t_s = t_s;
    tr.pelvis_m[0] = 0.01 * (double)i;
    tr.pelvis_m[1] = 0.001 * (double)i;
    tr.pelvis_m[2] = 0.6;
    tr.pelvis_quat[0] = 1.0;
    tr.com_m[0] = 0.01 * (double)i + 0.001;
    tr.com_m[2] = 0.54;
    tr.contact[0] = (int8_t)(i % 2);
    tr.contact[1] = (int8_t)(1 - i % 2);
    tr.force_N[1][2] = 274.6;
    for (int j = 0; j < 12; j++)
        tr.q_rad[j] = 0.1 * j + 0.001 * (double)i;
    EMIT(o, "STRIDE_SIM_TRUTH", sim_truth, &tr);

    stride_command c;
    memset(&c, 0, sizeof c);
    c.utime = utime;
    c.seq = i + 1;
    c.kind = 1;
    c.n_steps = 1;
    c.step_length_m[0] = 0.1;
    EMIT(o, "STRIDE_CMD", command, &c);
}

/* --answers: the command_status messages, kept in arrival order. */
typedef struct {
    lcm_eventlog_t *log;
    unsigned n, accepted, failed;
} answers_t;

static void on_answer(const lcm_recv_buf_t *rb, const char *channel, void *user)
{
    answers_t *a = user;
    stride_command_status st;
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = rb->recv_utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = (int32_t)rb->data_size;
    ev.channel = (char *)(uintptr_t)channel;
    ev.data = rb->data;
    if (lcm_eventlog_write_event(a->log, &ev) != 0) a->failed = 1;
    a->n++;
    if (stride_command_status_decode(rb->data, 0, (int)rb->data_size, &st) >= 0) {
        if (st.accepted) a->accepted++;
        stride_command_status_decode_cleanup(&st);
    }
}

/* Dispatch whatever has arrived, waiting at most timeout_ms for the first. */
static void drain(lcm_t *lcm, int timeout_ms)
{
    while (lcm_handle_timeout(lcm, timeout_ms) > 0)
        timeout_ms = 0;
}

/* --commands: one command per line. Returns 0, 1 (LCM failed) or 2 (bad file). */
static int send_commands(lcm_t *lcm, const char *path, double gap_ms, answers_t *ans, double wait_s,
                         const tlm_key_t *key, long flip, int64_t date_offset_us)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr, "lcmpub: %s: %s\n", path, strerror(errno));
        return 2;
    }
    char line[512];
    unsigned ln = 0, sent = 0;
    while (fgets(line, sizeof line, f) != NULL) {
        ln++;
        char *hash = strchr(line, '#');
        if (hash != NULL)
            *hash = '\0';
        double v[9];
        int n = 0;
        char *p = line, *end;
        while (n < 9) {
            while (*p == ' ' || *p == '\t')
                p++;
            if (*p == '\0' || *p == '\n')
                break;
            v[n] = strtod(p, &end);
            if (end == p)
                break;
            n++;
            p = end;
        }
        if (n == 0)
            continue;
        if (n != 9) {
            fprintf(stderr, "lcmpub: %s line %u: want 9 numbers\n", path, ln);
            fclose(f);
            return 2;
        }
        stride_command c;
        memset(&c, 0, sizeof c);
        c.utime = tlm_utime_now() + date_offset_us;
        c.seq = isfinite(v[0]) ? (int64_t)v[0] : 0;
        c.kind = (int8_t)(isfinite(v[1]) && fabs(v[1]) < 128 ? v[1] : 0);
        c.n_steps = (int8_t)(isfinite(v[2]) && fabs(v[2]) < 128 ? v[2] : 0);
        for (int k = 0; k < 8; k++) {
            c.step_length_m[k] = v[3];
            c.step_lateral_m[k] = v[4];
            c.step_turn_rad[k] = v[5];
        }
        c.vx_mps = v[6];
        c.vy_mps = v[7];
        c.yaw_rate_rad_s = v[8];
        if (key != NULL && tlm_cmd_sign(key, &c) != 0) {
            fclose(f);
            return 1;
        }
        uint8_t buf[1024];
        int len = stride_command_encode(buf, 0, (int)sizeof buf, &c);
        if (len <= 0) {
            fclose(f);
            return 1;
        }
        if (flip >= len) {
            fprintf(stderr, "lcmpub: --flip-byte %ld is past the message's %d bytes\n", flip, len);
            fclose(f);
            return 2;
        }
        if (flip >= 0)
            buf[flip] ^= 0x01u;
        if (lcm_publish(lcm, "STRIDE_CMD", buf, (unsigned)len) != 0) {
            fclose(f);
            return 1;
        }
        sent++;
        if (ans != NULL) drain(lcm, 0);
        if (gap_ms > 0) {
            struct timespec ts = {(time_t)(gap_ms / 1000), (long)(fmod(gap_ms, 1000.0) * 1e6)};
            nanosleep(&ts, NULL);
        }
    }
    fclose(f);
    if (ans == NULL) {
        printf("lcmpub: %u commands sent\n", sent);
        return 0;
    }
    /* wait for the answers: until one per command, or wait_s without any */
    unsigned last = ans->n;
    struct timespec t0, now;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (ans->n < sent) {
        drain(lcm, 50);
        clock_gettime(CLOCK_MONOTONIC, &now);
        if (ans->n != last) {
            last = ans->n;
            t0 = now;
        } else if ((double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec) > wait_s) {
            break;
        }
    }
    printf("lcmpub: %u commands sent, %u answers (%u accepted, %u refused), %u unanswered\n", sent, ans->n,
           ans->accepted, ans->n - ans->accepted, sent > ans->n ? sent - ans->n : 0u);
    return ans->failed ? 1 : 0;
}

int main(int argc, char **argv)
{
    const char *url = NULL, *log_path = NULL, *cmd_path = NULL, *ans_path = NULL, *key_path = NULL;
    double count = 100, rate = 50, gap_ms = 10, wait_s = 5, date_offset_s = 0;
    long flip = -1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help")) {
            printf("usage: lcmpub [--url URL] [--log FILE] [--count N] [--rate HZ]\n"
                   "       lcmpub [--url URL] --commands FILE [--key KEYFILE [--flip-byte N]] [--gap-ms MS]\n"
                   "              [--date-offset S] [--answers LOG [--wait-s S]]\n"
                   "  every stride LCM type with known values (see sil/lcmpub/lcmpub.c)\n");
            return 0;
        } else if (!strcmp(argv[i], "--url") && i + 1 < argc) {
            url = argv[++i];
        } else if (!strcmp(argv[i], "--log") && i + 1 < argc) {
            log_path = argv[++i];
        } else if (!strcmp(argv[i], "--commands") && i + 1 < argc) {
            cmd_path = argv[++i];
        } else if (!strcmp(argv[i], "--gap-ms") && i + 1 < argc) {
            if (parse_double(argv[++i], 0, 1e6, &gap_ms)) {
                fprintf(stderr, "lcmpub: bad --gap-ms '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--key") && i + 1 < argc) {
            key_path = argv[++i];
        } else if (!strcmp(argv[i], "--flip-byte") && i + 1 < argc) {
            if (parse_long(argv[++i], 0, 4096, &flip)) {
                fprintf(stderr, "lcmpub: bad --flip-byte '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--date-offset") && i + 1 < argc) {
            if (parse_double(argv[++i], -1e6, 1e6, &date_offset_s)) {
                fprintf(stderr, "lcmpub: bad --date-offset '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--answers") && i + 1 < argc) {
            ans_path = argv[++i];
        } else if (!strcmp(argv[i], "--wait-s") && i + 1 < argc) {
            if (parse_double(argv[++i], 0, 3600, &wait_s)) {
                fprintf(stderr, "lcmpub: bad --wait-s '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--count") && i + 1 < argc) {
            if (parse_double(argv[++i], 0, 1e9, &count)) {
                fprintf(stderr, "lcmpub: bad --count '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--rate") && i + 1 < argc) {
            if (parse_double(argv[++i], 0.1, 1e5, &rate)) {
                fprintf(stderr, "lcmpub: bad --rate '%s'\n", argv[i]);
                return 2;
            }
        } else {
            fprintf(stderr, "lcmpub: unexpected argument '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (ans_path != NULL && cmd_path == NULL) {
        fprintf(stderr, "lcmpub: --answers goes with --commands\n");
        return 2;
    }
    if ((key_path != NULL || flip >= 0) && cmd_path == NULL) {
        fprintf(stderr, "lcmpub: --key and --flip-byte go with --commands\n");
        return 2;
    }
    tlm_key_t key;
    memset(&key, 0, sizeof key);
    if (key_path != NULL) {
        char why[128];
        if (tlm_key_load(key_path, &key, why, sizeof why) != 0) {
            fprintf(stderr, "lcmpub: --key %s: %s\n", key_path, why);
            return 2;
        }
    }
    out_t o;
    memset(&o, 0, sizeof o);
    if (cmd_path != NULL) {
        lcm_t *lcm = lcm_create(url);
        if (lcm == NULL) {
            fprintf(stderr, "lcmpub: lcm_create(%s) failed (a multicast route on lo?)\n",
                    url ? url : "default");
            return 1;
        }
        answers_t ans;
        memset(&ans, 0, sizeof ans);
        if (ans_path != NULL) {
            lcm_subscription_t *sub;
            ans.log = lcm_eventlog_create(ans_path, "w");
            if (ans.log == NULL) {
                fprintf(stderr, "lcmpub: cannot create log %s\n", ans_path);
                lcm_destroy(lcm);
                return 1;
            }
            sub = lcm_subscribe(lcm, "STRIDE_CMD_STATUS", on_answer, &ans);
            if (sub == NULL || lcm_subscription_set_queue_capacity(sub, 1 << 16) != 0) {
                fprintf(stderr, "lcmpub: cannot listen on STRIDE_CMD_STATUS\n");
                lcm_eventlog_destroy(ans.log);
                lcm_destroy(lcm);
                return 1;
            }
        }
        int r = send_commands(lcm, cmd_path, gap_ms, ans_path ? &ans : NULL, wait_s,
                              key_path ? &key : NULL, (long)flip,
                              (int64_t)(date_offset_s * 1e6));
        tlm_key_wipe(&key);
        if (ans.log != NULL) lcm_eventlog_destroy(ans.log);
        lcm_destroy(lcm);
        return r;
    }
    if (log_path != NULL) {
        o.log = lcm_eventlog_create(log_path, "w");
        if (o.log == NULL) {
            fprintf(stderr, "lcmpub: cannot create log %s\n", log_path);
            return 1;
        }
    } else {
        o.lcm = lcm_create(url);
        if (o.lcm == NULL) {
            fprintf(stderr, "lcmpub: lcm_create(%s) failed (a multicast route on lo?)\n",
                    url ? url : "default");
            return 1;
        }
    }
    struct timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    long step_ns = (long)(1e9 / rate);
    const int64_t n_rounds = (int64_t)count;
    for (int64_t i = 0; n_rounds == 0 || i < n_rounds; i++) {
        round_i(&o, i);
        if (o.failed)
            break;
        if (o.lcm != NULL) {
            next.tv_nsec += step_ns;
            while (next.tv_nsec >= 1000000000L) {
                next.tv_nsec -= 1000000000L;
                next.tv_sec++;
            }
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
        }
    }
    if (o.log != NULL)
        lcm_eventlog_destroy(o.log);
    if (o.lcm != NULL)
        lcm_destroy(o.lcm);
    if (o.failed) {
        fprintf(stderr, "lcmpub: %s failed\n", log_path ? "writing the log" : "publishing");
        return 1;
    }
    return 0;
}
