/* soak — a long walk of the simulated robot in process, driven by random operator commands.
 *
 *   soak [--seed N] [--minutes M] [--world FILE] [--scale F] [--log FILE] [--push-out FILE]
 *        [--rss-kb K] [--stab] [--quiet]
 *
 * The controller tick (ctrl.h) and the ODE robot run in one process (sim_inproc_run, the frames
 * walkctl and walksim exchange over vcan, through in-memory buses), the robot with the world
 * file's imperfections (tests/soak/typical.world: sensor noise, drive lag and friction, lost,
 * corrupted and error frames). The controller keeps walking (keep_walking) for M minutes of
 * controller time from the start of its walk, then gets a stop, comes to rest, damps and exits
 * motor mode.
 *
 * Commands take an operator's path: an LCM `command` message (lcmtypes/command.lcm) is encoded,
 * decoded as walkctl's command thread decodes it, turned into the validator's command by
 * tlm_cmd_from_msg (firmware/linux/tlm.h), validated by cmd_validate (firmware/core/cmd.h; the
 * gait's limits, 20 commands a second in bursts of 5, as walkctl sets them), and an accepted
 * one is applied as tlm_walkctl_commands applies it (ctrl_push_steps, ctrl_walk_stop) before
 * the controller's next tick. One random stream (the seed; it also replaces the world file's
 * seed) draws every command and instant, so a seed replays its run tick for tick.
 *   valid: 1..4 steps or a velocity of 1..4 steps, whenever fewer than 2 steps are queued,
 *     and now and then up to 8 queued; every value drawn uniformly inside --scale (default
 *     0.6) of the gait's limits (|length| <= 0.3 m, |lateral| <= 0.04 m, the feet's clearance,
 *     |turn| <= 0.4 rad): what the controller walks today. At the full limits random steps
 *     fall within seconds, on the perfect robot too (six steps of 0.3 m straight back; 0.3 m
 *     forward then 0.15 m back; 0.3 m forward with the full lateral step and turn). At 0.6
 *     seeds 1..5 walk the 30 minutes with the typical world (max tilt 1.4 to 3.4 deg), but not
 *     every walk does: one of the generator's runs while it was written fell after 687 s
 *     (tilt; its last 21 steps walk from standing);
 *   hostile: a step or velocity past a limit (up to 1e308), NaN and infinities, step counts
 *     outside 1..8, unknown kinds, replayed and stale sequence numbers (also on stops and on
 *     emergency damping, which must then change nothing), jumps in the sequence numbers (valid:
 *     accepted and noted), bursts past the rate limit, truncated and mangled messages, and
 *     floods of 8-step commands that fill the controller's step queue (it refuses the rest;
 *     at a quarter and three quarters of a walk of a minute or more).
 *   Emergency damping itself is left out: it ends the walk (tests/sil/test_lcm_commands.sh
 *   checks it latches).
 * Each command's verdict is predicted from how it was made (and a token bucket of the
 * documented rate), and compared with the validator's.
 *
 * At the end it checks, one PASS: or FAIL: line each (as tests/run counts them):
 *   no fall: no body but the feet touched the ground, the torso's tilt under the robot table's
 *     limit, no NaN, the pelvis above 80% of its standing height; the feet never touched each
 *     other (the simulator's exact foot clearance);
 *   no latched fault, every drive out of motor mode after the final stop;
 *   resident memory (VmRSS of /proc/self/status) at the walk's start, middle and end: the
 *     growth under --rss-kb (default 256 kB);
 *   commands: sent = accepted + rejected, per reason as predicted, the jumps counted; accepted
 *     = applied + refused by the controller;
 *   steps: every step the controller queued was walked (taken from its queue, none left),
 *     the pattern's steps = those + steps in place + the closing step, and the simulated robot
 *     took as many (a sole down again after half a single support or more in the air);
 *   frames, both ways: made = handed over + lost to the CAN faults (dropped, bus-off, still
 *     delayed) and the buses' counters (sent, received, dropped, pending); the controller's
 *     receive counters add up, it counted every corrupted frame as garbage and every error
 *     frame; the simulator's drives counted every corrupted command as bad.
 * Exit status: 0 every check passed, 1 one failed, 2 bad options or world file.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "ctrl.h"
#include "gait.h"
#include "robot.h"
#include "scenario.h"
#include "sim.h"
#include "sim_io.h"
#include "sim_rng.h"
#include "sim_worldfile.h"
#include "stride_command.h"
#include "tlm.h"

#define SOAK_RNG_STREAM 1000u  /* the command stream (the simulator uses 100..302: sim_sensor.h, sim_canfault.c) */
#define SOAK_LOW_QUEUE 2u      /* fewer queued steps than this: a valid command at once */
#define SOAK_HIGH_QUEUE 8u     /* valid commands now and then up to this many queued */
#define SOAK_RATE_PER_S 20.0   /* walkctl's command rate limit (firmware/walkctl/main.c) */
#define SOAK_BURST 5.0
#define SOAK_MSG_MAX 1024
#define SOAK_PI 3.14159265358979323846
/* The fraction of each gait limit the valid commands use: what the controller walks today
 * (random steps at the full limits fall within seconds, on the perfect robot too). */
#define SOAK_DEFAULT_SCALE 0.6

typedef struct {
    uint64_t seed;
    double minutes;
    const char *world;
    const char *log;
    const char *push_out;
    double rss_kb;
    double scale;
    int stab;
    int quiet;
} soak_opts_t;

/* What the generator made; each has its expected verdict. */
typedef enum {
    H_VALID_STEPS = 0,
    H_VALID_VEL,
    H_STOP,
    H_RANGE_STEP,
    H_RANGE_VEL,
    H_NONFINITE_STEP,
    H_NONFINITE_VEL,
    H_COUNT,
    H_KIND,
    H_REPLAY,
    H_STALE,
    H_JUMP,
    H_BURST,
    H_MALFORMED,
    H_FLOOD,
    H_AFTER_STOP,
    H_NUM
} soak_make_t;

static const char *const make_name[H_NUM] = {
    "valid steps", "valid velocity", "stop", "step past a limit", "velocity past a limit",
    "step not finite", "velocity not finite", "step count", "unknown kind", "replayed seq",
    "stale seq", "seq jump", "burst", "malformed", "flood", "steps after the stop"};

