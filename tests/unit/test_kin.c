/* Check suite for kin.h: leg FK against an independent chain of 4x4 transforms (Rodrigues
 * rotations about the robot table's joint axes), FK(IK) identity over a grid of poses, clamps,
 * NaN rejection, whole-body COM and COM tracking. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check_main.h"
#include "kin.h"
#include "robot.h"

/* ---- an independent forward kinematics: homogeneous transforms --------------------------- */

typedef struct {
    double m[4][4];
} tf_t;

static tf_t tf_mul(tf_t a, tf_t b)
{
    tf_t c;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++) {
                s += a.m[i][k] * b.m[k][j];
            }
            c.m[i][j] = s;
        }
    }
    return c;
}

static tf_t tf_trans(double x, double y, double z)
{
    tf_t t;
    memset(&t, 0, sizeof t);
    for (int i = 0; i < 4; i++) {
        t.m[i][i] = 1.0;
    }
    t.m[0][3] = x;
    t.m[1][3] = y;
    t.m[2][3] = z;
    return t;
}

/* Rotation by angle q about unit axis u (Rodrigues: I + sin q K + (1 - cos q) K^2). */
static tf_t tf_rot(const double u[3], double q)
{
    double K[3][3] = { { 0.0, -u[2], u[1] }, { u[2], 0.0, -u[0] }, { -u[1], u[0], 0.0 } };
    tf_t t = tf_trans(0.0, 0.0, 0.0);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            double k2 = 0.0;
            for (int k = 0; k < 3; k++) {
                k2 += K[i][k] * K[k][j];
            }
            t.m[i][j] += sin(q) * K[i][j] + (1.0 - cos(q)) * k2;
        }
    }
    return t;
}

static tf_t tf_of_pose(const kin_pose_t *p)
{
    tf_t t = tf_trans(p->p_m[0], p->p_m[1], p->p_m[2]);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            t.m[i][j] = p->R.m[i][j];
        }
    }
    return t;
}

/* Reference frames of leg l: out[k] the frame of link k, out[6] the sole. */
static void ref_leg_fk(const robot_t *rb, int l, const kin_pose_t *pelvis, const double q[6],
                       tf_t out[7])
{
    const robot_joint_t *j = &rb->joint[l * 6];
    double ys = (l == 0) ? 1.0 : -1.0;
    tf_t t = tf_mul(tf_of_pose(pelvis),
                    tf_trans(rb->hip_offset_m[l][0], rb->hip_offset_m[l][1], rb->hip_offset_m[l][2]));
    t = tf_mul(t, tf_rot(j[0].axis, q[0]));
    out[0] = t;
    t = tf_mul(t, tf_rot(j[1].axis, q[1]));
    out[1] = t;
    t = tf_mul(t, tf_rot(j[2].axis, q[2]));
    out[2] = t;
    t = tf_mul(t, tf_trans(0.0, 0.0, -rb->thigh_m));
    t = tf_mul(t, tf_rot(j[3].axis, q[3]));
    out[3] = t;
    t = tf_mul(t, tf_trans(0.0, 0.0, -rb->shank_m));
    t = tf_mul(t, tf_rot(j[4].axis, q[4]));
    out[4] = t;
    t = tf_mul(t, tf_rot(j[5].axis, q[5]));
    out[5] = t;
    out[6] = tf_mul(t, tf_trans(rb->sole_offset_m[0], ys * rb->sole_offset_m[1], -rb->ankle_to_sole_m));
}

/* Reference whole-body COM from the reference FK. */
static void ref_com(const robot_t *rb, const kin_pose_t *pelvis, const double q[12], double com[3])
{
    tf_t tp = tf_of_pose(pelvis);
    double m = rb->body.mass_kg, acc[3];
    for (int i = 0; i < 3; i++) {
        acc[i] = rb->body.mass_kg * (tp.m[i][3] + tp.m[i][0] * rb->body.com_m[0] +
                                     tp.m[i][1] * rb->body.com_m[1] + tp.m[i][2] * rb->body.com_m[2]);
    }
    for (int l = 0; l < 2; l++) {
        tf_t fr[7];
        ref_leg_fk(rb, l, pelvis, &q[l * 6], fr);
        double ys = (l == 0) ? 1.0 : -1.0;
        for (int k = 0; k < 6; k++) {
            const robot_link_t *ln = &rb->leg[k];
            double c[3] = { ln->com_m[0], ys * ln->com_m[1], ln->com_m[2] };
            for (int i = 0; i < 3; i++) {
                acc[i] += ln->mass_kg * (fr[k].m[i][3] + fr[k].m[i][0] * c[0] +
                                         fr[k].m[i][1] * c[1] + fr[k].m[i][2] * c[2]);
            }
            m += ln->mass_kg;
        }
    }
    for (int i = 0; i < 3; i++) {
        com[i] = acc[i] / m;
    }
}

/* Rotation Rz(yaw) Ry(pitch) Rx(roll) built from the reference rotations. */
static void ref_rpy(double roll, double pitch, double yaw, kin_rot_t *R)
{
    const double ex[3] = { 1, 0, 0 }, ey[3] = { 0, 1, 0 }, ez[3] = { 0, 0, 1 };
    tf_t t = tf_mul(tf_mul(tf_rot(ez, yaw), tf_rot(ey, pitch)), tf_rot(ex, roll));
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            R->m[i][j] = t.m[i][j];
        }
    }
}

static void make_pose(kin_pose_t *p, double x, double y, double z, double roll, double pitch,
                      double yaw)
{
    p->p_m[0] = x;
    p->p_m[1] = y;
    p->p_m[2] = z;
    ref_rpy(roll, pitch, yaw, &p->R);
}

/* Largest position / rotation difference between a transform and a pose. */
static double tf_pos_err(tf_t t, const kin_pose_t *p)
{
    double e = 0.0;
    for (int i = 0; i < 3; i++) {
        e = fmax(e, fabs(t.m[i][3] - p->p_m[i]));
    }
    return e;
}

static double tf_rot_err(tf_t t, const kin_pose_t *p)
{
    double e = 0.0;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            e = fmax(e, fabs(t.m[i][j] - p->R.m[i][j]));
        }
    }
    return e;
}

static kin_pose_t stand_pelvis(const robot_t *rb)
{
    kin_pose_t p;
    make_pose(&p, 0.0, 0.0, rb->stand_pelvis_z_m, 0.0, 0.0, 0.0);
    return p;
}

/* ---- tests --------------------------------------------------------------------------------- */

