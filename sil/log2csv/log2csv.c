/* log2csv — turn an LCM event log of stride's types into CSV.
 *
 *   build/log2csv LOG [--out DIR] [--channel NAME] [--list]
 *
 * Every event is decoded by its type fingerprint (the first 8 bytes of the message) with the
 * generated decoder of the lcmtypes/ definitions. One CSV file per channel, DIR/CHANNEL.csv (DIR default:
 * the current directory), or with --channel only that channel (to stdout when --out is not
 * given). Each file has a header row: log_utime (the log's receive time, us since the epoch),
 * then the message's fields in declaration order, arrays flattened as name_i (and name_i_j).
 * Doubles are written with 17 significant digits (they read back exactly).
 * --list prints "channel type count" per channel instead.
 *
 * The log is untrusted: a file that does not start with an LCM event, an event cut short,
 * bytes between events that are not an event, a message that does not decode as its type, or a
 * channel whose type changes: each gives a clear error on stderr and exit status 1 (the rows
 * read before it are kept). Messages of types that are not ours are counted and skipped.
 * Exit status 2: bad command line.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lcm/eventlog.h>

#include "stride_can_stats.h"
#include "stride_command.h"
#include "stride_command_status.h"
#include "stride_event.h"
#include "stride_joint_state.h"
#include "stride_loop_timing.h"
#include "stride_sim_truth.h"
#include "stride_walk_state.h"

typedef enum { F_I8, F_I32, F_I64, F_F64, F_STR } ftype_t;

typedef struct {
    const char *name;
    ftype_t t;
    size_t off;
    unsigned n1, n2; /* 0: scalar; n1: 1-D array; n1 x n2: 2-D array */
} field_t;

typedef struct {
    const char *name;
    int64_t (*hash)(void);
    size_t size;
    int (*decode)(const void *buf, int len, void *msg);
    void (*cleanup)(void *msg);
    const field_t *fields;
    unsigned n_fields;
} type_t;

#define FS(T, f, ty) {#f, ty, offsetof(stride_##T, f), 0, 0}
#define FA(T, f, ty, n) {#f, ty, offsetof(stride_##T, f), n, 0}
#define FM(T, f, ty, n, m) {#f, ty, offsetof(stride_##T, f), n, m}

