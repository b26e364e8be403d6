/* stride — COM tracking (pattern COM -> pelvis pose -> 12 joint angles by leg IK) and the
 * joint-velocity reference for the PD. */
#ifndef STRIDE_KIN_TRACK_H
#define STRIDE_KIN_TRACK_H

#include "robot.h"
#include "stride_config.h"
#include "kin_fk.h"
#include "kin_ik.h"

/* ---- COM tracking ------------------------------------------------------------------------
 * The pattern gives the COM (x, y), the feet and the body yaw; the pelvis height is constant on
 * flat ground (the paper's simulation kept it so). kin_track_com finds the pelvis (x, y) whose
 * whole-body COM, with both legs solved by IK for the given feet, equals the target (x, y):
 * quasi-Newton steps p <- p + W (c_target - c(p)), W an inverse COM-vs-pelvis Jacobian, each
 * step costing two leg IKs and one whole-body COM (the IK builds each leg's link frames from the
 * foot up and the COM is taken from them, so no separate FK pass; the pelvis rotation, hip
 * offsets, ankles and reach bounds are computed once a call). After each step W is refined by
 * the step's own secant (Broyden's update: W dc = dp for the step dp and the COM change dc it
 * made), accepted only when it is well conditioned (|dp| above 1e-8 m, dp . W dc > dp . dp / 2);
 * should an entry of W stray from the nominal W's by more than half the nominal diagonal's mean,
 * W falls back to the nominal one. The inner steps skip the hip angles when no hip link's COM
 * depends on them (a link COM on its joint's axis turns with the parent link).
 * Two kinds of call, each of fixed cost:
 *   cold (the first after kin_tracker_init / _reset, or after a flagged solution):
 *     KIN_TRACK_ITERS steps from the walking posture's COM offset (or the last solution's),
 *     W starting from the Jacobian measured once in the walking posture (kin_tracker_init) and
 *     rotated with the pelvis yaw;
 *   warm (the last solution was clean): KIN_TRACK_ITERS_WARM steps from the last solution's
 *     pelvis-COM offset (pelvis frame), extrapolated by its change from the solution before
 *     when there is one (2 off_last - off_before), with the last call's refined W, so in a walk
 *     the first step starts micrometres from the answer with a Jacobian fitted to the current
 *     posture; when that start is within KIN_TRACK_WARM_NEAR_M of the target (|ex| + |ey|) one
 *     step is taken instead (a warm call costs 1 or KIN_TRACK_ITERS_WARM steps, never more).
 * The inner steps leave the joint limits out (they only move the pelvis); the last evaluation
 * applies them, so a clamped solution is flagged and its COM is the clamped posture's. The COM
 * height is not tracked: it is what the legs make of the fixed pelvis height (it varies by a few
 * mm).
 * Measured (tests/unit/test_kin.c): cold start |COM - target| < 1e-7 m over the test's targets
 * (4.4e-8), warm (a walk-like sweep) < 1e-8 m (1.8e-9), a warm call after a 2 cm jump 2.0e-6 m;
 * the walk scenarios tracked every 1 ms: worst 6.6e-8 m (rms 2e-9), every 5 ms (the look-ahead's
 * grid): worst 1e-8 m; about 7.5k instructions per warm call on x86-64 (make bench). */
#define KIN_TRACK_ITERS 3u      /* steps of a cold call */
#define KIN_TRACK_ITERS_WARM 2u /* steps of a warm call */
#define KIN_TRACK_WARM_NEAR_M 5e-6 /* a warm call that starts this near (|ex| + |ey|) takes 1 step */

typedef struct {
    double com_m[2];          /* target COM x, y (world) */
    double pelvis_z_m;        /* pelvis origin height */
    double pelvis_rpy_rad[3]; /* pelvis roll, pitch, yaw (upright walking: 0, 0, body yaw) */
    kin_pose_t sole[STRIDE_NUM_LEGS]; /* [0] left, [1] right sole centre poses */
} kin_track_target_t;

typedef struct {
    kin_pose_t pelvis;
    double q_rad[STRIDE_NUM_JOINTS];
    double com_m[3];          /* whole-body COM of this solution */
    double com_err_m;         /* horizontal distance from the target COM */
    unsigned flags;           /* KIN_FLAG_* of the final IK of either leg */
} kin_track_solution_t;

/* What COM tracking needs of the robot table besides the pose: each leg's reach bounds and its
 * mass model (m_k c_k of the links whose COM is off their joint, the masses at the hip, knee and
 * ankle). kin_tracker_init computes it once; kin_track_com uses it when called with the same
 * table (rb pointer), or computes it afresh (a table changed in place after kin_tracker_init
 * needs a new kin_tracker_init). Private to kin_track.c. */