START_TEST(test_fk_matches_reference)
{
    const robot_t *rb = robot_table();
    /* deterministic pseudo-random angles inside the limits, pelvis tilted and turned */
    unsigned seed = 12345u;
    double worst_p = 0.0, worst_r = 0.0;
    for (int n = 0; n < 200; n++) {
        kin_pose_t pelvis;
        double u[6];
        for (int k = 0; k < 6; k++) {
            seed = seed * 1103515245u + 12345u;
            u[k] = (double)((seed >> 8) & 0xFFFFu) / 65535.0;
        }
        make_pose(&pelvis, 0.3 * u[0] - 0.1, 0.2 * u[1], 0.5 + 0.2 * u[2], 0.4 * u[3] - 0.2,
                  0.4 * u[4] - 0.2, 2.0 * u[5] - 1.0);
        for (int l = 0; l < 2; l++) {
            double q[6];
            for (int k = 0; k < 6; k++) {
                seed = seed * 1103515245u + 12345u;
                double v = (double)((seed >> 8) & 0xFFFFu) / 65535.0;
                const robot_joint_t *jt = &rb->joint[l * 6 + k];
                q[k] = jt->q_min_rad + v * (jt->q_max_rad - jt->q_min_rad);
            }
            kin_leg_frames_t fr;
            tf_t ref[7];
            ck_assert_int_eq(kin_leg_fk(rb, (robot_leg_t)l, &pelvis, q, &fr), 0);
            ref_leg_fk(rb, l, &pelvis, q, ref);
            for (int k = 0; k < 6; k++) {
                worst_p = fmax(worst_p, tf_pos_err(ref[k], &fr.link[k]));
                worst_r = fmax(worst_r, tf_rot_err(ref[k], &fr.link[k]));
            }
            worst_p = fmax(worst_p, tf_pos_err(ref[6], &fr.sole));
            worst_r = fmax(worst_r, tf_rot_err(ref[6], &fr.sole));
        }
    }
    printf("kin: FK vs reference transforms: %.2e m, %.2e\n", worst_p, worst_r);
    ck_assert_double_le(worst_p, 1e-12);
    ck_assert_double_le(worst_r, 1e-12);
}
END_TEST

/* The walking posture by hand: feet flat, each sole w = stand_foot_y - hip_offset_y outside its
 * hip and h = stand_pelvis_z - 0.11 below it (ankle height), so the leg lies in a plane rolled
 * by phi = atan(w / h) at the hip (and back by -phi at the ankle, keeping the foot flat), its
 * hip-ankle distance d = sqrt(h^2 + w^2); in that plane thigh and shank make the angle
 * a = acos(d / 0.6) with the hip-ankle line: hip pitch = ankle pitch = -a, knee 2a. */
START_TEST(test_ik_walking_posture_by_hand)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis = stand_pelvis(rb), sole;
    double h = rb->stand_pelvis_z_m - 0.11;
    double w = rb->stand_foot_y_m - 0.06; /* hips at +-0.06 m (half the 0.12 m pelvis) */
    double phi = atan2(w, h);
    double a = acos(sqrt(h * h + w * w) / 0.6);
    /* the table's soles are 3 cm outside the hips: the legs really are rolled */
    ck_assert_double_eq_tol(w, 0.03, 1e-12);
    for (int l = 0; l < 2; l++) {
        double side = l == 0 ? 1.0 : -1.0;
        make_pose(&sole, 0.0, side * rb->stand_foot_y_m, 0.0, 0.0, 0.0, 0.0);
        double q[6];
        unsigned flags = 99u;
        ck_assert_int_eq(kin_leg_ik(rb, (robot_leg_t)l, &pelvis, &sole, q, &flags, NULL), 0);
        ck_assert_uint_eq(flags, 0u);
        ck_assert_double_eq_tol(q[0], 0.0, 1e-12);
        /* rolled outward at the hip (+x roll swings the foot to +y), back at the ankle */
        ck_assert_double_eq_tol(q[1], side * phi, 1e-12);
        ck_assert_double_eq_tol(q[2], -a, 1e-12);
        ck_assert_double_eq_tol(q[3], 2.0 * a, 1e-12);
        ck_assert_double_eq_tol(q[4], -a, 1e-12);
        ck_assert_double_eq_tol(q[5], -side * phi, 1e-12);
        ck_assert_double_eq_tol(q[3], rb->stand_knee_rad, 1e-12);
    }
    /* foot 0.1 m to the left of the hip, pelvis unchanged: hip roll = ankle roll magnitude
     * atan(0.1 / 0.55) with opposite signs (parallel-link legs keep the foot flat) */
    make_pose(&sole, 0.0, 0.16, 0.0, 0.0, 0.0, 0.0);
    double q[6];
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &sole, q, NULL, NULL), 0);
    ck_assert_double_eq_tol(q[1], atan2(0.1, 0.55), 1e-12);
    ck_assert_double_eq_tol(q[5], -atan2(0.1, 0.55), 1e-12);
    ck_assert_double_eq_tol(q[3], 2.0 * acos(sqrt(0.55 * 0.55 + 0.01) / 0.6), 1e-12);
}
END_TEST

START_TEST(test_fk_ik_identity_grid)
{
    const robot_t *rb = robot_table();
    const double xs[] = { -0.15, -0.07, 0.0, 0.07, 0.15 };
    const double ys[] = { 0.0, 0.04, 0.08, 0.12 }; /* 0.06 = under the hip */
    const double zs[] = { 0.0, 0.04, 0.10 };
    const double yaws[] = { -0.6, -0.2, 0.0, 0.3, 0.6 };
    const double tilts[] = { -0.1, 0.0, 0.1 };
    double worst_p = 0.0, worst_r = 0.0;
    unsigned n = 0;
    for (unsigned a = 0; a < 5u; a++)
    for (unsigned b = 0; b < 4u; b++)
    for (unsigned c = 0; c < 3u; c++)
    for (unsigned d = 0; d < 5u; d++)
    for (unsigned e = 0; e < 3u; e++)
    for (int l = 0; l < 2; l++) {
        kin_pose_t pelvis, sole;
        double side = (l == 0) ? 1.0 : -1.0;
        /* pelvis rolled / pitched, the foot rolled the other way and pitched half */
        make_pose(&pelvis, 0.0, 0.0, rb->stand_pelvis_z_m, tilts[e], -tilts[e], 0.1);
        make_pose(&sole, xs[a], side * ys[b], zs[c], -0.5 * tilts[e], 0.5 * tilts[e], yaws[d]);
        double q[6];
        unsigned flags = 0;
        kin_stats_t st;
        memset(&st, 0, sizeof st);
        ck_assert_int_eq(kin_leg_ik(rb, (robot_leg_t)l, &pelvis, &sole, q, &flags, &st), 0);
        ck_assert_msg(flags == 0u, "pose %u %u %u %u %u leg %d flagged %u", a, b, c, d, e, l, flags);
        tf_t ref[7];
        ref_leg_fk(rb, l, &pelvis, q, ref);
        worst_p = fmax(worst_p, tf_pos_err(ref[6], &sole));
        worst_r = fmax(worst_r, tf_rot_err(ref[6], &sole));
        kin_leg_frames_t fr;
        ck_assert_int_eq(kin_leg_fk(rb, (robot_leg_t)l, &pelvis, q, &fr), 0);
        worst_p = fmax(worst_p, tf_pos_err(tf_of_pose(&fr.sole), &sole));
        worst_r = fmax(worst_r, tf_rot_err(tf_of_pose(&fr.sole), &sole));
        n++;
    }
    printf("kin: FK(IK) over %u poses: %.2e m, %.2e (rotation entries)\n", n, worst_p, worst_r);
    ck_assert_uint_eq(n, 1800u);
    ck_assert_double_le(worst_p, 1e-9);
    ck_assert_double_le(worst_r, 1e-9);
}
END_TEST

