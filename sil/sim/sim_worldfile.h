/* stride simulator — the world file: a real robot's imperfections, pushes and terrain.
 *
 * `walksim --world FILE`. Plain text, one directive a line, `#` starts a comment, blank lines
 * are ignored. A directive is a keyword followed by key=value fields in any order; every field
 * is range-checked. Everything is off unless a line turns it on: an empty file is the perfect
 * robot. A bad file is one error naming the line ("FILE:LINE: what is wrong") and walksim exits
 * with status 2; nothing of a bad file is used.
 *
 *   seed N                                      every random draw of the run (default 1)
 *
 *   push [body=NAME] (t=S | step=N phase=ss|ds [at=F]) (impulse=NS | force=N) [duration=S]
 *        [dir=DEG] [frame=body|world] [up=DEG]
 *       A force on body NAME (default torso; or a link name, e.g. l_knee) through its COM,
 *       constant for duration seconds (0.001..10, default 0.1). force 0..2000 N; impulse
 *       0..200 N s gives the force NS/duration (2000 N at most). t 0..86400 s, step 1..10000.
 *       When: controller time t=S, or a phase of the walk: step N (1 = the first step of the
 *       scenario) in single (ss) or double (ds) support, at fraction F of that phase (default
 *       0.5: mid single support). dir: horizontal direction in degrees, 0 forward, 90 left,
 *       measured from the pelvis heading at the push's start (frame=body, default) or from the
 *       world x axis (frame=world), |dir| <= 360; up: elevation in degrees (|up| <= 90,
 *       default 0).
 *   link NAME [mass=F] [com=DX,DY,DZ] [inertia=F] [length=F]
 *       Model error of the simulated body only (the controller keeps its table): mass and
 *       inertia scale factors (0.2..5), COM offset in metres added in the link frame (each
 *       |d| <= 0.1), and for thigh and shank links a length scale (0.9..1.1). NAME: torso (the
 *       body block), a joint's link name (l_hip_yaw ... r_ankle_roll: the link that joint
 *       moves; the thigh is l_hip_pitch / r_hip_pitch, the shank l_knee / r_knee), or legs
 *       (every leg link; length= then scales the thighs and shanks). mass scales the mass
 *       alone, inertia the principal inertia alone. length moves the next joint, the link's
 *       COM and its box along the link. The COM offset moves the mass, not the box.
 *   ground [mu=F] [erp=F] [cfm=F] [bounce=F]
 *       Foot-ground friction (0.05..3), contact ERP (0.01..0.9), CFM (1e-9..1e-2 m/(N s)),
 *       restitution (0..1).
 *   encoder [joint=NAME|all] [noise=RAD] [offset=RAD]
 *       Joint angle reading: Gaussian noise (sd, <= 0.05) and a fixed offset (|x| <= 0.1), on
 *       top of the MIT frame's 16-bit quantisation.
 *   imu [noise=RAD] [rate_noise=RAD_S] [bias=RAD_S] [drift=RAD_S_PER_SQRT_S] [latency=TICKS]
 *       [period=TICKS]
 *       Orientation noise (sd per axis, <= 0.1), angular-rate noise (sd, <= 1) and bias
 *       (|x| <= 0.5, on every axis, its sign drawn), bias random walk, frames delayed by whole
 *       ticks (<= 50), frame period (1..50 ticks; default the table's); drift <= 0.1.
 *   drive [joint=NAME|all] [bandwidth=HZ] [delay=TICKS] [viscous=NMS] [coulomb=NM]
 *         [backlash=RAD] [ripple=F] [silent=S] [late=TICKS] [zero=RAD] [reply_id=ID]
 *         [duplicate=0|1]
 *       Torque first-order lag (1..5000 Hz), command delay in whole ticks (<= 20), joint
 *       viscous (<= 10 Nm s/rad) and Coulomb (<= 20 Nm) friction, backlash (<= 0.05 rad),
 *       torque ripple (fraction of the torque, <= 0.5, with the motor's angle), the drive goes
 *       silent (no replies, commands ignored) from controller time S on, replies held back by
 *       TICKS (<= 20). For bring-up (walkctl --probe, --zero): the drive's zero RAD away from the
 *       table's (|RAD| <= 3.2: it reads the joint's angle minus RAD until a zero command), its
 *       replies on arbitration id ID (decimal, 0..2047) instead of the table's reply id, and duplicate=1
 *       a second drive set to the same id (every reply goes out twice).
 *   can [bus=N|all] [drop=P] [delay=TICKS] [reorder=P] [corrupt=P] [error=P]
 *       [busoff=T0,DURATION]
 *       Per bus: frame drop probability (0..1), a delay of whole ticks (<= 20), probability of
 *       swapping a frame with the next (0..1), of a corrupted payload (bad length or
 *       out-of-range field) (0..1), of an error frame per tick (0..1), and a bus-off episode
 *       from controller time T0 for DURATION seconds (0 <= T0, 0 < DURATION <= 86400).
 *   slope angle=DEG [dir=DEG] [x=M]
 *       The ground tilts up by angle (|angle| <= 30) toward direction dir (world, degrees) from
 *       the line through x (metres along dir, |x| <= 100, default 0.5); flat before it.
 *       Negative angles go down. One slope line at most.
 *   harness lift=M
 *       Bring-up with the legs hanging: the pelvis held fixed M (0.01..1) above its standing
 *       height for the whole run (the start's own harness is released once every drive runs;
 *       this one never is). One harness line at most.
 *   box x=M y=M lx=M ly=M h=M [yaw=DEG]
 *       A box standing on z = 0 (a step, an obstacle): centre x, y (|x|, |y| <= 100), size
 *       lx, ly (0.001..20), height h (0.001..2), turned by yaw about z.
 *   stairs x=M n=N rise=M tread=M [y=M] [dir=DEG] [width=M] [top=M] [down=N]
 *       A staircase going up toward direction dir (world, degrees, default 0): the first
 *       riser on the line through x (metres along dir, |x| <= 100), the flight centred on the
 *       line y metres to the left of it (|y| <= 100, default 0), width wide (0.1..20, default
 *       1): n steps (1..16) of rise (0.005..0.5) and tread (0.05..2), the last one's tread
 *       the landing, top long (tread..20, default the tread), then down steps (0..n, default
 *       0) of the same rise and tread going down on the far side. Each step is a box standing
 *       on z = 0 under its own tread (its top face is the tread), so n + down boxes of
 *       SIM_WF_MAX_BOXES (a step down to z = 0 is the ground, no box: one fewer for down = n).
 *   ramp x=M angle=DEG up=M [top=M] [down=M] [y=M] [dir=DEG] [width=M]
 *       A ramp over the flat ground toward dir (as stairs: x, y, dir, width): from the line
 *       through x it rises at angle (0.5..30 degrees) for up metres (horizontal, 0.05..20), is
 *       flat for top metres (0..20, default 0) and goes down at the same angle for down
 *       metres (0..up, default up; 0: it ends in a step down). At most SIM_WF_MAX_RAMPS.
 *
 * Every directive but seed, slope and harness may repeat: a later line overrides the fields it gives
 * (e.g. `link legs mass=1.2` then `link l_knee mass=1.5`). A directive must set something
 * (`link torso` alone, `drive joint=all` alone are errors), a field may not be given twice on a
 * line, a line is at most 512 characters. Counts: SIM_WF_MAX_PUSHES pushes, SIM_WF_MAX_BOXES
 * boxes (stairs' steps included), SIM_WF_MAX_RAMPS ramps; more is an error.
 */
