/* stride — forward kinematics of the legs (contract in kin_fk.h). */
#include "kin_impl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

/* FK from the cosines c[k] and sines s[k] of the six joint angles. */
void kin_fk_cs(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const double c[STRIDE_JOINTS_PER_LEG], const double s[STRIDE_JOINTS_PER_LEG],
               kin_leg_frames_t *out)
{
    const kin_rot_t *R;
    double hip[3], d[3];
    const double *off = rb->hip_offset_m[leg];
    double off_v[3] = { off[0], off[1], off[2] };

    kin_rot_apply(&pelvis->R, off_v, d);
    for (unsigned i = 0; i < 3u; i++) {
        hip[i] = pelvis->p_m[i] + d[i];
    }
    /* hip yaw, roll, pitch at the hip point */
    kin_rot_t *L0 = &out->link[0].R, *L1 = &out->link[1].R, *L2 = &out->link[2].R;
    kin_rot_mul_z(&pelvis->R, c[ROBOT_HIP_YAW], s[ROBOT_HIP_YAW], L0);
    kin_rot_mul_x(L0, c[ROBOT_HIP_ROLL], s[ROBOT_HIP_ROLL], L1);
    kin_rot_mul_y(L1, c[ROBOT_HIP_PITCH], s[ROBOT_HIP_PITCH], L2);
    for (unsigned i = 0; i < 3u; i++) {
        out->link[0].p_m[i] = hip[i];
        out->link[1].p_m[i] = hip[i];
        out->link[2].p_m[i] = hip[i];
    }

    /* knee thigh_m down the thigh */
    double knee[3];
    for (unsigned i = 0; i < 3u; i++) {
        knee[i] = hip[i] - rb->thigh_m * L2->m[i][2];
    }
    kin_rot_mul_y(L2, c[ROBOT_KNEE], s[ROBOT_KNEE], &out->link[3].R);

    double ankle[3];
    for (unsigned i = 0; i < 3u; i++) {
        out->link[3].p_m[i] = knee[i];
        ankle[i] = knee[i] - rb->shank_m * out->link[3].R.m[i][2];
    }
    kin_rot_mul_y(&out->link[3].R, c[ROBOT_ANKLE_PITCH], s[ROBOT_ANKLE_PITCH], &out->link[4].R);
    kin_rot_mul_x(&out->link[4].R, c[ROBOT_ANKLE_ROLL], s[ROBOT_ANKLE_ROLL], &out->link[5].R);
    R = &out->link[5].R;
    out->sole.R = *R;

    double so[3] = { rb->sole_offset_m[0], side_y(leg, rb->sole_offset_m[1]), -rb->ankle_to_sole_m };
    kin_rot_apply(R, so, d);
    for (unsigned i = 0; i < 3u; i++) {
        out->link[4].p_m[i] = ankle[i];
        out->link[5].p_m[i] = ankle[i];
        out->sole.p_m[i] = ankle[i] + d[i];
    }
}

void kin_fk_q(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
              const double q[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out)
{
    double c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG];
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        c[k] = cos(q[k]);
        s[k] = sin(q[k]);
    }
    kin_fk_cs(rb, leg, pelvis, c, s, out);
}

int kin_leg_fk(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const double q_rad[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out)
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || out == NULL || !kin_leg_ok(leg)) {
        return -EINVAL;
    }
    if (!kin_pose_valid(pelvis)) {
        return -EINVAL;
    }
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        if (!isfinite(q_rad[k])) {
            return -EINVAL;
        }
    }
    kin_fk_q(rb, leg, pelvis, q_rad, out);
    return 0;
}

int kin_legs_fk(const robot_t *rb, const kin_pose_t *pelvis, const double q_rad[STRIDE_NUM_JOINTS],
                kin_leg_frames_t fr[STRIDE_NUM_LEGS])
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || fr == NULL || !kin_pose_valid(pelvis)) {
        return -EINVAL;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_rad[j])) {
            return -EINVAL;
        }
    }
    kin_fk_q(rb, ROBOT_LEFT, pelvis, &q_rad[0], &fr[0]);
    kin_fk_q(rb, ROBOT_RIGHT, pelvis, &q_rad[STRIDE_JOINTS_PER_LEG], &fr[1]);
    return 0;
}
