/* stride — kinematics of the 12-DOF biped: forward and inverse kinematics of each leg, the
 * whole-body centre of mass, COM tracking (pattern COM -> pelvis pose -> 12 joint angles) and
 * the joint-velocity reference.
 *
 * The model is robot.h's: per leg hip yaw (z), hip roll (x), hip pitch (y) meeting at the hip
 * point, knee (y) thigh_m below, ankle pitch (y) and roll (x) meeting shank_m below the knee,
 * sole ankle_to_sole_m below the ankle (plus sole_offset_m in x, y). Link k of a leg is moved by
 * joint k; its frame sits at joint k's origin and is rotated by joints 0..k.
 *
 * The parts, each with its contract: kin_vec.h (rotations, poses, the shared vector algebra),
 * kin_fk.h (forward kinematics of the legs), kin_ik.h (closed-form leg IK, the solution flags
 * and counters), kin_com.h (whole-body centre of mass), kin_track.h (COM tracking, the joint
 * rate reference), kin_grav.h (gravity torques of a posture). This header includes them all.
 *
 * Frames are world frames (x forward, y left, z up; floor z = 0). A rotation matrix R maps a
 * vector from the body frame to the world (its columns are the body axes); rpy angles mean
 * R = Rz(yaw) Ry(pitch) Rx(roll).
 *
 * Numbers: double (the 1e-9 FK/IK acceptance needs it). Cost is fixed (COM tracking: fixed per
 * kind of call, cold, warm or warm and near, see there): no loop depends on the data, every
 * function is RT-safe (no allocation, no I/O, no globals) and never writes a NaN. Errors are
 * negative errno values; on an error nothing the caller owns is written, so a caller's output
 * keeps the last good solution.
 */
#ifndef STRIDE_KIN_H
#define STRIDE_KIN_H

#include "kin_vec.h"
#include "kin_fk.h"
#include "kin_ik.h"
#include "kin_com.h"
#include "kin_track.h"
#include "kin_grav.h"

#endif /* STRIDE_KIN_H */
