/* stride — LCM telemetry and commands for walkctl and walksim.
 *
 * Real-time side (the loop): builds a message struct (lcmtypes/, generated stride_*.h) and calls
 * tlm_put_*(). That encodes the message with the generated *_encode() straight into a slot of a
 * fixed single-producer single-consumer ring (tlm_ring.h). The generated encoders of our
 * fixed-size types do not allocate (tests/integ/test_tlm.c counts malloc calls to prove it), and
 * their type hashes are computed once in tlm_open(), so the loop never allocates, never takes a
 * lock and never touches a socket. A full ring drops the record and counts it.
 *
 * Non-real-time side: a publisher thread (SCHED_OTHER, explicitly: it does not inherit the
 * loop's SCHED_FIFO) drains the ring and calls lcm_publish(). With commands enabled a subscriber
 * thread receives STRIDE_CMD, decodes it (untrusted: a decode failure is counted), checks its MAC
 * with the robot's key when it has one (tlm_auth.h: refused unsigned, other key, bad MAC, each
 * counted with its reason before the validator sees the command), validates it
 * with firmware/core/cmd.h at the controller time the loop last stored with tlm_set_time(),
 * answers every command on STRIDE_CMD_STATUS (published from that thread), and passes
 * accepted ones to the loop through a second SPSC ring (tlm_cmd_poll()). Over udpm the
 * subscriber has its own LCM instance with a 2 MB receive buffer (a socket on the multicast
 * group also receives our own 1 kHz telemetry; with the default 208 kB a busy machine lost a
 * third of a command burst, with 2 MB none in tests/sil/test_lcm_commands.sh). A command the
 * loop has no room for (command ring full) is refused as rate limited.
 * LCM is UDP: a command can still be lost; a sender that gets no answer resends with a new
 * sequence number.
 *
 * Call order: tlm_default_config(), tlm_open(), tlm_start() (before the loop raises its own
 * priority or pins itself, so the threads do not start on the loop's CPU), the loop, tlm_close().
 */
#ifndef STRIDE_TLM_H
#define STRIDE_TLM_H

#include <pthread.h>
#include <stdint.h>

#include "cmd.h"
#include "tlm_auth.h"
#include "tlm_ring.h"

#include "stride_can_stats.h"
#include "stride_command.h"
#include "stride_command_status.h"
#include "stride_event.h"
#include "stride_joint_state.h"
#include "stride_loop_timing.h"
#include "stride_sim_truth.h"
#include "stride_walk_state.h"

#define TLM_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
#define TLM_CMD_CHANNEL "STRIDE_CMD"
/* Commands liblcm may hold for the subscriber thread before it drops one (its default is 30):
 * a 4096-command burst sent back to back is validated, refused and counted in full. */
#define TLM_CMD_QUEUE 4096

/* Channels; tlm_channel_name() gives the LCM channel name. */
typedef enum {
    TLM_CH_JOINTS = 0,     /* STRIDE_JOINTS      joint_state     every tick by default */
    TLM_CH_WALK = 1,       /* STRIDE_WALK        walk_state      100 Hz */
    TLM_CH_TIMING = 2,     /* STRIDE_TIMING      loop_timing     10 Hz */
    TLM_CH_CAN = 3,        /* STRIDE_CAN         can_stats       10 Hz */
    TLM_CH_EVENT = 4,      /* STRIDE_EVENT       event           when it happens */
    TLM_CH_CMD_STATUS = 5, /* STRIDE_CMD_STATUS  command_status  one per command received */
    TLM_CH_SIM_TRUTH = 6,  /* STRIDE_SIM_TRUTH   sim_truth       walksim, every tick */
    TLM_CH_SIM_TIMING = 7, /* STRIDE_SIM_TIMING  loop_timing     walksim, 10 Hz */
    TLM_CH_SIM_EVENT = 8,  /* STRIDE_SIM_EVENT   event           walksim, when it happens */
    TLM_CH_COUNT = 9
} tlm_channel_t;

/* Ring capacity: 1024 records of up to 2040 bytes (the largest type, walk_state, is ~1.1 kB):
 * a second of joint states at 1 kHz even if the publisher stalls that long. */
