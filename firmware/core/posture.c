/* stride — the walking posture from the robot's geometry (the rule: posture.h). */
#include "posture.h"

#include <errno.h>
#include <math.h>

#include "kin_com.h"

static int pos_len(double v)
{
    return isfinite(v) && v > 0.0;
}

/* Angle at the vertex between sides a and b of the triangle a, b, c (law of cosines). */
static double tri_angle(double a, double b, double c)
{
    double cs = (a * a + b * b - c * c) / (2.0 * a * b);
    if (cs > 1.0) cs = 1.0;
    if (cs < -1.0) cs = -1.0;
    return acos(cs);
}

static int in_limits(const robot_joint_t *j, double q_rad)
{
    return q_rad >= j->q_min_rad && q_rad <= j->q_max_rad;
}

void posture_joint_angles(const posture_t *p, double q_rad[STRIDE_NUM_JOINTS])
{
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        const double side = (l == 0u) ? 1.0 : -1.0;
        double *ql = &q_rad[l * STRIDE_JOINTS_PER_LEG];
        ql[ROBOT_HIP_YAW] = 0.0;
        ql[ROBOT_HIP_ROLL] = side * p->hip_roll_rad;
        ql[ROBOT_HIP_PITCH] = p->hip_pitch_rad;
        ql[ROBOT_KNEE] = p->knee_rad;
        ql[ROBOT_ANKLE_PITCH] = p->ankle_pitch_rad;
        ql[ROBOT_ANKLE_ROLL] = -side * p->hip_roll_rad;
    }
}

double posture_max_step_m(const robot_t *rb)
{
    return POSTURE_STEP_RATIO * (rb->thigh_m + rb->shank_m);
}

double posture_lift_m(const robot_t *rb)
{
    return (rb->thigh_m + rb->shank_m) / 15.0;
}

int posture_from_geometry(const robot_t *rb, posture_t *out)
{
    posture_t p;
    if (rb == 0 || out == 0) return -EINVAL;
    if (!pos_len(rb->thigh_m) || !pos_len(rb->shank_m) || !pos_len(rb->ankle_to_sole_m) ||
        !pos_len(rb->foot_length_m) || !pos_len(rb->foot_width_m) ||
        !pos_len(rb->hip_offset_m[ROBOT_LEFT][1]) || !isfinite(rb->sole_offset_m[1]))
        return -EINVAL;
    const double a = rb->thigh_m, b = rb->shank_m, leg = a + b;
    const double hip_y = rb->hip_offset_m[ROBOT_LEFT][1];

    p.max_hip_ankle_m = POSTURE_REACH_RATIO * leg;
    p.foot_y_m = 0.5 * (rb->foot_width_m + rb->foot_length_m * sin(POSTURE_TURN_RAD) +
                        POSTURE_FOOT_GAP_M);
    /* whole millimetres: the feet's up (never less clearance), the pelvis height's to the nearest */
    p.foot_y_m = ceil(p.foot_y_m * 1000.0 - 1e-6) / 1000.0;
    if (p.foot_y_m < hip_y) p.foot_y_m = hip_y;
    p.pelvis_z_m = round((POSTURE_HEIGHT_RATIO * leg + rb->ankle_to_sole_m) * 1000.0) / 1000.0;
    const double h = p.pelvis_z_m - rb->ankle_to_sole_m;

    /* the left ankle's lateral offset from the left hip (the sole centre is sole_offset_m from
     * the point under the ankle) */
    const double dy = p.foot_y_m - rb->sole_offset_m[1] - hip_y;
    const double d = sqrt(h * h + dy * dy);
    const double half_step = 0.5 * posture_max_step_m(rb);
    p.step_reach_m = sqrt(h * h + half_step * half_step + dy * dy);
    if (d >= p.max_hip_ankle_m || p.step_reach_m > p.max_hip_ankle_m) return -ERANGE;

    const double th = tri_angle(a, d, b); /* thigh from the hip-ankle line */
    const double sh = tri_angle(b, d, a); /* shank from the hip-ankle line */
    p.hip_roll_rad = atan2(dy, h);
    p.hip_pitch_rad = -th;
    p.knee_rad = th + sh;
    p.ankle_pitch_rad = -sh;

    double q[STRIDE_NUM_JOINTS];
    posture_joint_angles(&p, q);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!in_limits(&rb->joint[j], q[j])) return -ERANGE;
    }

    kin_pose_t pelvis;
    kin_rot_rpy(0.0, 0.0, 0.0, &pelvis.R);
    pelvis.p_m[0] = 0.0;
    pelvis.p_m[1] = 0.0;
    pelvis.p_m[2] = p.pelvis_z_m;
    double com[3];
    int err = kin_body_com(rb, &pelvis, q, com);
    if (err) return err;
    p.com_z_m = com[2];
    *out = p;
    return 0;
}
