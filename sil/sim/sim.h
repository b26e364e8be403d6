/* stride simulator — the time master: world, drives, IMU, SYNC and the run's measurements,
 * independent of the transport (SocketCAN in walksim, direct frame arrays in --inproc).
 *
 * One tick (lockstep, firmware/DESIGN.md section 10.1):
 *   1. sim_rx() for every frame the controller sent (any bus): each drive takes the frames
 *      addressed to it on its own bus; anything else is counted and dropped.
 *   2. When sim_ready() (every drive has a frame for the tick) or the caller's timeout has
 *      expired, sim_step(): a drive without a frame keeps its last command (a lockstep miss is
 *      counted when any drive is missing), the physics advances one period in
 *      cfg.substeps substeps (drive PD and the world file's pushes at each, sim_push.h), the
 *      measurements are taken, and the outgoing frames are produced in order: every drive's
 *      reply (drives that got a frame; the angle as the encoder reads it, sim_sensor.h), the
 *      IMU frames when tick % imu.period_ticks == 0 (the world file's period and
 *      imperfections: sim_sensor.h), then the SYNC (id 0x080, bus 0, counter).
 *   Before the controller's first frame the caller sends sim_sync_frame() every 20 ms and does
 *   not step. The SYNC counter counts ticks (mod 256): the start-up SYNCs all carry the same
 *   value (0), the one after the first step 1, and so on. So a controller that wakes on one
 *   start-up SYNC and finds more of them queued (it was slow to start) sees no jump.
 *
 * A controller ahead by a tick: a drive that already has its frame for this tick keeps further
 * frames (up to SIM_MAX_EARLY) for the next ticks (counted in frames_early). That happens when
 * the controller answered one more of the 20 ms start-up SYNCs than the simulator waited for
 * (a slow start in the VM): after the step, if every drive already holds the next tick's frame,
 * the simulator sends no SYNC for it (counted in sync_skipped) and steps again, so the
 * controller sees no jump in the SYNC counter and the two are back in step.
 *
 * The harness: until every drive is in motor mode and has received a command, the pelvis is
 * held by a fixed joint (a real robot hangs on its gantry while its drives are switched on);
 * then it is released for good.
 *
 * Time: the controller's tick k runs at t = k period; the state after the k-th step is that of
 * t = (k + 1) period, and that is the instant the pattern (the scenario's gait, planned exactly
 * as ctrl_init plans it) is sampled at for the COM tracking error.
 *
 * Measurements stop at the first damping command (kp = 0, kd > 0: the controller's end of run
 * or a fault), so that the robot sagging under damping is not counted as a fall:
 *   closure / final pose: the pelvis at the last tick before damping (or at the end).
 *   COM RMS: |COM - pattern COM| (3D and horizontal) from t_walk_s to the end of the walk +
 *   t_rest_s (or damping).
 *   end error: |COM - pattern COM| horizontally at the last tick of that window, where the
 *   pattern has come to rest (the walk's end against the pattern's end).
 *   stand error: max |pelvis - target| from the end of the stand ramp (+ 0.5 s to settle) to
 *   t_walk_s (a scenario without steps: to damping); the target is the upright pelvis at
 *   stand_pelvis_z_m that puts the whole-body COM over the pattern's start COM with the feet
 *   where they stand (sim_world_stand_target: the simulator's own kinematics).
 *   min pelvis height, max tilt, min foot separation, foot collisions (separation <= 0),
 *   NaN ticks (any non-finite state), contact force mean in double support at rest.
 * Body touches are counted over the whole run, damping or not (a fall ends in damping): ticks
 * on which a body other than the feet (the body block, any other link) touches the ground or
 * the terrain, and the first such body and instant.
 *
 * Touchdowns (every foot landing after the harness is released, until damping): a stance
 * begins at the first contact after SIM_LIFT_TICKS without one and ends after SIM_LIFT_TICKS
 * without one (or at damping). Over its loaded ticks (the foot's contact force above
 * SIM_LOADED_SHARE of m g; a stance never loaded is a touch, not counted): the terrain geoms the foot touched, the largest overhang of the
 * sole past its tread, the most side / edge contacts, and the contact patch (sim_foot_patch_t)
 * of the tick with the largest force. It is on its tread when it was loaded, touched one
 * terrain geom only (no foot on two levels), reached less than SIM_OVERHANG_TOL_M past its
 * top face, had no side or edge contact, and its patch lies inside the sole's rectangle
 * (+ SIM_SOLE_TOL_M). Terrain collisions: ticks on which a body other than the feet touches
 * the terrain (body_touch_ticks) and ticks on which a foot box touches it with a side or an
 * edge (sole_edge_ticks, until damping; first foot and instant).
 *
 * Imperfections (cfg.wf): each drive gets its `drive` line (sim_drive.h: its torque pipeline,
 * command delay, silence and late replies); the frames a step produces pass the controller's
 * lane of the CAN faults (sim_canfault.h) before they are returned. A silent drive counts as
 * out of motor mode for sim_all_exited (it has no power). The results carry "drive_faults"
 * and "can_faults" (counts of what was injected) whether or not anything is on.
 *
 * Not RT code (ODE allocates); no allocation of ours after sim_init.
 */