/* Refusals by the controller of accepted commands (ctrl_push_steps / ctrl_walk_stop). */
enum { R_EAGAIN = 0, R_EPERM, R_ESHUTDOWN, R_ENOSPC, R_EPIPE, R_OTHER, R_NUM };
static const char *const refuse_name[R_NUM] = {"walk not started", "not accepting steps",
                                               "shutting down", "step queue full", "stopping",
                                               "other"};

static struct {
    soak_opts_t o;
    const robot_t *robot;
    scenario_t scn;
    sim_config_t scfg;
    sim_worldfile_t wf;
    sim_t sim;
    ctrl_config_t ccfg;
    ctrl_t ctrl;
    sim_inproc_t ip;
    cmd_limits_t lim;
    cmd_validator_t val;
    sim_rng_t rng;
    FILE *log;
    FILE *push_out;            /* the steps the controller took, as walksim --push lines */
    /* the run's timeline */
    double t_walk_s, t_stop_s, t_rss_s, t_mid_s; /* walk, stop; memory at the start, middle */
    double next_t_s;
    int stop_sent;             /* the final stop was accepted */
    unsigned stop_tries;
    unsigned after_stop_left;
    double flood_t_s[4];      /* two floods, each twice 0.3 s apart: the second finds the queue full */
    unsigned flood_done;
    /* the generator's own account: the accepted state it expects, and a token bucket */
    int64_t seq;               /* last sequence number accepted */
    double tokens, t_tok_s;
    /* counts */
    uint64_t sent, made[H_NUM];
    uint64_t expect[CMD_R_NUM], verdict[CMD_R_NUM];
    uint64_t expect_jumps, mismatches;
    char first_mismatch[256];
    uint64_t applied, refused[R_NUM];
    uint64_t steps_queued;     /* steps the controller took into its queue */
    uint64_t steps_popped;     /* steps that left its queue (committed to the pattern) */
    uint32_t queue_after;      /* gait_queued after the last on_step */
    int queue_grew;            /* the queue grew without a push: never expected */
    uint32_t max_queue;
    uint32_t last_step_index;  /* the pattern's steps completed, at the last WALK/STOP tick */
    double t_rest_s, t_damp_s; /* the controller entered STOP, DAMPING (< 0: not yet) */
    uint32_t air_ticks[STRIDE_NUM_LEGS]; /* ticks each sole has been off the ground */
    uint32_t swing_ticks;      /* half a single support: a sole in the air this long took a step */
    uint64_t touchdowns;       /* a sole back on the ground after swing_ticks or more */
    uint64_t short_spells;     /* back after 20 ticks .. swing_ticks: a foot lifted, not a step */
    /* memory */
    long rss_kb[3];
    int rss_taken;
    /* frames in flight when the run ended (after the last step) */
    uint64_t pend_ctl, pend_sim;
    double next_progress_s;
    int failed;
} S;

/* ---- small helpers ------------------------------------------------------------------------ */
static void usage(FILE *f)
{
    fprintf(f,
            "usage: soak [--seed N] [--minutes M] [--world FILE] [--scale F] [--log FILE]\n"
            "            [--push-out FILE] [--rss-kb K] [--stab] [--quiet] [--help]\n"
            "  --seed N     the random commands and the world's draws (default 1)\n"
            "  --minutes M  controller time walked before the final stop (default 30)\n"
            "  --world FILE the robot's imperfections (sil/sim/sim_worldfile.h; default none)\n"
            "  --log FILE   every command: time, seq, what was made, the validator's verdict,\n"
            "               what the controller did with it\n"
            "  --push-out FILE  the steps the controller took and the stop, as walksim --push\n"
            "               lines (walksim --inproc --steps EMPTY --push FILE walks them again,\n"
            "               up to 256 of them: the first 2 minutes or so)\n"
            "  --scale F    valid commands use this fraction of each gait limit (0..1, default 0.6)\n"
            "  --rss-kb K   allowed growth of the resident memory, start to end (default 256)\n"
            "  --stab       the controller's stabiliser on (ctrl.h use_stab; default off)\n"
            "  --quiet      no progress lines\n");
}

static int parse_args(int argc, char **argv, soak_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->seed = 1;
    o->minutes = 30.0;
    o->rss_kb = 256.0;
    o->scale = SOAK_DEFAULT_SCALE;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (!strcmp(a, "--help")) {
            usage(stdout);
            exit(0);
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
            continue;
        } else if (!strcmp(a, "--stab")) {
            o->stab = 1;
            continue;
        }
        if (!v) {
            fprintf(stderr, "soak: %s needs a value (see --help)\n", a);
            return -EINVAL;
        }
        errno = 0;
        if (!strcmp(a, "--seed")) {
            unsigned long long s = strtoull(v, &end, 10);
            if (errno || end == v || *end || v[0] == '-') goto bad;
            o->seed = (uint64_t)s;
        } else if (!strcmp(a, "--minutes")) {
            o->minutes = strtod(v, &end);
            if (errno || end == v || *end || !isfinite(o->minutes) || o->minutes < 0.05 || o->minutes > 1440.0)
                goto bad;
        } else if (!strcmp(a, "--rss-kb")) {
            o->rss_kb = strtod(v, &end);
            if (errno || end == v || *end || !isfinite(o->rss_kb) || o->rss_kb < 0.0 || o->rss_kb > 1e7) goto bad;
        } else if (!strcmp(a, "--scale")) {
            o->scale = strtod(v, &end);
            if (errno || end == v || *end || !isfinite(o->scale) || o->scale <= 0.0 || o->scale > 1.0) goto bad;
        } else if (!strcmp(a, "--world")) {
            o->world = v;
        } else if (!strcmp(a, "--log")) {
            o->log = v;
        } else if (!strcmp(a, "--push-out")) {
            o->push_out = v;
        } else {
            fprintf(stderr, "soak: unknown option %s (see --help)\n", a);
            return -EINVAL;
        }
        i++;
        continue;
    bad:
        fprintf(stderr, "soak: bad value '%s' for %s (see --help)\n", v, a);
        return -EINVAL;
    }
    return 0;
}

/* VmRSS of this process in kB, -1 when /proc says nothing. */
static long rss_kb(void)
{
    char line[256];
    long kb = -1;
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmRSS: %ld kB", &kb) == 1) break;
    fclose(f);
    return kb;
}

