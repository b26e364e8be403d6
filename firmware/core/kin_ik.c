/* stride — inverse kinematics of one leg, closed form (contract in kin_ik.h; the shared steps
 * in kin_impl.h).
 *
 * Inverse kinematics, closed form. Write the leg chain as
 *   R_foot = R_pelvis Rz(q0) Rx(q1) Ry(q2) Ry(q3) Ry(q4) Rx(q5),
 *   ankle  = hip + R_thigh (0, 0, -A) + R_shank (0, 0, -B)    (A = thigh, B = shank).
 * The hip seen from the ankle in the foot frame, r = R_foot^T (hip - ankle), is then
 *   r = Rx(-q5) Ry(-q4) v,   v = Ry(-q3) (0, 0, A) + (0, 0, B) = (-A sin q3, 0, B + A cos q3),
 * so |r|^2 = A^2 + B^2 + 2 A B cos q3 gives the knee, the x-z angle of v less that of r gives
 * the ankle pitch, and r_y / r_z gives the ankle roll. The hip rotation is what is left:
 *   Rz(q0) Rx(q1) Ry(q2) = R_pelvis^T R_foot Rx(-q5) Ry(-(q3 + q4)) = M,
 * and from the product's entries M01 = -sin q0 cos q1, M11 = cos q0 cos q1, M21 = sin q1,
 * M20 = -cos q1 sin q2, M22 = cos q1 cos q2.
 */
#include "kin_impl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

/* The hip-ankle distances the leg can take: from the knee's upper limit (shortest) to the
 * smaller of max_hip_ankle_m and the knee's lower limit. */
void kin_ik_reach(const robot_t *rb, robot_leg_t leg, double *c_min, double *c_max)
{
    const double A = rb->thigh_m, B = rb->shank_m;
    const robot_joint_t *knee = &rb->joint[robot_joint_index(leg, ROBOT_KNEE)];
    *c_min = sqrt(fmax(0.0, A * A + B * B + 2.0 * A * B * cos(knee->q_max_rad)));
    *c_max = sqrt(fmax(0.0, A * A + B * B + 2.0 * A * B * cos(knee->q_min_rad)));
    if (rb->max_hip_ankle_m < *c_max) {
        *c_max = rb->max_hip_ankle_m;
    }
}

/* x / n, or `fallback` when n is too small to divide by. */
static double ratio(double x, double n, double fallback)
{
    return n > 1e-12 ? x / n : fallback;
}

void kin_ik_goal(const robot_t *rb, robot_leg_t leg, const kin_rot_t *Rp,
                 const kin_pose_t *sole, double c_min, double c_max, kin_ik_goal_t *g)
{
    const double *off = rb->hip_offset_m[leg];
    double off_v[3] = { off[0], off[1], off[2] }, d[3];
    double so[3] = { rb->sole_offset_m[0], side_y(leg, rb->sole_offset_m[1]), -rb->ankle_to_sole_m };
    g->Rp = Rp;
    g->Rf = &sole->R;
    kin_rot_apply(Rp, off_v, g->hip_off);
    kin_rot_apply(&sole->R, so, d);
    for (unsigned i = 0; i < 3u; i++) {
        g->ankle[i] = sole->p_m[i] - d[i];
    }
    g->c_min = c_min;
    g->c_max = c_max;
}

/* Reach: move the ankle along the hip-ankle line into [c_min, c_max]. r is the hip seen from the
 * ankle (foot frame), *C its length; both are moved. Returns KIN_FLAG_REACH or 0. */
static unsigned reach_clamp(const kin_ik_goal_t *g, double r[3], double *C)
{
    if (!(*C > g->c_max || *C < g->c_min)) {
        return 0;
    }
    double Cn = clampd(*C, g->c_min, g->c_max);
    if (*C > 1e-12) {
        for (unsigned i = 0; i < 3u; i++) {
            r[i] *= Cn / *C;
        }
    } else {
        r[0] = 0.0;
        r[1] = 0.0;
        r[2] = Cn;
    }
    *C = Cn;
    return KIN_FLAG_REACH;
}

/* The hip's cosines and sines (c, s of joints 0..2) from the thigh's frame fr->link[2].R and the
 * pelvis rotation Rp: M = R_pelvis^T R_thigh = Rz(q0) Rx(q1) Ry(q2), the entries that give the
 * angles; then the frames of links 1 and 0. */