static const field_t joint_state_f[] = {
    FS(joint_state, utime, F_I64), FS(joint_state, tick, F_I64), FS(joint_state, t_s, F_F64),
    FA(joint_state, q_rad, F_F64, 12), FA(joint_state, qd_rad_s, F_F64, 12),
    FA(joint_state, tau_Nm, F_F64, 12), FA(joint_state, q_ref_rad, F_F64, 12),
    FA(joint_state, qd_ref_rad_s, F_F64, 12), FA(joint_state, tau_cmd_Nm, F_F64, 12),
    FA(joint_state, mode, F_I8, 12), FA(joint_state, fault, F_I32, 12),
    FA(joint_state, age_ticks, F_I32, 12),
};
static const field_t walk_state_f[] = {
    FS(walk_state, utime, F_I64), FS(walk_state, tick, F_I64), FS(walk_state, t_s, F_F64),
    FS(walk_state, ctrl_mode, F_I8), FS(walk_state, walking, F_I8), FS(walk_state, support, F_I8),
    FS(walk_state, step_index, F_I32), FS(walk_state, phase, F_F64),
    FS(walk_state, steps_queued, F_I32), FA(walk_state, com_pattern_m, F_F64, 3),
    FA(walk_state, com_vel_pattern_mps, F_F64, 3), FA(walk_state, com_est_m, F_F64, 3),
    FA(walk_state, com_vel_est_mps, F_F64, 3), FA(walk_state, com_offset_m, F_F64, 2),
    FA(walk_state, zmp_m, F_F64, 2),
    FM(walk_state, foot_m, F_F64, 2, 4), FS(walk_state, n_planned, F_I32),
    FM(walk_state, planned_m, F_F64, 16, 3), FA(walk_state, planned_leg, F_I8, 16),
    FA(walk_state, planned_t_s, F_F64, 16), FS(walk_state, n_placed, F_I32),
    FM(walk_state, placed_m, F_F64, 16, 3), FA(walk_state, placed_leg, F_I8, 16),
};
static const field_t loop_timing_f[] = {
    FS(loop_timing, utime, F_I64), FS(loop_timing, tick, F_I64),
    FS(loop_timing, period_ns, F_I64), FS(loop_timing, latency_ns, F_I64),
    FS(loop_timing, latency_max_ns, F_I64), FS(loop_timing, compute_ns, F_I64),
    FS(loop_timing, compute_max_ns, F_I64), FS(loop_timing, overruns, F_I64),
    FS(loop_timing, missed_sync, F_I64), FS(loop_timing, hist_bin_ns, F_I64),
    FA(loop_timing, latency_hist, F_I64, 32), FA(loop_timing, compute_hist, F_I64, 32),
    FS(loop_timing, tlm_dropped, F_I64), FS(loop_timing, tlm_published, F_I64),
};
static const field_t can_stats_f[] = {
    FS(can_stats, utime, F_I64), FS(can_stats, tick, F_I64), FS(can_stats, n_buses, F_I8),
    FA(can_stats, tx_frames, F_I64, 4), FA(can_stats, tx_busy, F_I64, 4),
    FA(can_stats, tx_errors, F_I64, 4), FA(can_stats, rx_frames, F_I64, 4),
    FA(can_stats, rx_dropped, F_I64, 4), FA(can_stats, rx_errors, F_I64, 4),
    FA(can_stats, tx_failed, F_I64, 4), FA(can_stats, rx_failed, F_I64, 4),
    FA(can_stats, err_frames, F_I64, 4), FA(can_stats, bus_off, F_I64, 4),
    FA(can_stats, state, F_I32, 4), FA(can_stats, load_worst, F_F64, 4),
    FA(can_stats, load_measured, F_F64, 4), FS(can_stats, rx_garbage, F_I64),
    FS(can_stats, rx_err_frames, F_I64),
};
static const field_t event_f[] = {
    FS(event, utime, F_I64), FS(event, tick, F_I64), FS(event, t_s, F_F64),
    FS(event, severity, F_I8), FS(event, code, F_I32), FS(event, joint, F_I8),
    FS(event, bus, F_I8), FS(event, value, F_F64), FS(event, text, F_STR),
};
static const field_t command_f[] = {
    FS(command, utime, F_I64), FS(command, seq, F_I64), FS(command, kind, F_I8),
    FS(command, n_steps, F_I8), FA(command, step_length_m, F_F64, 8),
    FA(command, step_lateral_m, F_F64, 8), FA(command, step_turn_rad, F_F64, 8),
    FS(command, vx_mps, F_F64), FS(command, vy_mps, F_F64), FS(command, yaw_rate_rad_s, F_F64),
    FS(command, key_id, F_I64), FS(command, mac_len, F_I8), FA(command, mac, F_I8, 32),
};
static const field_t command_status_f[] = {
    FS(command_status, utime, F_I64), FS(command_status, seq, F_I64),
    FS(command_status, kind, F_I8), FS(command_status, accepted, F_I8),
    FS(command_status, reason, F_I32), FS(command_status, reason_code, F_I32),
    FS(command_status, reason_text, F_STR), FS(command_status, seq_jump, F_I8),
    FS(command_status, last_seq, F_I64), FS(command_status, n_accepted, F_I64),
    FS(command_status, n_rejected, F_I64), FA(command_status, n_by_reason, F_I64, 16),
};
static const field_t sim_truth_f[] = {
    FS(sim_truth, utime, F_I64), FS(sim_truth, tick, F_I64), FS(sim_truth, t_s, F_F64),
    FA(sim_truth, pelvis_m, F_F64, 3), FA(sim_truth, pelvis_quat, F_F64, 4),
    FA(sim_truth, pelvis_vel_mps, F_F64, 3), FA(sim_truth, com_m, F_F64, 3),
    FA(sim_truth, com_vel_mps, F_F64, 3), FA(sim_truth, com_pattern_m, F_F64, 3),
    FM(sim_truth, foot_m, F_F64, 2, 4), FA(sim_truth, contact, F_I8, 2),
    FM(sim_truth, force_N, F_F64, 2, 3), FS(sim_truth, min_foot_sep_m, F_F64),
    FA(sim_truth, q_rad, F_F64, 12), FA(sim_truth, tau_Nm, F_F64, 12),
};

