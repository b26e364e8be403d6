/* Foot clearance with libccd: distances between boxes worked out by hand. */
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
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(footsep_suite)
