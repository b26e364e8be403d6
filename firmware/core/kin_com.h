/* stride — the whole-body centre of mass, from joint angles or from frames already built. */
#ifndef STRIDE_KIN_COM_H
#define STRIDE_KIN_COM_H

#include "robot.h"
#include "stride_config.h"
#include "kin_fk.h"


/* Whole-body centre of mass (world) of the robot with the pelvis at `pelvis` and joint angles
 * q_rad (global order), from forward kinematics and the table's link masses.
 * Returns 0, or -EINVAL for NULL / non-finite input (com untouched). RT-safe. */
int kin_body_com(const robot_t *rb, const kin_pose_t *pelvis,
                 const double q_rad[STRIDE_NUM_JOINTS], double com_m[3]);

/* Whole-body centre of mass (world) from both legs' frames already built for `pelvis` (by
 * kin_legs_fk or kin_tracker_fk with the same pelvis): kin_body_com without its FK. The frames
 * are trusted (they come from this module). Returns 0, or -EINVAL for NULL or a non-finite
 * pelvis (com untouched). RT-safe, fixed cost. */
int kin_body_com_frames(const robot_t *rb, const kin_pose_t *pelvis,
                        const kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com_m[3]);

#endif /* STRIDE_KIN_COM_H */
