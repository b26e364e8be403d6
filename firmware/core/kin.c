/* stride — kinematics (contract in kin.h).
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
#include "kin.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* ---- small linear algebra ---------------------------------------------------------------- */

static void rot_identity(kin_rot_t *R)
{
    for (unsigned i = 0; i < 3u; i++) {
        for (unsigned j = 0; j < 3u; j++) {
            R->m[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
}

/* D = S Rz(a), S Rx(a), S Ry(a) given c = cos a, s = sin a (column operations; D may be S). */
static void rot_mul_z(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    for (unsigned i = 0; i < 3u; i++) {
        double x = S->m[i][0], y = S->m[i][1], z = S->m[i][2];
        D->m[i][0] = c * x + s * y;
        D->m[i][1] = -s * x + c * y;
        D->m[i][2] = z;
    }
}

static void rot_mul_x(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    for (unsigned i = 0; i < 3u; i++) {
        double x = S->m[i][0], y = S->m[i][1], z = S->m[i][2];
        D->m[i][0] = x;
        D->m[i][1] = c * y + s * z;
        D->m[i][2] = -s * y + c * z;
    }
}

static void rot_mul_y(const kin_rot_t *S, double c, double s, kin_rot_t *D)
{
    for (unsigned i = 0; i < 3u; i++) {
        double x = S->m[i][0], y = S->m[i][1], z = S->m[i][2];
        D->m[i][0] = c * x - s * z;
        D->m[i][1] = y;
        D->m[i][2] = s * x + c * z;
    }
}

/* out = R^T v */
static void mat_t_vec(const kin_rot_t *R, const double v[3], double out[3])
{
    for (unsigned i = 0; i < 3u; i++) {
        out[i] = R->m[0][i] * v[0] + R->m[1][i] * v[1] + R->m[2][i] * v[2];
    }
}

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* A finite proper rotation: R^T R = I to 1e-6 and det R > 0. No separate finiteness test: the
 * diagonal of R^T R holds every entry squared, so a NaN or an infinity anywhere (or an entry
 * whose square overflows) makes one of them NaN or infinite, which the test refuses. */
static int rot_valid(const kin_rot_t *R)
{
    for (unsigned i = 0; i < 3u; i++) {
        for (unsigned j = i; j < 3u; j++) { /* R^T R is symmetric: its upper triangle */
            double d = R->m[0][i] * R->m[0][j] + R->m[1][i] * R->m[1][j] + R->m[2][i] * R->m[2][j];
            double e = (i == j) ? d - 1.0 : d;
            if (!(fabs(e) <= 1e-6)) {
                return 0;
            }
        }
    }
    double det = R->m[0][0] * (R->m[1][1] * R->m[2][2] - R->m[1][2] * R->m[2][1]) -
                 R->m[0][1] * (R->m[1][0] * R->m[2][2] - R->m[1][2] * R->m[2][0]) +
                 R->m[0][2] * (R->m[1][0] * R->m[2][1] - R->m[1][1] * R->m[2][0]);
    return det > 0.0;
}

static int pose_valid(const kin_pose_t *p)
{
    return finite3(p->p_m) && rot_valid(&p->R);
}

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* y of a leg-table vector, mirrored for the right leg. */
static double side_y(robot_leg_t leg, double y)
{
    return leg == ROBOT_RIGHT ? -y : y;
}

/* cos a and sin a; for a zero angle (the walk's roll and pitch) without the library call:
 * cos(+-0) = 1 and sin(+-0) = +-0 exactly, so the result is the same bit for bit. */
static void cos_sin(double a, double *c, double *s)
{
    if (fabs(a) > 0.0 || !isfinite(a)) {
        *c = cos(a);
        *s = sin(a);
    } else {
        *c = 1.0;
        *s = a;
    }
}

void kin_rot_rpy(double roll_rad, double pitch_rad, double yaw_rad, kin_rot_t *R)
{
    double c, s;
    rot_identity(R);
    cos_sin(yaw_rad, &c, &s);
    rot_mul_z(R, c, s, R);
    cos_sin(pitch_rad, &c, &s);
    rot_mul_y(R, c, s, R);
    cos_sin(roll_rad, &c, &s);
    rot_mul_x(R, c, s, R);
}

/* ---- forward kinematics -------------------------------------------------------------------- */

/* FK from the cosines c[k] and sines s[k] of the six joint angles. */
static void leg_fk_cs(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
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
    rot_mul_z(&pelvis->R, c[ROBOT_HIP_YAW], s[ROBOT_HIP_YAW], L0);
    rot_mul_x(L0, c[ROBOT_HIP_ROLL], s[ROBOT_HIP_ROLL], L1);
    rot_mul_y(L1, c[ROBOT_HIP_PITCH], s[ROBOT_HIP_PITCH], L2);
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
    rot_mul_y(L2, c[ROBOT_KNEE], s[ROBOT_KNEE], &out->link[3].R);

    double ankle[3];
    for (unsigned i = 0; i < 3u; i++) {
        out->link[3].p_m[i] = knee[i];
        ankle[i] = knee[i] - rb->shank_m * out->link[3].R.m[i][2];
    }
    rot_mul_y(&out->link[3].R, c[ROBOT_ANKLE_PITCH], s[ROBOT_ANKLE_PITCH], &out->link[4].R);
    rot_mul_x(&out->link[4].R, c[ROBOT_ANKLE_ROLL], s[ROBOT_ANKLE_ROLL], &out->link[5].R);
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

static void leg_fk_core(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
                        const double q[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out)
{
    double c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG];
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        c[k] = cos(q[k]);
        s[k] = sin(q[k]);
    }
    leg_fk_cs(rb, leg, pelvis, c, s, out);
}

static int leg_ok(robot_leg_t leg)
{
    return leg == ROBOT_LEFT || leg == ROBOT_RIGHT;
}

int kin_leg_fk(const robot_t *rb, robot_leg_t leg, const kin_pose_t *pelvis,
               const double q_rad[STRIDE_JOINTS_PER_LEG], kin_leg_frames_t *out)
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || out == NULL || !leg_ok(leg)) {
        return -EINVAL;
    }
    if (!pose_valid(pelvis)) {
        return -EINVAL;
    }
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        if (!isfinite(q_rad[k])) {
            return -EINVAL;
        }
    }
    leg_fk_core(rb, leg, pelvis, q_rad, out);
    return 0;
}

