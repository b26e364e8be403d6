/* stride — forward kinematics of the legs: every link frame and the sole from the pelvis pose
 * and the joint angles (model and conventions: kin.h). */
#ifndef STRIDE_KIN_FK_H
#define STRIDE_KIN_FK_H

#include "robot.h"
#include "stride_config.h"
#include "kin_vec.h"

/* Every frame of one leg. link[k] is link k's frame (robot.h): link[0..2] at the hip point,
 * link[3] at the knee, link[4], link[5] at the ankle. sole is the sole centre with the foot's
 * rotation (= link[5].R). */
typedef struct {
    kin_pose_t link[STRIDE_JOINTS_PER_LEG];
    kin_pose_t sole;
} kin_leg_frames_t;

/* Forward kinematics of leg `leg` from the pelvis pose and the leg's six joint angles (joint
 * order of robot.h). Returns 0, or -EINVAL for a NULL pointer, a leg index out of range or a
 * non-finite input (out untouched). RT-safe, fixed cost. */
int kin_leg_fk(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const double q_rad[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out);

/* Forward kinematics of both legs (fr[0] left, fr[1] right) from the pelvis pose and the twelve
 * joint angles (global order): kin_leg_fk for each leg with the input checked once. Returns 0 or
 * -EINVAL (as kin_leg_fk; fr untouched). RT-safe, fixed cost. */
int kin_legs_fk(const robot_t *rb, const kin_pose_t *pelvis, const double q_rad[STRIDE_NUM_JOINTS],
                kin_leg_frames_t fr[STRIDE_NUM_LEGS]);

#endif /* STRIDE_KIN_FK_H */