#ifndef STRIDE_SIM_H
#define STRIDE_SIM_H

#include <stdint.h>
#include <stdio.h>

#include "gait.h"
#include "hal_can.h"
#include "robot.h"
#include "scenario.h"
#include "sim_canfault.h"
#include "sim_drive.h"
#include "sim_push.h"
#include "sim_sensor.h"
#include "sim_world.h"
#include "sim_worldfile.h"

#define SIM_SYNC_ID 0x080u
#define SIM_MAX_OUT (2u * STRIDE_NUM_JOINTS + 3u + 2u * STRIDE_MAX_BUSES) /* + duplicates, error frames */
#define SIM_MAX_SNAPSHOTS 16u
#define SIM_MAX_EARLY 4u /* frames a drive may hold for later ticks */
#define SIM_MAX_TOUCHDOWNS 256u /* touchdowns kept for the results (more are counted) */
#define SIM_LIFT_TICKS 10u      /* a foot without contact this many ticks has lifted off */
#define SIM_LOADED_SHARE 0.2    /* a stance tick counts once the foot carries 20% of m g */
#define SIM_OVERHANG_TOL_M 0.001 /* a sole reaching less than this past its tread is on it */

typedef struct {
    double period_s;          /* controller tick, > 0 (1 ms) */
    unsigned substeps;        /* physics substeps per tick, >= 1 (1: 1 ms, sim_world.h) */
    uint32_t watchdog_ticks;  /* drive watchdog (50) */
    unsigned n_buses;         /* buses in use (4); drives on a bus >= n_buses cannot be reached */
    double snap_t_s[SIM_MAX_SNAPSHOTS]; /* instants for robot snapshots (controller time) */
    unsigned n_snap;
    int footsep;              /* 1: foot clearance every tick (sim_footsep, closed form);
                                 2: the same by sim_footsep_ccd (libccd bisection, slower) */
    const sim_worldfile_t *wf; /* imperfections, pushes, terrain (sim_worldfile.h); NULL: none.
                                  The caller keeps it alive for the run. */
} sim_config_t;

typedef struct {
    /* run */
    uint64_t ticks;
    uint64_t frames_rx, frames_foreign, frames_bad, frames_tx;
    uint64_t lockstep_misses;     /* steps taken with some drive's frame missing */
    uint64_t frames_early;        /* frames kept for a later tick (the controller was ahead) */
    uint64_t frames_early_dropped;/* more than SIM_MAX_EARLY ahead: dropped */
    uint64_t sync_skipped;        /* SYNCs not sent because the next tick's frames were in */
    uint64_t drive_frames_missing;/* drive-ticks without a frame */
    uint64_t nan_ticks;
    uint64_t watchdog_trips, tau_saturated, rx_off;
    /* pose */
    double start_pelvis_m[3], start_yaw_rad;
    double final_pelvis_m[3], final_yaw_rad;
    /* the pelvis at the walk's start (the first state at or after t_walk_s: standing in the
     * walking posture, which puts the pelvis 3 cm behind where the simulator starts it) */
    double walk_pelvis_m[3], walk_yaw_rad;
    int walk_pose_ok;
    double yaw_unwrapped_rad, last_yaw_rad; /* total turn of the pelvis */
    double pelvis_z_min_m, tilt_max_rad;
    /* tracking */
    double com_sq_sum, com_xy_sq_sum, com_err_max_m;
    uint64_t com_n;
    double end_com_m[2], end_pattern_com_m[2]; /* COM and pattern COM, last tick of that window */
    double stand_err_max_m;
    uint64_t stand_n;
    double stand_target_m[3];     /* sim_world_stand_target for the pattern's start COM */
    int stand_target_ok;
    double foot_sep_min_m;
    uint64_t foot_collisions;
    /* the controller's state estimate against the truth (sim_note_estimate), horizontal, over
     * the COM RMS window */
    double est_sq_sum, est_max_m, est_vel_sq_sum, est_vel_max_mps;
    uint64_t est_n;
    /* the controller's commanded COM (pattern + its compensation offset, sim_note_command)
     * against the truth, horizontal, over the COM RMS window */
    double cmd_sq_sum;
    uint64_t cmd_n;
    double fz_sum_N;
    uint64_t fz_n;
    uint64_t body_touch_ticks;    /* ticks with a body other than the feet on the ground */
    int first_touch_body;         /* its body index (sim_world_body_name), -1 none */
    double first_touch_t_s;       /* < 0 none */
    uint64_t sole_edge_ticks;     /* ticks with a foot box's side or edge on the terrain */
    int first_edge_leg;           /* -1 none */
    double first_edge_t_s;
    /* timeline */
    double damping_t_s;           /* first damping command, < 0 none */
    double walk_end_t_s;          /* pattern came to rest, < 0 not yet */
    double release_t_s;           /* harness released, < 0 not yet */
    int pattern_ok;
    int walk_moved;
} sim_metrics_t;