int kin_legs_fk(const robot_t *rb, const kin_pose_t *pelvis, const double q_rad[STRIDE_NUM_JOINTS],
                kin_leg_frames_t fr[STRIDE_NUM_LEGS])
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || fr == NULL || !pose_valid(pelvis)) {
        return -EINVAL;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_rad[j])) {
            return -EINVAL;
        }
    }
    leg_fk_core(rb, ROBOT_LEFT, pelvis, &q_rad[0], &fr[0]);
    leg_fk_core(rb, ROBOT_RIGHT, pelvis, &q_rad[STRIDE_JOINTS_PER_LEG], &fr[1]);
    return 0;
}

/* ---- inverse kinematics -------------------------------------------------------------------- */

/* The hip-ankle distances the leg can take: from the knee's upper limit (shortest) to the
 * smaller of max_hip_ankle_m and the knee's lower limit. */
static void leg_reach(const robot_t *rb, robot_leg_t leg, double *c_min, double *c_max)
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

/* What one leg's IK needs besides the pelvis position: the pelvis rotation, the hip point's
 * offset from the pelvis origin and the ankle in the world, the foot's rotation and the reach
 * bounds. None of it moves when COM tracking moves the pelvis, so it is computed once a call. */
typedef struct {
    const kin_rot_t *Rp;  /* pelvis rotation */
    const kin_rot_t *Rf;  /* foot rotation (the sole's) */
    double hip_off[3];    /* hip point - pelvis origin, world */
    double ankle[3];      /* the ankle the sole target implies, world */
    double c_min, c_max;  /* leg_reach */
} leg_goal_t;

static void leg_goal(const robot_t *rb, robot_leg_t leg, const kin_rot_t *Rp,
                     const kin_pose_t *sole, double c_min, double c_max, leg_goal_t *g)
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

/* IK without input checks (the callers check), for the pelvis origin at p. Writes the cosines
 * c / sines s of the six angles and the leg's link frames (link[] of fr, not its sole), built
 * from the foot up: link 5 is the foot, link 4 = foot Rx(-q5), link 3 = link 4 Ry(-q4), the
 * thigh link 2 = link 3 Ry(-q3), link 1 = link 2 Ry(-q2), link 0 = pelvis Rz(q0). They are the
 * frames forward kinematics of (c, s) gives, to rounding, so the COM needs no second pass down
 * the chain. With hip_angles 0 the hip angles and the frames of links 0 and 1 are left out (c, s of
 * the hip joints 1, 0; link[0].R, link[1].R unwritten). Joint limits are not applied here
 * (leg_angles does). Returns KIN_FLAG_REACH or 0. */
