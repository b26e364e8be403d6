/* stride — the walking pattern generator (Kajita et al. 2002, sections 4 and 5).
 *
 * A fixed-capacity queue of step commands (appendable while walking) becomes a 3D-LIPM pattern:
 * footholds by the control law (42) with the double-support travel (43), in a frame rotated
 * step by step; from standstill (both feet down) to rest between the feet. How it is planned:
 * firmware/DESIGN.md section 7.
 *
 * What callers rely on:
 *  - gait_sample() answers for any t at or after the oldest piece kept (at least the last
 *    GAIT_MAX_PHASES), the same whatever instants it is asked at (firmware/DESIGN.md section
 *    7.5). Steps queued before the first sample start the walk at t0; steps pushed while at
 *    final rest restart it at the latest instant answered (at the rest's start if none was),
 *    or earlier by gait_restart_at, whose caller gives up the answers after its instant.
 *    gait_replan (step adjustment) is the one other event: from its instant on every sampler
 *    sees the re-planned pattern, before it nothing changes.
 *  - A step is committed one support before it is walked, when the furthest sample reaches
 *    that support; gait_queued() counts the steps not yet committed. An empty queue without
 *    gait_stop() walks in place.
 *  - gait_stop() (or a pause) ends with a closing step beside the leading foot and the COM at
 *    rest midway between the feet; sample.walking is 1 from the start to that rest (also
 *    through pauses), 0 before and after.
 *  - Step commands: length_m along the frame after the step's turn, lateral_m sideways (the
 *    feet come closer by it: limit (foot_sep - foot_width) / 2 by default), turn_rad turns the
 *    frame. The first swing leg is the left for a step to the left or turning left.
 *  - Yaws are continuous (a full circle ends at start yaw + 2 pi). Footholds begin with the two
 *    standing feet (left, right) at t0, at z = 0.
 *  - Terrain (dz_m, pitch_rad, roll_rad of a step): the foothold's z is the support foot's plus
 *    dz_m; the sole is tilted as commanded. In each single support the COM moves on the
 *    constraint plane (10) through z_c above the support foot and z_c above the step's
 *    nominal foothold, sloped along the step's frame x only (lateral sway keeps its height);
 *    the ZMP is the pivot, so (19) holds and the horizontal motion is the flat ground's,
 *    exactly. In double support (and the start) the height blends from one plane to the next
 *    on the quintic (C2). At rest and in the stop the plane is flat, z_c above the feet.
 *    A flat step's swing foot rises to lift_m (16 u^2 (1 - u)^2); a step that changes height
 *    or tilt rises over the higher foothold plus lift_m before it moves on (up) or moves on
 *    before it comes down (down), so toe and heel clear the edges (gait.c: swing_terrain).
 *  - Within 1 ns of a lift-off or touchdown the sample is the double support's.
 *
 * RT-safe (O(1) or O(STRIDE_MAX_STEPS), no allocation, no I/O) unless noted; gait_sample()
 * plans at most 4 x STRIDE_MAX_STEPS phases per call (-ERANGE beyond). Errors are negative
 * errno values; on error nothing planned changes. Numbers: double (1e-9 m foothold acceptance).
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
    /* Terrain (zero on flat ground): the foothold's height above the support foot the step
     * starts from (+ up a stair, - down), and the sole's tilt there, the ground's slope, in
     * the step's frame: pitch about its y axis (right-hand rule: + toe down, so walking up a
     * ramp is negative), roll about its x axis (+ left edge up). */
    double dz_m;
    double pitch_rad;
    double roll_rad;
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
    double max_step_up_m;   /* dz_m limit up (a stair), >= 0 */
    double max_step_down_m; /* -dz_m limit down, >= 0 */
    double max_slope_rad;   /* |pitch_rad|, |roll_rad| limit, in [0, 0.5) */
} gait_params_t;

typedef enum {
    GAIT_DOUBLE = 0, /* both feet on the ground */
    GAIT_LEFT = 1,   /* left foot supports, right swings */
    GAIT_RIGHT = 2   /* right foot supports, left swings */
} gait_support_t;

/* A foot: sole centre in the world (z = its foothold's height when down, 0 on the start's
 * level) and yaw; the sole's tilt, pitch about the yawed y axis then roll about the foot's x
 * (the rotation Rz(yaw) Ry(pitch) Rx(roll)), 0 on flat ground. */
