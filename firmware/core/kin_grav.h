/* stride — the gravity model of the PD feed-forward: joint torques that hold a posture. */
#ifndef STRIDE_KIN_GRAV_H
#define STRIDE_KIN_GRAV_H

#include "robot.h"
#include "stride_config.h"
#include "kin_vec.h"

/* ---- gravity model (PD feed-forward) -----------------------------------------------------
 * The joint torques that hold the posture (pelvis, q_rad) against gravity while the ground
 * carries the robot: each joint holds the weight of the links below it in its leg, plus the
 * ground force on its foot. The ground force is F = M (g e_z + com_acc) (M the whole mass;
 * com_acc may be NULL for the static F = M g e_z), applied at the sole height:
 *   single support (support = 1 left, 2 right, gait.h's numbering): all of it on that foot, at
 *     the ZMP (x, y) and that sole's height;
 *   double support (support = 0): split between the two sole centres in the ratio the ZMP
 *     divides the segment between them (projected onto it, clamped to its ends).
 * The soles are where FK puts them for q_rad.
 * Link inertia (other than through com_acc) is neglected. tau is the torque each joint applies
 * to the links below it about its positive axis, the sign the PD uses.
 * Returns 0, or -EINVAL for NULL, support > 2 or a non-finite input (tau untouched). RT-safe,
 * fixed cost (one FK per leg). */
int kin_gravity_torques(const robot_t *rb, const kin_pose_t *pelvis,
                        const double q_rad[STRIDE_NUM_JOINTS], unsigned support,
                        const double zmp_m[2], const double com_acc_mps2[3],
                        double tau_Nm[STRIDE_NUM_JOINTS]);

#endif /* STRIDE_KIN_GRAV_H */