static unsigned leg_solve(const robot_t *rb, const leg_goal_t *g, const double p[3], int hip_angles,
                          kin_leg_frames_t *fr, double c[STRIDE_JOINTS_PER_LEG],
                          double s[STRIDE_JOINTS_PER_LEG])
{
    unsigned flags = 0;
    const double A = rb->thigh_m, B = rb->shank_m;
    const kin_rot_t *Rf = g->Rf, *Rp = g->Rp;
    double hip[3], d[3], r[3];
    for (unsigned i = 0; i < 3u; i++) {
        hip[i] = p[i] + g->hip_off[i];
        d[i] = hip[i] - g->ankle[i];
    }
    /* the hip seen from the ankle, foot frame */
    mat_t_vec(Rf, d, r);
    double C = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);

    /* reach: move the ankle along the hip-ankle line into [c_min, c_max] */
    if (C > g->c_max || C < g->c_min) {
        double Cn = clampd(C, g->c_min, g->c_max);
        if (C > 1e-12) {
            for (unsigned i = 0; i < 3u; i++) {
                r[i] *= Cn / C;
            }
        } else {
            r[0] = 0.0;
            r[1] = 0.0;
            r[2] = Cn;
        }
        C = Cn;
        flags |= KIN_FLAG_REACH;
    }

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
    rot_mul_x(Rf, c5, -s5, &fr->link[4].R);
    rot_mul_y(&fr->link[4].R, c4, -s4, &fr->link[3].R);
    rot_mul_y(&fr->link[3].R, c3, -s3, &fr->link[2].R);

    /* hip (only when asked: COM tracking's inner steps need no hip angles when the hip links'
     * COMs do not depend on them, see track_model): M = R_pelvis^T R_thigh = Rz(q0) Rx(q1)
     * Ry(q2), the entries that give the angles */
    double c0 = 1.0, s0 = 0.0, c1 = 1.0, s1 = 0.0, c2 = 1.0, s2 = 0.0;
    if (hip_angles) {
        const double (*T)[3] = (const double (*)[3])fr->link[2].R.m;
        const double (*P)[3] = (const double (*)[3])Rp->m;
        double M01 = P[0][0] * T[0][1] + P[1][0] * T[1][1] + P[2][0] * T[2][1];
        double M11 = P[0][1] * T[0][1] + P[1][1] * T[1][1] + P[2][1] * T[2][1];
        double M21 = P[0][2] * T[0][1] + P[1][2] * T[1][1] + P[2][2] * T[2][1];
        double M20 = P[0][2] * T[0][0] + P[1][2] * T[1][0] + P[2][2] * T[2][0];
        double M22 = P[0][2] * T[0][2] + P[1][2] * T[1][2] + P[2][2] * T[2][2];
        double cb = sqrt(M01 * M01 + M11 * M11); /* cos q1 >= 0 */
        c0 = ratio(M11, cb, 1.0);
        s0 = ratio(-M01, cb, 0.0);
        double n1 = sqrt(M21 * M21 + cb * cb);
        c1 = ratio(cb, n1, 1.0);
        s1 = ratio(M21, n1, 0.0);
        double n2 = sqrt(M20 * M20 + M22 * M22);
        c2 = ratio(M22, n2, 1.0);
        s2 = ratio(-M20, n2, 0.0);
        rot_mul_y(&fr->link[2].R, c2, -s2, &fr->link[1].R);
        rot_mul_z(Rp, c0, s0, &fr->link[0].R);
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

    c[ROBOT_HIP_YAW] = c0;
    s[ROBOT_HIP_YAW] = s0;
    c[ROBOT_HIP_ROLL] = c1;
    s[ROBOT_HIP_ROLL] = s1;
    c[ROBOT_HIP_PITCH] = c2;
    s[ROBOT_HIP_PITCH] = s2;
    c[ROBOT_KNEE] = c3;
    s[ROBOT_KNEE] = s3;
    c[ROBOT_ANKLE_PITCH] = c4;
    s[ROBOT_ANKLE_PITCH] = s4;
    c[ROBOT_ANKLE_ROLL] = c5;
    s[ROBOT_ANKLE_ROLL] = s5;
    return flags;
}

/* The angles of a leg_solve solution, each from its own cosine and sine (q3 in [0, pi]), clamped
 * to the joint limits (c, s follow the clamp). Returns KIN_FLAG_LIMIT or 0. */
static unsigned leg_angles(const robot_t *rb, robot_leg_t leg, double c[STRIDE_JOINTS_PER_LEG],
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

/* The sole frame of a solution whose angles were not clamped: the foot's rotation at the
 * ankle plus the sole offset. */
static void leg_sole(const robot_t *rb, robot_leg_t leg, kin_leg_frames_t *fr)
{
    double so[3] = { rb->sole_offset_m[0], side_y(leg, rb->sole_offset_m[1]), -rb->ankle_to_sole_m };
    double d[3];
    fr->sole.R = fr->link[5].R;
    kin_rot_apply(&fr->link[5].R, so, d);
    for (unsigned i = 0; i < 3u; i++) {
        fr->sole.p_m[i] = fr->link[5].p_m[i] + d[i];
    }
}

static void count_flags(kin_stats_t *stats, unsigned flags)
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
    if (rb == NULL || pelvis == NULL || sole == NULL || q_rad == NULL || !leg_ok(leg) ||
        !pose_valid(pelvis) || !pose_valid(sole)) {
        if (stats != NULL) {
            stats->rejects++;
        }
        return -EINVAL;
    }
    double q[STRIDE_JOINTS_PER_LEG], c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG];
    leg_goal_t g;
    kin_leg_frames_t fr;
    double c_min, c_max;
    leg_reach(rb, leg, &c_min, &c_max);
    leg_goal(rb, leg, &pelvis->R, sole, c_min, c_max, &g);
    unsigned f = leg_solve(rb, &g, pelvis->p_m, 1, &fr, c, s);
    f |= leg_angles(rb, leg, c, s, q);
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        q_rad[k] = q[k];
    }
    if (flags != NULL) {
        *flags = f;
    }
    count_flags(stats, f);
    return 0;
}

/* ---- centre of mass -------------------------------------------------------------------------- */

