/* stride — inverse dynamics of the reference motion, for the joint PD's feed-forward.
 *
 * The robot as 13 point masses (the body and the six links of each leg, at their COMs: robot
 * table). Given the reference posture, every link COM's acceleration (from the caller: finite
 * differences of successive references) and how the ground carries the robot (support state and
 * ZMP, as in kin_gravity_torques), each joint's torque is the one that gives the links below it
 * in its leg their accelerations against gravity while the ground pushes on the foot:
 *
 *   tau_k = a_k . [ sum_{i below k} (p_i - o_k) x m_i (acc_i + g e_z) - (p_F - o_k) x F_foot ]
 *
 * with o_k, a_k the joint's origin and axis in the world, F = sum over all links of
 * m_i (acc_i + g e_z) (the whole robot's ground force), applied at the ZMP on the supporting
 * sole (single support) or split between the soles in the ratio the ZMP divides the segment
 * between them (double support). The sign is the PD's: the torque the joint applies to the
 * links below it about its positive axis. With all accelerations zero this is the gravity model
 * of kin.h. Link rotational inertia is left out.
 *
 * RT-safe, fixed cost (one FK per leg, none when the caller has the frames). Double precision.
 */
#ifndef STRIDE_INVDYN_H
#define STRIDE_INVDYN_H

#include "kin.h"
#include "robot.h"
#include "stride_config.h"

#define INVDYN_LINKS (1u + STRIDE_NUM_JOINTS) /* body, left leg 0..5, right leg 0..5 */

/* One 3-vector per link: [0] body, [1 + 6 l + k] link k of leg l. */
typedef struct {
    double v[INVDYN_LINKS][3];
} invdyn_links_t;

/* A posture's leg frames and link COMs, computed once and shared by the link-COM history of
 * the caller (for the accelerations) and the torques. Written by invdyn_posture(). */
typedef struct {
    kin_pose_t pelvis;
    kin_leg_frames_t leg[STRIDE_NUM_LEGS]; /* [0] left, [1] right: kin.h's frames */
    invdyn_links_t com_m;                  /* link COMs (world) */
} invdyn_posture_t;

/* The posture (pelvis, q_rad): its leg frames (kin_legs_fk: one FK per leg) and link COMs.
 * Returns 0, or -EINVAL for NULL / non-finite input or a malformed pelvis rotation (out
 * untouched). RT-safe, fixed cost. */
int invdyn_posture(const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], invdyn_posture_t *out);

/* The same from leg frames the caller already has (fr as kin_legs_fk writes them for this
 * pelvis; not re-checked against it): the link COMs only, no FK. Returns 0, or -EINVAL for NULL
 * or a non-finite frame entry (out untouched). RT-safe. */
int invdyn_posture_from_frames(const robot_t *rb, const kin_pose_t *pelvis,
                               const kin_leg_frames_t fr[STRIDE_NUM_LEGS], invdyn_posture_t *out);

/* invdyn_posture_from_frames's com_m alone, the same bit for bit, written straight to *pos_m
 * (no posture to fill: for a caller that needs the link COMs only). Returns 0, or -EINVAL for
 * NULL or a non-finite frame entry (pos_m untouched). RT-safe. */
int invdyn_link_coms_from_frames(const robot_t *rb, const kin_pose_t *pelvis,
                                 const kin_leg_frames_t fr[STRIDE_NUM_LEGS], invdyn_links_t *pos_m);

/* Link COMs (world) of the posture (pelvis, q_rad): invdyn_posture's com_m.
 * Returns 0, or -EINVAL for NULL / non-finite input. */
int invdyn_link_coms(const robot_t *rb, const kin_pose_t *pelvis,
                     const double q_rad[STRIDE_NUM_JOINTS], invdyn_links_t *pos_m);

/* Joint torques of the posture ps with link COM accelerations acc (world, m/s^2; NULL: all
 * zero), support 0 double / 1 left / 2 right (gait.h), zmp the ground point (x, y). No FK: the
 * frames and COMs are ps's. Returns 0, or -EINVAL for NULL, support > 2 or non-finite input
 * (tau untouched). RT-safe, fixed cost. */
int invdyn_torques_posture(const robot_t *rb, const invdyn_posture_t *ps,
                           const invdyn_links_t *acc_mps2, unsigned support, const double zmp_m[2],
                           double tau_Nm[STRIDE_NUM_JOINTS]);

/* invdyn_posture then invdyn_torques_posture, for callers without a posture at hand.
 * Returns 0, or -EINVAL for NULL, support > 2 or non-finite input (tau untouched). */
int invdyn_torques(const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], const invdyn_links_t *acc_mps2,
                   unsigned support, const double zmp_m[2], double tau_Nm[STRIDE_NUM_JOINTS]);

#endif /* STRIDE_INVDYN_H */