#ifndef STRIDE_SIM_WORLDFILE_H
#define STRIDE_SIM_WORLDFILE_H

#include <stddef.h>
#include <stdint.h>

#include "robot.h"
#include "stride_config.h"

#define SIM_WF_MAX_PUSHES 64u
#define SIM_WF_MAX_BOXES 32u
#define SIM_WF_MAX_RAMPS 4u
#define SIM_WF_NAME_MAX 256u
#define SIM_WF_NUM_LINKS (1u + STRIDE_NUM_JOINTS) /* 0 torso (the body block), 1 + j joint j's link */

typedef enum { SIM_PUSH_AT_TIME = 0, SIM_PUSH_AT_PHASE = 1 } sim_push_when_t;
typedef enum { SIM_PHASE_SS = 0, SIM_PHASE_DS = 1 } sim_push_phase_t;

typedef struct {
    unsigned body;          /* 0 torso, 1 + j the link of joint j */
    sim_push_when_t when;
    double t_s;             /* SIM_PUSH_AT_TIME: controller time of the start */
    unsigned step;          /* SIM_PUSH_AT_PHASE: step number, 1 = the scenario's first */
    sim_push_phase_t phase;
    double at;              /* fraction of the phase, 0..1 */
    double force_N;         /* magnitude */
    double duration_s;      /* > 0 */
    double dir_rad;         /* horizontal direction (0 forward / world x) */
    double up_rad;          /* elevation */
    int world_frame;        /* 1: dir from the world x axis; 0: from the pelvis heading */
} sim_push_t;

