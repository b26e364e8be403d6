/* stride — the controller tick: modes, safety, pattern -> kinematics -> PD -> command frames.
 *
 * Pure: time and the frames received since the last tick come in, the frames to send go out
 * into a caller-owned array; all state is in the caller's ctrl_t. The same tick runs in walkctl
 * (SocketCAN, real time) and in walksim's in-process mode (in-memory bus). No I/O, no clock, no
 * allocation, no globals. RT-safe: ctrl_tick is O(joints + frames + STRIDE_MAX_STEPS). The
 * tick's data flow and each stage's cost: firmware/DESIGN.md section 5.
 *
 * Modes (ctrl_mode_t; the numbers are walk_state.ctrl_mode's; firmware/DESIGN.md section 6):
 * DISABLED -> ENABLE (enter motor mode until every drive answered, within t_enable_s) -> STAND
 * (ramp to the walking posture) -> WALK (from t_walk_s) -> STOP (at rest, t_rest_s) -> DAMPING
 * (kp 0, the table's damping kd, t_damp_s) -> EXIT (exit motor mode until confirmed, within
 * t_exit_s) -> DONE; DAMPING also on ctrl_request_stop() or a fault. From ENABLE to EXIT
 * every tick writes exactly one frame per drive, in joint order (the lockstep simulator waits
 * for all of them).
 *
 * Safety (STAND, WALK, STOP; bus-off also in ENABLE): the first of these latches DAMPING as
 * ctrl_t.fault, never cleared: a reply missing stale_ticks ticks in a row, bus-off, a joint past
 * its limit by limit_margin_rad, with use_imu the torso tilt past the table's limit or no
 * orientation frame for imu_stale_ticks, a pattern or kinematics error (or a non-finite value),
 * a joint command that cannot be made (the PD or the drive codec refuses a gain of the table:
 * that tick already sends the damping frames), ctrl_damp(), ENABLE not done by t_enable_s.
 *
 * Torques: by default the firmware's PD (pd.h) with kp = kd = 0 on the wire; drive_pd sends
 * q_ref, qd_ref, kp, kd, tau_ff for the drive's PD. Feed-forward in WALK and STOP: dyn_ff
 * (default) the reference motion's inverse dynamics (invdyn.h), else gravity_ff the gravity
 * model, else none; torso_k adds the torso's roll and pitch feedback to the supporting hips.
 * COM reference: with zmp_comp (default) the pattern's COM plus mbzmp.h's offset, blended in
 * over the walk's first 0.3 s; its look-ahead delays pushed steps and stops by MBZMP_AHEAD_S.
 * (firmware/DESIGN.md sections 8 and 9.) Every command is clamped to the drive's ranges before
 * it is encoded (servo.h); clamps and saturations are counted.
 *
 * State estimate (use_est, default on; est.h): every tick in STAND, WALK and STOP, after the
 * references, from the replies and the IMU frame of this tick and the pattern's sample, into
 * ctrl_t.est (pelvis pose, COM position and velocity, contact, in the pattern's world frame).
 * In STAND its odometry is anchored at the pattern's start feet every tick (est_pin: the robot
 * is put down where its walk begins); from WALK on the feet stay where they land.
 * Stabiliser (use_stab, default off: the default walks' COM error to the pattern grows up to
 * 2 mm with it, while it doubles the forward and backward pushes survived in single support;
 * needs use_est; stab.h): in WALK and STOP, from the previous tick's estimate (one tick old),
 * the DCM c + cdot / omega against the COM reference's (the
 * pattern's COM with the compensation above, and their rates); the ZMP it asks for, inside the
 * support polygon, is the ground point of the inverse-dynamics feed-forward (the stance ankles'
 * torques change by m g dp, the rest of the legs with them); with stab_hip_max_Nm the part that
 * does not fit goes to the supporting hips' roll and pitch torques (the torso). With
 * gravity_ff instead of dyn_ff the gravity model's ground point is moved the same way; with
 * neither feed-forward its output is computed but nothing acts on it.
 * Step adjustment (use_stepadj, default off; needs use_est; stepadj.h): in WALK and STOP, from the previous
 * tick's estimate less the compensation's offset (the pattern's own terms), before the tick's
 * pattern sample is used: a re-plan makes that state the pattern's from t on, and the tick
 * samples the re-planned pattern.
 *
 * Input frames: drive replies (servo.h decides what is one), IMU orientation and rate (imu.h),
 * the SIL's SYNC (counted, otherwise ignored), error frames (counted per bus). Anything else is
 * counted in rx_garbage. Nothing from a frame can make a reference non-finite.
 */
