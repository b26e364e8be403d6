/* log2csv's reader: framing, decoding and CSV of stride's LCM logs (lcmlog.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcmlog.h"

typedef enum { F_I8, F_I32, F_I64, F_F64, F_STR } ftype_t;

typedef struct {
    const char *name;
    ftype_t t;
    size_t off;
    unsigned n1, n2; /* 0: scalar; n1: 1-D array; n1 x n2: 2-D array */
} field_t;

struct lcmlog_type {
    const char *name;
    int64_t (*hash)(void);
    int (*decode)(const void *buf, int len, void *msg);
    int (*encode)(void *buf, int len, const void *msg);
    void (*cleanup)(void *msg);
    const field_t *fields;
    unsigned n_fields;
};
typedef lcmlog_type_t type_t;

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
    FA(command, step_dz_m, F_F64, 8), FA(command, step_pitch_rad, F_F64, 8),
    FA(command, step_roll_rad, F_F64, 8), FS(command, vx_mps, F_F64), FS(command, vy_mps, F_F64), FS(command, yaw_rate_rad_s, F_F64),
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
    FS(sim_truth, est_valid, F_I8), FS(sim_truth, est_t_s, F_F64),
    FA(sim_truth, com_est_m, F_F64, 3), FA(sim_truth, com_vel_est_mps, F_F64, 3),
    FS(sim_truth, est_com_err_m, F_F64), FS(sim_truth, est_vel_err_mps, F_F64),
};