typedef struct {
    const robot_t *rb;
    double c_min_m[STRIDE_NUM_LEGS], c_max_m[STRIDE_NUM_LEGS];
    double mc[STRIDE_NUM_LEGS][STRIDE_JOINTS_PER_LEG][3];
    unsigned off[STRIDE_JOINTS_PER_LEG], n_off;
    int frame[STRIDE_NUM_LEGS][STRIDE_JOINTS_PER_LEG]; /* the frame that turns link k's COM
                                 offset: k, or k - 1 (-1 the pelvis) when it lies on joint k's axis */
    int inner_hip;            /* the inner steps need the hip angles (a hip link's COM needs them) */
    double m_hip_kg, m_knee_kg, m_ankle_kg, m_all_kg;
} kin_track_model_t;

typedef struct {
    kin_track_model_t model;  /* the table's reach bounds and mass model (kin_tracker_init) */
    double jinv[2][2];        /* inverse COM Jacobian in the pelvis-yaw frame (walking posture) */
    double jinv_warm[2][2];   /* the same refined by the last call's steps (warm calls start
                                 from it) */
    double offset_m[3];       /* COM - pelvis of the last solution, pelvis frame */
    double offset_prev_m[3];  /* the same of the solution before it; valid if have_prev */
    double nominal_offset_m[3];
    int have_last;
    int have_prev;
    int warm;                 /* the next call is warm (the last solution was unflagged) */
    kin_stats_t stats;        /* clamps count once per tracking call (not per iteration) */
    /* the last solution's pelvis, angles and leg frames (kin_tracker_fk); valid if frames_ok */
    int frames_ok;
    kin_pose_t last_pelvis;
    double last_q_rad[STRIDE_NUM_JOINTS];
    kin_leg_frames_t last_frames[STRIDE_NUM_LEGS];
} kin_tracker_t;

/* Measure the walking posture's COM offset and the COM Jacobian (robot table posture: pelvis
 * at stand_pelvis_z_m, soles at +-stand_foot_y_m under it). Not RT (call once at start-up; it
 * is still fixed cost). Returns 0, or -EINVAL for NULL or a table whose posture IK clamps or
 * whose Jacobian is singular. */
int kin_tracker_init(kin_tracker_t *tr, const robot_t *rb);

/* Forget the last solution: the next call is cold and starts from the walking posture's offset. */
void kin_tracker_reset(kin_tracker_t *tr);

/* Track the target COM. Returns 0 with *out written (clamps flagged in out->flags and counted
 * in tr->stats), or -EINVAL for NULL or non-finite / malformed input (out untouched, counted in
 * tr->stats.rejects, the tracker otherwise unchanged). RT-safe, fixed cost per kind of call:
 * (KIN_TRACK_ITERS + 1) x (2 leg IK + 1 COM) cold, (KIN_TRACK_ITERS_WARM + 1) x (...) warm, or
 * 2 x (...) for a warm call that starts within KIN_TRACK_WARM_NEAR_M (the walk's usual case). */
int kin_track_com(kin_tracker_t *tr, const robot_t *rb, const kin_track_target_t *tgt,
                  kin_track_solution_t *out);

/* Forward kinematics of both legs for (pelvis, q_rad), as kin_legs_fk, for a caller that has
 * just tracked: when (pelvis, q_rad) are bit for bit tr's last solution (out->pelvis, out->q_rad
 * of its last successful kin_track_com), fr gets the frames that solution's IK built (equal to
 * FK's to rounding, ~1e-16), without FK or trigonometry; otherwise kin_legs_fk. Returns 0, or
 * -EINVAL as kin_legs_fk (fr untouched). RT-safe, fixed cost (at most one FK per leg). */
int kin_tracker_fk(const kin_tracker_t *tr, const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], kin_leg_frames_t fr[STRIDE_NUM_LEGS]);

/* ---- joint velocity reference -------------------------------------------------------------
 * Joint velocity reference (for the PD): kin_rates_fd() — the backward difference of two
 * successive kin_track_com() solutions divided by the tick period, each rate saturated to the
 * joint's qd_max_rad_s. It is consistent with the angles actually commanded (clamps included),
 * needs no pattern velocities, and lags the true rate by half a period (0.5 ms at 1 kHz).
 */

/* Joint velocity reference: qd = (q_now - q_prev) / dt_s, each clamped to +-qd_max_rad_s of its
 * joint (KIN_FLAG_RATE in *flags, may be NULL; stats may be NULL). Returns 0, or -EINVAL for
 * NULL, dt_s not finite or <= 0, or a non-finite angle (qd untouched). RT-safe. */
int kin_rates_fd(const robot_t *rb, const double q_prev_rad[STRIDE_NUM_JOINTS],
                 const double q_now_rad[STRIDE_NUM_JOINTS], double dt_s,
                 double qd_rad_s[STRIDE_NUM_JOINTS], unsigned *flags, kin_stats_t *stats);

#endif /* STRIDE_KIN_TRACK_H */