#ifndef STRIDE_CTRL_H
#define STRIDE_CTRL_H

#include <errno.h>
#include <stdint.h>
#include "est.h"
#include "gait.h"
#include "hal_can.h"
#include "invdyn.h"
#include "kin.h"
#include "mbzmp.h"
#include "robot.h"
#include "scenario.h"
#include "stab.h"
#include "stepadj.h"
#include "stride_config.h"

/* Newlib (the Cortex-M build) keeps ESHUTDOWN behind its Linux extensions; same value. */
#ifndef ESHUTDOWN
#define ESHUTDOWN 110
#endif

/* The SIL's tick signal (firmware/DESIGN.md section 4.4): 1 data byte, a counter mod 256,
 * on bus 0. */
#define CTRL_SYNC_ID 0x080u

/* A frame together with the bus it came from or goes to. */
typedef struct {
    uint8_t bus;
    hal_can_frame_t f;
} ctrl_frame_t;

typedef enum {
    CTRL_MODE_DISABLED = 0,
    CTRL_MODE_ENABLE = 1,
    CTRL_MODE_STAND = 2,
    CTRL_MODE_WALK = 3,
    CTRL_MODE_STOP = 4,
    CTRL_MODE_DAMPING = 5,
    CTRL_MODE_EXIT = 6,
    CTRL_MODE_DONE = 7
} ctrl_mode_t;

typedef enum {
    CTRL_FAULT_NONE = 0,
    CTRL_FAULT_STALE_REPLY = 1,    /* joint: its reply missing stale_ticks ticks in a row */
    CTRL_FAULT_BUS_OFF = 2,        /* bus: bus-off reported */
    CTRL_FAULT_JOINT_LIMIT = 3,    /* joint: measured position past its limit (value: q_rad) */
    CTRL_FAULT_TILT = 4,           /* value: the torso tilt in rad */
    CTRL_FAULT_ENABLE_TIMEOUT = 5, /* joint: the first drive that had not answered by t_enable_s */
    CTRL_FAULT_PATTERN = 6,        /* the pattern generator or the kinematics failed, or a
                                      joint's command could not be made (joint: that joint;
                                      value: err) */
    CTRL_FAULT_REQUESTED = 7,      /* damping asked for from outside (ctrl_damp(): an operator) */
    CTRL_FAULT_IMU_STALE = 8       /* bus: the IMU's; value: ticks without an orientation frame */
} ctrl_fault_t;

#define CTRL_NUM_FAULTS 9u

/* The torso feedback's default gain over the torso's gravity stiffness about the hips
 * (ctrl_torso_k_default; ctrl.c says how it was chosen). */
#define CTRL_TORSO_K_PER_MGL 100.0

/* The inverse-dynamics feed-forward takes link accelerations as second differences of the
 * reference link COMs CTRL_ID_STEP ticks apart (5 ms at 1 kHz: the COM tracking's micrometre
 * residue, divided by (1 ms)^2, would be metres per second squared of noise). */
#define CTRL_ID_STEP 5u
#define CTRL_ID_HIST 16u
/* The part of the compensation offset's acceleration (its second difference over the same
 * span) that the feed-forward takes is limited to CTRL_ID_OFF_ACC_MPS2: the offset's grid values
 * kink where a Dp spike of a support change enters or leaves the filter's window, and that
 * kink, differentiated twice, was hundreds of N m at the hips. The paper's circle stays below
 * 3.6 m/s^2. */
#define CTRL_ID_OFF_ACC_MPS2 4.0
#if CTRL_ID_HIST <= 2u * CTRL_ID_STEP
#error "CTRL_ID_HIST must hold two CTRL_ID_STEP spans"
#endif