/* Mass-weighted sum of one leg's link COMs (world) added to acc; returns the leg's mass. */
static double leg_com_acc(const robot_t *rb, robot_leg_t leg, const kin_leg_frames_t *fr,
                          double acc[3])
{
    double m = 0.0;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        const robot_link_t *ln = &rb->leg[k];
        double c[3] = { ln->com_m[0], side_y(leg, ln->com_m[1]), ln->com_m[2] };
        double w[3];
        kin_rot_apply(&fr->link[k].R, c, w);
        for (unsigned i = 0; i < 3u; i++) {
            acc[i] += ln->mass_kg * (fr->link[k].p_m[i] + w[i]);
        }
        m += ln->mass_kg;
    }
    return m;
}

static void body_com_core(const robot_t *rb, const kin_pose_t *pelvis,
                          const kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com[3])
{
    double acc[3], w[3];
    kin_rot_apply(&pelvis->R, rb->body.com_m, w);
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] = rb->body.mass_kg * (pelvis->p_m[i] + w[i]);
    }
    double m = rb->body.mass_kg;
    m += leg_com_acc(rb, ROBOT_LEFT, &fr[0], acc);
    m += leg_com_acc(rb, ROBOT_RIGHT, &fr[1], acc);
    for (unsigned i = 0; i < 3u; i++) {
        com[i] = acc[i] / m;
    }
}

int kin_body_com(const robot_t *rb, const kin_pose_t *pelvis,
                 const double q_rad[STRIDE_NUM_JOINTS], double com_m[3])
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || com_m == NULL || !pose_valid(pelvis)) {
        return -EINVAL;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_rad[j])) {
            return -EINVAL;
        }
    }
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    leg_fk_core(rb, ROBOT_LEFT, pelvis, &q_rad[0], &fr[0]);
    leg_fk_core(rb, ROBOT_RIGHT, pelvis, &q_rad[STRIDE_JOINTS_PER_LEG], &fr[1]);
    body_com_core(rb, pelvis, fr, com_m);
    return 0;
}

int kin_body_com_frames(const robot_t *rb, const kin_pose_t *pelvis,
                        const kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com_m[3])
{
    if (rb == NULL || pelvis == NULL || fr == NULL || com_m == NULL || !pose_valid(pelvis)) {
        return -EINVAL;
    }
    body_com_core(rb, pelvis, fr, com_m);
    return 0;
}

/* ---- COM tracking ---------------------------------------------------------------------------- */

/* The table's part of COM tracking (kin.h's kin_track_model_t). */
static void track_model(const robot_t *rb, kin_track_model_t *md)
{
    const robot_link_t *ln = rb->leg;
    md->rb = rb;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        leg_reach(rb, (robot_leg_t)l, &md->c_min_m[l], &md->c_max_m[l]);
    }
    md->n_off = 0;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        const double *c = ln[k].com_m;
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            md->mc[l][k][0] = ln[k].mass_kg * c[0];
            md->mc[l][k][1] = ln[k].mass_kg * side_y((robot_leg_t)l, c[1]);
            md->mc[l][k][2] = ln[k].mass_kg * c[2];
        }
        if (!(fabs(c[0]) + fabs(c[1]) + fabs(c[2]) <= 0.0)) {
            md->off[md->n_off++] = k;
        }
        /* R_k c = R_(k-1) Rot(axis_k, q_k) c = R_(k-1) c when c lies on joint k's axis */
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            const double *a = rb->joint[robot_joint_index((robot_leg_t)l, (robot_joint_kind_t)k)].axis;
            const double *mc = md->mc[l][k];
            double x[3] = { mc[1] * a[2] - mc[2] * a[1], mc[2] * a[0] - mc[0] * a[2],
                            mc[0] * a[1] - mc[1] * a[0] };
            int on_axis = fabs(x[0]) + fabs(x[1]) + fabs(x[2]) <= 0.0;
            md->frame[l][k] = on_axis ? (int)k - 1 : (int)k;
        }
    }
    md->inner_hip = 0;
    for (unsigned n = 0; n < md->n_off; n++) {
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            int fk = md->frame[l][md->off[n]];
            if (fk == 0 || fk == 1) {
                md->inner_hip = 1;
            }
        }
    }
    md->m_hip_kg = ln[0].mass_kg + ln[1].mass_kg + ln[2].mass_kg;
    md->m_knee_kg = ln[3].mass_kg;
    md->m_ankle_kg = ln[4].mass_kg + ln[5].mass_kg;
    md->m_all_kg = rb->body.mass_kg + 2.0 * (md->m_hip_kg + md->m_knee_kg + md->m_ankle_kg);
}

/* What stays fixed while a tracking call moves the pelvis: its rotation, the body COM's offset
 * from the pelvis origin, both legs' goals, the table's model. */
typedef struct {
    double body_w[3];                 /* body COM - pelvis origin, world */
    leg_goal_t leg[STRIDE_NUM_LEGS];
    const kin_track_model_t *md;
} track_call_t;

static void track_call(const robot_t *rb, const kin_track_model_t *md, const kin_rot_t *Rp,
                       const kin_pose_t sole[STRIDE_NUM_LEGS], track_call_t *tc)
{
    kin_rot_apply(Rp, rb->body.com_m, tc->body_w);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        leg_goal(rb, (robot_leg_t)l, Rp, &sole[l], md->c_min_m[l], md->c_max_m[l], &tc->leg[l]);
    }
    tc->md = md;
}

/* One leg's mass-weighted link COMs (world) added to acc, from its frames: leg_com_acc with
 * the masses and offsets of tc. */