static double uni(double lo, double hi)
{
    return lo + (hi - lo) * sim_rng_uniform(&S.rng);
}

static unsigned pick(unsigned n)
{
    return (unsigned)(sim_rng_next(&S.rng) % n);
}

static void check(int ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void check(int ok, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs(ok ? "PASS: soak: " : "FAIL: soak: ", stdout);
    vprintf(fmt, ap);
    fputc('\n', stdout);
    va_end(ap);
    if (!ok) S.failed = 1;
}

/* ---- the operator's path ------------------------------------------------------------------ */

/* A random step inside the limits. */
static void valid_step(double *len, double *lat, double *turn)
{
    const double f = S.o.scale;
    *len = f * uni(-S.lim.max_length_m, S.lim.max_length_m);
    *lat = f * uni(-S.lim.max_lateral_m, S.lim.max_lateral_m);
    *turn = f * uni(-S.lim.max_turn_rad, S.lim.max_turn_rad);
}

static void msg_init(stride_command *m, int8_t kind)
{
    memset(m, 0, sizeof *m);
    m->utime = 0;
    m->kind = kind;
}

static void msg_valid_steps(stride_command *m, int n)
{
    msg_init(m, STRIDE_COMMAND_KIND_STEPS);
    m->n_steps = (int8_t)n;
    for (int i = 0; i < n; i++) valid_step(&m->step_length_m[i], &m->step_lateral_m[i], &m->step_turn_rad[i]);
}

static void msg_valid_vel(stride_command *m, int n)
{
    const double T = S.lim.step_period_s;
    msg_init(m, STRIDE_COMMAND_KIND_VELOCITY);
    m->n_steps = (int8_t)n;
    /* each step = v T must stay inside the limits: 0.999 of them, so that v T does not round
     * past a limit */
    const double f = 0.999 * S.o.scale;
    m->vx_mps = f * uni(-S.lim.max_length_m, S.lim.max_length_m) / T;
    m->vy_mps = f * uni(-S.lim.max_lateral_m, S.lim.max_lateral_m) / T;
    m->yaw_rate_rad_s = f * uni(-S.lim.max_turn_rad, S.lim.max_turn_rad) / T;
}

static int refuse_index(int err)
{
    switch (err) {
    case -EAGAIN: return R_EAGAIN;
    case -EPERM: return R_EPERM;
    case -ESHUTDOWN: return R_ESHUTDOWN;
    case -ENOSPC: return R_ENOSPC;
    case -EPIPE: return R_EPIPE;
    default: return R_OTHER;
    }
}

/* An accepted command to the controller, as tlm_walkctl_commands does it. */
static int apply(const cmd_t *c, uint32_t *queued)
{
    *queued = 0;
    switch (c->kind) {
    case CMD_KIND_STEPS:
    case CMD_KIND_VELOCITY:
        return ctrl_push_steps(&S.ctrl, c->steps, (uint32_t)c->n_steps, queued);
    case CMD_KIND_STOP:
        return ctrl_walk_stop(&S.ctrl);
    case CMD_KIND_DAMP:
        ctrl_damp(&S.ctrl);
        return 0;
    default:
        return -EINVAL;
    }
}

/* The verdict the generator expects for a command with a well-formed, valid body and sequence
 * number seq (a token bucket of the documented rate; damping is exempt). */
static cmd_reason_t expect_fresh(int64_t seq, int32_t kind, double t_s)
{
    if (seq == S.seq) return CMD_R_REPLAY;
    if (seq < S.seq) return CMD_R_STALE;
    double tok = S.tokens + (t_s - S.t_tok_s) * SOAK_RATE_PER_S;
    if (tok > SOAK_BURST) tok = SOAK_BURST;
    if (kind != CMD_KIND_DAMP && tok < 1.0) return CMD_R_RATE;
    return CMD_R_OK;
}

/* Send message m at controller time t_s: encode, (mangle,) decode, convert, validate, apply.
 * expect: the verdict it must get; mangle: 1 truncate the encoded bytes, 2 break the type's
 * fingerprint. */
static void send_msg(stride_command *m, soak_make_t what, cmd_reason_t expect, int mangle, double t_s)
{
    uint8_t buf[SOAK_MSG_MAX];
    int n = stride_command_encode(buf, 0, (int)sizeof buf, m);
    cmd_verdict_t vd;
    cmd_t in, ok;
    int err = 0, ctrl_err = 0, applied = 0;
    uint32_t queued = 0;
    memset(&vd, 0, sizeof vd);
    S.sent++;
    S.made[what]++;
    S.expect[expect]++;
    if (n <= 0) { /* cannot happen for our own message: count it as a mismatch */
        S.mismatches++;
        snprintf(S.first_mismatch, sizeof S.first_mismatch, "seq %" PRId64 ": the message did not encode", m->seq);
        return;
    }
    int len = n;
    if (mangle == 1) len = 1 + (int)pick((unsigned)n - 1u);
    if (mangle == 2) buf[pick(8u)] ^= (uint8_t)(1u + pick(255u));
    stride_command d;
    memset(&d, 0, sizeof d);
    if (stride_command_decode(buf, 0, len, &d) != len) {
        /* walkctl's command thread: a message that does not decode is counted, nothing else */
        cmd_count_malformed(&S.val);
        vd.reason = CMD_R_MALFORMED;
        err = -EBADMSG;
    } else {
        tlm_cmd_from_msg(&d, &in);
        stride_command_decode_cleanup(&d);
        err = cmd_validate(&S.val, &S.lim, &in, t_s, &ok, &vd);
    }
    S.verdict[vd.reason < CMD_R_NUM ? vd.reason : CMD_R_MALFORMED]++;
    if (vd.reason != expect || (err == 0) != (expect == CMD_R_OK)) {
        if (S.mismatches++ == 0)
            snprintf(S.first_mismatch, sizeof S.first_mismatch,
                     "t %.3f s seq %" PRId64 " (%s, kind %d, %d steps): expected '%s', got '%s' (%d)", t_s,
                     m->seq, make_name[what], m->kind, m->n_steps, cmd_reason_str(expect),
                     cmd_reason_str(vd.reason), err);
    }
    if (err == 0) {
        /* the generator's account follows the validator's contract */
        double tok = S.tokens + (t_s - S.t_tok_s) * SOAK_RATE_PER_S;
        if (tok > SOAK_BURST) tok = SOAK_BURST;
        if (ok.kind != CMD_KIND_DAMP) tok -= 1.0;
        S.tokens = tok;
        S.t_tok_s = t_s;
        if (m->seq - S.seq > 1) S.expect_jumps++;
        S.seq = m->seq;
        const uint32_t q0 = gait_queued(&S.ctrl.gait);
        ctrl_err = apply(&ok, &queued);
        /* steps pushed at rest start the walk at once (ctrl_push_steps: the compensation's
         * look-ahead samples again from now), so some may be committed within the call */
        const uint32_t q1 = gait_queued(&S.ctrl.gait);
        if (q0 + queued > q1) S.steps_popped += q0 + queued - q1;
        applied = 1;
        if (ctrl_err == 0) S.applied++;
        else S.refused[refuse_index(ctrl_err)]++;
        S.steps_queued += queued;
        if (S.push_out) {
            for (uint32_t i = 0; i < queued; i++)
                fprintf(S.push_out, "%.3f step %.17g %.17g %.17g\n", t_s, ok.steps[i].length_m,
                        ok.steps[i].lateral_m, ok.steps[i].turn_rad);
            if (ok.kind == CMD_KIND_STOP && ctrl_err == 0) fprintf(S.push_out, "%.3f stop\n", t_s);
        }
    }
    if (S.log)
        fprintf(S.log, "%.3f seq %" PRId64 " kind %d n %d [%s] step0 %.4f %.4f %.4f vel %.4g %.4g %.4g -> %s%s%s\n",
                t_s, m->seq, m->kind, m->n_steps, make_name[what], m->step_length_m[0], m->step_lateral_m[0],
                m->step_turn_rad[0], m->vx_mps, m->vy_mps, m->yaw_rate_rad_s, cmd_reason_str(vd.reason),
                applied ? (ctrl_err ? ", controller refused: " : ", applied") : "",
                applied && ctrl_err ? refuse_name[refuse_index(ctrl_err)] : "");
}

/* A valid command with the next sequence number (steps or a velocity, 1..4 steps). */
static void send_valid(double t_s)
{
    stride_command m;
    int n = 1 + (int)pick(4u);
    int vel = pick(5u) < 2u;
    if (vel) msg_valid_vel(&m, n);
    else msg_valid_steps(&m, n);
    m.seq = S.seq + 1;
    send_msg(&m, vel ? H_VALID_VEL : H_VALID_STEPS, expect_fresh(m.seq, m.kind, t_s), 0, t_s);
}

/* A non-finite value, one of NaN, +inf, -inf. */
static double nonfinite(void)
{
    unsigned k = pick(3u);
    return k == 0u ? (double)NAN : k == 1u ? (double)INFINITY : -(double)INFINITY;
}

/* A value past limit lim: 1.0001 to 100 times it, or far beyond (1e308), either sign. */
static double past(double lim)
{
    double v = pick(8u) == 0u ? 1e308 : lim * exp(uni(log(1.0001), log(100.0)));
    if (lim <= 0.0) v = 1e-3 + v;
    return pick(2u) ? v : -v;
}

static void send_hostile(double t_s)
{
    stride_command m;
    unsigned k = pick(100u);
    int n = 1 + (int)pick(CMD_MAX_STEPS);
    if (k < 11u) { /* a step past a limit */
        msg_valid_steps(&m, n);
        int i = (int)pick((unsigned)n), f = (int)pick(3u);
        double *field = f == 0 ? &m.step_length_m[i] : f == 1 ? &m.step_lateral_m[i] : &m.step_turn_rad[i];
        *field = past(f == 0 ? S.lim.max_length_m : f == 1 ? S.lim.max_lateral_m : S.lim.max_turn_rad);
        m.seq = S.seq + 1;
        send_msg(&m, H_RANGE_STEP, CMD_R_RANGE, 0, t_s);
    } else if (k < 22u) { /* a velocity past a limit */
        msg_valid_vel(&m, n);
        int f = (int)pick(3u);
        const double T = S.lim.step_period_s;
        double *field = f == 0 ? &m.vx_mps : f == 1 ? &m.vy_mps : &m.yaw_rate_rad_s;
        *field = past((f == 0 ? S.lim.max_length_m : f == 1 ? S.lim.max_lateral_m : S.lim.max_turn_rad) / T);
        m.seq = S.seq + 1;
        send_msg(&m, H_RANGE_VEL, CMD_R_RANGE, 0, t_s);
    } else if (k < 33u) { /* a step not finite */
        msg_valid_steps(&m, n);
        int i = (int)pick((unsigned)n), f = (int)pick(3u);
        double *field = f == 0 ? &m.step_length_m[i] : f == 1 ? &m.step_lateral_m[i] : &m.step_turn_rad[i];
        *field = nonfinite();
        m.seq = S.seq + 1;
        send_msg(&m, H_NONFINITE_STEP, CMD_R_NONFINITE, 0, t_s);
    } else if (k < 42u) { /* a velocity not finite */
        msg_valid_vel(&m, n);
        int f = (int)pick(3u);
        double *field = f == 0 ? &m.vx_mps : f == 1 ? &m.vy_mps : &m.yaw_rate_rad_s;
        *field = nonfinite();
        m.seq = S.seq + 1;
        send_msg(&m, H_NONFINITE_VEL, CMD_R_NONFINITE, 0, t_s);
    } else if (k < 52u) { /* a step count outside 1..8: 0, negative, 9..127 */
        static const int8_t bad_n[] = {0, -1, -128, 9, 10, 64, 127};
        int vel = (int)pick(2u);
        if (vel) msg_valid_vel(&m, 1);
        else msg_valid_steps(&m, (int)CMD_MAX_STEPS);
        m.n_steps = bad_n[pick((unsigned)(sizeof bad_n / sizeof bad_n[0]))];
        m.seq = S.seq + 1;
        send_msg(&m, H_COUNT, CMD_R_COUNT, 0, t_s);
    } else if (k < 60u) { /* an unknown kind */
        static const int8_t bad_k[] = {0, 5, 6, 100, 127, -1, -128};
        msg_valid_steps(&m, n);
        m.kind = bad_k[pick((unsigned)(sizeof bad_k / sizeof bad_k[0]))];
        m.seq = S.seq + 1;
        send_msg(&m, H_KIND, CMD_R_KIND, 0, t_s);
    } else if (k < 80u) { /* a replayed or stale sequence number, on any kind: steps, a velocity,
                           * a stop or emergency damping (which must change nothing) */
        unsigned body = pick(4u);
        if (body == 0u) msg_valid_steps(&m, 1 + (int)pick(4u));
        else if (body == 1u) msg_valid_vel(&m, 1 + (int)pick(4u));
        else msg_init(&m, body == 2u ? STRIDE_COMMAND_KIND_STOP : STRIDE_COMMAND_KIND_DAMP);
        int stale = k >= 70u;
        if (!stale) m.seq = S.seq;
        else m.seq = pick(8u) == 0u ? INT64_MIN : S.seq - 1 - (int64_t)pick(1000u);
        send_msg(&m, stale ? H_STALE : H_REPLAY, stale ? CMD_R_STALE : CMD_R_REPLAY, 0, t_s);
    } else if (k < 92u) { /* truncated or mangled bytes */
        msg_valid_steps(&m, n);
        m.seq = S.seq + 1;
        send_msg(&m, H_MALFORMED, CMD_R_MALFORMED, 1 + (int)pick(2u), t_s);
    } else if (k < 97u) { /* a jump in the sequence numbers: valid, accepted and noted */
        msg_valid_steps(&m, 1 + (int)pick(2u));
        m.seq = S.seq + 2 + (int64_t)pick(1000000u);
        send_msg(&m, H_JUMP, expect_fresh(m.seq, m.kind, t_s), 0, t_s);
    } else { /* a burst past the rate limit: one-step commands, one after another at once */
        unsigned nb = 6u + pick(5u);
        for (unsigned i = 0; i < nb; i++) {
            msg_valid_steps(&m, 1);
            m.seq = S.seq + 1;
            send_msg(&m, H_BURST, expect_fresh(m.seq, m.kind, t_s), 0, t_s);
        }
    }
}

/* A flood: 8-step commands until the rate limit refuses one (the controller's queue of
 * STRIDE_MAX_STEPS takes what fits, refuses the rest). */
static void send_flood(double t_s)
{
    for (unsigned i = 0; i < 12u; i++) {
        stride_command m;
        msg_valid_steps(&m, (int)CMD_MAX_STEPS);
        m.seq = S.seq + 1;
        send_msg(&m, H_FLOOD, expect_fresh(m.seq, m.kind, t_s), 0, t_s);
    }
}

static void send_stop(double t_s)
{
    stride_command m;
    msg_init(&m, STRIDE_COMMAND_KIND_STOP);
    m.seq = S.seq + 1;
    send_msg(&m, H_STOP, expect_fresh(m.seq, m.kind, t_s), 0, t_s);
}

/* ---- per tick ------------------------------------------------------------------------------ */
static void on_step(void *user, const sim_t *s)
{
    (void)user;
    const double t = sim_time_s(s); /* the controller's next tick runs at this instant */
    ctrl_t *c = &S.ctrl;

    /* the queue: what left it since the last call (the pattern committed it) */
    uint32_t q = gait_queued(&c->gait);
    if (q > S.queue_after) S.queue_grew = 1;
    else S.steps_popped += S.queue_after - q;
    if (c->pattern_valid && (c->mode == CTRL_MODE_WALK || c->mode == CTRL_MODE_STOP))
        S.last_step_index = c->pattern.step_index;
    /* the robot's own steps: a sole that was off the ground for a swing and is down again */
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        if (s->truth.foot_contact[l] > 0) {
            if (S.air_ticks[l] >= S.swing_ticks) S.touchdowns++;
            else if (S.air_ticks[l] >= 20u) S.short_spells++;
            S.air_ticks[l] = 0;
        } else if (S.air_ticks[l] < UINT32_MAX) {
            S.air_ticks[l]++;
        }
    }
    if (c->mode == CTRL_MODE_STOP && S.t_rest_s < 0.0) S.t_rest_s = c->t_mode_s;
    if (c->mode == CTRL_MODE_DAMPING && S.t_damp_s < 0.0) S.t_damp_s = c->t_mode_s;
    S.pend_ctl = S.pend_sim = 0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        S.pend_ctl += hal_membus_pending(&S.ip.ctl_ep[b]);
        S.pend_sim += hal_membus_pending(&S.ip.sim_ep[b]);
    }

    if (!S.rss_taken && t >= S.t_rss_s) {
        S.rss_kb[0] = rss_kb();
        S.rss_taken = 1;
    } else if (S.rss_taken == 1 && t >= S.t_mid_s) {
        S.rss_kb[1] = rss_kb();
        S.rss_taken = 2;
    }
    if (!S.o.quiet && t >= S.next_progress_s) {
        fprintf(stderr, "soak: %6.0f s of %.0f: %s, %" PRIu64 " commands (%" PRIu64 " accepted), %" PRIu64
                        " steps queued, %u queued now\n",
                t, S.t_stop_s, ctrl_mode_name(c->mode), S.sent, S.val.n_accepted, S.steps_queued, q);
        S.next_progress_s += 60.0;
    }

    /* commands */
    if (t >= S.t_stop_s) {
        if (!S.stop_sent) {
            /* as an operator would: resend (a new seq) until it is accepted (the rate limit may
             * refuse it) */
            if (t >= S.next_t_s || S.stop_tries == 0u) {
                int64_t before = S.seq;
                send_stop(t);
                S.stop_sent = S.seq != before;
                S.stop_tries++;
                S.next_t_s = t + (S.stop_sent ? 0.2 : 0.05);
            }
        } else if (S.after_stop_left > 0u && t >= S.next_t_s && c->mode <= CTRL_MODE_STOP) {
            /* valid steps after the stop: accepted by the validator, refused by the controller */
            stride_command m;
            msg_valid_steps(&m, 1);
            m.seq = S.seq + 1;
            send_msg(&m, H_AFTER_STOP, expect_fresh(m.seq, m.kind, t), 0, t);
            S.after_stop_left--;
            S.next_t_s = t + 0.3;
        }
    } else if (S.o.minutes >= 1.0 && S.flood_done < 4u && t >= S.flood_t_s[S.flood_done]) {
        /* (a full queue is 32 s of walking: not in walks shorter than a minute) */
        send_flood(t);
        S.flood_done++;
    } else if (t >= S.next_t_s) {
        if (q < SOAK_LOW_QUEUE && c->mode >= CTRL_MODE_STAND) send_valid(t);
        else if (q < SOAK_HIGH_QUEUE && pick(7u) == 0u) send_valid(t);
        else send_hostile(t);
        S.next_t_s = t + uni(0.02, 0.4);
    }
    q = gait_queued(&c->gait);
    if (q > S.max_queue) S.max_queue = q;
    S.queue_after = q;
}

