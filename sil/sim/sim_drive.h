/* stride simulator — one simulated MIT-mode servo drive per joint.
 *
 * Speaks the protocol through the firmware's own codec (servo.h, drive side): a command or a
 * special frame to drive.cmd_id on the drive's bus; a reply (quantised position, velocity and
 * torque) on drive.reply_id after the physics step of the tick in which a frame arrived.
 *
 * The shaft. The drive sits on the joint's shaft through the table's calibration
 * (robot_drive_t: direction, gear_ratio, zero_offset_rad): everything on the wire is in shaft
 * units, p = direction gear (q - zero), v = direction gear qd, tau_drive = tau / (direction gear),
 * kp and kd / gear^2, the profile's ranges the shaft's; zero is the joint angle at which the
 * shaft reads 0, the table's zero_offset_rad at power-up. Inside, the model works in joint units
 * (a command is converted once, when it arrives). With the identity calibration every
 * conversion is exact and the drive is the one it was without them.
 *
 * Behaviour, as the drives do it:
 *  - Off (not in motor mode): no torque; commands are answered but not applied (counted).
 *  - ENTER: motor mode on (the last command is forgotten: zero torque until a command comes).
 *    EXIT: motor mode off. ZERO: the present position becomes the drive's zero (zero_rad, in
 *    or out of motor mode); positions on the wire (command and reply) are then measured from it.
 *  - In motor mode: tau = kp (p - q) + kd (v - qd) + t_ff with q, qd the joint's true state at
 *    every physics substep (the drive's loop is faster than the bus), saturated to the drive's
 *    own torque range [t_min, t_max] of its profile (at the shaft; direction gear times it at
 *    the joint).
 *  - Watchdog: motor mode but no command for watchdog_ticks ticks -> zero torque (counted once
 *    per trip) until the next command.
 * Frames that are not for the drive, or malformed, change nothing and are counted.
 *
 * Imperfections (sim_drive_set_err, the world file's `drive` line; all off by default, and then
 * every number is what the ideal drive above gives, bit for bit). Per physics substep:
 *   1. PD: tau_cmd as above (on the joint's angle and speed: the drive's encoder is on the
 *      output), saturated. A silent drive commands 0.
 *   2. Torque bandwidth f (first-order lag, time constant 1 / (2 pi f)): the motor torque
 *      tau_m follows tau_cmd, discretised exactly for a command held over the substep h:
 *      tau_m += (1 - exp(-2 pi f h)) (tau_cmd - tau_m). tau_m starts at 0; the reply reports it.
 *   3. Ripple r: the torque produced is tau_m (1 + r sin(SIM_DRIVE_RIPPLE_PER_RAD theta_m)),
 *      theta_m the motor's angle: SIM_DRIVE_RIPPLE_PER_RAD = 126 cycles per joint radian, one
 *      per electrical turn of a 21 pole-pair motor behind a 6:1 gear (period 2 pi / 126 rad =
 *      0.050 rad of joint angle). Not seen by the reply (the drive measures current).
 *   4. Backlash b: a gap of width b between the motor and the joint. The motor (reflected
 *      inertia SIM_DRIVE_MOTOR_INERTIA_KGM2) sits in the gap, delta = theta_m - q in
 *      [-b/2, +b/2], starting at 0 (the middle). At +b/2 it passes a torque >= 0 to the joint,
 *      at -b/2 a torque <= 0 (rigidly: the motor then moves with the joint). A torque away from
 *      the flank, or a motor inside the gap, passes nothing: the motor flies freely,
 *      J w_m' = torque (semi-implicit Euler per substep), until it meets a flank, where the
 *      impact is plastic (w_m becomes the joint's speed). So every reversal of the torque
 *      reaches the joint only after the motor has crossed the gap: sqrt(2 b J / |tau|).
 *   5. Friction at the joint: - viscous qd - coulomb tanh(qd / SIM_DRIVE_COULOMB_V_RAD_S):
 *      Coulomb smoothed through zero velocity over 0.02 rad/s (at 0.02 rad/s 76% of it, from
 *      0.06 rad/s on over 99.5%); near rest it acts as a damping of coulomb / 0.02 Nm s/rad.
 *   Per tick:
 *   - Command delay N ticks: a command that arrives in tick k is applied from tick k + N (a
 *     ring of whole ticks; ENTER / EXIT / ZERO act at once and ENTER / EXIT forget the commands
 *     on their way). The watchdog counts from the applied command.
 *   - Silent from controller time S (the first tick k with k period >= S): the drive's
 *     processor is dead: it ignores every frame (counted in rx_silent), sends no reply (late
 *     replies still on their way are lost too) and commands zero torque (step 1, through the
 *     lag); the joint keeps its friction. Motor mode and the watchdog no longer matter.
 *   - Late N ticks: the reply to tick k's frame leaves after tick k + N's step (a FIFO of
 *     frames), with the state measured at tick k. The reply to the last tick before the
 *     silence is the last one sent.
 *   Set-up errors (bring-up): zero_rad, the drive's zero that far from the table's (zero_rad
 *   starts at the table's offset plus it); reply_id_on, replies on reply_id instead of the
 *   table's id; duplicate, a second drive with the same id (sim.c sends each reply twice).
 *
 * No allocation; O(1) per call.
 */
#ifndef STRIDE_SIM_DRIVE_H
#define STRIDE_SIM_DRIVE_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"
#include "servo.h"
#include "sim_worldfile.h"

#define SIM_DRIVE_RIPPLE_PER_RAD 126.0     /* ripple cycles per joint radian */
#define SIM_DRIVE_MOTOR_INERTIA_KGM2 0.005 /* motor inertia seen at the joint (backlash) */
#define SIM_DRIVE_COULOMB_V_RAD_S 0.02     /* Coulomb friction's smoothing speed */
#define SIM_DRIVE_MAX_DELAY 20u            /* command delay and lateness, ticks */
#define SIM_DRIVE_RING (SIM_DRIVE_MAX_DELAY + 1u)