static void leg_com_tc(const track_call_t *tc, unsigned l, const kin_rot_t *Rp,
                       const kin_leg_frames_t *fr, double acc[3])
{
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] += tc->md->m_hip_kg * fr->link[0].p_m[i] + tc->md->m_knee_kg * fr->link[3].p_m[i] +
                  tc->md->m_ankle_kg * fr->link[4].p_m[i];
    }
    for (unsigned n = 0; n < tc->md->n_off; n++) {
        unsigned k = tc->md->off[n];
        double w[3];
        int fk = tc->md->frame[l][k];
        kin_rot_apply(fk < 0 ? Rp : &fr->link[fk].R, tc->md->mc[l][k], w);
        for (unsigned i = 0; i < 3u; i++) {
            acc[i] += w[i];
        }
    }
}

/* Both legs' IK for the pelvis at `pelvis` (its rotation the one tc was made with), then the
 * whole-body COM from the legs' frames. With q NULL (inner iterations) no angle is computed and
 * the joint limits are not applied; with q the angles are clamped to the limits, and a clamped
 * leg's frames are forward kinematics of its clamped angles, so the COM is the clamped
 * posture's. fr gets both legs' link frames (and, with q, their soles). Returns the OR of both
 * legs' flags. */
static unsigned track_eval(const robot_t *rb, const track_call_t *tc, const kin_pose_t *pelvis,
                           double *q, kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com[3])
{
    double c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG], acc[3];
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] = rb->body.mass_kg * (pelvis->p_m[i] + tc->body_w[i]);
    }
    unsigned f = 0;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        robot_leg_t leg = (robot_leg_t)l;
        f |= leg_solve(rb, &tc->leg[l], pelvis->p_m, q != NULL || tc->md->inner_hip, &fr[l], c, s);
        if (q != NULL) {
            unsigned lim = leg_angles(rb, leg, c, s, &q[l * STRIDE_JOINTS_PER_LEG]);
            if (lim != 0u) {
                leg_fk_cs(rb, leg, pelvis, c, s, &fr[l]);
            } else {
                leg_sole(rb, leg, &fr[l]);
            }
            f |= lim;
        }
        leg_com_tc(tc, l, &pelvis->R, &fr[l], acc);
    }
    for (unsigned i = 0; i < 3u; i++) {
        com[i] = acc[i] / tc->md->m_all_kg;
    }
    return f;
}

/* The walking posture with the pelvis origin at (x, y, stand_pelvis_z_m), upright, yaw 0. */
static unsigned nominal_eval(const robot_t *rb, double x, double y, double q[STRIDE_NUM_JOINTS],
                             double com[3])
{
    kin_pose_t pelvis, sole[STRIDE_NUM_LEGS];
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    rot_identity(&pelvis.R);
    pelvis.p_m[0] = x;
    pelvis.p_m[1] = y;
    pelvis.p_m[2] = rb->stand_pelvis_z_m;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        rot_identity(&sole[l].R);
        sole[l].p_m[0] = 0.0;
        sole[l].p_m[1] = (l == 0u) ? rb->stand_foot_y_m : -rb->stand_foot_y_m;
        sole[l].p_m[2] = 0.0;
    }
    kin_track_model_t md;
    track_model(rb, &md);
    track_call_t tc;
    track_call(rb, &md, &pelvis.R, sole, &tc);
    return track_eval(rb, &tc, &pelvis, q, fr, com);
}

void kin_tracker_reset(kin_tracker_t *tr)
{
    if (tr == NULL) {
        return;
    }
    for (unsigned i = 0; i < 3u; i++) {
        tr->offset_m[i] = tr->nominal_offset_m[i];
    }
    tr->have_last = 0;
    tr->have_prev = 0;
    tr->warm = 0;
    tr->frames_ok = 0;
}

int kin_tracker_init(kin_tracker_t *tr, const robot_t *rb)
{
    if (tr == NULL || rb == NULL) {
        return -EINVAL;
    }
    double q[STRIDE_NUM_JOINTS], c0[3], cp[3], cm[3];
    unsigned f = nominal_eval(rb, 0.0, 0.0, q, c0);
    if (f != 0u || !finite3(c0)) {
        return -EINVAL;
    }
    /* central differences of the COM against the pelvis position, 1 mm each way */
    const double h = 1e-3;
    double J[2][2];
    for (unsigned j = 0; j < 2u; j++) {
        f = nominal_eval(rb, j == 0u ? h : 0.0, j == 1u ? h : 0.0, q, cp);
        f |= nominal_eval(rb, j == 0u ? -h : 0.0, j == 1u ? -h : 0.0, q, cm);
        if (f != 0u) {
            return -EINVAL;
        }
        J[0][j] = (cp[0] - cm[0]) / (2.0 * h);
        J[1][j] = (cp[1] - cm[1]) / (2.0 * h);
    }
    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!isfinite(det) || fabs(det) < 1e-3) {
        return -EINVAL;
    }
    tr->jinv[0][0] = J[1][1] / det;
    tr->jinv[0][1] = -J[0][1] / det;
    tr->jinv[1][0] = -J[1][0] / det;
    tr->jinv[1][1] = J[0][0] / det;
    track_model(rb, &tr->model);
    tr->nominal_offset_m[0] = c0[0];
    tr->nominal_offset_m[1] = c0[1];
    tr->nominal_offset_m[2] = c0[2] - rb->stand_pelvis_z_m;
    tr->stats.reach_clamps = 0;
    tr->stats.limit_clamps = 0;
    tr->stats.rate_clamps = 0;
    tr->stats.rejects = 0;
    kin_tracker_reset(tr);
    return 0;
}