#define TYPE(T)                                                                  \
    static int dec_##T(const void *buf, int len, void *msg)                      \
    {                                                                            \
        return stride_##T##_decode(buf, 0, len, (stride_##T *)msg);              \
    }                                                                            \
    static void clean_##T(void *msg) { stride_##T##_decode_cleanup((stride_##T *)msg); }
TYPE(joint_state)
TYPE(walk_state)
TYPE(loop_timing)
TYPE(can_stats)
TYPE(event)
TYPE(command)
TYPE(command_status)
TYPE(sim_truth)

#define T_ENTRY(T) \
    {#T, __stride_##T##_get_hash, sizeof(stride_##T), dec_##T, clean_##T, T##_f, sizeof T##_f / sizeof T##_f[0]}
static const type_t types[] = {
    T_ENTRY(joint_state), T_ENTRY(walk_state), T_ENTRY(loop_timing), T_ENTRY(can_stats),
    T_ENTRY(event),       T_ENTRY(command),    T_ENTRY(command_status), T_ENTRY(sim_truth),
};
#define N_TYPES (sizeof types / sizeof types[0])

#define MAX_CHANNELS 64
typedef struct {
    char *name;
    const type_t *type;
    FILE *out;
    uint64_t count;
} chan_t;

static void usage(FILE *f)
{
    fprintf(f, "usage: log2csv LOG [--out DIR] [--channel NAME] [--list]\n"
               "  one CSV per channel (DIR/CHANNEL.csv) with a header row; --channel: only that\n"
               "  channel (stdout unless --out); --list: channel, type and count per channel\n");
}

static void write_header(FILE *f, const type_t *t)
{
    fputs("log_utime", f);
    for (unsigned i = 0; i < t->n_fields; i++) {
        const field_t *fd = &t->fields[i];
        if (fd->n1 == 0)
            fprintf(f, ",%s", fd->name);
        else if (fd->n2 == 0)
            for (unsigned a = 0; a < fd->n1; a++)
                fprintf(f, ",%s_%u", fd->name, a);
        else
            for (unsigned a = 0; a < fd->n1; a++)
                for (unsigned b = 0; b < fd->n2; b++)
                    fprintf(f, ",%s_%u_%u", fd->name, a, b);
    }
    fputc('\n', f);
}

static void write_value(FILE *f, ftype_t t, const uint8_t *p)
{
    switch (t) {
    case F_I8: { int8_t v; memcpy(&v, p, sizeof v); fprintf(f, ",%d", (int)v); break; }
    case F_I32: { int32_t v; memcpy(&v, p, sizeof v); fprintf(f, ",%" PRId32, v); break; }
    case F_I64: { int64_t v; memcpy(&v, p, sizeof v); fprintf(f, ",%" PRId64, v); break; }
    case F_F64: { double v; memcpy(&v, p, sizeof v); fprintf(f, ",%.17g", v); break; }
    case F_STR: {
        char *s;
        memcpy(&s, p, sizeof s);
        fputs(",\"", f);
        for (; s != NULL && *s; s++) {
            if (*s == '"')
                fputc('"', f);
            fputc((*s == '\n' || *s == '\r') ? ' ' : *s, f);
        }
        fputc('"', f);
        break;
    }
    }
}

static size_t ftype_size(ftype_t t)
{
    switch (t) {
    case F_I8: return 1;
    case F_I32: return 4;
    case F_I64: return 8;
    case F_F64: return 8;
    case F_STR: return sizeof(char *);
    }
    return 0;
}

static void write_row(FILE *f, int64_t log_utime, const type_t *t, const void *msg)
{
    const uint8_t *base = msg;
    fprintf(f, "%" PRId64, log_utime);
    for (unsigned i = 0; i < t->n_fields; i++) {
        const field_t *fd = &t->fields[i];
        unsigned n = (fd->n1 ? fd->n1 : 1u) * (fd->n2 ? fd->n2 : 1u);
        for (unsigned k = 0; k < n; k++)
            write_value(f, fd->t, base + fd->off + k * ftype_size(fd->t));
    }
    fputc('\n', f);
}

static const type_t *type_of(const void *data, int32_t len)
{
    if (len < 8)
        return NULL;
    const uint8_t *b = data;
    uint64_t h = 0;
    for (int i = 0; i < 8; i++)
        h = (h << 8) | b[i];
    for (size_t i = 0; i < N_TYPES; i++)
        if ((uint64_t)types[i].hash() == h)
            return &types[i];
    return NULL;
}

/* The channel name as a file name: anything but [A-Za-z0-9_.-] becomes '_'. */
static void file_name(char *out, size_t cap, const char *dir, const char *ch)
{
    size_t n = (size_t)snprintf(out, cap, "%s/", dir);
    for (; *ch && n + 5 < cap; ch++) {
        char c = *ch;
        int ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                 c == '_' || c == '-' || (c == '.' && n > 0);
        out[n++] = ok ? c : '_';
    }
    snprintf(out + n, cap - n, ".csv");
}

int main(int argc, char **argv)
{
    const char *log_path = NULL, *out_dir = NULL, *only = NULL;
    int list = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out_dir = argv[++i];
        } else if (!strcmp(argv[i], "--channel") && i + 1 < argc) {
            only = argv[++i];
        } else if (!strcmp(argv[i], "--list")) {
            list = 1;
        } else if (argv[i][0] == '-' || log_path != NULL) {
            fprintf(stderr, "log2csv: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else {
            log_path = argv[i];
        }
    }
    if (log_path == NULL) {
        fprintf(stderr, "log2csv: no log file given\n");
        usage(stderr);
        return 2;
    }
    struct stat st;
    if (stat(log_path, &st) != 0) {
        fprintf(stderr, "log2csv: %s: %s\n", log_path, strerror(errno));
        return 1;
    }
    /* An LCM log starts with the event sync word EDA1DA01. */
    {
        FILE *f = fopen(log_path, "rb");
        uint8_t magic[4] = {0};
        size_t n = f ? fread(magic, 1, 4, f) : 0;
        if (f)
            fclose(f);
        if (f == NULL || n != 4 || magic[0] != 0xED || magic[1] != 0xA1 || magic[2] != 0xDA ||
            magic[3] != 0x01) {
            fprintf(stderr, "log2csv: %s: not an LCM log (%s)\n", log_path,
                    st.st_size == 0 ? "empty file" : "no event sync word at the start");
            return 1;
        }
    }
    if (out_dir != NULL && mkdir(out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "log2csv: %s: %s\n", out_dir, strerror(errno));
        return 1;
    }
    lcm_eventlog_t *log = lcm_eventlog_create(log_path, "r");
    if (log == NULL) {
        fprintf(stderr, "log2csv: %s: cannot open as an LCM log\n", log_path);
        return 1;
    }

    static chan_t chans[MAX_CHANNELS];
    unsigned n_chans = 0;
    uint64_t n_events = 0, n_foreign = 0;
    long prev_end = 0;
    int status = 0;
    union {
        stride_joint_state a; stride_walk_state b; stride_loop_timing c; stride_can_stats d;
        stride_event e; stride_command f; stride_command_status g; stride_sim_truth h;
    } msg;

    for (;;) {
        lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
        if (ev == NULL)
            break;
        long end = ftell(log->f);
        long start = end - (long)(4 + 8 + 8 + 4 + 4) - (long)ev->channellen - (long)ev->datalen;
        if (start != prev_end) {
            fprintf(stderr, "log2csv: %s: corrupt log: %ld bytes that are not an event at offset %ld"
                            " (before event %" PRIu64 ")\n", log_path, start - prev_end, prev_end,
                    n_events);
            status = 1;
            lcm_eventlog_free_event(ev);
            break;
        }
        prev_end = end;
        n_events++;
        const type_t *t = type_of(ev->data, ev->datalen);
        if (t == NULL) {
            n_foreign++;
            lcm_eventlog_free_event(ev);
            continue;
        }
        if (only != NULL && strcmp(only, ev->channel) != 0) {
            lcm_eventlog_free_event(ev);
            continue;
        }
        chan_t *c = NULL;
        for (unsigned i = 0; i < n_chans; i++)
            if (!strcmp(chans[i].name, ev->channel))
                c = &chans[i];
        if (c == NULL) {
            if (n_chans == MAX_CHANNELS) {
                fprintf(stderr, "log2csv: %s: more than %d channels\n", log_path, MAX_CHANNELS);
                status = 1;
                lcm_eventlog_free_event(ev);
                break;
            }
            c = &chans[n_chans++];
            c->name = strdup(ev->channel);
            c->type = t;
            if (!list) {
                if (out_dir == NULL && only != NULL) {
                    c->out = stdout;
                } else {
                    char path[4096];
                    file_name(path, sizeof path, out_dir ? out_dir : ".", ev->channel);
                    c->out = fopen(path, "w");
                    if (c->out == NULL) {
                        fprintf(stderr, "log2csv: %s: %s\n", path, strerror(errno));
                        status = 1;
                        lcm_eventlog_free_event(ev);
                        break;
                    }
                }
                write_header(c->out, t);
            }
        }
        if (c->type != t) {
            fprintf(stderr, "log2csv: %s: channel %s changes type from %s to %s at event %" PRIu64
                            "\n", log_path, c->name, c->type->name, t->name, n_events - 1);
            status = 1;
            lcm_eventlog_free_event(ev);
            break;
        }
        memset(&msg, 0, sizeof msg);
        int n = t->decode(ev->data, ev->datalen, &msg);
        if (n != ev->datalen) {
            fprintf(stderr, "log2csv: %s: event %" PRIu64 " on %s does not decode as %s "
                            "(%d of %d bytes)\n", log_path, n_events - 1, c->name, t->name, n,
                    (int)ev->datalen);
            if (n >= 0)
                t->cleanup(&msg);
            status = 1;
            lcm_eventlog_free_event(ev);
            break;
        }
        if (!list)
            write_row(c->out, ev->timestamp, t, &msg);
        c->count++;
        t->cleanup(&msg);
        lcm_eventlog_free_event(ev);
    }
    if (status == 0 && prev_end != (long)st.st_size) {
        fprintf(stderr, "log2csv: %s: truncated or corrupt log: %ld trailing bytes at offset %ld "
                        "are not a whole event (after %" PRIu64 " events)\n", log_path,
                (long)st.st_size - prev_end, prev_end, n_events);
        status = 1;
    }
    lcm_eventlog_destroy(log);
    for (unsigned i = 0; i < n_chans; i++) {
        if (list)
            printf("%s %s %" PRIu64 "\n", chans[i].name, chans[i].type->name, chans[i].count);
        if (chans[i].out != NULL && chans[i].out != stdout && fclose(chans[i].out) != 0) {
            fprintf(stderr, "log2csv: writing %s.csv failed\n", chans[i].name);
            status = 1;
        }
        free(chans[i].name);
    }
    if (only != NULL && n_chans == 0 && status == 0) {
        fprintf(stderr, "log2csv: %s: no messages on channel %s\n", log_path, only);
        status = 1;
    }
    fprintf(stderr, "log2csv: %" PRIu64 " events, %u channels%s", n_events, n_chans,
            n_foreign ? "" : "\n");
    if (n_foreign)
        fprintf(stderr, ", %" PRIu64 " messages of other types skipped\n", n_foreign);
    if (stdout != NULL && fflush(stdout) != 0)
        status = 1;
    return status;
}