typedef struct {
    double x_m, y_m, z_m;
    double yaw_rad;
    double pitch_rad, roll_rad;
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

/* Private to gait.c: a constraint plane (lipm.h (10)) through the COM height z0_m above the
 * pivot o_m: z = z0 + k . (c - o). */
typedef struct {
    double k[2], o_m[2], z0_m;
} gait_plane_t;

/* Private to gait.c: one piece of the plan. Over [t0_s, t1_s) the ZMP moves linearly,
 * p(tau) = p0 + pv tau, and the COM follows the LIPM from (c0, v0) (lipm_axis_zmp). */
typedef struct {
    double t0_s, t1_s;          /* t1_s = DBL_MAX for the open-ended rest */
    double ph_t0_s, ph_t1_s;    /* span the sample's phase fraction refers to */
    double c0_m[2], v0_mps[2];
    double p0_m[2], pv_mps[2];
    gait_foot_t foot[STRIDE_NUM_LEGS]; /* both feet at t0 (the swing foot's lift-off pose) */
    gait_foot_t swing_to;       /* single support: where the swing foot lands at t1 */
    uint32_t step_index;        /* steps completed at t0 */
    uint8_t kind;               /* gait.c's GAIT_PH_* */
    uint8_t support;            /* gait_support_t */
    uint8_t swing_leg;          /* single support: the swinging leg */
    uint8_t walking;            /* the sample's walking flag */
    /* COM height: on plane pl_a, blended into pl_b over [bl_t0_s, bl_t1_s] (double support;
     * between planes of different slope also GAIT_SLOPE_BLEND of the single supports either
     * side), then into pl_c over [bl2_t0_s, bl2_t1_s] (a single support before such a change;
     * bl2_t1_s = bl2_t0_s when there is none) */
    gait_plane_t pl_a, pl_b, pl_c;
    double bl_t0_s, bl_t1_s, bl2_t0_s, bl2_t1_s;
    /* single support: the aim its landing was chosen for (gait_replan re-plans from it): the
     * next step's nominal foothold and frame yaw, the current step's length, 1 if the next
     * step is a closing step, 1 if this support is one */
    gait_foot_t aim_nom;
    double aim_theta_rad, aim_s_m;
    uint8_t aim_close, closing;
} gait_phase_t;

/* Private to gait.c: a body-yaw key (the walking direction at the middle of a support). */
typedef struct {
    double t_s, yaw_rad;
} gait_yaw_key_t;

/* Private to gait.c: a queue entry, a step or a pause (gait_push_pause). */
typedef struct {
    gait_step_cmd_t cmd;
    double pause_s;
    uint8_t kind;
} gait_entry_t;

/* Pieces of plan and yaw keys kept (the current ones and a short look-back). */
#define GAIT_MAX_PHASES 16u
#define GAIT_MAX_YAW_KEYS 16u
#if GAIT_MAX_PHASES < 8u || GAIT_MAX_YAW_KEYS < 4u
#error "GAIT_MAX_PHASES / GAIT_MAX_YAW_KEYS too small"
#endif

/* The generator's state. Declared by the caller; opaque in use, fields private to gait.c. */
typedef struct {
    gait_params_t p;
    double t_c_s;
    /* step queue (ring) */
    gait_entry_t queue[STRIDE_MAX_STEPS];
    uint32_t q_head, q_count;
    /* planned footholds (ring) */
    gait_foothold_t hold[STRIDE_MAX_FOOTHOLDS];
    uint32_t hold_head, hold_count;
    /* the plan (ring of pieces, oldest first) and the body-yaw keys */
    gait_phase_t ph[GAIT_MAX_PHASES];
    uint32_t ph_head, ph_count;
    gait_yaw_key_t yaw[GAIT_MAX_YAW_KEYS];
    uint32_t yaw_head, yaw_count;
    /* the plan's state at its horizon (the end of the last piece) */
    double h_c_m[2], h_v_mps[2];      /* COM at the horizon */
    gait_foot_t h_foot[STRIDE_NUM_LEGS];
    uint8_t h_support_leg;            /* the leg that supports the next single support */
    uint8_t cur_kind, next_kind;      /* gait.c's GAIT_ST_*: the step being walked, the next */
    gait_step_cmd_t next_cmd;
    /* the nominal step chain: frame origin / yaw after the last committed step, and the
     * nominal pose of each leg's last committed foothold */
    double nom_o_m[2], nom_theta_rad;
    gait_foot_t nom_foot[STRIDE_NUM_LEGS];
    double cur_theta_rad, next_theta_rad;
    uint32_t steps_done;
    uint8_t stop_req;
    double t_last_s;                  /* the latest instant answered */
    /* COM planes: the support planned last (rest, stop) and the next support's; the plane
     * before the last change of slope and that change's blend span (into the next support) */
    gait_plane_t pl_cur, pl_next, pl_prev;
    double bl_in_t0_s, bl_in_t1_s;
} gait_t;

/* Defaults: the paper's gait (T_s 0.4 s, T_dbl 0.1 s), z_c and foot separation for the robot
 * table's walking posture, the step limit and the swing apex scaled by its leg (posture.h:
 * 0.3 m and 0.04 m for the paper's 0.6 m leg). Never fails. */
void gait_default_params(gait_params_t *p);

/* Start at rest at (x, y) facing yaw, both feet down foot_sep_m apart, COM between them at z_c,
 * at time t0_s. -EINVAL for a bad parameter (non-finite, z_c <= 0, durations <= 0, a or b <= 0). */
int gait_init(gait_t *g, const gait_params_t *p, double x_m, double y_m, double yaw_rad, double t0_s);

/* Why a step is refused (gait_check_step). */
typedef enum {
    GAIT_STEP_OK = 0,
    GAIT_STEP_NONFINITE = 1, /* a NaN or infinite field */
    GAIT_STEP_LENGTH = 2,    /* |length_m| > max_length_m */
    GAIT_STEP_LATERAL = 3,   /* |lateral_m| > max_lateral_m */
    GAIT_STEP_TURN = 4,      /* |turn_rad| > max_turn_rad */
    GAIT_STEP_UP = 5,        /* dz_m > max_step_up_m */
    GAIT_STEP_DOWN = 6,      /* -dz_m > max_step_down_m */
    GAIT_STEP_SLOPE = 7,     /* |pitch_rad| or |roll_rad| > max_slope_rad */
    GAIT_STEP_CLIMB = 8,     /* a height change with |length_m| < GAIT_MIN_CLIMB_LENGTH_M */
    GAIT_STEP_REACH = 9,     /* the lower leg's hip-ankle distance would pass the robot table's
                                max_hip_ankle_m (below) */
    GAIT_STEP_NUM = 10
} gait_step_check_t;

/* A step that changes height must travel forward at least this much (the COM plane's slope is
 * dz over the forward travel). */
#define GAIT_MIN_CLIMB_LENGTH_M 0.05

/* Where the COM plane's slope changes (the first and last step of a flight of stairs or of a
 * ramp), the COM height blends from one plane to the next over the double support and this
 * fraction of T_s of each single support beside it: the two planes differ at the COM's place
 * there by the change of slope times the COM's distance to the support foot (0.4 x 0.094 m on
 * the built-in stairs), which within T_dbl alone asks for 3 g of vertical acceleration and
 * lifts both feet off the ground. Within that fraction the COM leaves its support's plane. */
#define GAIT_SLOPE_BLEND 0.25

/* Is the step walkable under p? 0, or -EINVAL (non-finite) / -ERANGE with the reason in *why
 * (may be NULL; GAIT_STEP_OK on success). Besides the limits, the reach: the COM passes at
 * most length - x_bar (the walk primitive's end, gait.c) ahead of or behind the lower foot at
 * a double support's boundary, its plane then at most |dz_m| above its flat height over that
 * foot, and the pelvis follows the COM's height; the hip-ankle distance of that pose (the
 * table's pelvis height, hip offsets, sole-ankle height turned by the sole's tilt, the
 * nominal foot separation plus half the lateral travel) must stay within the table's
 * max_hip_ankle_m. The pattern's geometry with the pelvis over the COM, not the whole body:
 * COM tracking puts the pelvis up to 0.075 m behind the COM when a leg reaches out, and flat
 * walks at the table's height already stretch a leg to max_hip_ankle_m there (the IK clamps
 * it by millimetres; measured 0.615 m on the circle's swing leg, 0.619 m on the slope's). So
 * it refuses what flat walking could not match, on the same terms. RT-safe, O(1). */
int gait_check_step(const gait_params_t *p, const gait_step_cmd_t *cmd, gait_step_check_t *why);

/* A short English reason, never NULL. */
const char *gait_step_check_str(gait_step_check_t r);

/* Append one step. -EINVAL non-finite, -ERANGE beyond the configured limits or the legs' reach
 * (gait_check_step says which), -ENOSPC queue full, -EPIPE the walk has been told to stop and
 * has not come to rest. */
int gait_push(gait_t *g, const gait_step_cmd_t *cmd);

/* Come to rest between the feet after the steps already queued (or at once if none are). */
int gait_stop(gait_t *g);

/* The pattern at time t_s (>= t0). -EINVAL non-finite t or t before the oldest kept piece,
 * -ERANGE t too far past the plan for one call, -EDOM when the plan's pendulum state at t is
 * not finite (parameters whose exponential overflows within a support, e.g. a z_c of
 * micrometres). On an error *out is untouched. Plans lazily, hence the non-const g. */
int gait_sample(gait_t *g, double t_s, gait_sample_t *out);

/* Restart a walk from final rest at t_s instead of at the latest instant answered: for a
 * caller that has sampled ahead of t_s and gives up those answers (the legs' compensation,
 * mbzmp_rewind). Call after queuing the steps (or a pause) at rest; the walk then starts at
 * *t_restart_s = t_s, or the rest's start if later, or the latest instant answered if earlier.
 * The answers at or before *t_restart_s do not change; those after it do (the new walk's).
 * 0, -EAGAIN if the pattern is not at final rest with something queued (nothing changes),
 * -EINVAL for NULL or a non-finite t_s. RT-safe, O(1). */
int gait_restart_at(gait_t *g, double t_s, double *t_restart_s);

/* Steps queued and not yet begun. */
uint32_t gait_queued(const gait_t *g);

/* Footholds planned so far, oldest first: copy up to max into out; returns the count. */
uint32_t gait_footholds(const gait_t *g, gait_foothold_t *out, uint32_t max);

/* Append a pause: after the steps queued before it, come to rest between the feet, stand for
 * pause_s, then walk on with the steps queued after it (stop-and-go). The walk counts as going
 * on (gait_sample().walking stays 1) through the pause. -EINVAL non-finite or pause_s <= 0,
 * -ENOSPC queue full, -EPIPE as gait_push. */
int gait_push_pause(gait_t *g, double pause_s);

/* A landing's limits for gait_replan: given the support foot and the swing leg (0 left, 1
 * right), move *land (x, y; its yaw is kept) to the nearest foothold the robot may take. */
typedef void (*gait_land_limit_fn)(void *ctx, const gait_foot_t *support, unsigned swing_leg,
                                   gait_foot_t *land);

/* Re-plan from a measured state: from t_s on, the pattern's COM starts at (c_m, v_mps) (x, y,
 * world) and every landing from the current swing's on is chosen again by (42) from it, each
 * passed through limit (may be NULL); the steps committed, their timing and the yaws are kept.
 * t_s must lie inside a single support of the plan (more than 1 ns from its ends), at most
 * the latest instant answered (the plan is extended that far), and the plan from there to its
 * horizon must hold only single and double supports that are not a closing step's (-EBUSY
 * otherwise: start, stop, rest, a pause). The swing foot goes on from where it is at t_s to
 * its new landing. Every sampler sees the new pattern for t >= t_s (samples before t_s are
 * unchanged): an event as a push is. -EINVAL NULL or non-finite input or t_s outside the plan,
 * -EBUSY as above; on error nothing changes. RT-safe: O(GAIT_MAX_PHASES + footholds). */
int gait_replan(gait_t *g, double t_s, const double c_m[2], const double v_mps[2],
                gait_land_limit_fn limit, void *ctx);

/* The signed distance (m) of the point zmp_m from the edge of the support polygon of a sample:
 * the support foot's foot_length_m x foot_width_m rectangle, yawed, in single support; the
 * convex hull of both feet in double support. Positive inside. foot: both feet (left, right),
 * zmp_m: x, y. RT-safe, O(1). */
double gait_zmp_margin(const gait_params_t *p, gait_support_t support, const gait_foot_t *foot,
                       const double *zmp_m);

#endif /* STRIDE_GAIT_H */