#define TYPE(T)                                                                  \
    static int dec_##T(const void *buf, int len, void *msg)                      \
    {                                                                            \
        return stride_##T##_decode(buf, 0, len, (stride_##T *)msg);              \
    }                                                                            \
    static int enc_##T(void *buf, int len, const void *msg)                      \
    {                                                                            \
        return stride_##T##_encode(buf, 0, len, (const stride_##T *)msg);        \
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
    {#T, __stride_##T##_get_hash, dec_##T, enc_##T, clean_##T, T##_f, sizeof T##_f / sizeof T##_f[0]}
static const type_t types[] = {
    T_ENTRY(joint_state), T_ENTRY(walk_state), T_ENTRY(loop_timing), T_ENTRY(can_stats),
    T_ENTRY(event),       T_ENTRY(command),    T_ENTRY(command_status), T_ENTRY(sim_truth),
};
#define N_TYPES (sizeof types / sizeof types[0])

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

static const type_t *type_of(const void *data, uint32_t len)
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

const char *lcmlog_type_name(const lcmlog_type_t *t)
{
    return t->name;
}

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

static int64_t be64(const uint8_t *p)
{
    uint64_t v = (uint64_t)be32(p) << 32 | be32(p + 4);
    int64_t s;
    memcpy(&s, &v, sizeof s);
    return s;
}

/* The offset of the next sync word at or after off, or len. */
static size_t next_sync(const uint8_t *buf, size_t len, size_t off)
{
    for (; off + 4u <= len; off++)
        if (be32(buf + off) == LCMLOG_SYNC)
            return off;
    return len;
}

int lcmlog_frame(const uint8_t *buf, size_t len, size_t off, lcmlog_event_t *ev, size_t *next,
                 size_t *skip)
{
    if (off >= len)
        return -ENODATA;
    const size_t left = len - off;
    const uint8_t *p = buf + off;
    if (left < 4u || be32(p) != LCMLOG_SYNC) {
        *skip = next_sync(buf, len, off + 1u) - off;
        return -EINVAL;
    }
    if (left < LCMLOG_HEADER_BYTES) {
        *skip = left;
        return -EINVAL;
    }
    const uint32_t clen = be32(p + 20), dlen = be32(p + 24);
    if (clen < 1u || clen > LCMLOG_CHANNEL_MAX || dlen > INT32_MAX ||
        (uint64_t)clen + dlen > left - LCMLOG_HEADER_BYTES ||
        memchr(p + LCMLOG_HEADER_BYTES, '\0', clen) != NULL) {
        *skip = next_sync(buf, len, off + 1u) - off;
        return -EINVAL;
    }
    ev->event_num = be64(p + 4);
    ev->utime = be64(p + 12);
    ev->channel = (const char *)p + LCMLOG_HEADER_BYTES;
    ev->channel_len = clen;
    ev->data = p + LCMLOG_HEADER_BYTES + clen;
    ev->data_len = dlen;
    *next = off + LCMLOG_HEADER_BYTES + clen + dlen;
    return 0;
}

/* The message's wire layout, walked by the field table before the generated decoder sees it
 * (our types are flat: scalars, fixed arrays, strings, in declaration order): every field
 * inside len and ending at len, each string's length 1.. with its NUL last and only there. The
 * decoder would take a string without its NUL (and read past it later) or leak on a short one. */
static int wire_ok(const type_t *t, const uint8_t *data, uint32_t len)
{
    uint64_t off = 8; /* the fingerprint */
    for (unsigned i = 0; i < t->n_fields; i++) {
        const field_t *fd = &t->fields[i];
        const uint64_t n = (uint64_t)(fd->n1 ? fd->n1 : 1u) * (fd->n2 ? fd->n2 : 1u);
        if (fd->t != F_STR) {
            off += n * ftype_size(fd->t);
            if (off > len)
                return 0;
            continue;
        }
        for (uint64_t k = 0; k < n; k++) {
            if (off + 4u > len)
                return 0;
            const uint32_t sl = be32(data + off);
            off += 4u;
            if (sl < 1u || sl > len - off || data[off + sl - 1u] != 0u ||
                memchr(data + off, '\0', sl - 1u) != NULL)
                return 0;
            off += sl;
        }
    }
    return off == len;
}

int lcmlog_decode(const uint8_t *data, uint32_t len, const lcmlog_type_t **type, lcmlog_msg_t *msg)
{
    const type_t *t = type_of(data, len);
    if (t == NULL)
        return -ENOENT;
    *type = t;
    memset(msg, 0, sizeof *msg);
    static uint8_t again[LCMLOG_MSG_MAX];
    if (len > LCMLOG_MSG_MAX || !wire_ok(t, data, len))
        return -EINVAL;
    const int n = t->decode(data, (int)len, msg);
    /* exactly its length, and the encoder's bytes again */
    if (n == (int)len && t->encode(again, (int)len, msg) == n && memcmp(again, data, len) == 0)
        return 0;
    t->cleanup(msg); /* what it allocated before it failed (the rest is NULL) */
    return -EINVAL;
}

void lcmlog_release(const lcmlog_type_t *type, lcmlog_msg_t *msg)
{
    type->cleanup(msg);
}

int lcmlog_encode(const lcmlog_type_t *type, const lcmlog_msg_t *msg, uint8_t *buf, size_t cap)
{
    const int n = type->encode(buf, cap > INT32_MAX ? INT32_MAX : (int)cap, msg);
    return n < 0 ? -ENOSPC : n;
}

void lcmlog_conv_reset(lcmlog_conv_t *c)
{
    c->n_chans = 0; /* a channel's entry is written whole when it is added */
    c->n_events = c->n_foreign = c->n_other = 0;
}

int lcmlog_check_start(const uint8_t *buf, size_t len, char *msg, size_t msg_cap)
{
    if (len >= 4u && be32(buf) == LCMLOG_SYNC)
        return 0;
    snprintf(msg, msg_cap, "not an LCM log (%s)", len == 0 ? "empty file" : "no event sync word at the start");
    return -EINVAL;
}

/* The channel of an event: found, or added with its CSV opened and its header written. */
static int channel_of(lcmlog_conv_t *c, const lcmlog_event_t *ev, const type_t *t, lcmlog_chan_t **out,
                      char *msg, size_t msg_cap)
{
    for (unsigned i = 0; i < c->n_chans; i++) {
        lcmlog_chan_t *ch = &c->chan[i];
        if (strlen(ch->name) == ev->channel_len && memcmp(ch->name, ev->channel, ev->channel_len) == 0) {
            *out = ch;
            return 0;
        }
    }
    if (c->n_chans == LCMLOG_MAX_CHANNELS) {
        snprintf(msg, msg_cap, "more than %u channels", LCMLOG_MAX_CHANNELS);
        return -ENOSPC;
    }
    lcmlog_chan_t *ch = &c->chan[c->n_chans];
    memset(ch, 0, sizeof *ch);
    memcpy(ch->name, ev->channel, ev->channel_len);
    ch->type = t;
    if (!c->list) {
        if (c->to != NULL) {
            ch->out = c->to;
        } else {
            char path[4096];
            file_name(path, sizeof path, c->out_dir ? c->out_dir : ".", ch->name);
            ch->out = fopen(path, "w");
            if (ch->out == NULL) {
                snprintf(msg, msg_cap, "%s: %s", path, strerror(errno));
                return -EIO;
            }
        }
        write_header(ch->out, t);
    }
    c->n_chans++;
    *out = ch;
    return 0;
}

/* One framed event: skipped, or a row of its channel. */
static int convert_event(lcmlog_conv_t *c, const lcmlog_event_t *ev, char *msg, size_t msg_cap)
{
    const type_t *t = type_of(ev->data, ev->data_len);
    if (t == NULL) {
        c->n_foreign++;
        return 0;
    }
    if (c->only != NULL && (strlen(c->only) != ev->channel_len || memcmp(c->only, ev->channel, ev->channel_len))) {
        c->n_other++;
        return 0;
    }
    lcmlog_chan_t *ch;
    int err = channel_of(c, ev, t, &ch, msg, msg_cap);
    if (err)
        return err;
    if (ch->type != t) {
        snprintf(msg, msg_cap, "channel %s changes type from %s to %s at event %" PRIu64, ch->name,
                 ch->type->name, t->name, c->n_events - 1u);
        return -EINVAL;
    }
    lcmlog_msg_t m;
    const type_t *dt;
    if (lcmlog_decode(ev->data, ev->data_len, &dt, &m) != 0) {
        snprintf(msg, msg_cap, "event %" PRIu64 " on %s does not decode as %s (%" PRIu32 " bytes)",
                 c->n_events - 1u, ch->name, t->name, ev->data_len);
        return -EINVAL;
    }
    if (!c->list)
        write_row(ch->out, ev->utime, t, &m);
    ch->count++;
    lcmlog_release(t, &m);
    return 0;
}

int lcmlog_convert(lcmlog_conv_t *c, const uint8_t *buf, size_t len, char *msg, size_t msg_cap)
{
    size_t off = 0;
    lcmlog_conv_reset(c);
    if (msg_cap > 0)
        msg[0] = '\0';
    int err = lcmlog_check_start(buf, len, msg, msg_cap);
    if (err)
        return err;
    for (;;) {
        lcmlog_event_t ev;
        size_t next = 0, skip = 0;
        err = lcmlog_frame(buf, len, off, &ev, &next, &skip);
        if (err == -ENODATA)
            return 0;
        if (err) {
            if (off + skip < len)
                snprintf(msg, msg_cap, "corrupt log: %zu bytes that are not an event at offset %zu (before event %"
                         PRIu64 ")", skip, off, c->n_events);
            else
                snprintf(msg, msg_cap, "truncated or corrupt log: %zu trailing bytes at offset %zu are not a whole "
                         "event (after %" PRIu64 " events)", skip, off, c->n_events);
            return -EINVAL;
        }
        c->n_events++;
        err = convert_event(c, &ev, msg, msg_cap);
        if (err)
            return err;
        off = next;
    }
}

int lcmlog_conv_close(lcmlog_conv_t *c, char *msg, size_t msg_cap)
{
    int err = 0;
    for (unsigned i = 0; i < c->n_chans; i++) {
        lcmlog_chan_t *ch = &c->chan[i];
        if (ch->out != NULL && ch->out != c->to && fclose(ch->out) != 0) {
            snprintf(msg, msg_cap, "writing %s.csv failed", ch->name);
            err = -EIO;
        }
        ch->out = NULL;
    }
    return err;
}