/* IK(FK(q)) = q for angles inside the limits (the solution branch is the table's). */
START_TEST(test_ik_fk_joint_identity)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis;
    make_pose(&pelvis, 0.02, -0.01, 0.65, 0.05, -0.08, 0.3);
    const double qs[][6] = {
        { 0.0, 0.0, -0.41, 0.82, -0.41, 0.0 },
        { 0.3, 0.1, -0.7, 1.2, -0.3, -0.1 },
        { -0.5, -0.3, 0.2, 0.4, -0.6, 0.3 },
        { 0.7, 0.45, -1.4, 2.0, -0.9, -0.45 },
        { -0.1, 0.2, 0.5, 0.3, 0.7, 0.2 },
    };
    for (unsigned n = 0; n < sizeof qs / sizeof qs[0]; n++) {
        for (int l = 0; l < 2; l++) {
            tf_t ref[7];
            ref_leg_fk(rb, l, &pelvis, qs[n], ref);
            kin_pose_t sole;
            for (int i = 0; i < 3; i++) {
                sole.p_m[i] = ref[6].m[i][3];
                for (int j = 0; j < 3; j++) {
                    sole.R.m[i][j] = ref[6].m[i][j];
                }
            }
            double q[6];
            unsigned flags = 7u;
            ck_assert_int_eq(kin_leg_ik(rb, (robot_leg_t)l, &pelvis, &sole, q, &flags, NULL), 0);
            ck_assert_uint_eq(flags, 0u);
            for (int k = 0; k < 6; k++) {
                ck_assert_double_eq_tol(q[k], qs[n][k], 1e-9);
            }
        }
    }
}
END_TEST

static int all_finite(const double *v, unsigned n)
{
    for (unsigned i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

START_TEST(test_ik_unreachable_clamped)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis = stand_pelvis(rb), sole;
    kin_stats_t st;
    memset(&st, 0, sizeof st);
    double q[6];
    unsigned flags = 0;

    /* 1 m below the hip: stretched to max_hip_ankle_m, straight down */
    make_pose(&sole, 0.0, 0.06, rb->stand_pelvis_z_m - 1.0 - 0.11, 0.0, 0.0, 0.0);
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &sole, q, &flags, &st), 0);
    ck_assert(all_finite(q, 6));
    ck_assert_uint_ne(flags & KIN_FLAG_REACH, 0u);
    ck_assert_uint_eq(st.reach_clamps, 1u);
    ck_assert_double_eq_tol(q[3], 2.0 * acos(rb->max_hip_ankle_m / 0.6), 1e-12);
    tf_t ref[7];
    ref_leg_fk(rb, 0, &pelvis, q, ref);
    /* the ankle is max_hip_ankle_m straight under the hip */
    ck_assert_double_eq_tol(ref[4].m[0][3], 0.0, 1e-12);
    ck_assert_double_eq_tol(ref[4].m[1][3], 0.06, 1e-12);
    ck_assert_double_eq_tol(ref[4].m[2][3], rb->stand_pelvis_z_m - rb->max_hip_ankle_m, 1e-12);

    /* far forward and sideways: on the hip-target line, at max reach */
    make_pose(&sole, 0.5, 0.3, 0.0, 0.0, 0.0, 0.0);
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &sole, q, &flags, &st), 0);
    ck_assert(all_finite(q, 6));
    ck_assert_uint_ne(flags & KIN_FLAG_REACH, 0u);
    ck_assert_uint_eq(st.reach_clamps, 2u);

    /* the ankle on the hip itself: degenerate direction, still finite and flagged */
    make_pose(&sole, 0.0, 0.06, rb->stand_pelvis_z_m - 0.11, 0.0, 0.0, 0.0);
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &sole, q, &flags, &st), 0);
    ck_assert(all_finite(q, 6));
    ck_assert_uint_ne(flags & KIN_FLAG_REACH, 0u);
    ck_assert_double_le(q[3], rb->joint[3].q_max_rad);

    /* foot turned past the hip yaw limit: yaw clamped to it */
    uint32_t limits_before = st.limit_clamps;
    make_pose(&sole, 0.0, -0.06, 0.0, 0.0, 0.0, -1.2);
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_RIGHT, &pelvis, &sole, q, &flags, &st), 0);
    ck_assert(all_finite(q, 6));
    ck_assert_uint_eq(flags, KIN_FLAG_LIMIT);
    ck_assert_double_eq(q[0], rb->joint[6].q_min_rad);
    ck_assert_uint_eq(st.limit_clamps, limits_before + 1u);
    ck_assert_uint_eq(st.reach_clamps, 3u);

    /* every angle stays within its limits for wild targets */
    for (int n = 0; n < 50; n++) {
        make_pose(&sole, -1.0 + 0.04 * n, 0.5 - 0.02 * n, -0.5 + 0.02 * n, 0.1 * n, -0.05 * n,
                  0.13 * n);
        for (int l = 0; l < 2; l++) {
            ck_assert_int_eq(kin_leg_ik(rb, (robot_leg_t)l, &pelvis, &sole, q, &flags, &st), 0);
            for (int k = 0; k < 6; k++) {
                ck_assert(isfinite(q[k]));
                ck_assert_double_ge(q[k], rb->joint[l * 6 + k].q_min_rad);
                ck_assert_double_le(q[k], rb->joint[l * 6 + k].q_max_rad);
            }
        }
    }
}
END_TEST

/* The rotation check refuses a non-finite (or overflowing) value in any one of the nine
 * entries, of the pelvis and of the sole, and accepts the rotation itself. */