static void hip_angles_from_thigh(const kin_rot_t *Rp, kin_leg_frames_t *fr, double c[3],
                                  double s[3])
{
    const double (*T)[3] = (const double (*)[3])fr->link[2].R.m;
    const double (*P)[3] = (const double (*)[3])Rp->m;
    double M01 = P[0][0] * T[0][1] + P[1][0] * T[1][1] + P[2][0] * T[2][1];
    double M11 = P[0][1] * T[0][1] + P[1][1] * T[1][1] + P[2][1] * T[2][1];
    double M21 = P[0][2] * T[0][1] + P[1][2] * T[1][1] + P[2][2] * T[2][1];
    double M20 = P[0][2] * T[0][0] + P[1][2] * T[1][0] + P[2][2] * T[2][0];
    double M22 = P[0][2] * T[0][2] + P[1][2] * T[1][2] + P[2][2] * T[2][2];
    double cb = sqrt(M01 * M01 + M11 * M11); /* cos q1 >= 0 */
    c[0] = ratio(M11, cb, 1.0);
    s[0] = ratio(-M01, cb, 0.0);
    double n1 = sqrt(M21 * M21 + cb * cb);
    c[1] = ratio(cb, n1, 1.0);
    s[1] = ratio(M21, n1, 0.0);
    double n2 = sqrt(M20 * M20 + M22 * M22);
    c[2] = ratio(M22, n2, 1.0);
    s[2] = ratio(-M20, n2, 0.0);
    kin_rot_mul_y(&fr->link[2].R, c[2], -s[2], &fr->link[1].R);
    kin_rot_mul_z(Rp, c[0], s[0], &fr->link[0].R);
}

/* IK without input checks (the callers check), for the pelvis origin at p. Writes the cosines
 * c / sines s of the six angles and the leg's link frames (link[] of fr, not its sole), built
 * from the foot up: link 5 is the foot, link 4 = foot Rx(-q5), link 3 = link 4 Ry(-q4), the
 * thigh link 2 = link 3 Ry(-q3), link 1 = link 2 Ry(-q2), link 0 = pelvis Rz(q0). They are the
 * frames forward kinematics of (c, s) gives, to rounding, so the COM needs no second pass down
 * the chain. With hip_angles 0 the hip angles and the frames of links 0 and 1 are left out (c, s
 * of the hip joints 1, 0; link[0].R, link[1].R unwritten). Joint limits are not applied here
 * (kin_ik_angles does). Returns KIN_FLAG_REACH or 0. */
unsigned kin_ik_solve(const robot_t *rb, const kin_ik_goal_t *g, const double p[3], int hip_angles,
                      kin_leg_frames_t *fr, double c[STRIDE_JOINTS_PER_LEG],
                      double s[STRIDE_JOINTS_PER_LEG])
{
    const double A = rb->thigh_m, B = rb->shank_m;
    const kin_rot_t *Rf = g->Rf;
    double hip[3], d[3], r[3];
    for (unsigned i = 0; i < 3u; i++) {
        hip[i] = p[i] + g->hip_off[i];
        d[i] = hip[i] - g->ankle[i];
    }
    /* the hip seen from the ankle, foot frame */
    mat_t_vec(Rf, d, r);
    double C = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    const unsigned flags = reach_clamp(g, r, &C);

    /* knee (0..pi, so its sine is the positive root) */
    double c3 = clampd((C * C - A * A - B * B) / (2.0 * A * B), -1.0, 1.0);
    double s3 = sqrt(fmax(0.0, 1.0 - c3 * c3));

    /* ankle roll: r_y = sin q5 w_z, r_z = cos q5 w_z with w_z > 0 */
    double wz = sqrt(r[1] * r[1] + r[2] * r[2]);
    double c5 = ratio(r[2], wz, 1.0), s5 = ratio(r[1], wz, 0.0);

    /* ankle pitch: the x-z angle of v = (-A s3, B + A c3) less that of w = (r_x, w_z) */
    double vx = -A * s3, vz = B + A * c3;
    double nvw = sqrt((vx * vx + vz * vz) * (r[0] * r[0] + wz * wz));
    double c4 = ratio(vz * wz + vx * r[0], nvw, 1.0);
    double s4 = ratio(vx * wz - vz * r[0], nvw, 0.0);

    /* the frames from the foot up to the thigh */
    fr->link[5].R = *Rf;
    kin_rot_mul_x(Rf, c5, -s5, &fr->link[4].R);
    kin_rot_mul_y(&fr->link[4].R, c4, -s4, &fr->link[3].R);
    kin_rot_mul_y(&fr->link[3].R, c3, -s3, &fr->link[2].R);

    /* hip (only when asked: COM tracking's inner steps need no hip angles when the hip links'
     * COMs do not depend on them, see track_model) */
    double ch[3] = { 1.0, 1.0, 1.0 }, sh[3] = { 0.0, 0.0, 0.0 };
    if (hip_angles) {
        hip_angles_from_thigh(g->Rp, fr, ch, sh);
    }

    /* joint origins: hip point, knee thigh_m down the thigh, ankle shank_m down the shank (the
     * target ankle unless the reach was clamped) */
    for (unsigned i = 0; i < 3u; i++) {
        double knee = hip[i] - A * fr->link[2].R.m[i][2];
        fr->link[0].p_m[i] = hip[i];
        fr->link[1].p_m[i] = hip[i];
        fr->link[2].p_m[i] = hip[i];
        fr->link[3].p_m[i] = knee;
        double ankle = (flags & KIN_FLAG_REACH) ? knee - B * fr->link[3].R.m[i][2] : g->ankle[i];
        fr->link[4].p_m[i] = ankle;
        fr->link[5].p_m[i] = ankle;
    }

    c[ROBOT_HIP_YAW] = ch[0];
    s[ROBOT_HIP_YAW] = sh[0];
    c[ROBOT_HIP_ROLL] = ch[1];
    s[ROBOT_HIP_ROLL] = sh[1];
    c[ROBOT_HIP_PITCH] = ch[2];
    s[ROBOT_HIP_PITCH] = sh[2];
    c[ROBOT_KNEE] = c3;
    s[ROBOT_KNEE] = s3;
    c[ROBOT_ANKLE_PITCH] = c4;
    s[ROBOT_ANKLE_PITCH] = s4;
    c[ROBOT_ANKLE_ROLL] = c5;
    s[ROBOT_ANKLE_ROLL] = s5;
    return flags;
}

