/* stride simulator — one simulated MIT-mode servo drive per joint.
 *
 * Speaks the protocol through the firmware's own codec (servo.h, drive side): a command or a
 * special frame to drive.cmd_id on the drive's bus; a reply (quantised position, velocity and
 * torque) on drive.reply_id after the physics step of the tick in which a frame arrived.
 *
 * Behaviour, as the drives do it:
 *  - Off (not in motor mode): no torque; commands are answered but not applied (counted).
 *  - ENTER: motor mode on (the last command is forgotten: zero torque until a command comes).
 *    EXIT: motor mode off. ZERO: the present position becomes the drive's zero; positions on the
 *    wire (command and reply) are then measured from it.
 *  - In motor mode: tau = kp (p - q) + kd (v - qd) + t_ff with q, qd the joint's true state at
 *    every physics substep (the drive's loop is faster than the bus), saturated to the drive's
 *    own torque range [t_min, t_max] of its profile.
 *  - Watchdog: motor mode but no command for watchdog_ticks ticks -> zero torque (counted once
 *    per trip) until the next command.
 * Frames that are not for the drive, or malformed, change nothing and are counted.
 *
 * No allocation; O(1) per call.
 */
#ifndef STRIDE_SIM_DRIVE_H
#define STRIDE_SIM_DRIVE_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"
#include "servo.h"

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
} sim_drive_stats_t;

typedef struct {
    const robot_drive_t *prof;
    unsigned joint;           /* global joint index */
    uint32_t watchdog_ticks;  /* >= 1 */
    int motor_mode;
    int have_cmd;             /* a command since ENTER */
    servo_cmd_t cmd;
    double zero_rad;          /* joint angle that reads as 0 on the wire */
    uint32_t ticks_since_cmd;
    int tripped;
    int rx_this_tick;         /* frames accepted since the last reply */
    double tau_Nm;            /* torque applied in the last substep */
    int last_kind;            /* servo_msg_kind_t of the last frame, -1 none */
    sim_drive_stats_t st;
} sim_drive_t;

/* Set up the drive of joint j. -EINVAL for a bad profile or watchdog_ticks 0. */
int sim_drive_init(sim_drive_t *d, const robot_t *r, unsigned joint, uint32_t watchdog_ticks);

/* A frame that arrived on the drive's bus. Returns 0 when the drive took it (a reply is due),
 * -ENOENT when it is not addressed to this drive (nothing counted), or the decode error
 * (-EINVAL bad length, -EIO error frame, -EPROTO RTR / 29-bit; counted in rx_bad). q_rad is the
 * joint's true angle now (for ZERO). */
int sim_drive_rx(sim_drive_t *d, const hal_can_frame_t *f, double q_rad);

/* Torque for one physics substep at the true state (q, qd). Updates tau_Nm. */
double sim_drive_torque(sim_drive_t *d, double q_rad, double qd_rad_s);

/* End of a tick: age the watchdog. Call once per tick after the physics. */
void sim_drive_end_tick(sim_drive_t *d);

/* The reply after the tick's step, when a frame arrived in it: returns 1 with *f filled,
 * 0 when no reply is due, or -EINVAL if the state cannot be encoded (non-finite). */
int sim_drive_reply(sim_drive_t *d, double q_rad, double qd_rad_s, hal_can_frame_t *f);

#endif /* STRIDE_SIM_DRIVE_H */