START_TEST(test_rotation_check_every_entry)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis = stand_pelvis(rb), sole;
    make_pose(&sole, 0.01, 0.06, 0.0, 0.02, -0.03, 0.2);
    const double badv[4] = { NAN, INFINITY, -INFINITY, 1e200 };
    double q[6];
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &sole, q, NULL, NULL), 0);
    for (unsigned i = 0; i < 3u; i++) {
        for (unsigned j = 0; j < 3u; j++) {
            for (unsigned v = 0; v < 4u; v++) {
                kin_pose_t bp = pelvis, bs = sole;
                bp.R.m[i][j] = badv[v];
                bs.R.m[i][j] = badv[v];
                ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &bp, &sole, q, NULL, NULL), -EINVAL);
                ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &bs, q, NULL, NULL), -EINVAL);
                kin_leg_frames_t fr;
                ck_assert_int_eq(kin_leg_fk(rb, ROBOT_LEFT, &bp, q, &fr), -EINVAL);
            }
        }
    }
}
END_TEST

START_TEST(test_ik_rejects_bad_input)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis = stand_pelvis(rb), sole;
    make_pose(&sole, 0.0, 0.06, 0.0, 0.0, 0.0, 0.0);
    kin_stats_t st;
    memset(&st, 0, sizeof st);
    double q[6] = { 1, 2, 3, 4, 5, 6 };
    unsigned flags = 42u;

    kin_pose_t bad = sole;
    bad.p_m[2] = NAN;
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &bad, q, &flags, &st), -EINVAL);
    bad = pelvis;
    bad.R.m[1][1] = INFINITY;
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &bad, &sole, q, &flags, &st), -EINVAL);
    bad = sole;
    bad.R.m[0][0] = 2.0; /* not a rotation */
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &bad, q, &flags, &st), -EINVAL);
    bad = sole;
    bad.R.m[2][2] = -1.0; /* a reflection */
    bad.R.m[1][1] = 1.0;
    bad.R.m[0][0] = 1.0;
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, &pelvis, &bad, q, &flags, &st), -EINVAL);
    ck_assert_int_eq(kin_leg_ik(rb, (robot_leg_t)2, &pelvis, &sole, q, &flags, &st), -EINVAL);
    ck_assert_int_eq(kin_leg_ik(rb, ROBOT_LEFT, NULL, &sole, q, &flags, &st), -EINVAL);
    ck_assert_uint_eq(st.rejects, 6u);
    for (int k = 0; k < 6; k++) {
        ck_assert_double_eq(q[k], (double)(k + 1)); /* the last good output stays */
    }
    ck_assert_uint_eq(flags, 42u);

    double qn[6] = { 0, 0, NAN, 0, 0, 0 };
    kin_leg_frames_t fr;
    ck_assert_int_eq(kin_leg_fk(rb, ROBOT_LEFT, &pelvis, qn, &fr), -EINVAL);
    double q12[12] = { 0 }, com[3] = { 7, 8, 9 };
    q12[11] = NAN;
    ck_assert_int_eq(kin_body_com(rb, &pelvis, q12, com), -EINVAL);
    ck_assert_double_eq(com[0], 7.0);
}
END_TEST

START_TEST(test_body_com_matches_reference)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis;
    make_pose(&pelvis, 0.1, -0.05, 0.63, 0.05, 0.1, 0.7);
    double q[12] = { 0.1, 0.2, -0.5, 0.9, -0.3, -0.1, -0.2, -0.1, -0.3, 0.6, -0.4, 0.15 };
    double c[3], r[3];
    ck_assert_int_eq(kin_body_com(rb, &pelvis, q, c), 0);
    ref_com(rb, &pelvis, q, r);
    for (int i = 0; i < 3; i++) {
        ck_assert_double_eq_tol(c[i], r[i], 1e-12);
    }
}
END_TEST

/* A target set: COM anywhere between and around the feet, steps of various lengths and turns. */
typedef struct {
    double lx, ly, lyaw, rx, ry, ryaw, rz, cx, cy, yaw;
} track_case_t;

static const track_case_t track_cases[] = {
    { 0.0, 0.06, 0.0, 0.0, -0.06, 0.0, 0.0, 0.0, 0.0, 0.0 },
    { 0.0, 0.06, 0.0, 0.0, -0.06, 0.0, 0.0, 0.03, 0.05, 0.0 },
    { 0.15, 0.06, 0.0, -0.15, -0.06, 0.0, 0.0, 0.0, -0.04, 0.0 },
    { 0.15, 0.06, 0.0, -0.05, -0.06, 0.0, 0.06, 0.08, 0.05, 0.0 },   /* right foot swinging */
    { 0.1, 0.1, 0.31, -0.05, -0.05, 0.0, 0.03, 0.02, 0.03, 0.16 },    /* turning */
    { 1.0, 2.0, 1.0, 1.1, 1.85, 1.3, 0.0, 1.05, 1.9, 1.15 },          /* far from the origin */
    { -0.12, 0.07, -0.3, 0.1, -0.07, -0.2, 0.05, -0.01, -0.05, -0.25 },
};

START_TEST(test_track_converges)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    double worst = 0.0, worst_ref = 0.0;
    for (unsigned n = 0; n < sizeof track_cases / sizeof track_cases[0]; n++) {
        const track_case_t *k = &track_cases[n];
        kin_track_target_t t;
        t.com_m[0] = k->cx;
        t.com_m[1] = k->cy;
        if (n == 5u) {
            t.com_m[0] = k->cx;
        }
        t.pelvis_z_m = rb->stand_pelvis_z_m;
        t.pelvis_rpy_rad[0] = 0.0;
        t.pelvis_rpy_rad[1] = 0.0;
        t.pelvis_rpy_rad[2] = k->yaw;
        make_pose(&t.sole[0], k->lx, k->ly, 0.0, 0.0, 0.0, k->lyaw);
        make_pose(&t.sole[1], k->rx, k->ry, k->rz, 0.0, 0.0, k->ryaw);
        kin_tracker_reset(&tr); /* cold start each time: the hard case */
        kin_track_solution_t s;
        ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
        ck_assert_msg(s.flags == 0u, "case %u flagged %u", n, s.flags);
        worst = fmax(worst, s.com_err_m);
        /* independent check: the reference COM of the returned pelvis and angles */
        double r[3];
        ref_com(rb, &s.pelvis, s.q_rad, r);
        double e = hypot(r[0] - k->cx, r[1] - k->cy);
        worst_ref = fmax(worst_ref, e);
        ck_assert_double_eq_tol(s.pelvis.p_m[2], rb->stand_pelvis_z_m, 1e-15);
        /* and the feet are where they were asked to be */
        for (int l = 0; l < 2; l++) {
            tf_t fr[7];
            ref_leg_fk(rb, l, &s.pelvis, &s.q_rad[l * 6], fr);
            ck_assert_double_le(tf_pos_err(fr[6], &t.sole[l]), 1e-9);
            ck_assert_double_le(tf_rot_err(fr[6], &t.sole[l]), 1e-9);
        }
    }
    printf("kin: COM tracking, cold start, %u iterations: worst |COM - target| %.2e m "
           "(reference COM %.2e m)\n", KIN_TRACK_ITERS, worst, worst_ref);
    ck_assert_double_le(worst, 1e-4);
    ck_assert_double_le(worst_ref, 1e-4);
}
END_TEST