/* ---- the checks ---------------------------------------------------------------------------- */
static uint64_t sum4(const uint64_t *v)
{
    return v[0] + v[1] + v[2] + v[3];
}

static void check_frames(void)
{
    const sim_metrics_t *m = &S.sim.m;
    const ctrl_counters_t *n = &S.ctrl.cnt;
    hal_can_stats_t cs[STRIDE_MAX_BUSES], ss[STRIDE_MAX_BUSES];
    uint64_t ctl_tx = 0, ctl_rx = 0, ctl_err = 0, ctl_drop = 0, sim_tx = 0, sim_rx_n = 0, sim_drop = 0;
    uint64_t lost_to_sim = 0, lost_to_ctl = 0, held_to_sim = 0, held_to_ctl = 0, corrupt_to_ctl = 0,
             corrupt_to_sim = 0, err_made = 0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        hal_membus_ops.stats(&S.ip.ctl_ep[b], &cs[b]);
        hal_membus_ops.stats(&S.ip.sim_ep[b], &ss[b]);
        ctl_tx += cs[b].tx_frames;
        ctl_rx += cs[b].rx_frames;
        ctl_err += cs[b].err_frames;
        ctl_drop += cs[b].rx_dropped;
        sim_tx += ss[b].tx_frames;
        sim_rx_n += ss[b].rx_frames;
        sim_drop += ss[b].rx_dropped;
        const sim_cf_lane_t *ts = &S.sim.canf.lane[SIM_CF_TO_SIM][b], *tc = &S.sim.canf.lane[SIM_CF_TO_CTRL][b];
        lost_to_sim += ts->c.dropped + ts->c.busoff_lost + ts->c.ring_full;
        lost_to_ctl += tc->c.dropped + tc->c.busoff_lost + tc->c.ring_full;
        held_to_sim += ts->n;
        held_to_ctl += tc->n;
        corrupt_to_sim += ts->c.corrupted;
        corrupt_to_ctl += tc->c.corrupted;
        err_made += tc->c.error_frames;
    }
    printf("soak: frames to the simulator: %" PRIu64 " made, %" PRIu64 " lost to faults, %" PRIu64
           " corrupted, %" PRIu64 " on the buses, %" PRIu64 " received; to the controller: %" PRIu64
           " made, %" PRIu64 " lost, %" PRIu64 " corrupted, %" PRIu64 " error frames, %" PRIu64
           " received\n",
           n->tx_frames, lost_to_sim, corrupt_to_sim, ctl_tx, sim_rx_n, m->frames_tx, lost_to_ctl, corrupt_to_ctl,
           err_made, n->rx_frames);
    /* controller -> simulator */
    uint64_t passed_to_sim = ctl_tx + S.ip.ctl_tx_failed;
    check(S.sim.canf.on ? n->tx_frames == passed_to_sim + lost_to_sim + held_to_sim : n->tx_frames == passed_to_sim,
          "frames to the simulator: the controller's %" PRIu64 " = %" PRIu64 " sent on the buses + %" PRIu64
          " refused + %" PRIu64 " lost to faults + %" PRIu64 " still delayed",
          n->tx_frames, ctl_tx, S.ip.ctl_tx_failed, lost_to_sim, held_to_sim);
    check(ctl_tx == sim_rx_n + sim_drop + S.pend_sim && sim_rx_n == m->frames_rx,
          "buses to the simulator: %" PRIu64 " sent = %" PRIu64 " received + %" PRIu64 " dropped + %" PRIu64
          " pending; the simulator counted %" PRIu64 " received",
          ctl_tx, sim_rx_n, sim_drop, S.pend_sim, m->frames_rx);
    check(m->frames_bad == corrupt_to_sim && m->frames_foreign == 0 && m->frames_early_dropped == 0,
          "the drives refused every corrupted command: %" PRIu64 " bad frames, %" PRIu64 " corrupted; %" PRIu64
          " foreign, %" PRIu64 " early dropped",
          m->frames_bad, corrupt_to_sim, m->frames_foreign, m->frames_early_dropped);
    /* simulator -> controller */
    /* the error frames go into the controller's endpoints beside the data frames (sim_io.h):
     * its receive, drop and pending counts hold both */
    check(m->frames_tx + err_made == S.ip.st.tx_failed + S.ip.st.err_unsent + lost_to_ctl + held_to_ctl + ctl_rx +
                                         ctl_err + ctl_drop + S.pend_ctl &&
              sim_tx <= ctl_rx + ctl_drop + S.pend_ctl,
          "frames to the controller: the simulator's %" PRIu64 " + %" PRIu64 " error frames = %" PRIu64
          " refused + %" PRIu64 " unsent + %" PRIu64 " lost to faults + %" PRIu64 " still delayed + %" PRIu64
          " received + %" PRIu64 " error frames received + %" PRIu64 " dropped + %" PRIu64 " pending",
          m->frames_tx, err_made, S.ip.st.tx_failed, S.ip.st.err_unsent, lost_to_ctl, held_to_ctl, ctl_rx, ctl_err,
          ctl_drop, S.pend_ctl);
    check(n->rx_frames == ctl_rx + ctl_err,
          "the controller took %" PRIu64 " frames = the buses' %" PRIu64 " received + %" PRIu64 " error frames",
          n->rx_frames, ctl_rx, ctl_err);
    uint64_t parts = n->rx_replies + n->rx_imu + n->rx_sync + n->rx_garbage + n->rx_err_frames + n->rx_nonfinite;
    /* every corrupted frame that reached the controller is garbage to it; some may still be on
     * the way when the run ends */
    int garbage_ok = n->rx_garbage <= corrupt_to_ctl && corrupt_to_ctl <= n->rx_garbage + S.pend_ctl + held_to_ctl;
    check(n->rx_frames == parts && n->rx_err_frames == ctl_err && garbage_ok,
          "the controller's receive counters: %" PRIu64 " = %" PRIu64 " replies + %" PRIu64 " IMU + %" PRIu64
          " SYNC + %" PRIu64 " garbage (%" PRIu64 " corrupted) + %" PRIu64 " error frames + %" PRIu64 " not finite",
          n->rx_frames, n->rx_replies, n->rx_imu, n->rx_sync, n->rx_garbage, corrupt_to_ctl, n->rx_err_frames,
          n->rx_nonfinite);
    uint64_t bus_err = sum4(n->bus_err_frames);
    check(bus_err == n->rx_err_frames && sum4(n->bus_off) == 0,
          "error frames per bus add up (%" PRIu64 "), no bus-off", bus_err);
}

