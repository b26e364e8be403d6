/* Foot clearance: distances between boxes worked out by hand, and the closed form against
 * libccd's bisection (an independent method) on random poses. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "sim_footsep.h"

static sim_box_t box_at(double x, double y, double z, double yaw, double sx, double sy, double sz)
{
    sim_box_t b;
    double c = cos(yaw), s = sin(yaw);
    double R[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    b.c_m[0] = x;
    b.c_m[1] = y;
    b.c_m[2] = z;
    memcpy(b.R, R, sizeof R);
    b.size_m[0] = sx;
    b.size_m[1] = sy;
    b.size_m[2] = sz;
    return b;
}

START_TEST(test_face_gap)
{
    /* two feet 0.21 x 0.10 x 0.06 side by side, centres 0.12 apart: gap 0.12 - 0.10 = 0.02 */
    sim_box_t a = box_at(0, 0.06, 0.03, 0, 0.21, 0.10, 0.06), b = box_at(0, -0.06, 0.03, 0, 0.21, 0.10, 0.06);
    double d = 1.0;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, 0.02, 1e-6);
    ck_assert_int_eq(sim_footsep(&b, &a, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, 0.02, 1e-6);
}
END_TEST

START_TEST(test_edge_and_corner)
{
    /* unit cubes: offset (2, 2, 0) -> edges 1 x 1 apart in x and y: sqrt(2) */
    sim_box_t a = box_at(0, 0, 0, 0, 1, 1, 1), b = box_at(2, 2, 0, 0, 1, 1, 1);
    double d = 0;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, sqrt(2.0), 1e-6);
    /* offset (2, 2, 2): corners sqrt(3) apart */
    b = box_at(2, 2, 2, 0, 1, 1, 1);
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, sqrt(3.0), 1e-6);
}
END_TEST

START_TEST(test_rotated)
{
    /* a cube turned 45 deg about z at x = 2: its nearest edge at x = 2 - sqrt(2)/2, the other
     * cube's face at x = 0.5 */
    sim_box_t a = box_at(0, 0, 0, 0, 1, 1, 1), b = box_at(2, 0, 0, 0.78539816339744831, 1, 1, 1);
    double d = 0;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, 1.5 - sqrt(2.0) / 2.0, 1e-6);
}
END_TEST

START_TEST(test_overlap_negative)
{
    /* unit cubes 0.9 apart in x overlap 0.1 */
    sim_box_t a = box_at(0, 0, 0, 0, 1, 1, 1), b = box_at(0.9, 0.05, 0.02, 0, 1, 1, 1);
    double d = 0;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
    ck_assert_double_eq_tol(d, -0.1, 1e-4);
}
END_TEST

/* A rotation from yaw, pitch, roll (z-y-x), row-major. */
static void rot_zyx(double yaw, double pitch, double roll, double R[9])
{
    double cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
           sr = sin(roll);
    double M[9] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
                   sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
                   -sp,     cp * sr,                cp * cr};
    memcpy(R, M, sizeof M);
}

static double lcg_uniform(unsigned long *st, double lo, double hi)
{
    *st = (*st * 6364136223846793005ul + 1442695040888963407ul) & 0xfffffffffffffffful;
    return lo + (hi - lo) * (double)(*st >> 11) / 9007199254740992.0;
}

START_TEST(test_closed_form_matches_ccd)
{
    /* two feet 0.21 x 0.10 x 0.06 in 2000 random poses: centres within 0.3 m, any yaw, pitch and
     * roll up to 0.5 rad (a swing foot's worst), so apart and overlapping both occur */
    unsigned long st = 12345u;
    unsigned apart = 0, overlap = 0;
    for (unsigned n = 0; n < 2000u; ++n) {
        sim_box_t a = box_at(0, 0, 0.03, 0, 0.21, 0.10, 0.06), b;
        b = box_at(lcg_uniform(&st, -0.3, 0.3), lcg_uniform(&st, -0.3, 0.3),
                   lcg_uniform(&st, -0.05, 0.15), 0, 0.21, 0.10, 0.06);
        rot_zyx(lcg_uniform(&st, -3.2, 3.2), lcg_uniform(&st, -0.5, 0.5),
                lcg_uniform(&st, -0.5, 0.5), b.R);
        rot_zyx(lcg_uniform(&st, -0.3, 0.3), lcg_uniform(&st, -0.2, 0.2), 0.0, a.R);
        double d = NAN, ref = NAN;
        ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), 0);
        ck_assert_int_eq(sim_footsep_ccd(&a, &b, 1e-7, &ref), 0);
        ck_assert_msg(fabs(d - ref) < 2e-6, "pose %u: closed form %.9f, libccd %.9f", n, d, ref);
        if (ref > 0.0) apart++;
        else overlap++;
    }
    ck_assert_uint_gt(apart, 500u);
    ck_assert_uint_gt(overlap, 50u);
}
END_TEST

START_TEST(test_bad_input)
{
    sim_box_t a = box_at(0, 0, 0, 0, 1, 1, 1), b = box_at(2, 0, 0, 0, 1, 1, 1);
    double d = 42.0;
    b.c_m[1] = NAN;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), -EINVAL);
    b = box_at(2, 0, 0, 0, 1, 0, 1);
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), -EINVAL);
    b = box_at(2, 0, 0, 0, 1, 1, 1);
    b.R[4] = INFINITY;
    ck_assert_int_eq(sim_footsep(&a, &b, 1e-7, &d), -EINVAL);
    b = box_at(2, 0, 0, 0, 1, 1, 1);
    ck_assert_int_eq(sim_footsep(&a, &b, 0.0, &d), -EINVAL);
    ck_assert_int_eq(sim_footsep(&a, &b, NAN, &d), -EINVAL);
    ck_assert_double_eq(d, 42.0);
}
END_TEST

static Suite *footsep_suite(void)
{
    Suite *s = suite_create("sim_footsep");
    TCase *tc = tcase_create("ccd");
    tcase_add_test(tc, test_face_gap);
    tcase_add_test(tc, test_edge_and_corner);
    tcase_add_test(tc, test_rotated);
    tcase_add_test(tc, test_overlap_negative);
    tcase_add_test(tc, test_closed_form_matches_ccd);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(footsep_suite)