/* A tilted pelvis (roll, pitch) is held as given while the COM is tracked. */
START_TEST(test_track_tilted_pelvis)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    kin_track_target_t t;
    t.com_m[0] = 0.04;
    t.com_m[1] = -0.02;
    t.pelvis_z_m = 0.64;
    t.pelvis_rpy_rad[0] = 0.06;
    t.pelvis_rpy_rad[1] = -0.08;
    t.pelvis_rpy_rad[2] = 0.2;
    make_pose(&t.sole[0], 0.1, 0.08, 0.0, 0.0, 0.0, 0.25);
    make_pose(&t.sole[1], -0.05, -0.06, 0.02, 0.0, 0.0, 0.1);
    kin_track_solution_t s;
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    ck_assert_uint_eq(s.flags, 0u);
    kin_rot_t R;
    ref_rpy(0.06, -0.08, 0.2, &R);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            ck_assert_double_eq_tol(s.pelvis.R.m[i][j], R.m[i][j], 1e-12);
        }
    }
    double r[3];
    ref_com(rb, &s.pelvis, s.q_rad, r);
    ck_assert_double_le(hypot(r[0] - 0.04, r[1] + 0.02), 1e-4);
    ck_assert_double_eq_tol(s.pelvis.p_m[2], 0.64, 1e-15);
}
END_TEST

/* A walk-like tracking target: COM (cx, cy), upright pelvis at the table's height turned by
 * yaw, the left sole flat at (0.05, 0.06), the right (swing) sole at (sx, -0.06, sz) turned by
 * yaw too. */
static void sweep_target(const robot_t *rb, double cx, double cy, double yaw, double sx, double sz,
                         kin_track_target_t *t)
{
    t->com_m[0] = cx;
    t->com_m[1] = cy;
    t->pelvis_z_m = rb->stand_pelvis_z_m;
    t->pelvis_rpy_rad[0] = 0.0;
    t->pelvis_rpy_rad[1] = 0.0;
    t->pelvis_rpy_rad[2] = yaw;
    make_pose(&t->sole[0], 0.05, 0.06, 0.0, 0.0, 0.0, 0.0);
    make_pose(&t->sole[1], sx, -0.06, sz, 0.0, 0.0, yaw);
}

/* A walk-like sweep: the COM moves 1 mm per call, a foot swings; warm starts. */
START_TEST(test_track_warm_sweep)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    double worst = 0.0;
    kin_track_solution_t s;
    for (int i = 0; i <= 400; i++) {
        double ph = i / 400.0;
        kin_track_target_t t;
        sweep_target(rb, -0.05 + 0.2 * ph, 0.04 * sin(2.0 * 3.14159265358979 * ph), 0.3 * ph,
                     -0.1 + 0.3 * ph, 0.05 * sin(3.14159265358979 * ph), &t);
        ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
        ck_assert_uint_eq(s.flags, 0u);
        worst = fmax(worst, s.com_err_m);
    }
    printf("kin: COM tracking, warm sweep of 401 targets: worst %.2e m\n", worst);
    ck_assert_double_le(worst, 1e-5);
    /* a jump while warm (the COM 2 cm, the swing foot 5 cm and 0.1 rad in one call): the warm
     * call's two steps with the refined Jacobian still land within the warm bound */
    kin_track_target_t t;
    sweep_target(rb, 0.17, 0.02, 0.3, 0.25, 0.05, &t);
    make_pose(&t.sole[1], 0.25, -0.06, 0.05, 0.0, 0.0, 0.4); /* the swing foot turned further */
    ck_assert(tr.warm);
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    ck_assert_uint_eq(s.flags, 0u);
    printf("kin: COM tracking, warm call after a 2 cm / 5 cm jump: %.2e m\n", s.com_err_m);
    ck_assert_double_le(s.com_err_m, 1e-5);
}
END_TEST

/* A finer walk-like sweep (the COM 0.2 mm per call, as a 1 kHz walk's; a foot swings and
 * turns): warm calls from the extrapolated offset, most of them within KIN_TRACK_WARM_NEAR_M and
 * so of one step. Every solution's COM, from the test's own FK of its angles, is on the target;
 * a reset tracker gives the fresh tracker's solution bit for bit (no extrapolation left over). */
START_TEST(test_track_warm_fine_sweep)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr, fresh;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    double worst = 0.0;
    kin_track_solution_t s, s2;
    kin_track_target_t t;
    for (int i = 0; i <= 1000; i++) {
        double ph = i / 1000.0;
        sweep_target(rb, -0.05 + 0.2 * ph, 0.03 * sin(2.0 * 3.14159265358979 * ph), 0.2 * ph,
                     -0.1 + 0.25 * ph, 0.04 * sin(3.14159265358979 * ph), &t);
        ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
        ck_assert_uint_eq(s.flags, 0u);
        double r[3];
        ref_com(rb, &s.pelvis, s.q_rad, r);
        worst = fmax(worst, hypot(r[0] - t.com_m[0], r[1] - t.com_m[1]));
    }
    printf("kin: COM tracking, fine warm sweep of 1001 targets: worst reference |COM - target| %.2e m\n",
           worst);
    ck_assert_double_le(worst, 1e-7);
    ck_assert_int_eq(kin_tracker_init(&fresh, rb), 0);
    kin_tracker_reset(&tr);
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    ck_assert_int_eq(kin_track_com(&fresh, rb, &t, &s2), 0);
    ck_assert_mem_eq(s.q_rad, s2.q_rad, sizeof s.q_rad);
    ck_assert_mem_eq(&s.pelvis, &s2.pelvis, sizeof s.pelvis);
    /* and the second call of each, warm from one solution (no extrapolation yet), too */
    t.com_m[0] += 2e-4;
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    ck_assert_int_eq(kin_track_com(&fresh, rb, &t, &s2), 0);
    ck_assert_mem_eq(s.q_rad, s2.q_rad, sizeof s.q_rad);
}
END_TEST