typedef struct {
    uint64_t rx_cmd;        /* commands accepted */
    uint64_t rx_special;    /* enter / exit / zero frames */
    uint64_t rx_off;        /* commands while not in motor mode (answered, not applied) */
    uint64_t rx_bad;        /* frames to the drive's id that failed decoding */
    uint64_t rx_nonfinite;  /* decoded commands with a non-finite field (cannot happen on the
                               wire, checked all the same) */
    uint64_t watchdog_trips;
    uint64_t tau_saturated; /* substeps where the PD torque hit the drive's limit */
    uint64_t replies;
    uint64_t rx_silent;     /* frames ignored by a silent drive */
    uint64_t cmds_delayed;  /* commands applied through the command delay */
    uint64_t replies_late;  /* replies sent late */
    uint64_t replies_lost;  /* late replies still on their way when the drive went silent */
    uint64_t gap_substeps;  /* substeps the backlash passed no torque (motor inside the gap) */
} sim_drive_stats_t;

/* The imperfect drive's state (see above). */
typedef struct {
    sim_drive_err_t e;
    int on;                   /* any imperfection set */
    double lag_a;             /* 1 - exp(-2 pi f h); 0: no lag */
    double h_s;               /* physics substep */
    uint64_t silent_tick;     /* UINT64_MAX: never */
    double tau_m_Nm;          /* motor torque after the lag */
    double theta_m_rad, w_m_rad_s; /* motor angle and speed (backlash) */
    int contact;              /* +1 / -1 at that flank, 0 inside the gap */
    int bl_started;           /* theta_m set from the joint's first angle */
    servo_cmd_t dcmd[SIM_DRIVE_RING]; /* commands on their way, by tick */
    uint8_t dcmd_has[SIM_DRIVE_RING];
    hal_can_frame_t late[SIM_DRIVE_RING]; /* replies on their way, FIFO */
    uint64_t late_due[SIM_DRIVE_RING];
    unsigned late_head, late_n;
} sim_drive_imp_t;

typedef struct {
    const robot_drive_t *prof;
    unsigned joint;           /* global joint index */
    uint32_t watchdog_ticks;  /* >= 1 */
    int motor_mode;
    int have_cmd;             /* a command since ENTER */
    servo_cmd_t cmd;          /* the applied command, in joint units */
    double sg;                /* direction x gear ratio of the table's calibration */
    double zero_rad;          /* joint angle at which the shaft reads 0 (the table's zero
                                 offset until a ZERO frame moves it to the present angle) */
    uint32_t ticks_since_cmd;
    int tripped;
    int rx_this_tick;         /* frames accepted since the last reply */
    double tau_Nm;            /* torque applied in the last substep */
    int last_kind;            /* servo_msg_kind_t of the last frame, -1 none */
    servo_cmd_t rx_cmd;       /* the last command received (applied at once, or delayed) */
    double tau_joint_Nm;      /* torque on the joint in the last substep (after ripple,
                                 backlash and friction; = tau_Nm for the ideal drive) */
    uint64_t tick;            /* ticks ended (sim_drive_end_tick): the present tick's index */
    sim_drive_imp_t imp;
    sim_drive_stats_t st;
} sim_drive_t;

/* Set up the drive of joint j. -EINVAL for a bad profile or watchdog_ticks 0. */
int sim_drive_init(sim_drive_t *d, const robot_t *r, unsigned joint, uint32_t watchdog_ticks);

/* Imperfections for this drive (e NULL or every field off: the ideal drive; zero_rad and the
 * reply id also leave m->on alone, since they change no torque). substep_s and
 * period_s: the physics substep and the tick, > 0. -EINVAL for a field beyond the world file's
 * ranges (sim_worldfile.h) or a non-finite one; nothing changes then. Call after init, before
 * the first frame. */
int sim_drive_set_err(sim_drive_t *d, const sim_drive_err_t *e, double substep_s, double period_s);

/* The drive is silent (dead) in its present tick. */
int sim_drive_silent(const sim_drive_t *d);

/* A frame that arrived on the drive's bus. Returns 0 when the drive took it (a reply is due),
 * -ENOENT when it is not addressed to this drive (nothing counted), or the decode error
 * (-EINVAL bad length, -EIO error frame, -EPROTO RTR / 29-bit; counted in rx_bad). q_rad is the
 * joint's true angle now (for ZERO). */
int sim_drive_rx(sim_drive_t *d, const hal_can_frame_t *f, double q_rad);

/* Start of a tick's physics: the delayed command due now takes effect. Call once per tick
 * before the substeps (a no-op without a command delay). */
void sim_drive_begin_tick(sim_drive_t *d);

/* Torque on the joint for one physics substep at the joint's true state (q, qd). Updates
 * tau_Nm (the motor's torque, what the reply reports) and tau_joint_Nm (the return value). */
double sim_drive_torque(sim_drive_t *d, double q_rad, double qd_rad_s);

/* End of a tick: age the watchdog, move the command delay on. Call once per tick after the
 * physics. */
void sim_drive_end_tick(sim_drive_t *d);

/* The reply after the tick's step, when a frame arrived in it (late: the one held back for
 * this tick): returns 1 with *f filled, 0 when no reply is due, or -EINVAL if the state cannot
 * be encoded (non-finite). q, qd: the joint's true state. Call after sim_drive_end_tick. */
int sim_drive_reply(sim_drive_t *d, double q_rad, double qd_rad_s, hal_can_frame_t *f);

#endif /* STRIDE_SIM_DRIVE_H */