typedef struct {
    double period_s;           /* tick period, > 0 (the scenario timeline is in ticks x period) */
    double kp_scale;           /* multiplies the robot table's kp, >= 0 */
    double kd_scale;           /* multiplies the robot table's kd, >= 0 */
    int drive_pd;              /* 0: firmware PD, kp = kd = 0 on the wire; 1: the drive's PD */
    int gravity_ff;            /* 1: gravity feed-forward in WALK / STOP (kin_gravity_torques);
                                  used only when dyn_ff is 0 */
    int dyn_ff;                /* 1 (default): the reference motion's inverse dynamics (invdyn.h)
                                  as feed-forward in WALK / STOP, gravity included */
    int zmp_comp;              /* 1 (default): the legs' dynamics compensated in the COM
                                  reference (mbzmp.h) */
    double torso_k;            /* torso attitude feedback, Nm/rad: < 0 (the default) from the
                                  robot table at ctrl_init (ctrl_torso_k_default; ctrl_t.cfg then
                                  holds the gain taken), 0 off, > 0 as given. In WALK / STOP each
                                  supporting hip's roll and pitch torque gets torso_k x the
                                  torso's roll and pitch: the estimator's filtered orientation
                                  (use_est, est.h orient_tau_s), else the last IMU frame's; which
                                  stands the torso back up over the support leg; needs use_imu */
    int use_imu;               /* 1: decode the IMU frames, check the tilt and the IMU's
                                  freshness (imu_stale_ticks) */
    uint32_t imu_stale_ticks;  /* with use_imu: no valid orientation frame for this many ticks
                                  (counted from the last one, or from the start of STAND if none
                                  came yet) latches CTRL_FAULT_IMU_STALE; >= 1, default 25 (six
                                  of the robot table's 4-tick IMU periods at 1 kHz) */
    uint32_t stale_ticks;      /* missing replies in a row that latch damping, >= 1; default 5
                                  (1% frame loss both ways: 5 in a row about once in 7 h) */
    double limit_margin_rad;   /* slack beyond the joint limits before it is a fault, >= 0 */
    double t_damp_s;           /* damping hold before exit, >= 0 */
    double t_exit_s;           /* budget for every drive to confirm exit, > 0 */
    int keep_walking;          /* 0: the scenario's steps are the whole walk (gait_stop at init);
                                  1: steps keep coming (ctrl_push_steps) until ctrl_walk_stop() */
    int use_est;               /* 1 (default): the state estimate (est.h) every tick in STAND,
                                  WALK and STOP from the measured joints, the IMU (with use_imu)
                                  and the pattern (in STAND: the pattern's start); the
                                  stabiliser (use_stab) acts on it */
    int use_stab;              /* 1: the stabiliser (stab.h) in WALK / STOP (default 0), needs
                                  use_est: the DCM of the estimate against the COM reference's
                                  moves the feed-forward's ZMP (the stance ankles' torques) */
    double stab_t_conv_s;      /* the stabiliser's DCM time constant, > 0 (default 0.15 s) */
    double stab_hip_max_Nm;    /* its hip strategy's torso torque cap, >= 0 (default 0: off) */
    uint32_t limp_mask;        /* bring-up: bit j set holds joint j limp in STAND, WALK and STOP
                                  (kp 0, kd 0, torque 0 to its drive, in motor mode all the same;
                                  its limit, reply and the tilt still checked); default 0: none.
                                  Bits at or above STRIDE_NUM_JOINTS: -EINVAL */
    int use_stepadj;           /* 1: step adjustment (stepadj.h) in WALK / STOP (default 0: in
                                  the SIL it survived fewer pushes than without), needs use_est:
                                  when the estimate's DCM says the ZMP would leave the foot,
                                  the pattern is re-planned from the estimate (gait_replan) */
} ctrl_config_t;

/* One joint as the controller sees it. */
typedef struct {
    double q_rad, qd_rad_s, tau_Nm; /* last reply */
    uint32_t age_ticks;             /* ticks since the last reply (0: one arrived this tick) */
    uint8_t seen;                   /* a reply has arrived since enable began */
    uint8_t answered;               /* answered the current special frame (enable / exit) */
} ctrl_joint_t;

typedef struct {
    uint64_t ticks;
    uint64_t rx_frames;      /* every frame handed to ctrl_tick */
    uint64_t rx_replies;     /* accepted drive replies */
    uint64_t rx_imu;         /* accepted IMU frames */
    uint64_t rx_sync;        /* SYNC frames (ignored by the tick) */
    uint64_t rx_garbage;     /* frames that are none of the above, or a reply/IMU frame that
                                failed its checks */
    uint64_t rx_err_frames;  /* error frames */
    uint64_t rx_nonfinite;   /* decoded values that were not finite (dropped) */
    uint64_t tx_frames;
    uint64_t tx_clamped;     /* commands with at least one field clamped to the drive range */
    uint64_t tau_saturated;  /* PD torques saturated to the joint limit */
    uint64_t kin_clamped;    /* ticks whose IK clamped reach or a joint limit */
    uint64_t rate_clamped;   /* ticks whose qd_ref was clamped to a joint's speed limit */
    uint64_t stale_joint_ticks; /* joint-ticks without a reply in STAND/WALK/STOP */
    uint64_t exit_unconfirmed;  /* drives that never confirmed exit within t_exit_s */
    uint64_t zmp_comp_errors;   /* look-ahead samples of the ZMP compensation that failed */
    uint64_t bus_off[STRIDE_MAX_BUSES];
    uint64_t bus_err_frames[STRIDE_MAX_BUSES];
} ctrl_counters_t;