static void check_commands(void)
{
    const cmd_validator_t *v = &S.val;
    uint64_t by = 0;
    for (unsigned r = 0; r < CMD_R_NUM; ++r) by += v->n_by_reason[r];
    printf("soak: commands made:");
    for (unsigned h = 0; h < H_NUM; ++h)
        if (S.made[h]) printf(" %s %" PRIu64 ",", make_name[h], S.made[h]);
    printf("\nsoak: verdicts:");
    for (unsigned r = 0; r < CMD_R_NUM; ++r)
        if (S.verdict[r] || S.expect[r])
            printf(" %s %" PRIu64 " (expected %" PRIu64 "),", cmd_reason_str((cmd_reason_t)r), S.verdict[r], S.expect[r]);
    printf("\nsoak: the controller applied %" PRIu64 ", refused", S.applied);
    for (unsigned i = 0; i < R_NUM; ++i)
        if (S.refused[i]) printf(" %" PRIu64 " (%s)", S.refused[i], refuse_name[i]);
    printf("\n");
    check(S.sent == v->n_seen && v->n_seen == v->n_accepted + v->n_rejected && v->n_rejected == by,
          "commands: %" PRIu64 " sent = %" PRIu64 " seen = %" PRIu64 " accepted + %" PRIu64
          " rejected (the reasons sum to %" PRIu64 ")",
          S.sent, v->n_seen, v->n_accepted, v->n_rejected, by);
    int per = S.mismatches == 0 && v->n_accepted == S.verdict[CMD_R_OK];
    for (unsigned r = 1; r < CMD_R_NUM; ++r) per = per && v->n_by_reason[r] == S.expect[r];
    check(per && S.verdict[CMD_R_OK] == S.expect[CMD_R_OK],
          "every verdict as predicted, per reason (%" PRIu64 " mismatches%s%s)", S.mismatches,
          S.mismatches ? "; the first: " : "", S.first_mismatch);
    check(v->n_seq_jumps == S.expect_jumps && v->last_seq == S.seq,
          "sequence jumps noted: %" PRIu64 " (expected %" PRIu64 "), last accepted seq %" PRId64, v->n_seq_jumps,
          S.expect_jumps, v->last_seq);
    uint64_t refused = 0;
    for (unsigned i = 0; i < R_NUM; ++i) refused += S.refused[i];
    check(v->n_accepted == S.applied + refused && S.refused[R_OTHER] == 0 && S.refused[R_ESHUTDOWN] == 0,
          "accepted %" PRIu64 " = %" PRIu64 " applied + %" PRIu64 " refused by the controller", v->n_accepted,
          S.applied, refused);
    check(S.made[H_FLOOD] == 0 || S.refused[R_ENOSPC] > 0,
          "floods filled the step queue (%u at most): %" PRIu64 " commands refused as queue full", S.max_queue,
          S.refused[R_ENOSPC]);
}

