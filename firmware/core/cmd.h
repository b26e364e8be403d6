/* stride — validation of walk, stop and damping commands (pure, portable core).
 *
 * Commands come from outside (LCM, firmware/linux/tlm.h) and are untrusted. cmd_validate()
 * checks one command against the robot's envelope (the gait limits), a rate limit and the
 * sequence numbers, in this order:
 *   1. structure: a known kind; for KIND_STEPS 1..CMD_MAX_STEPS steps, for KIND_VELOCITY
 *      1..CMD_MAX_STEPS steps to generate                          (CMD_R_KIND, CMD_R_COUNT)
 *   2. every number finite                                        (CMD_R_NONFINITE)
 *   3. inside the envelope: |length| <= max_length_m, |lateral| <= max_lateral_m,
 *      |turn| <= max_turn_rad per step; a velocity command (vx, vy, yaw rate) is turned into
 *      steps of one step period (T_s + T_dbl) each and the steps must be inside the same
 *      limits                                                     (CMD_R_RANGE)
 *   4. controller time finite and not before the last accepted command (CMD_R_TIME)
 *   5. the sequence number greater than the last accepted one (0 before the first, so numbers
 *      start at 1): equal is a replay (CMD_R_REPLAY), smaller is stale (CMD_R_STALE); a gap is
 *      accepted and noted (seq_jump, n_seq_jumps)
 *   6. the rate limit: a token bucket on controller time (rate_per_s tokens a second, at most
 *      burst); each accepted command takes one token, none left is CMD_R_RATE. Emergency
 *      damping (KIND_DAMP) is exempt from the rate limit only: it still needs a fresh sequence
 *      number, so a replayed or stale damping command is refused like any other.
 * A rejected command changes nothing in the accepted state (last sequence number, tokens, time);
 * only the counters move. Every command, good or bad, is counted.
 *
 * Numbers in double (the core's choice, stride_config.h). Everything here is RT-safe: O(1),
 * no allocation, no I/O, no clock reads (time is an argument).
 */
#ifndef STRIDE_CMD_H
#define STRIDE_CMD_H

#include <stdint.h>
#include "gait.h"
#include "stride_config.h"

/* Steps one command can carry (lcmtypes/command.lcm has arrays of this size). */
#define CMD_MAX_STEPS 8u
#if CMD_MAX_STEPS < 1u || CMD_MAX_STEPS > STRIDE_MAX_STEPS
#error "CMD_MAX_STEPS must be 1..STRIDE_MAX_STEPS"
#endif

/* Values as in lcmtypes/command.lcm KIND_*. */
typedef enum {
    CMD_KIND_STEPS = 1,
    CMD_KIND_VELOCITY = 2,
    CMD_KIND_STOP = 3,
    CMD_KIND_DAMP = 4
} cmd_kind_t;

/* Why a command was refused. Index of cmd_validator_t.n_by_reason; at most 16 (the size of
 * command_status.n_by_reason). The receiver decides MALFORMED and the three of the MAC check
 * (firmware/linux/tlm_auth.h) before cmd_validate() and counts them with cmd_count_refused(). */
typedef enum {
    CMD_R_OK = 0,
    CMD_R_MALFORMED = 1, /* could not be decoded at all (counted by the receiver) */
    CMD_R_KIND = 2,      /* unknown kind */
    CMD_R_COUNT = 3,     /* step count outside 1..CMD_MAX_STEPS */
    CMD_R_NONFINITE = 4, /* NaN or infinity */
    CMD_R_RANGE = 5,     /* outside the gait limits */
    CMD_R_TIME = 6,      /* controller time not finite, or before the last accepted command */
    CMD_R_REPLAY = 7,    /* the same sequence number as the last accepted one */
    CMD_R_STALE = 8,     /* a sequence number below the last accepted one */
    CMD_R_RATE = 9,      /* rate limit: no token left */
    CMD_R_UNSIGNED = 10, /* no MAC, and the receiver wants one */
    CMD_R_KEY = 11,      /* signed with another key (its key id is not the receiver's) */
    CMD_R_MAC = 12,      /* the MAC does not match: forged, or modified after signing */
    CMD_R_TERRAIN = 13,  /* a step's height change or sole tilt beyond the gait limits */
    CMD_R_REACH = 14,    /* a step the legs cannot reach (gait_check_step) */
    CMD_R_NUM = 15
} cmd_reason_t;
STRIDE_STATIC_ASSERT(CMD_R_NUM <= 16, cmd_reasons_fit_command_status);

/* A command as received (after the wire decode). kind is an int, not cmd_kind_t, because it
 * is untrusted. */