START_TEST(test_track_rejects_and_clamps)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    kin_track_target_t t;
    memset(&t, 0, sizeof t);
    t.pelvis_z_m = rb->stand_pelvis_z_m;
    make_pose(&t.sole[0], 0.0, 0.06, 0.0, 0.0, 0.0, 0.0);
    make_pose(&t.sole[1], 0.0, -0.06, 0.0, 0.0, 0.0, 0.0);
    kin_track_solution_t s, keep;
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    keep = s;

    kin_track_target_t b = t;
    b.com_m[0] = NAN;
    ck_assert_int_eq(kin_track_com(&tr, rb, &b, &s), -EINVAL);
    b = t;
    b.pelvis_rpy_rad[2] = INFINITY;
    ck_assert_int_eq(kin_track_com(&tr, rb, &b, &s), -EINVAL);
    b = t;
    b.sole[1].R.m[0][1] = 0.5;
    ck_assert_int_eq(kin_track_com(&tr, rb, &b, &s), -EINVAL);
    ck_assert_uint_eq(tr.stats.rejects, 3u);
    ck_assert(tr.warm); /* refused input changes nothing: still warm from the good solution */
    /* out untouched (fields compared: the struct has padding) */
    ck_assert_mem_eq(s.q_rad, keep.q_rad, sizeof s.q_rad);
    ck_assert_mem_eq(s.pelvis.p_m, keep.pelvis.p_m, sizeof s.pelvis.p_m);
    ck_assert_mem_eq(&s.pelvis.R, &keep.pelvis.R, sizeof s.pelvis.R);
    ck_assert_mem_eq(s.com_m, keep.com_m, sizeof s.com_m);
    ck_assert_uint_eq(s.flags, keep.flags);

    /* the COM 1 m ahead of the feet: legs stretched, flagged, counted, finite */
    b = t;
    b.com_m[0] = 1.0;
    ck_assert_int_eq(kin_track_com(&tr, rb, &b, &s), 0);
    ck_assert_uint_ne(s.flags & KIN_FLAG_REACH, 0u);
    ck_assert_uint_eq(tr.stats.reach_clamps, 1u);
    ck_assert(!tr.warm); /* a flagged solution makes the next call cold */
    ck_assert(all_finite(s.q_rad, 12));
    ck_assert(all_finite(s.pelvis.p_m, 3));
    ck_assert(all_finite(s.com_m, 3));
    /* and the tracker recovers on the next good target */
    ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
    ck_assert_uint_eq(s.flags, 0u);
    ck_assert_double_le(s.com_err_m, 1e-4);
}
END_TEST

START_TEST(test_rates_fd)
{
    const robot_t *rb = robot_table();
    double a[12], b[12], qd[12];
    for (int j = 0; j < 12; j++) {
        a[j] = 0.1 * j;
        b[j] = a[j] + 0.001 * (j - 5); /* (j - 5) rad/s at 1 ms */
    }
    unsigned flags = 9u;
    kin_stats_t st;
    memset(&st, 0, sizeof st);
    ck_assert_int_eq(kin_rates_fd(rb, a, b, 0.001, qd, &flags, &st), 0);
    ck_assert_uint_eq(flags, 0u);
    for (int j = 0; j < 12; j++) {
        ck_assert_double_eq_tol(qd[j], (double)(j - 5), 1e-9);
    }
    b[3] = a[3] + 1.0; /* 1000 rad/s: clamped */
    b[4] = a[4] - 1.0;
    ck_assert_int_eq(kin_rates_fd(rb, a, b, 0.001, qd, &flags, &st), 0);
    ck_assert_uint_eq(flags, KIN_FLAG_RATE);
    ck_assert_double_eq(qd[3], rb->joint[3].qd_max_rad_s);
    ck_assert_double_eq(qd[4], -rb->joint[4].qd_max_rad_s);
    ck_assert_uint_eq(st.rate_clamps, 1u);
    double keep[12];
    memcpy(keep, qd, sizeof keep);
    ck_assert_int_eq(kin_rates_fd(rb, a, b, 0.0, qd, &flags, &st), -EINVAL);
    ck_assert_int_eq(kin_rates_fd(rb, a, b, NAN, qd, &flags, &st), -EINVAL);
    b[7] = NAN;
    ck_assert_int_eq(kin_rates_fd(rb, a, b, 0.001, qd, &flags, &st), -EINVAL);
    ck_assert_uint_eq(st.rejects, 3u);
    ck_assert_mem_eq(qd, keep, sizeof keep);
}
END_TEST


/* The gravity model against virtual work: with the pelvis held, the holding torques are the
 * gradient of V(q) = sum m_i g z_i - sum_l F_l . p_l(q) (p_l a point fixed in foot l where its
 * ground force acts), taken by central differences of the reference FK. */
static double ref_potential(const robot_t *rb, const kin_pose_t *pelvis, const double q[12],
                            double F[2][3], double p_local[2][3])
{
    double V = 0.0;
    for (int l = 0; l < 2; l++) {
        tf_t fr[7];
        ref_leg_fk(rb, l, pelvis, &q[l * 6], fr);
        double ys = (l == 0) ? 1.0 : -1.0;
        for (int k = 0; k < 6; k++) {
            const robot_link_t *ln = &rb->leg[k];
            double c[3] = { ln->com_m[0], ys * ln->com_m[1], ln->com_m[2] };
            double z = fr[k].m[2][3] + fr[k].m[2][0] * c[0] + fr[k].m[2][1] * c[1] +
                       fr[k].m[2][2] * c[2];
            V += ln->mass_kg * 9.80665 * z;
        }
        for (int i = 0; i < 3; i++) {
            double pw = fr[5].m[i][3] + fr[5].m[i][0] * p_local[l][0] +
                        fr[5].m[i][1] * p_local[l][1] + fr[5].m[i][2] * p_local[l][2];
            V -= F[l][i] * pw;
        }
    }
    return V;
}

/* p_local: the world point w expressed in foot l's frame at q */
static void foot_local(const robot_t *rb, const kin_pose_t *pelvis, const double q[12], int l,
                       const double w[3], double out[3])
{
    tf_t fr[7];
    ref_leg_fk(rb, l, pelvis, &q[l * 6], fr);
    double d[3] = { w[0] - fr[5].m[0][3], w[1] - fr[5].m[1][3], w[2] - fr[5].m[2][3] };
    for (int i = 0; i < 3; i++) {
        out[i] = fr[5].m[0][i] * d[0] + fr[5].m[1][i] * d[1] + fr[5].m[2][i] * d[2];
    }
}