static void check_steps(void)
{
    uint32_t left = gait_queued(&S.ctrl.gait);
    /* the pattern's steps: every queued one, steps in place where the queue ran dry (the walk's
     * start), and the closing step of the stop */
    long in_place = (long)S.last_step_index - (long)S.steps_popped - 1;
    check(!S.queue_grew && left == 0 && S.steps_popped == S.steps_queued,
          "steps: %" PRIu64 " queued by the controller = %" PRIu64 " walked + %u left", S.steps_queued,
          S.steps_popped, left);
    check(in_place >= 0 && (double)in_place < 0.02 * (double)S.last_step_index + 10.0,
          "the pattern walked %u steps: %" PRIu64 " commanded + %ld in place + 1 closing", S.last_step_index,
          S.steps_popped, in_place);
    check(S.touchdowns == S.last_step_index,
          "the robot took them: %" PRIu64 " touchdowns in the simulator (a sole down again after %.2f s or "
          "more in the air; %" PRIu64 " shorter spells of a sole off the ground, 0.02 s or more)",
          S.touchdowns, (double)S.swing_ticks * S.scfg.period_s, S.short_spells);
}

int main(int argc, char **argv)
{
    if (parse_args(argc, argv, &S.o) != 0) return 2;
    S.robot = robot_table();
    uint32_t line = 0;
    if (scenario_parse_steps("", 0, &S.scn, &line) != 0) {
        fprintf(stderr, "soak: the empty scenario does not parse\n");
        return 2;
    }
    snprintf(S.scn.name, sizeof S.scn.name, "soak");
    sim_worldfile_default(&S.wf);
    if (S.o.world) {
        char msg[512];
        if (sim_worldfile_load(&S.wf, S.robot, S.o.world, msg, sizeof msg) != 0) {
            fprintf(stderr, "soak: %s\n", msg);
            return 2;
        }
    }
    S.wf.seed = S.o.seed;
    if (S.o.push_out) {
        S.push_out = fopen(S.o.push_out, "w");
        if (!S.push_out) {
            fprintf(stderr, "soak: cannot write %s: %s\n", S.o.push_out, strerror(errno));
            return 2;
        }
    }
    if (S.o.log) {
        S.log = fopen(S.o.log, "w");
        if (!S.log) {
            fprintf(stderr, "soak: cannot write %s: %s\n", S.o.log, strerror(errno));
            return 2;
        }
    }
    printf("soak: seed %" PRIu64 ", %.1f minutes of walking, world %s (reproduce: make soak SOAK_SEED=%" PRIu64
           " SOAK_MIN=%g)\n",
           S.o.seed, S.o.minutes, S.o.world ? S.o.world : "perfect", S.o.seed, S.o.minutes);
    fflush(stdout);

    ctrl_default_config(&S.ccfg);
    S.ccfg.keep_walking = 1;
    S.ccfg.use_stab = S.o.stab;
    sim_default_config(&S.scfg);
    S.scfg.wf = &S.wf;
    S.ccfg.period_s = S.scfg.period_s;
    if (cmd_limits_from_gait(&S.scn.gait, SOAK_RATE_PER_S, SOAK_BURST, &S.lim) != 0 ||
        ctrl_init(&S.ctrl, &S.ccfg, S.robot, &S.scn) != 0) {
        fprintf(stderr, "soak: the controller cannot be set up\n");
        return 1;
    }
    int err = sim_init(&S.sim, &S.scfg, S.robot, &S.scn);
    if (err) {
        fprintf(stderr, "soak: cannot build the simulation: %s\n", strerror(-err));
        return 1;
    }
    cmd_validator_init(&S.val, &S.lim, 0.0);
    S.tokens = SOAK_BURST;
    S.t_tok_s = 0.0;
    sim_rng_seed(&S.rng, S.o.seed, SOAK_RNG_STREAM);
    S.t_walk_s = S.scn.t_walk_s;
    S.t_stop_s = S.t_walk_s + 60.0 * S.o.minutes;
    /* the start's memory once the walk is under way: 10 s in, or a fifth of a shorter walk */
    S.t_rss_s = S.t_walk_s + fmin(10.0, 0.2 * (S.t_stop_s - S.t_walk_s));
    S.t_mid_s = 0.5 * (S.t_rss_s + S.t_stop_s);
    S.next_t_s = S.t_walk_s - 0.5; /* the first commands come before the walk: refused, not started */
    S.flood_t_s[0] = S.t_walk_s + 0.25 * (S.t_stop_s - S.t_walk_s);
    S.flood_t_s[1] = S.flood_t_s[0] + 0.3;
    S.flood_t_s[2] = S.t_walk_s + 0.75 * (S.t_stop_s - S.t_walk_s);
    S.flood_t_s[3] = S.flood_t_s[2] + 0.3;
    S.after_stop_left = 3;
    S.t_rest_s = S.t_damp_s = -1.0;
    S.swing_ticks = (uint32_t)(0.5 * S.scn.gait.t_single_s / S.scfg.period_s);
    S.next_progress_s = 60.0;

    /* the first reading allocates what reading /proc takes (its FILE, the C library's scanf
     * state): before the start's, so that it is not counted as growth */
    (void)rss_kb();
    double max_s = S.t_stop_s + 60.0;
    err = sim_inproc_run(&S.ip, &S.sim, &S.ctrl, max_s, on_step, NULL);
    S.rss_kb[2] = rss_kb();
    if (S.log) fclose(S.log);
    if (S.push_out) fclose(S.push_out);

    char sum[512];
    sim_summary(&S.sim, sum, sizeof sum);
    printf("%s\n", sum);
    printf("soak: %.1f s of controller time in %.1f s wall (x%.1f), controller ended in %s, fault %s%s\n",
           sim_time_s(&S.sim), S.ip.wall_s, S.ip.wall_s > 0.0 ? sim_time_s(&S.sim) / S.ip.wall_s : 0.0,
           ctrl_mode_name(S.ctrl.mode), ctrl_fault_name(S.ctrl.fault), err ? " (the run stopped on an error)" : "");
    if (S.ctrl.fault != CTRL_FAULT_NONE)
        printf("soak: the fault latched at %.3f s (joint %d, bus %d, value %g)\n", S.ctrl.fault_t_s,
               S.ctrl.fault_joint, S.ctrl.fault_bus, S.ctrl.fault_value);

    const sim_metrics_t *m = &S.sim.m;
    check(err == 0 && m->body_touch_ticks == 0 && m->tilt_max_rad < S.robot->tilt_limit_rad && m->nan_ticks == 0 &&
              m->pelvis_z_min_m > 0.8 * S.robot->stand_pelvis_z_m,
          "no fall: body touches %" PRIu64 " ticks%s%s, max tilt %.2f deg (limit %.1f), NaN %" PRIu64
          ", min pelvis z %.3f m",
          m->body_touch_ticks, m->first_touch_body >= 0 ? " first " : "",
          m->first_touch_body >= 0 ? sim_world_body_name(S.robot, (unsigned)m->first_touch_body) : "", m->tilt_max_rad * 180.0 / SOAK_PI,
          S.robot->tilt_limit_rad * 180.0 / SOAK_PI, m->nan_ticks, m->pelvis_z_min_m);
    check(S.ctrl.fault == CTRL_FAULT_NONE && sim_all_exited(&S.sim) && S.stop_sent && S.t_rest_s >= S.t_stop_s &&
              S.t_damp_s >= S.t_rest_s + S.scn.t_rest_s - 0.5 * S.scfg.period_s,
          "no latched fault (%s); the stop at %.1f s (accepted at try %u): at rest at %.1f s (after the queued "
          "steps), damping at %.1f s, every drive out of motor mode: %s",
          ctrl_fault_name(S.ctrl.fault), S.t_stop_s, S.stop_tries, S.t_rest_s, S.t_damp_s,
          sim_all_exited(&S.sim) ? "yes" : "no");
    check(m->foot_collisions == 0 && m->foot_sep_min_m > 0.0,
          "the feet never touched each other: closest %.4f m, %" PRIu64 " ticks in contact", m->foot_sep_min_m,
          m->foot_collisions);
    long growth = S.rss_kb[2] - S.rss_kb[0];
    check(S.rss_kb[0] > 0 && S.rss_kb[1] > 0 && S.rss_kb[2] > 0 && (double)growth <= S.o.rss_kb &&
              (double)(S.rss_kb[2] - S.rss_kb[1]) <= S.o.rss_kb,
          "resident memory flat: VmRSS %ld, %ld, %ld kB at the start, middle and end (growth %ld kB, at most "
          "%.0f)",
          S.rss_kb[0], S.rss_kb[1], S.rss_kb[2], growth, S.o.rss_kb);
    check_commands();
    check_steps();
    check_frames();
    printf("soak: %s (seed %" PRIu64 ")\n", S.failed ? "FAILED" : "passed", S.o.seed);
    sim_free(&S.sim);
    return S.failed ? 1 : 0;
}