static int target_valid(const kin_track_target_t *t)
{
    if (!isfinite(t->com_m[0]) || !isfinite(t->com_m[1]) || !isfinite(t->pelvis_z_m) ||
        !finite3(t->pelvis_rpy_rad)) {
        return 0;
    }
    return pose_valid(&t->sole[0]) && pose_valid(&t->sole[1]);
}

/* B = Rz(yaw) A Rz(yaw)^T (sign +1) or Rz(yaw)^T A Rz(yaw) (sign -1), c = cos yaw, s = sin yaw. */
static void turn2(double A[2][2], double c, double s, double B[2][2])
{
    double a00 = c * A[0][0] - s * A[1][0], a01 = c * A[0][1] - s * A[1][1];
    double a10 = s * A[0][0] + c * A[1][0], a11 = s * A[0][1] + c * A[1][1];
    B[0][0] = a00 * c - a01 * s;
    B[0][1] = a00 * s + a01 * c;
    B[1][0] = a10 * c - a11 * s;
    B[1][1] = a10 * s + a11 * c;
}

/* Broyden's update of the inverse Jacobian W from one step dp and the COM change dc it made:
 * W += (dp - W dc) (dp^T W) / (dp^T W dc), so that W dc = dp afterwards. Skipped when the step is
 * too short to measure (|dp| <= 1e-8 m) or the secant disagrees with W (dp . W dc <= dp . dp / 2);
 * W falls back to Wn when an entry strays from Wn's by more than half Wn's mean diagonal. */
static void broyden(double W[2][2], double Wn[2][2], const double dp[2], const double dc[2])
{
    double dd = dp[0] * dp[0] + dp[1] * dp[1];
    double wdc0 = W[0][0] * dc[0] + W[0][1] * dc[1], wdc1 = W[1][0] * dc[0] + W[1][1] * dc[1];
    double den = dp[0] * wdc0 + dp[1] * wdc1;
    if (!(dd > 1e-16) || !(den > 0.5 * dd)) {
        return;
    }
    double u0 = (dp[0] - wdc0) / den, u1 = (dp[1] - wdc1) / den;
    double v0 = dp[0] * W[0][0] + dp[1] * W[1][0], v1 = dp[0] * W[0][1] + dp[1] * W[1][1];
    W[0][0] += u0 * v0;
    W[0][1] += u0 * v1;
    W[1][0] += u1 * v0;
    W[1][1] += u1 * v1;
    double lim = 0.25 * (fabs(Wn[0][0]) + fabs(Wn[1][1]));
    for (unsigned i = 0; i < 2u; i++) {
        for (unsigned j = 0; j < 2u; j++) {
            if (!(fabs(W[i][j] - Wn[i][j]) <= lim)) {
                W[0][0] = Wn[0][0];
                W[0][1] = Wn[0][1];
                W[1][0] = Wn[1][0];
                W[1][1] = Wn[1][1];
                return;
            }
        }
    }
}