#define TLM_RING_SLOTS 1024u
#define TLM_SLOT_BYTES 2048u
#define TLM_CMD_SLOTS 32u
#define TLM_CMD_SLOT_BYTES ((uint32_t)((sizeof(cmd_t) + sizeof(tlm_ring_rec_t) + 7u) / 8u * 8u))
#define TLM_TEXT_MAX 64u /* event and status text, with its NUL */
/* Receive buffer of the command subscriber's udpm socket (capped by net.core.rmem_max). */
#define TLM_CMD_RECV_BUF_BYTES 2097152u

typedef struct {
    const char *url;               /* NULL: TLM_DEFAULT_URL. "memq://" stays in the process */
    double loop_rate_hz;           /* ticks per second of the loop that calls tlm_due() */
    double rate_hz[TLM_CH_COUNT];  /* per channel; <= 0 off; >= loop_rate_hz every tick */
    int commands;                  /* 1: listen on STRIDE_CMD (walkctl --commands) */
    int auth;                      /* 1: every command must carry a MAC made with key */
    tlm_key_t key;                 /* with auth (tlm_key_load()); tlm_open() copies it */
    double clock_skew_s;           /* with auth: the date rule's allowance (tlm_auth.h: Dates),
                                      0..600 s; tlm_default_config: TLM_CLOCK_SKEW_DEFAULT_S */
    cmd_limits_t cmd_limits;       /* the envelope and rate limit for commands */
    int loop_cpu;                  /* >= 0: the CPU the real-time loop is pinned to; the
                                      telemetry threads then run on every other online CPU
                                      (their UDP sends run the loopback's softirq on their own
                                      CPU, not the loop's). -1 (default): wherever they start */
} tlm_config_t;

typedef struct {
    uint64_t put;            /* records the loop handed over */
    uint64_t dropped;        /* ring full */
    uint64_t encode_errors;  /* a message that did not encode (or did not fit a slot) */
    uint64_t published;      /* lcm_publish() succeeded */
    uint64_t publish_errors; /* lcm_publish() failed */
    uint64_t cmd_received;   /* messages on STRIDE_CMD */
    uint64_t cmd_accepted;   /* passed to the loop */
    uint64_t cmd_rejected;   /* refused (validation, malformed, or the command ring full) */
    uint64_t cmd_ring_full;
    uint64_t cmd_unsigned;   /* refused by the MAC check: no MAC (CMD_R_UNSIGNED) */
    uint64_t cmd_other_key;  /* another key id (CMD_R_KEY) */
    uint64_t cmd_bad_mac;    /* the MAC does not match (CMD_R_MAC) */
    uint64_t cmd_expired;    /* a good MAC, dated outside this run (CMD_R_EXPIRED) */
} tlm_stats_t;

/* The telemetry context. Large (about 2 MB of ring): declare it static. Fields are private. */
typedef struct {
    tlm_config_t cfg;
    void *lcm;                       /* lcm_t: telemetry and status answers */
    void *lcm_sub;                   /* lcm_t: commands (== lcm unless udpm) */
    uint32_t every[TLM_CH_COUNT];    /* publish when tick % every == 0; 0 = off */
    tlm_ring_t ring;
    uint64_t ring_mem[TLM_RING_SLOTS * TLM_SLOT_BYTES / 8u];
    tlm_ring_t cmd_ring;
    uint64_t cmd_mem[TLM_CMD_SLOTS * ((sizeof(cmd_t) + sizeof(tlm_ring_rec_t) + 7u) / 8u)];
    int open, started, running;      /* running: atomic */
    pthread_t pub_thread, sub_thread;
    uint64_t t_bits;                 /* controller time (double bits), atomic */
    cmd_validator_t validator;       /* subscriber thread only */
    void *subscription;
    uint64_t encode_errors, published, publish_errors; /* atomic */
    uint64_t cmd_received, cmd_accepted, cmd_rejected, cmd_ring_full; /* atomic */
    uint64_t cmd_auth[4];            /* atomic: unsigned, other key, bad MAC, expired */
    int64_t start_utime_us;          /* tlm_open()'s wall clock: the date rule's start */
} tlm_t;

