/* log2csv's reader: LCM event logs of stride's types, framed, decoded and written as CSV
 * (lcmlog.c). A function on a buffer holding the whole log, so that a fuzz target
 * (tests/fuzz/fuzz_log2csv.c) can call it on raw bytes. Not RT code: an offline tool.
 *
 * The log is untrusted. Its frame (LCM's event log format, big-endian): the sync word EDA1DA01,
 * the event number (int64), the receive time (int64, us since the epoch), the channel name's
 * length (int32, 1..LCMLOG_CHANNEL_MAX), the message's length (int32, >= 0), the channel name
 * (no NUL byte), the message. A message's first 8 bytes are its type's fingerprint. */
#ifndef STRIDE_LCMLOG_H
#define STRIDE_LCMLOG_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "stride_can_stats.h"
#include "stride_command.h"
#include "stride_command_status.h"
#include "stride_event.h"
#include "stride_joint_state.h"
#include "stride_loop_timing.h"
#include "stride_sim_truth.h"
#include "stride_walk_state.h"

#define LCMLOG_SYNC 0xEDA1DA01u
#define LCMLOG_HEADER_BYTES 28u
#define LCMLOG_CHANNEL_MAX 255u   /* bytes of a channel name */
#define LCMLOG_MAX_CHANNELS 64u
#define LCMLOG_MSG_MAX (1u << 20) /* bytes of a message (ours are a few KiB) */

/* One framed event; channel and data point into the log's buffer (channel not terminated). */
typedef struct {
    int64_t event_num;
    int64_t utime;
    const char *channel;
    uint32_t channel_len;
    const uint8_t *data;
    uint32_t data_len;
} lcmlog_event_t;

/* A message of one of stride's types, decoded (the generated decoder's struct). */
typedef union {
    stride_joint_state joint_state;
    stride_walk_state walk_state;
    stride_loop_timing loop_timing;
    stride_can_stats can_stats;
    stride_event event;
    stride_command command;
    stride_command_status command_status;
    stride_sim_truth sim_truth;
} lcmlog_msg_t;

typedef struct lcmlog_type lcmlog_type_t;

/* The type's name (the .lcm struct's: "joint_state", ...). */
const char *lcmlog_type_name(const lcmlog_type_t *t);

/* Frame the event at buf[off..len-1]. Returns 0 with *ev and *next (the offset after it);
 * -ENODATA at the end (off == len); -EINVAL when the bytes at off are not an event: *skip then
 * counts the bytes up to the next sync word (or to the end), *ev and *next untouched. */
int lcmlog_frame(const uint8_t *buf, size_t len, size_t off, lcmlog_event_t *ev, size_t *next,
                 size_t *skip);

/* Decode a message by its fingerprint. Returns 0 with *type and *msg set (release it with
 * lcmlog_release), -ENOENT for a type that is not ours, -EINVAL for a message that does not
 * decode to exactly its length, is longer than LCMLOG_MSG_MAX, or does not re-encode to the
 * same bytes (a string with a NUL inside: *type set, nothing to release). Not reentrant (a
 * static scratch buffer). */
int lcmlog_decode(const uint8_t *data, uint32_t len, const lcmlog_type_t **type, lcmlog_msg_t *msg);
void lcmlog_release(const lcmlog_type_t *type, lcmlog_msg_t *msg);

/* Encode a decoded message into buf (cap bytes). Returns its length, or -ENOSPC. */
int lcmlog_encode(const lcmlog_type_t *type, const lcmlog_msg_t *msg, uint8_t *buf, size_t cap);

/* The conversion: options, then what it found. */
typedef struct {
    const lcmlog_type_t *type;
    FILE *out;              /* NULL with list */
    uint64_t count;         /* rows (messages) */
    char name[LCMLOG_CHANNEL_MAX + 1u];
} lcmlog_chan_t;

typedef struct {
    /* options, set before lcmlog_convert */
    const char *out_dir;    /* one file per channel, OUT_DIR/CHANNEL.csv (NULL: ".") */
    FILE *to;               /* instead: every row to this stream (log2csv --channel to stdout) */
    const char *only;       /* NULL, or the one channel to convert */
    int list;               /* count only: no CSV written */
    /* results */
    lcmlog_chan_t chan[LCMLOG_MAX_CHANNELS];
    unsigned n_chans;
    uint64_t n_events;      /* framed */
    uint64_t n_foreign;     /* messages of types that are not ours, skipped */
    uint64_t n_other;       /* messages on channels --channel left out */
} lcmlog_conv_t;

/* Zero the results; the options are left as they are. */
void lcmlog_conv_reset(lcmlog_conv_t *c);

/* 0 if buf starts with the sync word; else -EINVAL with msg "not an LCM log (...)". */
int lcmlog_check_start(const uint8_t *buf, size_t len, char *msg, size_t msg_cap);

/* Convert the log in buf[0..len-1]: every event framed, our types decoded, a CSV header row per
 * channel (log_utime, then the fields in declaration order, arrays flattened as name_i and
 * name_i_j) and a row per message; doubles with 17 significant digits. Returns 0, or on the
 * first damage -EINVAL (not a log, bytes that are not an event, a truncated event, a message
 * that does not decode, a channel that changes type), -ENOSPC (more than LCMLOG_MAX_CHANNELS
 * channels) or -EIO (a CSV file cannot be opened) with msg (msg_cap bytes, NUL-terminated)
 * saying what and where; the rows before the damage are written and counted. Close the files
 * with lcmlog_conv_close. */
int lcmlog_convert(lcmlog_conv_t *c, const uint8_t *buf, size_t len, char *msg, size_t msg_cap);

/* Close the per-channel files. Returns 0, or -EIO if one failed (msg names it). */
int lcmlog_conv_close(lcmlog_conv_t *c, char *msg, size_t msg_cap);

#endif /* STRIDE_LCMLOG_H */