/* One stance of one foot (see above). */
typedef struct {
    unsigned leg;
    double t_s, end_t_s;          /* touchdown, liftoff (< 0: still standing) */
    double sole_m[3];             /* sole centre at the tick of the largest force */
    double force_max_N;
    int loaded;                   /* some tick carried SIM_LOADED_SHARE of m g */
    uint64_t terrain_mask;        /* terrain geoms touched on loaded ticks */
    int tread;                    /* the one geom, -1 none or several */
    double patch_m[4];            /* at the largest force: x min, x max, y min, y max (sole frame) */
    double overhang_max_m;
    int edge_max;                 /* most side / edge contact points on a loaded tick */
    int on_tread;
} sim_touchdown_t;

typedef struct {
    const robot_t *r;
    sim_config_t cfg;
    scenario_t scn;
    sim_world_t world;
    sim_drive_t drive[STRIDE_NUM_JOINTS];
    int entered[STRIDE_NUM_JOINTS];  /* the drive has been in motor mode */
    gait_t gait;
    gait_sample_t pattern;            /* at the last step's instant */
    sim_truth_t truth;                /* after the last step */
    sim_truth_t truth_prev;           /* before it (the state the controller's tick saw) */
    int track_now, track_prev;        /* that state is inside the COM RMS window */
    /* the estimate sim_note_estimate last compared: its instant, values and horizontal errors;
     * est_valid 0 when the last call compared none */
    int est_valid;
    double est_t_s, est_com_m[3], est_vel_mps[3], est_com_err_m, est_vel_err_mps;
    double q_rad[STRIDE_NUM_JOINTS], qd_rad_s[STRIDE_NUM_JOINTS];
    double foot_sep_m;                /* this tick */
    uint32_t got_mask;                /* drives with a frame for this tick */
    hal_can_frame_t early[STRIDE_NUM_JOINTS][SIM_MAX_EARLY]; /* frames for the next ticks */
    unsigned n_early[STRIDE_NUM_JOINTS];
    int started;                      /* the controller's first frame has arrived */
    uint8_t sync_counter;
    uint64_t tick;
    sim_metrics_t m;
    sim_pushes_t push;                /* the world file's pushes (sim_push.h) */
    sim_sensors_t sens;               /* encoder and IMU imperfections (sim_sensor.h) */
    sim_box_t snap[SIM_MAX_SNAPSHOTS][SIM_NUM_BODIES + STRIDE_NUM_LEGS];
    double snap_taken_t_s[SIM_MAX_SNAPSHOTS];
    unsigned n_snap_taken;
    sim_canfault_t canf;              /* the world file's CAN faults (sim_canfault.h) */
    sim_touchdown_t td[SIM_MAX_TOUCHDOWNS]; /* closed stances, in order of liftoff */
    unsigned n_td;                    /* kept */
    uint64_t td_count, td_on_tread;   /* closed stances, all of them */
    double td_overhang_max_m;         /* the largest overhang of a closed stance */
    sim_touchdown_t stance[STRIDE_NUM_LEGS]; /* open stances */
    int stance_open[STRIDE_NUM_LEGS];
    unsigned off_ticks[STRIDE_NUM_LEGS]; /* ticks without contact */
} sim_t;

/* Defaults: 1 ms, 1 substep, watchdog 50 ticks, 4 buses, foot clearance on, no snapshots, no
 * world file (the perfect robot). */
void sim_default_config(sim_config_t *c);

