/* stride — the MIT-mode drive protocol: pure encode / decode of the frames, no I/O.
 *
 * The impedance protocol of the open-source Mini Cheetah motor controller (T-Motor / CubeMars AK,
 * MyActuator drives). Every field is an unsigned integer that maps linearly onto the drive's
 * [min, max] (robot_drive_t in the robot table): raw 0 is min, raw 2^bits - 1 is max. Fields are
 * packed big-endian, most significant bit first:
 *
 *   command (8 bytes, to drive.cmd_id):
 *     byte 0..1  position p      16 bit   p[15:8]  p[7:0]
 *     byte 2..3  velocity v      12 bit   v[11:4]  v[3:0]<<4 | kp[11:8]
 *     byte 4     kp              12 bit   kp[7:0]
 *     byte 5..6  kd              12 bit   kd[11:4] kd[3:0]<<4 | t[11:8]
 *     byte 7     torque t        12 bit   t[7:0]
 *   reply (6 bytes, from drive.reply_id):
 *     byte 0     drive id (drive.motor_id)
 *     byte 1..2  position        16 bit
 *     byte 3..4  velocity        12 bit   v[11:4]  v[3:0]<<4 | t[11:8]
 *     byte 5     torque          12 bit   t[7:0]
 *   special frames (8 bytes, to drive.cmd_id): FF FF FF FF FF FF FF then
 *     FC enter motor mode, FD exit motor mode, FE set the current position as zero.
 *   A drive answers every command and every special frame with a reply.
 *
 * A command whose fields are all at their maxima except the last byte would read as a special
 * frame; the drive side gives special frames precedence, as the drives do, and servo_encode_cmd
 * never produces one (see there).
 *
 * Two sides, two units. The controller's side (servo_encode_cmd*, servo_decode_reply*) speaks
 * joint units: what it encodes is converted to the drive's shaft, what it decodes is converted
 * back, with the drive's calibration in the table (robot_drive_t: direction, gear_ratio,
 * zero_offset_rad):
 *   p_drive = direction gear (q_joint - zero_offset)   v_drive = direction gear qd_joint
 *   kp_drive = kp_joint / gear^2   kd_drive = kd_joint / gear^2   t_drive = direction tau_joint / gear
 * so the controller and its telemetry never see a raw drive angle. The drive's side
 * (servo_drive_decode, servo_encode_reply, the simulator's and the stand-in drives') speaks shaft
 * units, the units of the profile's ranges. Clamping happens on the wire, in shaft units: a
 * joint value whose shaft value lies outside the drive's range is saturated there and reported
 * (SERVO_CLAMP_*), as for the identity calibration; servo_joint_check says at start-up whether a
 * joint's limits fit its drive's ranges, so that inside its limits nothing is clamped. With the
 * identity calibration (1, 1, 0) every conversion is exact: the frames are those of a codec
 * without it, bit for bit.
 *
 * Encoding rounds to the nearest raw value, so decode(encode(x)) is within half a quantisation
 * step (servo_step()) of x for x inside the range. Values outside the range saturate to its ends
 * and the encoder says which field it clamped.
 *
 * Double precision, like the rest of the core. Everything here is RT-safe: O(1) or O(joints),
 * no syscalls, no allocation, nothing global.
 */
#ifndef STRIDE_SERVO_H
#define STRIDE_SERVO_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"
#include "stride_config.h"

#define SERVO_CMD_LEN 8u
#define SERVO_REPLY_LEN 6u

/* Field widths, bits. */
#define SERVO_P_BITS 16u
#define SERVO_V_BITS 12u
#define SERVO_KP_BITS 12u
#define SERVO_KD_BITS 12u
#define SERVO_T_BITS 12u

/* Clamp flags: which fields servo_encode_cmd / servo_encode_reply saturated. */
#define SERVO_CLAMP_P 0x01u
#define SERVO_CLAMP_V 0x02u
#define SERVO_CLAMP_KP 0x04u
#define SERVO_CLAMP_KD 0x08u
#define SERVO_CLAMP_T 0x10u

/* What the controller asks of a drive. tau = kp (p - q) + kd (v - qd) + t, evaluated by the drive. */
typedef struct {
    double p_rad;
    double v_rad_s;
    double kp_Nm_per_rad;
    double kd_Nms_per_rad;
    double t_Nm;
} servo_cmd_t;