typedef struct {
    double mass_scale, inertia_scale;   /* 1: the table's */
    double com_offset_m[3];             /* added in the link frame */
    double length_scale;                /* thigh / shank only, 1: the table's */
} sim_link_error_t;

typedef struct {
    double mu, erp, cfm, bounce;        /* < 0: the simulator's default */
} sim_ground_t;

typedef struct {
    double noise_rad, offset_rad;
} sim_encoder_err_t;

typedef struct {
    double noise_rad, rate_noise_rad_s, bias_rad_s, drift_rad_s_sqrt_s;
    uint32_t latency_ticks;
    uint32_t period_ticks;              /* 0: the table's */
} sim_imu_err_t;

typedef struct {
    double bandwidth_hz;                /* 0: ideal torque source */
    uint32_t delay_ticks;
    double viscous_Nms, coulomb_Nm, backlash_rad, ripple;
    double silent_t_s;                  /* < 0: never */
    uint32_t late_ticks;
    double zero_rad;                    /* the drive's zero off the table's by this */
    uint32_t reply_id_on;               /* 1: replies on reply_id, not the table's */
    uint32_t reply_id;
    uint32_t duplicate;                 /* 1: every reply twice (two drives with one id) */
} sim_drive_err_t;

typedef struct {
    double drop_p, reorder_p, corrupt_p, error_p;
    uint32_t delay_ticks;
    double busoff_t_s, busoff_dur_s;    /* busoff_dur_s 0: none */
} sim_can_err_t;

typedef struct {
    double angle_rad, dir_rad, x_m;     /* angle 0: flat */
} sim_slope_t;

typedef struct {
    double x_m, y_m, lx_m, ly_m, h_m, yaw_rad;
} sim_box_spec_t;

typedef struct {
    double x_m, y_m, dir_rad, width_m;  /* foot of the ramp: the line through x along dir */
    double angle_rad, up_m, top_m, down_m; /* horizontal lengths */
} sim_ramp_spec_t;

typedef struct {
    uint64_t seed;
    sim_push_t push[SIM_WF_MAX_PUSHES];
    unsigned n_push;
    sim_link_error_t link[SIM_WF_NUM_LINKS];
    sim_ground_t ground;
    sim_encoder_err_t encoder[STRIDE_NUM_JOINTS];
    sim_imu_err_t imu;
    sim_drive_err_t drive[STRIDE_NUM_JOINTS];
    sim_can_err_t can[STRIDE_MAX_BUSES];
    sim_slope_t slope;
    sim_box_spec_t box[SIM_WF_MAX_BOXES];
    unsigned n_box;
    double harness_lift_m;              /* > 0: the pelvis held this high above its standing
                                           height for the whole run (harness lift=M); 0: none */
    sim_ramp_spec_t ramp[SIM_WF_MAX_RAMPS];
    unsigned n_ramp;
    char name[SIM_WF_NAME_MAX];         /* the name it was parsed as (the file's path), cut short */
} sim_worldfile_t;

/* The perfect robot: seed 1, nothing on (every scale 1, every offset, noise and probability 0,
 * ground fields < 0, silent_t_s < 0). */
void sim_worldfile_default(sim_worldfile_t *w);

/* Parse text (NUL-terminated) named `name` (for messages and w->name) against robot r's link
 * and joint names: *w becomes the perfect robot plus the text's directives. Returns 0, or
 * -EINVAL with a one-line message "name:LINE: ..." in err[0..n) (NUL-terminated, cut short to
 * fit); *w is unchanged on an error. Start-up code: uses about 10 KiB of stack. */
int sim_worldfile_parse(sim_worldfile_t *w, const robot_t *r, const char *name, const char *text,
                        char *err, size_t n);

/* Terrain of src (its boxes and ramps; not its slope) added to dst's, after dst's own.
 * Returns 0, or -ENOSPC when dst would hold more than SIM_WF_MAX_BOXES boxes or
 * SIM_WF_MAX_RAMPS ramps (dst unchanged). */
int sim_worldfile_add_terrain(sim_worldfile_t *dst, const sim_worldfile_t *src);

/* 1 when w has terrain: a slope, a box or a ramp. */
int sim_worldfile_has_terrain(const sim_worldfile_t *w);

/* Read and parse a file (64 KiB at most, no NUL bytes: else -EINVAL "path: ..."). -ENOENT
 * (cannot open) / -EIO (read error), the message says so, or sim_worldfile_parse's error. */
int sim_worldfile_load(sim_worldfile_t *w, const robot_t *r, const char *path, char *err,
                       size_t n);

#endif /* STRIDE_SIM_WORLDFILE_H */