/* The angles of a kin_ik_solve solution, each from its own cosine and sine (q3 in [0, pi]),
 * clamped to the joint limits (c, s follow the clamp). Returns KIN_FLAG_LIMIT or 0. */
unsigned kin_ik_angles(const robot_t *rb, robot_leg_t leg, double c[STRIDE_JOINTS_PER_LEG],
                       double s[STRIDE_JOINTS_PER_LEG], double q[STRIDE_JOINTS_PER_LEG])
{
    const robot_joint_t *jt = &rb->joint[robot_joint_index(leg, ROBOT_HIP_YAW)];
    unsigned flags = 0;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        q[k] = atan2(s[k], c[k]);
    }
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        double v = clampd(q[k], jt[k].q_min_rad, jt[k].q_max_rad);
        if (v < q[k] || v > q[k]) {
            flags |= KIN_FLAG_LIMIT;
            q[k] = v;
            c[k] = cos(v);
            s[k] = sin(v);
        }
    }
    return flags;
}

void kin_count_flags(kin_stats_t *stats, unsigned flags)
{
    if (stats == NULL) {
        return;
    }
    if (flags & KIN_FLAG_REACH) {
        stats->reach_clamps++;
    }
    if (flags & KIN_FLAG_LIMIT) {
        stats->limit_clamps++;
    }
}

int kin_leg_ik(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const kin_pose_t *sole, double q_rad[STRIDE_JOINTS_PER_LEG], unsigned *flags,
               kin_stats_t *stats)
{
    if (rb == NULL || pelvis == NULL || sole == NULL || q_rad == NULL || !kin_leg_ok(leg) ||
        !kin_pose_valid(pelvis) || !kin_pose_valid(sole)) {
        if (stats != NULL) {
            stats->rejects++;
        }
        return -EINVAL;
    }
    double q[STRIDE_JOINTS_PER_LEG], c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG];
    kin_ik_goal_t g;
    kin_leg_frames_t fr;
    double c_min, c_max;
    kin_ik_reach(rb, leg, &c_min, &c_max);
    kin_ik_goal(rb, leg, &pelvis->R, sole, c_min, c_max, &g);
    unsigned f = kin_ik_solve(rb, &g, pelvis->p_m, 1, &fr, c, s);
    f |= kin_ik_angles(rb, leg, c, s, q);
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        q_rad[k] = q[k];
    }
    if (flags != NULL) {
        *flags = f;
    }
    kin_count_flags(stats, f);
    return 0;
}