int kin_track_com(kin_tracker_t *tr, const robot_t *rb, const kin_track_target_t *tgt,
                  kin_track_solution_t *out)
{
    if (tr == NULL) {
        return -EINVAL;
    }
    if (rb == NULL || tgt == NULL || out == NULL || !target_valid(tgt)) {
        tr->stats.rejects++;
        return -EINVAL;
    }

    /* the pelvis rotation, kin_rot_rpy's, keeping the yaw's cosine and sine for the Jacobian */
    kin_pose_t pelvis;
    double cy, sy, ca, sa;
    cos_sin(tgt->pelvis_rpy_rad[2], &cy, &sy);
    rot_identity(&pelvis.R);
    rot_mul_z(&pelvis.R, cy, sy, &pelvis.R);
    cos_sin(tgt->pelvis_rpy_rad[1], &ca, &sa);
    rot_mul_y(&pelvis.R, ca, sa, &pelvis.R);
    cos_sin(tgt->pelvis_rpy_rad[0], &ca, &sa);
    rot_mul_x(&pelvis.R, ca, sa, &pelvis.R);

    /* start: the target less the last (or nominal) COM offset, turned with the pelvis */
    double off_w[3], off_start[3];
    const int warm = tr->warm;
    for (unsigned i = 0; i < 3u; i++) {
        /* warm after two solutions: the offset extrapolated by its last change */
        off_start[i] = warm && tr->have_prev ? 2.0 * tr->offset_m[i] - tr->offset_prev_m[i]
                                             : tr->offset_m[i];
    }
    kin_rot_apply(&pelvis.R, off_start, off_w);
    pelvis.p_m[0] = tgt->com_m[0] - off_w[0];
    pelvis.p_m[1] = tgt->com_m[1] - off_w[1];
    pelvis.p_m[2] = tgt->pelvis_z_m;

    /* the inverse Jacobian in the world: Rz(yaw) Jinv Rz(yaw)^T, the nominal one and the one
     * this call starts from */
    double Wn[2][2], W[2][2];
    turn2(tr->jinv, cy, sy, Wn);
    turn2(warm ? tr->jinv_warm : tr->jinv, cy, sy, W);
    unsigned steps = warm ? KIN_TRACK_ITERS_WARM : KIN_TRACK_ITERS;

    kin_track_model_t md_now;
    const kin_track_model_t *md = &tr->model;
    if (md->rb != rb) {
        track_model(rb, &md_now);
        md = &md_now;
    }
    track_call_t tc;
    track_call(rb, md, &pelvis.R, tgt->sole, &tc);
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    double q[STRIDE_NUM_JOINTS] = { 0.0 }, com[3], c_prev[2] = { 0.0, 0.0 }, dp[2] = { 0.0, 0.0 };
    unsigned f = 0;
    for (unsigned it = 0; it <= steps; it++) {
        /* the last evaluation's frames go straight to the tracker (kin_tracker_fk) */
        f = track_eval(rb, &tc, &pelvis, it == steps ? q : NULL, it == steps ? tr->last_frames : fr,
                       com);
        if (it > 0u) {
            double dc[2] = { com[0] - c_prev[0], com[1] - c_prev[1] };
            broyden(W, Wn, dp, dc);
        }
        if (it == steps) {
            break;
        }
        double ex = tgt->com_m[0] - com[0], ey = tgt->com_m[1] - com[1];
        if (warm && it == 0u && fabs(ex) + fabs(ey) <= KIN_TRACK_WARM_NEAR_M) {
            steps = 1u; /* a warm start this near needs one step (kin.h) */
        }
        dp[0] = W[0][0] * ex + W[0][1] * ey;
        dp[1] = W[1][0] * ex + W[1][1] * ey;
        c_prev[0] = com[0];
        c_prev[1] = com[1];
        pelvis.p_m[0] += dp[0];
        pelvis.p_m[1] += dp[1];
    }
    if (!finite3(com) || !finite3(pelvis.p_m)) {
        /* cannot happen with finite input; kept so that no NaN ever leaves */
        tr->frames_ok = 0;
        tr->warm = 0;
        tr->stats.rejects++;
        return -EINVAL;
    }
    tr->frames_ok = 1;
    tr->last_pelvis = pelvis;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        tr->last_q_rad[j] = q[j];
    }
    /* a clean solution makes the next call warm, with this call's W (back in the yaw frame) */
    tr->warm = (f == 0u);
    if (f == 0u) {
        turn2(W, cy, -sy, tr->jinv_warm);
    }

    out->pelvis = pelvis;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        out->q_rad[j] = q[j];
    }
    for (unsigned i = 0; i < 3u; i++) {
        out->com_m[i] = com[i];
    }
    /* both finite and of metres: the squares cannot overflow, and only an error below 1e-154 m
     * would lose digits to underflow, so no hypot */
    const double ex = tgt->com_m[0] - com[0], ey = tgt->com_m[1] - com[1];
    out->com_err_m = sqrt(ex * ex + ey * ey);
    out->flags = f;
    count_flags(&tr->stats, f);

    double dw[3] = { com[0] - pelvis.p_m[0], com[1] - pelvis.p_m[1], com[2] - pelvis.p_m[2] };
    for (unsigned i = 0; i < 3u; i++) {
        tr->offset_prev_m[i] = tr->offset_m[i];
    }
    tr->have_prev = tr->have_last;
    mat_t_vec(&pelvis.R, dw, tr->offset_m);
    tr->have_last = 1;
    return 0;
}

int kin_tracker_fk(const kin_tracker_t *tr, const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], kin_leg_frames_t fr[STRIDE_NUM_LEGS])
{
    if (tr != NULL && pelvis != NULL && q_rad != NULL && fr != NULL && tr->frames_ok &&
        memcmp(pelvis, &tr->last_pelvis, sizeof *pelvis) == 0 &&
        memcmp(q_rad, tr->last_q_rad, sizeof tr->last_q_rad) == 0) {
        fr[0] = tr->last_frames[0];
        fr[1] = tr->last_frames[1];
        return 0;
    }
    return kin_legs_fk(rb, pelvis, q_rad, fr);
}

/* ---- joint rates ----------------------------------------------------------------------------- */

int kin_rates_fd(const robot_t *rb, const double q_prev_rad[STRIDE_NUM_JOINTS],
                 const double q_now_rad[STRIDE_NUM_JOINTS], double dt_s,
                 double qd_rad_s[STRIDE_NUM_JOINTS], unsigned *flags, kin_stats_t *stats)
{
    if (rb == NULL || q_prev_rad == NULL || q_now_rad == NULL || qd_rad_s == NULL ||
        !isfinite(dt_s) || !(dt_s > 0.0)) {
        if (stats != NULL) {
            stats->rejects++;
        }
        return -EINVAL;
    }
    double qd[STRIDE_NUM_JOINTS];
    unsigned f = 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_prev_rad[j]) || !isfinite(q_now_rad[j])) {
            if (stats != NULL) {
                stats->rejects++;
            }
            return -EINVAL;
        }
        double v = (q_now_rad[j] - q_prev_rad[j]) / dt_s;
        double lim = rb->joint[j].qd_max_rad_s;
        if (!isfinite(v) || v > lim || v < -lim) {
            v = clampd(isfinite(v) ? v : (v > 0.0 ? lim : -lim), -lim, lim);
            f |= KIN_FLAG_RATE;
        }
        qd[j] = v;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        qd_rad_s[j] = qd[j];
    }
    if (flags != NULL) {
        *flags = f;
    }
    if (stats != NULL && (f & KIN_FLAG_RATE)) {
        stats->rate_clamps++;
    }
    return 0;
}

