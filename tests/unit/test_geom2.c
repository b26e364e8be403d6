/* Check suite for geom2.h: the orientation test against hand-computed values, and the convex
 * hull of two feet's corners against hulls drawn by hand (feet side by side: the four outer
 * corners, the inner ones and the collinear edge points dropped; one foot ahead: six corners),
 * counter-clockwise from the lowest-x (then lowest-y) point, every corner inside or on it. */
#include <check.h>

#include "check_main.h"
#include "geom2.h"

/* The corners of the rectangle [x0, x1] x [y0, y1] into c[0..4), in the order given. */
static void rect(double x0, double x1, double y0, double y1, double c[4][2])
{
    c[0][0] = x0; c[0][1] = y0;
    c[1][0] = x1; c[1][1] = y1;
    c[2][0] = x1; c[2][1] = y0;
    c[3][0] = x0; c[3][1] = y1;
}

static void two_feet(double a[4][2], double b[4][2], double pt[8][2])
{
    unsigned i;
    for (i = 0; i < 4u; i++) {
        pt[i][0] = a[i][0];
        pt[i][1] = a[i][1];
        pt[4u + i][0] = b[i][0];
        pt[4u + i][1] = b[i][1];
    }
}

START_TEST(test_geom2_cross)
{
    const double o[2] = {0.0, 0.0}, a[2] = {1.0, 0.0}, up[2] = {0.0, 1.0}, down[2] = {0.0, -1.0};
    const double on[2] = {2.0, 0.0};
    const double o2[2] = {1.0, 1.0}, a2[2] = {3.0, 1.0}, b2[2] = {1.0, 4.0};
    ck_assert_double_eq_tol(geom2_cross(o, a, up), 1.0, 1e-15);    /* counter-clockwise */
    ck_assert_double_eq_tol(geom2_cross(o, a, down), -1.0, 1e-15); /* clockwise */
    ck_assert_double_eq_tol(geom2_cross(o, a, on), 0.0, 1e-15);    /* collinear */
    ck_assert_double_eq_tol(geom2_cross(o2, a2, b2), 6.0, 1e-15);  /* (2, 0) x (0, 3) */
}
END_TEST

/* Feet side by side, 0.2 x 0.1 m, soles 0.08 m apart: the hull is the outer rectangle. */
START_TEST(test_geom2_hull_side_by_side)
{
    static const double want[4][2] = {{-0.1, -0.14}, {0.1, -0.14}, {0.1, 0.14}, {-0.1, 0.14}};
    double l[4][2], r[4][2], pt[8][2], h[16][2];
    unsigned n, i;
    rect(-0.1, 0.1, 0.04, 0.14, l);
    rect(-0.1, 0.1, -0.14, -0.04, r);
    two_feet(l, r, pt);
    n = geom2_hull8(pt, h);
    ck_assert_uint_eq(n, 4u);
    for (i = 0; i < 4u; i++) {
        ck_assert_double_eq_tol(h[i][0], want[i][0], 1e-15);
        ck_assert_double_eq_tol(h[i][1], want[i][1], 1e-15);
    }
}
END_TEST

/* The left foot 0.2 m ahead: six corners (the inner corners of the step are inside). */
START_TEST(test_geom2_hull_staggered)
{
    static const double want[6][2] = {{-0.1, -0.14}, {0.1, -0.14}, {0.3, 0.04},
                                      {0.3, 0.14},   {0.1, 0.14},  {-0.1, -0.04}};
    double l[4][2], r[4][2], pt[8][2], h[16][2];
    unsigned n, i, j;
    rect(0.1, 0.3, 0.04, 0.14, l);
    rect(-0.1, 0.1, -0.14, -0.04, r);
    two_feet(l, r, pt);
    n = geom2_hull8(pt, h);
    ck_assert_uint_eq(n, 6u);
    for (i = 0; i < 6u; i++) {
        ck_assert_double_eq_tol(h[i][0], want[i][0], 1e-15);
        ck_assert_double_eq_tol(h[i][1], want[i][1], 1e-15);
    }
    /* every corner inside or on every edge, and pt sorted by x, then y */
    for (i = 0; i < n; i++)
        for (j = 0; j < 8u; j++) ck_assert(geom2_cross(h[i], h[(i + 1u) % n], pt[j]) >= -1e-15);
    for (j = 1; j < 8u; j++)
        ck_assert(pt[j - 1u][0] < pt[j][0] ||
                  (!(pt[j - 1u][0] > pt[j][0]) && !(pt[j - 1u][1] > pt[j][1])));
}
END_TEST

/* A foot turned 45 degrees (a diamond around (0, 0.2), half-diagonal 0.1) beside a square one
 * ([-0.05, 0.05]^2): the diamond's lower corner and the square's upper corners are inside, the
 * hull has five corners. */
START_TEST(test_geom2_hull_turned)
{
    double d[4][2] = {{0.0, 0.1}, {0.1, 0.2}, {0.0, 0.3}, {-0.1, 0.2}}, s[4][2], pt[8][2];
    double h[16][2];
    static const double want[5][2] = {
        {-0.1, 0.2}, {-0.05, -0.05}, {0.05, -0.05}, {0.1, 0.2}, {0.0, 0.3}};
    unsigned n, i;
    rect(-0.05, 0.05, -0.05, 0.05, s);
    two_feet(d, s, pt);
    n = geom2_hull8(pt, h);
    ck_assert_uint_eq(n, 5u);
    for (i = 0; i < 5u; i++) {
        ck_assert_double_eq_tol(h[i][0], want[i][0], 1e-15);
        ck_assert_double_eq_tol(h[i][1], want[i][1], 1e-15);
    }
}
END_TEST

static Suite *geom2_suite(void)
{
    Suite *s = suite_create("geom2");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_geom2_cross);
    tcase_add_test(tc, test_geom2_hull_side_by_side);
    tcase_add_test(tc, test_geom2_hull_staggered);
    tcase_add_test(tc, test_geom2_hull_turned);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(geom2_suite)
