/* stride — closed-form inverse kinematics of one leg, and the flags and counters of every
 * kinematic solution (IK, COM tracking, joint rates). */
#ifndef STRIDE_KIN_IK_H
#define STRIDE_KIN_IK_H

#include <stdint.h>
#include "robot.h"
#include "stride_config.h"
#include "kin_vec.h"

/* Flags of one IK / tracking solution (bit set = happened). */
#define KIN_FLAG_REACH 0x1u   /* hip-ankle distance clamped: beyond max_hip_ankle_m or shorter
                                 than the knee limit allows; the ankle was moved along the
                                 hip-ankle line to the nearest reachable point */
#define KIN_FLAG_LIMIT 0x2u   /* at least one joint clamped to [q_min_rad, q_max_rad] */
#define KIN_FLAG_RATE 0x4u    /* kin_rates_fd: at least one rate clamped to qd_max_rad_s */

/* Counters, owned by the caller; each call that clamps or rejects adds one. */
typedef struct {
    uint32_t reach_clamps;  /* solutions with KIN_FLAG_REACH (per leg for kin_leg_ik) */
    uint32_t limit_clamps;  /* solutions with KIN_FLAG_LIMIT (per leg for kin_leg_ik) */
    uint32_t rate_clamps;   /* kin_rates_fd calls with KIN_FLAG_RATE */
    uint32_t rejects;       /* calls refused with -EINVAL (non-finite or malformed input) */
} kin_stats_t;

/* Closed-form inverse kinematics of leg `leg`: the six joint angles that put the sole centre
 * at sole->p_m with rotation sole->R, the pelvis being at `pelvis`. Both rotations must be
 * proper rotations (orthonormal to 1e-6, determinant +1).
 * Unreachable targets give the nearest reachable pose and a flag: the hip-ankle distance is
 * clamped to [knee-limit minimum, max_hip_ankle_m] (KIN_FLAG_REACH), then each joint to its
 * limits (KIN_FLAG_LIMIT); stats (may be NULL) counts them. The solution takes the knee bent
 * forward (knee >= 0) and |hip roll| < pi/2.
 * Returns 0 (flags in *flags, may be NULL), or -EINVAL for NULL, bad leg, a non-finite input or
 * a malformed rotation (q_rad and *flags untouched, stats->rejects counted). RT-safe. */
int kin_leg_ik(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const kin_pose_t *sole, double q_rad[STRIDE_JOINTS_PER_LEG], unsigned *flags,
               kin_stats_t *stats);

#endif /* STRIDE_KIN_IK_H */
