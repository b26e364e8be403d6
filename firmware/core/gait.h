/* stride — the walking pattern generator (Kajita et al. 2002, sections 4 and 5).
 *
 * Steps come in as a fixed-capacity queue of step commands that may be appended to while
 * walking. Each support phase follows the 3D-LIPM about its foothold (lipm.h); footholds come
 * from the control law (42) with the double-support travel (43), in a reference frame rotated
 * step by step (section 4.3). The walk starts from standstill (both feet down, COM between them)
 * and stops at rest between the feet.
 *
 * Time is an input: gait_sample() answers for any t >= the last planned start, and what it
 * answers does not depend on how often or at which instants it is asked (planning happens at
 * step boundaries fixed by the step sequence, never at sample instants).
 *
 * All functions are RT-safe (O(1) or O(STRIDE_MAX_STEPS), no allocation, no I/O) unless noted.
 * Errors are negative errno values; on error nothing that was planned changes.
 */
#ifndef STRIDE_GAIT_H
#define STRIDE_GAIT_H

#include <stdint.h>
#include "stride_config.h"

/* One step command, in the walking frame of the step before it. */
typedef struct {
    double length_m;   /* forward travel of the step (along the rotated frame's x) */
    double lateral_m;  /* extra sideways travel (+ left), on top of the nominal foot separation */
    double turn_rad;   /* rotation of the reference frame for this step (+ counter-clockwise) */
} gait_step_cmd_t;

typedef struct {
    double z_c_m;           /* constant COM height of the LIPM plane (flat ground) */
    double g_mps2;          /* gravity */
    double t_single_s;      /* single support duration T_s */
    double t_double_s;      /* double support duration T_dbl */
    double weight_a;        /* control-law weights (42), > 0 */
    double weight_b;
    double foot_sep_m;      /* nominal lateral distance between the two sole centres */
    double lift_m;          /* swing foot apex height */
    double max_length_m;    /* |length_m| limit */
    double max_lateral_m;   /* |lateral_m| limit */
    double max_turn_rad;    /* |turn_rad| limit */
    double foot_length_m;   /* support rectangle, for the ZMP checks and telemetry */
    double foot_width_m;
} gait_params_t;

typedef enum {
    GAIT_DOUBLE = 0, /* both feet on the ground */
    GAIT_LEFT = 1,   /* left foot supports, right swings */
    GAIT_RIGHT = 2   /* right foot supports, left swings */
} gait_support_t;

/* A foot: sole centre in the world (z = 0 when down) and yaw. */
typedef struct {
    double x_m, y_m, z_m;
    double yaw_rad;
} gait_foot_t;

/* The pattern at one instant, world frame. */
typedef struct {
    double t_s;
    double com_m[3];
    double com_vel_mps[3];
    double com_acc_mps2[3];
    double zmp_m[2];          /* the ZMP of the LIPM (the support point / double-support line) */
    gait_support_t support;
    gait_foot_t foot[STRIDE_NUM_LEGS]; /* [0] left, [1] right; the swing foot on its trajectory */
    double foot_vel_mps[STRIDE_NUM_LEGS][3];
    double foot_yaw_rate_rad_s[STRIDE_NUM_LEGS];
    double body_yaw_rad;
    double body_yaw_rate_rad_s;
    uint32_t step_index;      /* steps completed since the start */
    double phase;             /* 0..1 within the current support phase */
    int walking;              /* 0 once the walk has come to rest (or before it starts) */
} gait_sample_t;

/* A planned foothold, kept for look-back. */
typedef struct {
    double t_touchdown_s;
    gait_foot_t foot;
    uint8_t leg;               /* 0 left, 1 right */
} gait_foothold_t;

/* The generator's state. Declared by the caller; opaque in use, fields private to gait.c. */
typedef struct {
    gait_params_t p;
    double t_c_s;
    /* step queue (ring) */
    gait_step_cmd_t queue[STRIDE_MAX_STEPS];
    uint32_t q_head, q_count;
    /* planned footholds (ring) */
    gait_foothold_t hold[STRIDE_MAX_FOOTHOLDS];
    uint32_t hold_head, hold_count;
    /* the current segment and the plan state — see gait.c */
    double seg_t0_s;
    double state[32];
    int32_t istate[8];
} gait_t;

/* Defaults: the paper's gait (T_s 0.4 s, T_dbl 0.1 s), z_c and foot separation for the robot
 * table's walking posture. Never fails. */
void gait_default_params(gait_params_t *p);

/* Start at rest at (x, y) facing yaw, both feet down foot_sep_m apart, COM between them at z_c,
 * at time t0_s. -EINVAL for a bad parameter (non-finite, z_c <= 0, durations <= 0, a or b <= 0). */
int gait_init(gait_t *g, const gait_params_t *p, double x_m, double y_m, double yaw_rad, double t0_s);

/* Append one step. -EINVAL non-finite, -ERANGE beyond the configured limits, -ENOSPC queue full,
 * -EPIPE the walk has been told to stop and has not come to rest. */
int gait_push(gait_t *g, const gait_step_cmd_t *cmd);

/* Come to rest between the feet after the steps already queued (or at once if none are). */
int gait_stop(gait_t *g);

/* The pattern at time t_s (>= t0). -EINVAL non-finite t or t before the planned start. */
int gait_sample(gait_t *g, double t_s, gait_sample_t *out);

/* Steps queued and not yet begun. */
uint32_t gait_queued(const gait_t *g);

/* Footholds planned so far, oldest first: copy up to max into out; returns the count. */
uint32_t gait_footholds(const gait_t *g, gait_foothold_t *out, uint32_t max);

#endif /* STRIDE_GAIT_H */