START_TEST(test_gravity_virtual_work)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis;
    make_pose(&pelvis, 0.03, 0.01, 0.65, 0.04, -0.03, 0.2);
    const double q[12] = { 0.1, 0.05, -0.5, 0.9, -0.35, -0.04, 0.15, -0.02, -0.2, 0.6, -0.4, 0.03 };
    const double M = 56.0, g = 9.80665;
    for (int c = 0; c < 4; c++) {
        unsigned support = (c == 3) ? 0u : (unsigned)(c % 3);
        const double acc[3] = { 0.8, -0.5, 0.3 };
        const double *accp = (c == 3) ? acc : NULL;
        double sole[2][3];
        for (int l = 0; l < 2; l++) {
            tf_t fr[7];
            ref_leg_fk(rb, l, &pelvis, &q[l * 6], fr);
            for (int i = 0; i < 3; i++) {
                sole[l][i] = fr[6].m[i][3];
            }
        }
        double zmp[2];
        double F[2][3] = { { 0 } }, pw[2][3];
        double Ft[3] = { accp ? M * acc[0] : 0.0, accp ? M * acc[1] : 0.0,
                         M * g + (accp ? M * acc[2] : 0.0) };
        if (support == 0u) {
            /* 30% of the way from the left sole centre to the right one, plus an offset
             * perpendicular to the segment (ignored by the split) */
            double dx = sole[1][0] - sole[0][0], dy = sole[1][1] - sole[0][1];
            zmp[0] = sole[0][0] + 0.3 * dx - 0.02 * dy;
            zmp[1] = sole[0][1] + 0.3 * dy + 0.02 * dx;
            for (int i = 0; i < 3; i++) {
                F[0][i] = 0.7 * Ft[i];
                F[1][i] = 0.3 * Ft[i];
                pw[0][i] = sole[0][i];
                pw[1][i] = sole[1][i];
            }
        } else {
            int sl = (int)support - 1;
            zmp[0] = sole[sl][0] + 0.03;
            zmp[1] = sole[sl][1] - 0.01;
            for (int i = 0; i < 3; i++) {
                F[sl][i] = Ft[i];
                pw[sl][i] = sole[sl][i];
                pw[1 - sl][i] = sole[1 - sl][i];
            }
            pw[sl][0] = zmp[0];
            pw[sl][1] = zmp[1];
        }
        double pl[2][3];
        foot_local(rb, &pelvis, q, 0, pw[0], pl[0]);
        foot_local(rb, &pelvis, q, 1, pw[1], pl[1]);
        double tau[12];
        ck_assert_int_eq(kin_gravity_torques(rb, &pelvis, q, support, zmp, accp, tau), 0);
        for (int j = 0; j < 12; j++) {
            double qp[12], qm[12];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            const double h = 1e-6;
            qp[j] += h;
            qm[j] -= h;
            double grad = (ref_potential(rb, &pelvis, qp, F, pl) - ref_potential(rb, &pelvis, qm, F, pl)) /
                          (2.0 * h);
            ck_assert_msg(fabs(tau[j] - grad) < 1e-5, "case %d joint %d: %g vs %g", c, j, tau[j], grad);
        }
    }
}
END_TEST

/* Standing on the left leg in the walking posture, ZMP under the ankle: the knee must push
 * the bend open (negative) by about the weight above it times the horizontal lever of the
 * knee from the ankle (0.3 sin a); the unloaded right knee only holds its shank and foot. */
START_TEST(test_gravity_walking_posture)
{
    const robot_t *rb = robot_table();
    kin_pose_t pelvis;
    make_pose(&pelvis, 0.0, 0.0, rb->stand_pelvis_z_m, 0.0, 0.0, 0.0);
    double a = 0.5 * rb->stand_knee_rad;
    double q[12] = { 0, 0, -a, 2 * a, -a, 0, 0, 0, -a, 2 * a, -a, 0 };
    double zmp[2] = { 0.0, 0.06 };
    double tau[12];
    ck_assert_int_eq(kin_gravity_torques(rb, &pelvis, q, 1u, zmp, NULL, tau), 0);
    /* left knee: ground force 56 g at lever 0.3 sin a, less the shank's and foot's own weight
     * (shank COM at lever 0.15 sin a, ankle and foot at 0.3 sin a from the knee) */
    double g = 9.80665, lv = 0.3 * sin(a);
    double expect = -(56.0 * g * lv - 4.0 * g * 0.5 * lv - 6.0 * g * lv);
    ck_assert_double_eq_tol(tau[3], expect, 1e-9);
    /* right knee, unloaded: holds the shank (COM 0.15 sin a behind... the knee) and foot */
    ck_assert_double_eq_tol(tau[9], 4.0 * g * 0.5 * lv + 6.0 * g * lv, 1e-9);
    /* the ZMP right under the ankle: no ankle pitch / roll torque from the ground, only the
     * foot's own weight, which sits straight under the ankle: zero */
    ck_assert_double_eq_tol(tau[4], 0.0, 1e-9);
    ck_assert_double_eq_tol(tau[5], 0.0, 1e-9);

    double bad[2] = { NAN, 0.0 }, keep[12];
    memcpy(keep, tau, sizeof keep);
    ck_assert_int_eq(kin_gravity_torques(rb, &pelvis, q, 1u, bad, NULL, tau), -EINVAL);
    ck_assert_int_eq(kin_gravity_torques(rb, &pelvis, q, 3u, zmp, NULL, tau), -EINVAL);
    ck_assert_mem_eq(tau, keep, sizeof keep);
}
END_TEST

/* Another table: link COMs off their joints in ways the walking table has not (the hip links'
 * off their axes, the ankle pitch link's on its axis): tracking still puts the reference COM on
 * the target, cold and warm. */
START_TEST(test_track_other_table)
{
    robot_t rb2 = *robot_table();
    const robot_t *rb = &rb2;
    rb2.leg[0].com_m[0] = 0.01;
    rb2.leg[1].com_m[0] = 0.015;
    rb2.leg[1].com_m[1] = 0.01;
    rb2.leg[1].com_m[2] = -0.02;
    rb2.leg[4].com_m[1] = 0.01;
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    double worst = 0.0;
    for (unsigned n = 0; n < 5u; n++) {
        const track_case_t *k = &track_cases[n];
        kin_track_target_t t;
        t.com_m[0] = k->cx;
        t.com_m[1] = k->cy;
        t.pelvis_z_m = rb->stand_pelvis_z_m;
        t.pelvis_rpy_rad[0] = 0.0;
        t.pelvis_rpy_rad[1] = 0.0;
        t.pelvis_rpy_rad[2] = k->yaw;
        make_pose(&t.sole[0], k->lx, k->ly, 0.0, 0.0, 0.0, k->lyaw);
        make_pose(&t.sole[1], k->rx, k->ry, k->rz, 0.0, 0.0, k->ryaw);
        for (int pass = 0; pass < 2; pass++) { /* cold, then warm on the same target */
            if (pass == 0) {
                kin_tracker_reset(&tr);
            }
            kin_track_solution_t s;
            ck_assert_int_eq(kin_track_com(&tr, rb, &t, &s), 0);
            ck_assert_uint_eq(s.flags, 0u);
            double r[3];
            ref_com(rb, &s.pelvis, s.q_rad, r);
            worst = fmax(worst, hypot(r[0] - k->cx, r[1] - k->cy));
            ck_assert_double_le(fabs(hypot(r[0] - k->cx, r[1] - k->cy) - s.com_err_m), 1e-12);
        }
    }
    printf("kin: COM tracking, another table's masses: worst reference |COM - target| %.2e m\n", worst);
    ck_assert_double_le(worst, 1e-6);
}
END_TEST