/* The controller. Declared by the caller; read freely (telemetry), written only by ctrl_*. */
typedef struct {
    ctrl_config_t cfg;
    const robot_t *robot;
    scenario_t scn;
    gait_t gait;
    kin_tracker_t kin;         /* COM tracking: pattern COM -> pelvis -> 12 joint angles */
    mbzmp_t mb;                /* the legs' dynamics compensated in the COM reference */
    double mb_off_m[2];        /* the compensation in this tick's COM reference */
    double q_plan_rad[STRIDE_NUM_JOINTS]; /* this tick's references before the torso feedback */
    invdyn_links_t id_pos[CTRL_ID_HIST]; /* reference link COMs of the last ticks (ring) */
    double id_off_m[CTRL_ID_HIST][2]; /* the compensation offsets that went with them */
    uint32_t id_n;             /* references pushed into id_pos */

    ctrl_mode_t mode;
    double t_s;                /* time of the last tick */
    double t_mode_s;           /* time the current mode began */
    uint64_t tick;             /* ticks done */

    ctrl_fault_t fault;        /* the latched fault, or CTRL_FAULT_NONE */
    int fault_joint;           /* joint index or -1 */
    int fault_bus;             /* bus index or -1 */
    double fault_value;
    double fault_t_s;
    int stop_requested;        /* ctrl_request_stop() was called */

    ctrl_joint_t joint[STRIDE_NUM_JOINTS];
    double q_start_rad[STRIDE_NUM_JOINTS];  /* posture measured at the end of enable */
    double q_walk_rad[STRIDE_NUM_JOINTS];   /* walking posture (IK of the pattern at t_walk_s) */
    double q_ref_rad[STRIDE_NUM_JOINTS];    /* this tick's references */
    double qd_ref_rad_s[STRIDE_NUM_JOINTS];
    double tau_ff_Nm[STRIDE_NUM_JOINTS];
    kin_pose_t pelvis_ref;     /* the pelvis pose of this tick's references (WALK / STOP) */
    double tau_cmd_Nm[STRIDE_NUM_JOINTS];   /* torque sent (firmware PD) or tau_ff (drive PD) */
    double kp_Nm_per_rad[STRIDE_NUM_JOINTS]; /* scaled gains */
    double kd_Nms_per_rad[STRIDE_NUM_JOINTS];
    uint8_t have_ref;          /* q_ref of the previous tick is valid (for qd_ref) */
    double tau_stand_ff_Nm[STRIDE_NUM_JOINTS]; /* gravity torques of the walking posture at rest
                                  at t_walk (the stand ramp's feed-forward target) */

    double imu_quat[4];        /* w, x, y, z of the last orientation frame */
    double imu_rate_rad_s[3];
    double tilt_rad;           /* from imu_quat; 0 until a frame arrived */
    uint8_t imu_seen;
    uint32_t imu_age_ticks;    /* ticks since the last valid orientation frame (see
                                  imu_stale_ticks) */

    est_t est;                 /* the state estimate (cfg.use_est) */
    stab_t stab;               /* the stabiliser (cfg.use_stab) */
    stab_out_t stab_out;       /* its last output (zero while it is not acting) */
    stepadj_t stepadj;         /* the step adjustment (cfg.use_stepadj) */
    double mb_off_prev_m[2];   /* the previous tick's compensation (its rate for the DCM) */
    gait_sample_t pattern_start; /* the pattern at t_walk_s (the estimate's input in STAND) */
    gait_sample_t pattern;     /* the pattern at the last tick in WALK / STOP */
    uint8_t pattern_valid;
    uint8_t walk_moved;        /* the pattern has reported walking = 1 at least once */
    uint8_t walk_stopped;      /* gait_stop has been called */

    ctrl_counters_t cnt;
} ctrl_t;

/* Defaults: 1 kHz, gains x1, firmware PD, inverse-dynamics feed-forward (dyn_ff), the legs'
 * compensation on (zmp_comp), torso_k from the robot table (-1), IMU on (25 ticks to stale), 5 stale ticks,
 * 0.05 rad limit margin, 0.5 s damping, 0.2 s exit budget, the scenario's steps only
 * (keep_walking 0), the state estimate on, the stabiliser off. Never fails. */
void ctrl_default_config(ctrl_config_t *cfg);