/* Defaults for a loop at loop_rate_hz: joint states every tick, walk state 100 Hz, timing and
 * CAN 10 Hz, events and status always, sim truth every tick, sim timing 10 Hz; commands off.
 * With commands on, fill cmd_limits (cmd_limits_from_gait() with the gait in use). */
void tlm_default_config(tlm_config_t *c, double loop_rate_hz);

/* Per-channel rates from a spec "NAME=HZ,NAME=HZ,..." where NAME is a channel's LCM name
 * (STRIDE_JOINTS) or the same without the STRIDE_ prefix (JOINTS, case-insensitive), HZ a
 * number >= 0 (0 switches the channel off; at or above the loop rate: every tick). NULL or ""
 * changes nothing. -EINVAL for an unknown name or a bad number; *c is then unchanged. */
int tlm_config_rates(tlm_config_t *c, const char *spec);

/* Connect to LCM and set everything up. Not RT-safe. -EINVAL bad config (rate not finite or
 * <= 0, bad command limits), -EPERM commands without a key (auth 0) on a URL whose packets can
 * leave the machine (tlm_cmd_policy()), -EIO lcm_create() failed (the URL or the network: LCM's udpm needs a
 * multicast route: README.md, "Multicast on a developer's machine"). */
int tlm_open(tlm_t *t, const tlm_config_t *cfg);

/* Start the publisher (and, with commands, the subscriber) thread. Not RT-safe. -EINVAL not
 * open or started already, -errno from pthread_create. */
int tlm_start(tlm_t *t);

/* Stop the threads (the publisher drains what is queued first), disconnect, wipe the key. Safe
 * on a context that never opened. Not RT-safe. */
void tlm_close(tlm_t *t);

/* The LCM channel name of a channel, NULL outside the enum. */
const char *tlm_channel_name(tlm_channel_t ch);

/* RT-safe. 1 when channel ch is due at this tick (by its configured rate), else 0. */
int tlm_due(const tlm_t *t, tlm_channel_t ch, uint64_t tick);

/* RT-safe: encode into the ring. Return 0, -ENOSPC ring full (dropped, counted), -EMSGSIZE /
 * -EINVAL the message did not encode (counted), -ENODEV not open or the channel is off. The
 * message is not kept: the caller may reuse it at once. */
int tlm_put_joint_state(tlm_t *t, const stride_joint_state *m);
int tlm_put_walk_state(tlm_t *t, const stride_walk_state *m);
int tlm_put_loop_timing(tlm_t *t, tlm_channel_t ch, const stride_loop_timing *m); /* TIMING or SIM_TIMING */
int tlm_put_can_stats(tlm_t *t, const stride_can_stats *m);
int tlm_put_sim_truth(tlm_t *t, const stride_sim_truth *m);
/* An event (EVENT or SIM_EVENT); text is cut to TLM_TEXT_MAX - 1 bytes; joint/bus -1 for none. */
int tlm_put_event(tlm_t *t, tlm_channel_t ch, int64_t tick, double t_s, int8_t severity,
                  int32_t code, int8_t joint, int8_t bus, double value, const char *text);

/* RT-safe: the controller time the command validator uses (store it every tick). */
void tlm_set_time(tlm_t *t, double t_s);

/* RT-safe: the next validated command, if any. Returns 1 with *out filled, 0 when none, -ENODEV
 * when commands are off. */
int tlm_cmd_poll(tlm_t *t, cmd_t *out);

/* The validator's command from a decoded LCM `command` message (every field copied, nothing
 * checked: cmd.h validates it). Pure; also what the command fuzz target feeds the validator. */
void tlm_cmd_from_msg(const stride_command *m, cmd_t *out);

/* A snapshot of the counters (any thread). */
void tlm_get_stats(const tlm_t *t, tlm_stats_t *out);

/* The LCM instance, for tests and tools that publish or subscribe beside it (lcm_t *). */
void *tlm_lcm(tlm_t *t);

/* Wall clock in microseconds since the epoch (CLOCK_REALTIME): the utime of every message.
 * RT-safe (vDSO clock read). */
int64_t tlm_utime_now(void);

#endif /* STRIDE_TLM_H */