typedef struct {
    int64_t seq;
    int32_t kind;
    int32_t n_steps;                       /* KIND_STEPS: steps given; VELOCITY: steps to make */
    gait_step_cmd_t steps[CMD_MAX_STEPS];  /* KIND_STEPS */
    double vx_mps, vy_mps, yaw_rate_rad_s; /* KIND_VELOCITY, in the walking frame */
} cmd_t;

/* The envelope and the rate limit. */
typedef struct {
    double max_length_m, max_lateral_m, max_turn_rad; /* per step, as gait_params_t */
    gait_params_t gait;   /* the gait's terrain limits and its reach check (gait_check_step);
                             a step with a height change or tilt needs complete parameters */
    double step_period_s;                             /* T_s + T_dbl: one step of a velocity */
    double rate_per_s;                                /* token refill, > 0 */
    double burst;                                     /* bucket size, >= 1 */
} cmd_limits_t;

typedef struct {
    /* accepted state: moves only when a command is accepted */
    int64_t last_seq; /* 0 before the first: sequence numbers start at 1 */
    double tokens;
    double t_last_s;
    /* counters */
    uint64_t n_seen;
    uint64_t n_accepted;
    uint64_t n_rejected;
    uint64_t n_seq_jumps;
    uint64_t n_by_reason[CMD_R_NUM];
} cmd_validator_t;

/* The verdict on one command. */
typedef struct {
    cmd_reason_t reason; /* CMD_R_OK when accepted */
    int err;             /* 0 or the negative errno returned */
    int seq_jump;        /* accepted with a gap after the last accepted sequence number */
} cmd_verdict_t;

/* Limits from the gait parameters, with a rate limit. -EINVAL for a bad parameter (non-finite,
 * limits < 0, period <= 0, rate <= 0, burst < 1); *out is then untouched. */
int cmd_limits_from_gait(const gait_params_t *p, double rate_per_s, double burst,
                         cmd_limits_t *out);

/* Start with a full bucket at time t0_s and no sequence number seen. */
void cmd_validator_init(cmd_validator_t *v, const cmd_limits_t *lim, double t0_s);

/* Validate one command at controller time t_s. On acceptance returns 0 and writes the command
 * to apply to *out (for a velocity command, kind stays KIND_VELOCITY and steps[0..n_steps) hold
 * the steps it was turned into). A step's terrain fields (dz_m, pitch_rad, roll_rad) are held
 * to the gait's step-up, step-down and slope limits (CMD_R_TERRAIN; so is any terrain field
 * when lim->gait is not a complete parameter set), and every step, when lim->gait is
 * complete, to the legs' reach (CMD_R_REACH): what gait_push would refuse is refused here,
 * with its reason. On rejection returns -EINVAL (CMD_R_KIND, COUNT, NONFINITE, TIME),
 * -ERANGE (CMD_R_RANGE, TERRAIN, REACH), -EALREADY (CMD_R_REPLAY), -ESTALE (CMD_R_STALE) or -EBUSY
 * (CMD_R_RATE), leaves *out untouched and changes only the counters. *verdict is always set. */
int cmd_validate(cmd_validator_t *v, const cmd_limits_t *lim, const cmd_t *in, double t_s,
                 cmd_t *out, cmd_verdict_t *verdict);

/* Count a command that could not be decoded (CMD_R_MALFORMED). */
void cmd_count_malformed(cmd_validator_t *v);

/* Count a command the receiver refused before cmd_validate() (CMD_R_MALFORMED, CMD_R_UNSIGNED,
 * CMD_R_KEY, CMD_R_MAC; also CMD_R_RATE for a loop with no room): n_seen, n_rejected and the
 * reason's counter move, nothing else. Returns 0, or -EINVAL for CMD_R_OK or a reason outside
 * the enum (nothing counted). */
int cmd_count_refused(cmd_validator_t *v, cmd_reason_t r);

/* A short English reason, never NULL ("ok" for CMD_R_OK, "unknown" outside the enum). */
const char *cmd_reason_str(cmd_reason_t r);

/* The steps of a velocity command: n steps, each length vx T, lateral vy T, turn yaw_rate T,
 * T = step_period_s. -EINVAL non-finite or n outside 1..CMD_MAX_STEPS, -ERANGE a step outside the
 * limits; out is then unspecified. */
int cmd_velocity_steps(const cmd_limits_t *lim, double vx_mps, double vy_mps,
                       double yaw_rate_rad_s, int32_t n, gait_step_cmd_t *out);

#endif /* STRIDE_CMD_H */
