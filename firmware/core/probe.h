/* stride — probing the drives before any torque: who answers, where, and at what angle.
 *
 * The first thing to do on a robot is to ask every drive in the table for its state without
 * enabling it. The MIT protocol has no query that leaves a drive as it is, but every special
 * frame is answered with a reply (servo.h), and "exit motor mode" (FF .. FD) is the one that
 * cannot move anything: a drive out of motor mode stays out of it, a drive in motor mode goes
 * limp. A probe round sends it once to every drive of the table, collects what comes back
 * for a while, and judges each joint:
 *
 *   PROBE_SILENT        no reply from the drive (not powered, not wired, wrong bus or id)
 *   PROBE_DUPLICATE     more than one reply for one query: two drives set to the same id
 *   PROBE_WRONG_ID      a reply naming the drive's motor id (byte 0) on an arbitration id that
 *                       is not its reply id (the drive's reply id is set wrong)
 *   PROBE_WRONG_BUS     its reply came on another bus than the table's
 *   PROBE_OUT_OF_LIMITS the measured angle (joint units, through the calibration) outside the
 *                       joint's [q_min, q_max]: a wrong zero, direction or gear, or a joint
 *                       really out of its range
 *
 * and, for the buses, frames that are not replies of the table's drives (counted) and, before
 * the round, traffic to or from the drives (probe_busy_frame): another controller is driving
 * them, and the probe must not send.
 *
 * Pure: no I/O, the caller sends the frames and hands in what it received. O(joints) per frame.
 * Design: firmware/DESIGN.md section 4.7.
 */
#ifndef STRIDE_PROBE_H
#define STRIDE_PROBE_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"
#include "stride_config.h"

#define PROBE_SILENT 0x01u
#define PROBE_DUPLICATE 0x02u
#define PROBE_WRONG_ID 0x04u
#define PROBE_WRONG_BUS 0x08u
#define PROBE_OUT_OF_LIMITS 0x10u

typedef struct {
    uint32_t replies;     /* well-formed replies from it on its own reply id and bus */
    uint32_t wrong_id;    /* replies naming it on another arbitration id */
    uint16_t wrong_id_seen; /* the last such id */
    uint32_t wrong_bus;   /* its replies on another bus */
    uint8_t wrong_bus_seen;
    double q_rad, qd_rad_s, tau_Nm; /* the first reply, joint units */
    unsigned flags;       /* PROBE_* after probe_finish */
} probe_joint_t;

typedef struct {
    const robot_t *robot;
    probe_joint_t joint[STRIDE_NUM_JOINTS];
    uint32_t frames;      /* frames handed to probe_rx */
    uint32_t foreign;     /* frames that are no reply of a table drive (IMU, SYNC, others) */
    uint32_t err_frames;  /* error frames */
} probe_t;

/* Start a round for the robot's drives. -EINVAL for NULL or a drive profile servo_profile_check
 * refuses. */
int probe_init(probe_t *p, const robot_t *robot);

/* The round's queries: "exit motor mode" to every drive, in joint order, f[j] to bus[j].
 * Returns STRIDE_NUM_JOINTS, or -EINVAL. */
int probe_queries(const probe_t *p, hal_can_frame_t f[STRIDE_NUM_JOINTS], uint8_t bus[STRIDE_NUM_JOINTS]);

/* A frame received on bus `bus` during the round. Returns the joint it was counted for (>= 0),
 * or -ENOENT for a frame that names no drive (counted in foreign or err_frames). -EINVAL for a
 * NULL pointer. */
int probe_rx(probe_t *p, unsigned bus, const hal_can_frame_t *f);

/* End the round: every joint's flags. Returns the number of joints with a flag. */
unsigned probe_finish(probe_t *p);

/* 1 when f (received before any query was sent) is a frame to or from one of the robot's drives
 * (on a command or reply id of the table): somebody else is talking to them. 0 otherwise. */
int probe_busy_frame(const robot_t *robot, const hal_can_frame_t *f);

/* The flag's name ("silent", "duplicate id", "wrong reply id", "wrong bus", "out of limits");
 * "?" for anything else. */
const char *probe_flag_name(unsigned flag);

#endif /* STRIDE_PROBE_H */
