/* stride — the gravity model of the PD feed-forward: joint torques that hold a posture. */
#ifndef STRIDE_KIN_GRAV_H
#define STRIDE_KIN_GRAV_H

#include "robot.h"
#include "stride_config.h"
#include "kin_vec.h"
#include "kin_fk.h"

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

/* Where the ground pushes on each foot, and its share of the total ground force: in single
 * support (support 1 left, 2 right) all of it (share 1) at the ZMP (x, y) at that sole's
 * height, none on the other foot (its sole centre); in double support (0) at both sole
 * centres, shared in the ratio the ZMP divides the segment between them (projected onto it,
 * clamped to its ends; half each when the soles coincide). The points come from the frames'
 * soles. Shared by the gravity model and the inverse dynamics (invdyn.h). Inputs are not
 * checked (support <= 2). RT-safe, O(1). */
static inline void kin_ground_split(const kin_leg_frames_t fr[STRIDE_NUM_LEGS], unsigned support,
                                    const double zmp_m[2], double share[STRIDE_NUM_LEGS],
                                    double point_m[STRIDE_NUM_LEGS][3])
{
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        for (unsigned i = 0; i < 3u; i++) {
            point_m[l][i] = fr[l].sole.p_m[i];
        }
    }
    if (support == 0u) {
        double dx = point_m[1][0] - point_m[0][0], dy = point_m[1][1] - point_m[0][1];
        double len2 = dx * dx + dy * dy, s = 0.5;
        if (len2 > 1e-12) {
            s = ((zmp_m[0] - point_m[0][0]) * dx + (zmp_m[1] - point_m[0][1]) * dy) / len2;
            if (s < 0.0) s = 0.0;
            if (s > 1.0) s = 1.0;
        }
        share[0] = 1.0 - s;
        share[1] = s;
    } else {
        unsigned sl = support - 1u; /* 1 left -> 0, 2 right -> 1 */
        share[sl] = 1.0;
        share[1u - sl] = 0.0;
        point_m[sl][0] = zmp_m[0];
        point_m[sl][1] = zmp_m[1];
    }
}

#endif /* STRIDE_KIN_GRAV_H */
