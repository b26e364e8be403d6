/* stride — what the kinematics files (kin_*.c) share among themselves: the small rotation
 * algebra, input checks and the steps of forward and inverse kinematics that COM tracking,
 * the COM and the gravity model reuse. Not a contract for callers (they include kin.h); inputs
 * here are not checked, the public functions check them. RT-safe, fixed cost, no allocation.
 */
#ifndef STRIDE_KIN_IMPL_H
#define STRIDE_KIN_IMPL_H

#include <math.h>
#include "kin.h"

/* ---- small linear algebra ---------------------------------------------------------------- */

static inline void rot_identity(kin_rot_t *R)
{
    for (unsigned i = 0; i < 3u; i++) {
        for (unsigned j = 0; j < 3u; j++) {
            R->m[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
}

/* D = S Rz(a), S Rx(a), S Ry(a) given c = cos a, s = sin a (column operations; D may be S).
 * Row by row, written out (as kin_rot_apply): each row read before it is written. */
static inline void kin_rot_mul_z(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    {
        const double x = S->m[0][0], y = S->m[0][1], z = S->m[0][2];
        D->m[0][0] = c * x + s * y;
        D->m[0][1] = -s * x + c * y;
        D->m[0][2] = z;
    }
    {
        const double x = S->m[1][0], y = S->m[1][1], z = S->m[1][2];
        D->m[1][0] = c * x + s * y;
        D->m[1][1] = -s * x + c * y;
        D->m[1][2] = z;
    }
    {
        const double x = S->m[2][0], y = S->m[2][1], z = S->m[2][2];
        D->m[2][0] = c * x + s * y;
        D->m[2][1] = -s * x + c * y;
        D->m[2][2] = z;
    }
}

static inline void kin_rot_mul_x(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    {
        const double x = S->m[0][0], y = S->m[0][1], z = S->m[0][2];
        D->m[0][0] = x;
        D->m[0][1] = c * y + s * z;
        D->m[0][2] = -s * y + c * z;
    }
    {
        const double x = S->m[1][0], y = S->m[1][1], z = S->m[1][2];
        D->m[1][0] = x;
        D->m[1][1] = c * y + s * z;
        D->m[1][2] = -s * y + c * z;
    }
    {
        const double x = S->m[2][0], y = S->m[2][1], z = S->m[2][2];
        D->m[2][0] = x;
        D->m[2][1] = c * y + s * z;
        D->m[2][2] = -s * y + c * z;
    }
}

static inline void kin_rot_mul_y(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    {
        const double x = S->m[0][0], y = S->m[0][1], z = S->m[0][2];
        D->m[0][0] = c * x - s * z;
        D->m[0][1] = y;
        D->m[0][2] = s * x + c * z;
    }
    {
        const double x = S->m[1][0], y = S->m[1][1], z = S->m[1][2];
        D->m[1][0] = c * x - s * z;
        D->m[1][1] = y;
        D->m[1][2] = s * x + c * z;
    }
    {
        const double x = S->m[2][0], y = S->m[2][1], z = S->m[2][2];
        D->m[2][0] = c * x - s * z;
        D->m[2][1] = y;
        D->m[2][2] = s * x + c * z;
    }
}

/* out = R^T v */
static inline void mat_t_vec(const kin_rot_t *R, const double v[3], double out[3])
{
    out[0] = R->m[0][0] * v[0] + R->m[1][0] * v[1] + R->m[2][0] * v[2];
    out[1] = R->m[0][1] * v[0] + R->m[1][1] * v[1] + R->m[2][1] * v[2];
    out[2] = R->m[0][2] * v[0] + R->m[1][2] * v[1] + R->m[2][2] * v[2];
}

static inline int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* A finite proper rotation: R^T R = I to 1e-6 and det R > 0 (kin_vec.c). */
int kin_rot_valid(const kin_rot_t *R);

/* A finite position and a proper rotation (kin_vec.c). */
int kin_pose_valid(const kin_pose_t *p);

static inline double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* y of a leg-table vector, mirrored for the right leg. */
static inline double side_y(robot_leg_t leg, double y)
{
    return leg == ROBOT_RIGHT ? -y : y;
}

/* cos a and sin a; for a zero angle (the walk's roll and pitch) without the library call:
 * cos(+-0) = 1 and sin(+-0) = +-0 exactly, so the result is the same bit for bit. */
static inline void cos_sin(double a, double *c, double *s)
{
    if (fabs(a) > 0.0 || !isfinite(a)) {
        *c = cos(a);
        *s = sin(a);
    } else {
        *c = 1.0;
        *s = a;
    }
}

/* A leg index in range. */
static inline int kin_leg_ok(robot_leg_t leg)
{
    return leg == ROBOT_LEFT || leg == ROBOT_RIGHT;
}

/* ---- forward kinematics steps (kin_fk.c) ------------------------------------------------- */

/* One leg's frames from the cosines c[k] and sines s[k] of its six joint angles. */
void kin_fk_cs(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const double c[STRIDE_JOINTS_PER_LEG], const double s[STRIDE_JOINTS_PER_LEG],
               kin_leg_frames_t *out);

/* One leg's frames from its six joint angles (kin_fk_cs after cos, sin). */
void kin_fk_q(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
              const double q[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out);

/* ---- inverse kinematics steps (kin_ik.c) ------------------------------------------------- */

/* What one leg's IK needs besides the pelvis position: the pelvis rotation, the hip point's
 * offset from the pelvis origin and the ankle in the world, the foot's rotation and the reach
 * bounds. None of it moves when COM tracking moves the pelvis, so it is computed once a call. */
typedef struct {
    const kin_rot_t *Rp;  /* pelvis rotation */
    const kin_rot_t *Rf;  /* foot rotation (the sole's) */
    double hip_off[3];    /* hip point - pelvis origin, world */
    double ankle[3];      /* the ankle the sole target implies, world */
    double c_min, c_max;  /* kin_ik_reach */
} kin_ik_goal_t;

/* The hip-ankle distances the leg can take (m), [*c_min, *c_max]. */
void kin_ik_reach(const robot_t *rb, robot_leg_t leg, double *c_min, double *c_max);

/* The goal of leg `leg` for the pelvis rotation Rp and the sole target (Rp and sole must
 * outlive g: it points at their rotations). */
void kin_ik_goal(const robot_t *rb, robot_leg_t leg, const kin_rot_t *Rp,
                 const kin_pose_t *sole, double c_min, double c_max, kin_ik_goal_t *g);

/* The leg's IK for the pelvis origin at p: cosines c, sines s of the six angles and the link
 * frames built from the foot up (hip_angles 0: the hip's left out; see kin_ik.c). No joint
 * limits. Returns KIN_FLAG_REACH or 0. */
unsigned kin_ik_solve(const robot_t *rb, const kin_ik_goal_t *g, const double p[3], int hip_angles,
                      kin_leg_frames_t *fr, double c[STRIDE_JOINTS_PER_LEG],
                      double s[STRIDE_JOINTS_PER_LEG]);

/* The angles q of a kin_ik_solve solution, clamped to the joint limits (c, s follow the
 * clamp). Returns KIN_FLAG_LIMIT or 0. */
unsigned kin_ik_angles(const robot_t *rb, robot_leg_t leg, double c[STRIDE_JOINTS_PER_LEG],
                       double s[STRIDE_JOINTS_PER_LEG], double q[STRIDE_JOINTS_PER_LEG]);

/* The sole frame of a solution whose angles were not clamped: the foot's rotation at the
 * ankle plus the sole offset. */
static inline void kin_ik_sole(const robot_t *rb, robot_leg_t leg, kin_leg_frames_t *fr)
{
    double so[3] = { rb->sole_offset_m[0], side_y(leg, rb->sole_offset_m[1]), -rb->ankle_to_sole_m };
    double d[3];
    fr->sole.R = fr->link[5].R;
    kin_rot_apply(&fr->link[5].R, so, d);
    for (unsigned i = 0; i < 3u; i++) {
        fr->sole.p_m[i] = fr->link[5].p_m[i] + d[i];
    }
}

/* Count a solution's KIN_FLAG_REACH and KIN_FLAG_LIMIT in stats (may be NULL). */
void kin_count_flags(kin_stats_t *stats, unsigned flags);

#endif /* STRIDE_KIN_IMPL_H */