/* The torso feedback's gain for a robot table, Nm/rad: CTRL_TORSO_K_PER_MGL x the body link's
 * mass x g x its COM's height above the hip axes (paper: 4972, biped35: 5001). -1 for NULL or
 * a table whose body mass or COM height is not finite and positive. Pure, O(1). */
double ctrl_torso_k_default(const robot_t *robot);

/* Set up a controller for one scenario: plans the whole walk (gait_init at the scenario's
 * t_walk_s and start pose, every step pushed, then gait_stop) and the walking posture. The
 * controller starts in DISABLED; the first ctrl_tick enters ENABLE.
 * Returns 0, -EINVAL for a bad configuration or scenario (non-finite, period <= 0, negative
 * scales, t_walk_s < t_enable_s + t_stand_s, a bad drive profile or a joint whose limits do not fit
 * its drive's ranges (servo_joint_check), a damping gain not finite or
 * negative, torso_k < 0 with a table ctrl_torso_k_default refuses), or the gait's / kinematics' error for a walk it cannot plan. Not meant for the
 * loop (it plans), but RT-safe. The robot table must not change while the controller runs. */
int ctrl_init(ctrl_t *c, const ctrl_config_t *cfg, const robot_t *robot, const scenario_t *scn);

/* One tick at controller time t_s (ticks x period; must not go backwards): consume the n_rx
 * frames received since the last tick, advance the mode machine, write the frames to send into
 * tx[0..*n_tx) (one per drive, joint order; none in DISABLED-before-start and DONE).
 * Returns 0; -EINVAL for a non-finite or decreasing t_s or a NULL array with a count; -ENOSPC
 * when max_tx < STRIDE_NUM_JOINTS. These are all its errors, checked before anything moves: on
 * an error nothing changes and *n_tx is 0. What goes wrong inside a tick (a pattern, kinematics
 * or command failure) is a fault, not an error: the tick returns 0 with the damping frames. */
int ctrl_tick(ctrl_t *c, double t_s, const ctrl_frame_t *rx, uint32_t n_rx, ctrl_frame_t *tx,
              uint32_t max_tx, uint32_t *n_tx);

/* Queue steps while walking (an operator's command, already validated by cmd.h). With
 * keep_walking only. Returns 0, -EPERM without keep_walking or after ctrl_walk_stop(), -EAGAIN
 * before the pattern has started (mode below WALK), -ESHUTDOWN in DAMPING or later, or the
 * gait's error (-EINVAL, -ERANGE, -ENOSPC, -EPIPE) for the first step it refused (the steps
 * before it stay queued; *n_queued, may be NULL, says how many). RT-safe.
 * When the steps are walked: the pattern commits a step one support before it is walked,
 * counted from its furthest sample, which with zmp_comp is MBZMP_AHEAD_S ahead of t
 * (firmware/DESIGN.md section 7.5): after the queue ran dry (stepping in place) the first
 * pushed step is walked MBZMP_AHEAD_S later than with zmp_comp off. From final rest the walk
 * starts at t all the same (gait_restart_at, mbzmp_rewind: three look-ahead samples in this
 * call; a failure is counted in zmp_comp_errors). */
int ctrl_push_steps(ctrl_t *c, const gait_step_cmd_t *steps, uint32_t n, uint32_t *n_queued);

/* Come to rest after the queued steps, then STOP -> DAMPING -> EXIT as at the end of a
 * scenario. Returns 0, or -ESHUTDOWN in DAMPING or later. RT-safe. */
int ctrl_walk_stop(ctrl_t *c);

/* Ask for the orderly end (SIGINT / SIGTERM): damping, then exit motor mode. Not a fault.
 * From DISABLED the controller goes straight to DONE. Idempotent. RT-safe. */
void ctrl_request_stop(ctrl_t *c);

/* Latch damping from outside (an operator's emergency command): fault CTRL_FAULT_REQUESTED.
 * Ignored once damping or exit has begun. RT-safe. */
void ctrl_damp(ctrl_t *c);

/* Report a bus-off the caller learned from the HAL (hal_can_stats_t.state) rather than from
 * an error frame. -EINVAL for a bus index out of range. RT-safe. */
int ctrl_note_bus_off(ctrl_t *c, unsigned bus);

/* Short names: "disabled", "enable", ..., "done"; "stale-reply", "bus-off", ... ("none").
 * Never NULL. */
const char *ctrl_mode_name(ctrl_mode_t m);
const char *ctrl_fault_name(ctrl_fault_t f);

/* Non-zero once the controller has nothing more to send (DONE). */
int ctrl_done(const ctrl_t *c);

#endif /* STRIDE_CTRL_H */