/* What a drive reports. */
typedef struct {
    uint8_t motor_id;
    double p_rad;
    double v_rad_s;
    double t_Nm;
} servo_reply_t;

/* A frame as the drive sees it: a command or one of the special frames. */
typedef enum {
    SERVO_MSG_CMD = 0,
    SERVO_MSG_ENTER = 1, /* FF .. FC */
    SERVO_MSG_EXIT = 2,  /* FF .. FD */
    SERVO_MSG_ZERO = 3   /* FF .. FE */
} servo_msg_kind_t;

typedef struct {
    servo_msg_kind_t kind;
    servo_cmd_t cmd; /* valid for SERVO_MSG_CMD */
} servo_drive_msg_t;

/* Fields of a drive profile, for servo_step(). */
typedef enum {
    SERVO_FIELD_P = 0,
    SERVO_FIELD_V = 1,
    SERVO_FIELD_KP = 2,
    SERVO_FIELD_KD = 3,
    SERVO_FIELD_T = 4
} servo_field_t;

/* Why replies were rejected, one counter per reason. The caller owns it (zero it once); the
 * decoder only increments. */
typedef struct {
    uint32_t ok;          /* accepted replies */
    uint32_t err_frame;   /* error frames (HAL_CAN_FLAG_ERR)             -> -EIO */
    uint32_t not_data;    /* remote requests or 29-bit ids               -> -EPROTO */
    uint32_t unknown_id;  /* no drive replies on this id                 -> -ENOENT */
    uint32_t bad_len;     /* length other than SERVO_REPLY_LEN           -> -EINVAL */
    uint32_t id_mismatch; /* byte 0 names no drive that replies on the id -> -EBADMSG */
    uint32_t wrong_bus;   /* the drive lives on another bus              -> -EXDEV */
} servo_rx_stats_t;

/* Quantisation step of one field of the profile: (max - min) / (2^bits - 1), in the field's unit.
 * Returns 0.0 for an unknown field or a profile whose range is not finite and increasing. */
double servo_step(const robot_drive_t *d, servo_field_t field);

/* Calibration bounds (servo_profile_check): gear ratio and zero offset. */
#define SERVO_GEAR_MIN 0.01
#define SERVO_GEAR_MAX 1000.0
#define SERVO_OFFSET_MAX_RAD 100.0

/* 0 if the profile is usable: every range finite with min < max, ids within 11 bits, bus
 * below STRIDE_MAX_BUSES, direction +1 or -1, gear_ratio in [SERVO_GEAR_MIN, SERVO_GEAR_MAX],
 * |zero_offset_rad| <= SERVO_OFFSET_MAX_RAD. -EINVAL otherwise. */
int servo_profile_check(const robot_drive_t *d);

/* 0 if the joint's limits fit its drive's ranges through the calibration: [q_min, q_max] inside
 * the position range, +-qd_max inside the velocity range, +-tau_max inside the torque range (all
 * in joint units, within 1e-9 relative). -EINVAL for a bad profile or non-finite limits,
 * -ERANGE for a limit the drive cannot carry (the joint would be clamped inside its limits). */
int servo_joint_check(const robot_joint_t *j);

/* Calibration, joint units <-> the drive's shaft units (formulas above). RT-safe, O(1).
 * servo_cmd_to_drive: a command as the controller means it -> as it goes on the wire;
 * servo_reply_to_joint: a reply as it comes off the wire -> as the controller reads it;
 * servo_cmd_to_joint and servo_reply_to_drive: the inverses, for a drive model.
 * out may be in; motor_id is copied. Return 0, or -EINVAL for a NULL pointer, a bad
 * profile or a non-finite value (*out untouched). */
int servo_cmd_to_drive(const robot_drive_t *d, const servo_cmd_t *joint, servo_cmd_t *out);
int servo_cmd_to_joint(const robot_drive_t *d, const servo_cmd_t *drive, servo_cmd_t *out);
int servo_reply_to_joint(const robot_drive_t *d, const servo_reply_t *drive, servo_reply_t *out);
int servo_reply_to_drive(const robot_drive_t *d, const servo_reply_t *joint, servo_reply_t *out);