/* ---- gravity model ----------------------------------------------------------------------------- */

int kin_gravity_torques(const robot_t *rb, const kin_pose_t *pelvis,
                        const double q_rad[STRIDE_NUM_JOINTS], unsigned support,
                        const double zmp_m[2], const double com_acc_mps2[3],
                        double tau_Nm[STRIDE_NUM_JOINTS])
{
    if (rb == NULL || pelvis == NULL || q_rad == NULL || zmp_m == NULL || tau_Nm == NULL ||
        support > 2u || !pose_valid(pelvis) || !isfinite(zmp_m[0]) || !isfinite(zmp_m[1]) ||
        (com_acc_mps2 != NULL && !finite3(com_acc_mps2))) {
        return -EINVAL;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_rad[j])) {
            return -EINVAL;
        }
    }
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    leg_fk_core(rb, ROBOT_LEFT, pelvis, &q_rad[0], &fr[0]);
    leg_fk_core(rb, ROBOT_RIGHT, pelvis, &q_rad[STRIDE_JOINTS_PER_LEG], &fr[1]);

    double m_all = rb->body.mass_kg;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        m_all += 2.0 * rb->leg[k].mass_kg;
    }
    const double g = STRIDE_GRAVITY_MPS2;
    double f_tot[3] = { 0.0, 0.0, m_all * g };
    if (com_acc_mps2 != NULL) {
        for (unsigned i = 0; i < 3u; i++) {
            f_tot[i] += m_all * com_acc_mps2[i];
        }
    }

    /* ground force share and point per foot */
    double share[STRIDE_NUM_LEGS], point[STRIDE_NUM_LEGS][3];
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        for (unsigned i = 0; i < 3u; i++) {
            point[l][i] = fr[l].sole.p_m[i];
        }
    }
    if (support == 0u) {
        double dx = point[1][0] - point[0][0], dy = point[1][1] - point[0][1];
        double len2 = dx * dx + dy * dy;
        double s = 0.5;
        if (len2 > 1e-12) {
            s = clampd(((zmp_m[0] - point[0][0]) * dx + (zmp_m[1] - point[0][1]) * dy) / len2,
                       0.0, 1.0);
        }
        share[0] = 1.0 - s;
        share[1] = s;
    } else {
        unsigned sl = support - 1u; /* 1 left -> 0, 2 right -> 1 */
        share[sl] = 1.0;
        share[1u - sl] = 0.0;
        point[sl][0] = zmp_m[0];
        point[sl][1] = zmp_m[1];
    }

    const double gv[3] = { 0.0, 0.0, -g };
    double tau[STRIDE_NUM_JOINTS];
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        const kin_leg_frames_t *f = &fr[l];
        double fl[3] = { share[l] * f_tot[0], share[l] * f_tot[1], share[l] * f_tot[2] };
        double mc[3] = { 0.0, 0.0, 0.0 }; /* sum of m c over the links from k down */
        double m = 0.0;
        for (unsigned kk = STRIDE_JOINTS_PER_LEG; kk-- > 0u;) {
            const robot_link_t *ln = &rb->leg[kk];
            double c[3] = { ln->com_m[0], side_y((robot_leg_t)l, ln->com_m[1]), ln->com_m[2] };
            double w[3];
            kin_rot_apply(&f->link[kk].R, c, w);
            for (unsigned i = 0; i < 3u; i++) {
                mc[i] += ln->mass_kg * (f->link[kk].p_m[i] + w[i]);
            }
            m += ln->mass_kg;
            /* moment about joint kk's origin o of the distal weights and the ground force:
             * (sum m c - m o) x g + (p - o) x F */
            const double *o = f->link[kk].p_m;
            double r_w[3], r_f[3], mw[3], mf[3], axis[3];
            for (unsigned i = 0; i < 3u; i++) {
                r_w[i] = mc[i] - m * o[i];
                r_f[i] = point[l][i] - o[i];
            }
            kin_cross(r_w, gv, mw);
            kin_cross(r_f, fl, mf);
            kin_rot_apply(&f->link[kk].R, rb->joint[robot_joint_index((robot_leg_t)l, (robot_joint_kind_t)kk)].axis,
                    axis);
            tau[l * STRIDE_JOINTS_PER_LEG + kk] =
                -(axis[0] * (mw[0] + mf[0]) + axis[1] * (mw[1] + mf[1]) + axis[2] * (mw[2] + mf[2]));
        }
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        tau_Nm[j] = tau[j];
    }
    return 0;
}