/* Build the world at the scenario's start pose (harness on), the drives, the pattern, the
 * pushes and sensors of cfg->wf. -EINVAL bad configuration (or world file values outside its
 * contract); -ERANGE a push at a phase the pattern does not have; the world's error otherwise.
 * Nothing is left allocated on an error. */
int sim_init(sim_t *s, const sim_config_t *cfg, const robot_t *r, const scenario_t *scn);
void sim_free(sim_t *s);

/* A frame from the controller on bus `bus`. Returns 0 when a drive took it, -ENOENT when no
 * drive on that bus is addressed (counted as foreign), or the drive's decode error (counted as
 * bad). Never changes the state on an error. */
int sim_rx(sim_t *s, unsigned bus, const hal_can_frame_t *f);

/* Every drive has its frame for this tick. */
int sim_ready(const sim_t *s);

/* Step one tick (see above); out[0..*n) are the frames to send (the SYNC last, unless the next
 * tick's frames are all in already: then sim_ready() is true on return and the caller steps
 * again at once). With CAN faults some may be error frames (HAL_CAN_FLAG_ERR, the
 * HAL_CAN_ERR_* bits in the id) for the transport to write its own way (sim_io_send_err).
 * Returns 0. */
int sim_step(sim_t *s, sim_frame_t out[SIM_MAX_OUT], unsigned *n);

/* The SYNC to send now (bus 0), with the present tick counter (not incremented: start-up). */
void sim_sync_frame(sim_t *s, sim_frame_t *out);

/* Every drive has been in motor mode and has left it: the run is over. */
int sim_all_exited(const sim_t *s);

/* Controller time of the state after the last step. */
double sim_time_s(const sim_t *s);

/* The controller's estimate (est.h) of the state at controller time t_s: COM and its velocity,
 * world frame. Compared, horizontally, with the ground truth of the same instant (the state
 * after the last step or the one before it: what a tick at t_s measured) inside the COM RMS
 * window; the summary and the results then carry the RMS and max errors. Returns 0, -ERANGE
 * when t_s is neither instant or outside the window (nothing counted), -EINVAL for a
 * non-finite value (counted as a NaN tick). The pair compared is kept (s->est_*, est_valid 1;
 * 0 after a call that compared none) for the ground truth on LCM. */
int sim_note_estimate(sim_t *s, double t_s, const double com_m[3], const double vel_mps[3]);

/* Touchdowns so far, open stances included (out of order last): the number; the i-th into *out
 * (i < the number; the ones past SIM_MAX_TOUCHDOWNS are counted, not kept: -ENOENT). */
unsigned sim_touchdowns(const sim_t *s, unsigned *on_tread, double *overhang_max_m);
int sim_touchdown(const sim_t *s, unsigned i, sim_touchdown_t *out);

/* The COM the controller commanded at controller time t_s (x, y: its pattern's plus the legs'
 * compensation offset, which moves the COM off the pattern on purpose), compared horizontally
 * with the truth as sim_note_estimate does; the results carry the RMS (cmd_com_rms_xy_m).
 * Returns 0, -ERANGE (nothing counted), -EINVAL for a non-finite value. */
int sim_note_command(sim_t *s, double t_s, const double com_m[2]);

/* Outputs. The summary is one line without a newline; with terrain (sim_worldfile_has_terrain)
 * it ends in the touchdowns ("touchdowns N on tread N max overhang X m") and the terrain
 * collisions ("body-terrain collisions N ticks"). */
void sim_summary(const sim_t *s, char *buf, size_t n);
/* JSON results (stable keys); wall_s from the caller. Returns 0 or -EIO. */
int sim_write_results(const sim_t *s, FILE *f, const char *mode, double wall_s);
/* The same keys without the braces and without a newline after the last, for a caller that
 * adds keys of its own (sim_io.h). Returns 0 or -EIO. */
int sim_write_results_keys(const sim_t *s, FILE *f, const char *mode, double wall_s);
/* Trajectory CSV: header, then one row per call. The last four columns: the pushes' mean force
 * over the tick (world frame, N) and the impulse (N s) of the push acting in it (0: none). */
void sim_traj_header(FILE *f);
void sim_traj_row(const sim_t *s, FILE *f);
/* Robot snapshots for gnuplot: one index per instant, each box as its 12 edges, one per line
 * "x y z dx dy dz" (splot ... index i using 1:2:3:4:5:6 with vectors nohead). */
int sim_write_snapshots(const sim_t *s, FILE *f);

#endif /* STRIDE_SIM_H */