/* Encode a command (joint units) to the drive. It is converted to shaft units (above), then each
 * field is clamped to the drive's range first; *clamped
 * (may be NULL) gets the SERVO_CLAMP_* bits of the fields that were. Should the result read as a
 * special frame (every field at its maximum and the torque raw 0xFFC..0xFFF), the torque is
 * lowered to raw 0xFFB (at most 4 steps) so the drive cannot mistake it; that is reported as
 * SERVO_CLAMP_T.
 * Returns 0, or -EINVAL for a non-finite field or a bad profile (*f and *clamped untouched). */
int servo_encode_cmd(const robot_drive_t *d, const servo_cmd_t *c, hal_can_frame_t *f,
                     unsigned *clamped);

/* servo_encode_cmd for a caller that has checked the profile itself: the profile checked by the
 * caller with servo_profile_check (returning 0), and not changed since. Everything else as
 * servo_encode_cmd (clamping, the special-frame rule, -EINVAL for a NULL pointer or a non-finite
 * field with *f and *clamped untouched), the same frame bit for bit; the profile's ranges are
 * not looked at again, so a profile that fails the check must never reach it (its ranges would
 * go into the float-to-integer conversion unchecked). For the loop: ctrl.c checks every drive
 * at ctrl_init and keeps the table it was given. */
int servo_encode_cmd_checked(const robot_drive_t *d, const servo_cmd_t *c, hal_can_frame_t *f,
                             unsigned *clamped);

/* Encode a special frame (kind ENTER, EXIT or ZERO) to the drive. Returns 0, or -EINVAL for
 * SERVO_MSG_CMD or a bad profile. */
int servo_encode_special(const robot_drive_t *d, servo_msg_kind_t kind, hal_can_frame_t *f);

/* Controller side: decode one frame that arrived on bus `bus` as a drive reply, into joint units
 * (above). The drive is
 * found among robot->joint[] by the reply id and byte 0 (several drives may share a reply id,
 * as with the original firmware's id 0; byte 0 tells them apart). Checks, in order: data frame
 * with an 11-bit id (-EIO error frame, -EPROTO RTR / 29-bit), a drive replies on this id
 * (-ENOENT), length 6 (-EINVAL), byte 0 is the id of a drive replying on it (-EBADMSG), the
 * drive's bus is `bus` (-EXDEV). Every outcome is counted in *st (may be NULL).
 * Returns the global joint index (>= 0) with *out filled, or the negative errno (*out untouched). */
int servo_decode_reply(const robot_t *robot, unsigned bus, const hal_can_frame_t *f,
                       servo_reply_t *out, servo_rx_stats_t *st);

/* servo_decode_reply for a caller whose table has every drive's profile checked by the caller
 * with servo_profile_check (returning 0), and not changed since: the same checks of the frame
 * in the same order, the same counts, the same result and *out, without re-checking the found
 * drive's profile (servo_decode_reply's -EINVAL for a broken table is not looked for). For the
 * loop: ctrl.c checks every drive at ctrl_init and keeps the table it was given. */
int servo_decode_reply_checked(const robot_t *robot, unsigned bus, const hal_can_frame_t *f,
                               servo_reply_t *out, servo_rx_stats_t *st);

/* Decode a reply against one known profile into joint units (no lookup, no bus check): -EIO/-EPROTO as above,
 * -ENOENT when f->id is not d->reply_id, -EINVAL for the length, -EBADMSG for byte 0.
 * Returns 0 with *out filled. */
int servo_decode_reply_for(const robot_drive_t *d, const hal_can_frame_t *f, servo_reply_t *out);

/* Drive side (the simulator): decode a frame addressed to the drive, in shaft units. Returns 0 with *out filled;
 * -EIO/-EPROTO as above, -ENOENT when f->id is not d->cmd_id, -EINVAL for a length other than
 * 8 or a bad profile. */
int servo_drive_decode(const robot_drive_t *d, const hal_can_frame_t *f, servo_drive_msg_t *out);

/* Drive side: encode the drive's reply, given in shaft units. Values saturate to the range (*clamped as above, may be
 * NULL); byte 0 is d->motor_id (r->motor_id is ignored). Returns 0, or -EINVAL for a non-finite
 * value or a bad profile (*f untouched). */
int servo_encode_reply(const robot_drive_t *d, const servo_reply_t *r, hal_can_frame_t *f,
                       unsigned *clamped);

#endif /* STRIDE_SERVO_H */