/* Worst difference between the frames of both legs and the reference chain for (pelvis, q). */
static double frames_vs_ref(const robot_t *rb, const kin_pose_t *pelvis, const double q[12],
                            const kin_leg_frames_t fr[2])
{
    double e = 0.0;
    for (int l = 0; l < 2; l++) {
        tf_t ref[7];
        ref_leg_fk(rb, l, pelvis, &q[l * 6], ref);
        for (int k = 0; k < 6; k++) {
            e = fmax(e, fmax(tf_pos_err(ref[k], &fr[l].link[k]), tf_rot_err(ref[k], &fr[l].link[k])));
        }
        e = fmax(e, fmax(tf_pos_err(ref[6], &fr[l].sole), tf_rot_err(ref[6], &fr[l].sole)));
    }
    return e;
}

/* kin_tracker_fk: the frames of the tracker's last solution are the reference chain's for its
 * pelvis and angles, in the plain, the reach-clamped and the limit-clamped case; any other
 * posture gets kin_legs_fk's; bad input is refused. */
START_TEST(test_tracker_fk)
{
    const robot_t *rb = robot_table();
    kin_tracker_t tr;
    ck_assert_int_eq(kin_tracker_init(&tr, rb), 0);
    kin_track_target_t t;
    kin_track_solution_t s;
    kin_leg_frames_t fr[2], fk[2], keep[2];
    memset(&t, 0, sizeof t);
    t.pelvis_z_m = rb->stand_pelvis_z_m;
    t.pelvis_rpy_rad[2] = 0.16;
    make_pose(&t.sole[0], 0.1, 0.1, 0.0, 0.0, 0.0, 0.31);
    make_pose(&t.sole[1], -0.05, -0.05, 0.03, 0.0, 0.0, 0.0);
    t.com_m[0] = 0.02;
    t.com_m[1] = 0.03;
    /* 0: plain, 1: the right sole 10 cm below the floor (reach clamped), 2: the left sole
     * turned 1 rad (hip yaw clamped), 3: the COM 1 m ahead (both) */
    for (int c = 0; c < 4; c++) {
        kin_track_target_t b = t;
        if (c == 1) {
            b.sole[1].p_m[2] = -0.1;
        } else if (c == 3) {
            b.com_m[0] = 1.0;
        } else if (c == 2) {
            make_pose(&b.sole[0], 0.0, 0.09, 0.0, 0.0, 0.0, 1.0);
        }
        ck_assert_int_eq(kin_track_com(&tr, rb, &b, &s), 0);
        if (c == 1) {
            ck_assert_uint_eq(s.flags, KIN_FLAG_REACH);
        } else if (c == 2) {
            ck_assert_uint_eq(s.flags, KIN_FLAG_LIMIT);
        } else if (c == 3) {
            ck_assert_uint_eq(s.flags, KIN_FLAG_REACH | KIN_FLAG_LIMIT);
        } else {
            ck_assert_uint_eq(s.flags, 0u);
        }
        ck_assert_int_eq(kin_tracker_fk(&tr, rb, &s.pelvis, s.q_rad, fr), 0);
        ck_assert_double_le(frames_vs_ref(rb, &s.pelvis, s.q_rad, fr), 1e-12);
        ck_assert_int_eq(kin_legs_fk(rb, &s.pelvis, s.q_rad, fk), 0);
        ck_assert_double_le(frames_vs_ref(rb, &s.pelvis, s.q_rad, fk), 1e-12);
    }
    /* another posture: FK's frames exactly */
    double q[12];
    memcpy(q, s.q_rad, sizeof q);
    q[3] += 0.01;
    ck_assert_int_eq(kin_tracker_fk(&tr, rb, &s.pelvis, q, fr), 0);
    ck_assert_int_eq(kin_legs_fk(rb, &s.pelvis, q, fk), 0);
    ck_assert_mem_eq(fr, fk, sizeof fr);
    /* after a reset the tracker has no solution: FK again */
    kin_tracker_reset(&tr);
    ck_assert_int_eq(kin_tracker_fk(&tr, rb, &s.pelvis, s.q_rad, fr), 0);
    ck_assert_int_eq(kin_legs_fk(rb, &s.pelvis, s.q_rad, fk), 0);
    ck_assert_mem_eq(fr, fk, sizeof fr);
    /* bad input: refused, fr untouched */
    memcpy(keep, fr, sizeof keep);
    q[7] = NAN;
    ck_assert_int_eq(kin_tracker_fk(&tr, rb, &s.pelvis, q, fr), -EINVAL);
    ck_assert_int_eq(kin_tracker_fk(&tr, rb, NULL, s.q_rad, fr), -EINVAL);
    kin_pose_t bad = s.pelvis;
    bad.R.m[1][0] += 0.2;
    ck_assert_int_eq(kin_tracker_fk(&tr, rb, &bad, s.q_rad, fr), -EINVAL);
    ck_assert_mem_eq(fr, keep, sizeof fr);
}
END_TEST

static Suite *kin_suite(void)
{
    Suite *s = suite_create("kin");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_fk_matches_reference);
    tcase_add_test(tc, test_ik_walking_posture_by_hand);
    tcase_add_test(tc, test_fk_ik_identity_grid);
    tcase_add_test(tc, test_ik_fk_joint_identity);
    tcase_add_test(tc, test_ik_unreachable_clamped);
    tcase_add_test(tc, test_ik_rejects_bad_input);
    tcase_add_test(tc, test_rotation_check_every_entry);
    tcase_add_test(tc, test_body_com_matches_reference);
    tcase_add_test(tc, test_track_converges);
    tcase_add_test(tc, test_track_warm_sweep);
    tcase_add_test(tc, test_track_warm_fine_sweep);
    tcase_add_test(tc, test_track_tilted_pelvis);
    tcase_add_test(tc, test_track_rejects_and_clamps);
    tcase_add_test(tc, test_tracker_fk);
    tcase_add_test(tc, test_track_other_table);
    tcase_add_test(tc, test_rates_fd);
    tcase_add_test(tc, test_gravity_virtual_work);
    tcase_add_test(tc, test_gravity_walking_posture);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(kin_suite)
