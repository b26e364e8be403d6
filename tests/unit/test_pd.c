/* Check suite for pd.h: sign and gains against hand-computed torques, saturation at both ends,
 * non-finite inputs and bad gains. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <float.h>

#include "check_main.h"
#include "pd.h"
#include "robot.h"

/* pd_torque's torque; *err its return value, *sat its saturation flag (both preset to 99 so
 * that each must be written). */
static double pd(const pd_gains_t *g, double q_ref, double qd_ref, double q, double qd, double ff,
                 int *err, int *sat)
{
    double tau = 99.0;
    if (sat) *sat = 99;
    *err = pd_torque(g, q_ref, qd_ref, q, qd, ff, &tau, sat);
    return tau;
}

static pd_gains_t gains(double kp, double kd, double tmax)
{
    pd_gains_t g;
    g.kp_Nm_per_rad = kp;
    g.kd_Nms_per_rad = kd;
    g.tau_max_Nm = tmax;
    return g;
}

START_TEST(test_pd_sign_and_gains)
{
    pd_gains_t g = gains(100.0, 2.0, 50.0);
    int st = 99;
    int err = 99;
    /* reference ahead: positive torque; 100 * 0.1 = 10 Nm */
    ck_assert_double_eq_tol(pd(&g, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 10.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_int_eq(err, 0);
    /* reference behind: negative */
    ck_assert_double_eq_tol(pd(&g, -0.2, 0.0, 0.0, 0.0, 0.0, &err, &st), -20.0, 1e-12);
    /* the measurement ahead of the reference pulls back */
    ck_assert_double_eq_tol(pd(&g, 0.5, 0.0, 0.6, 0.0, 0.0, &err, &st), -10.0, 1e-12);
    /* damping: moving faster than the reference brakes; 2 * (1 - 3) = -4 */
    ck_assert_double_eq_tol(pd(&g, 0.0, 1.0, 0.0, 3.0, 0.0, &err, &st), -4.0, 1e-12);
    /* all terms: 100 (0.3 - 0.1) + 2 (0.5 - (-1.5)) + 7 = 20 + 4 + 7 = 31 */
    ck_assert_double_eq_tol(pd(&g, 0.3, 0.5, 0.1, -1.5, 7.0, &err, &st), 31.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_int_eq(err, 0);
    /* per-joint gains: the same error, another joint's gains */
    pd_gains_t h = gains(1000.0, 20.0, 300.0);
    /* 1000 (0.2) + 20 (2) + 7 = 247 */
    ck_assert_double_eq_tol(pd(&h, 0.3, 0.5, 0.1, -1.5, 7.0, &err, &st), 247.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_int_eq(err, 0);
    /* status pointer may be NULL */
    ck_assert_double_eq_tol(pd(&g, 0.1, 0.0, 0.0, 0.0, 0.0, &err, NULL), 10.0, 1e-12);
    /* zero gains pass the feed-forward through */
    pd_gains_t z = gains(0.0, 0.0, 50.0);
    ck_assert_double_eq_tol(pd(&z, 3.0, 3.0, 0.0, 0.0, -12.5, &err, &st), -12.5, 1e-12);
}
END_TEST

START_TEST(test_pd_saturation)
{
    pd_gains_t g = gains(1000.0, 20.0, 200.0);
    int st = 0;
    int err = 99;
    /* 1000 * 0.5 = 500 > 200 */
    ck_assert_double_eq(pd(&g, 0.5, 0.0, 0.0, 0.0, 0.0, &err, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    ck_assert_int_eq(err, 0);
    ck_assert_double_eq(pd(&g, -0.5, 0.0, 0.0, 0.0, 0.0, &err, &st), -200.0);
    ck_assert_int_eq(st, PD_SAT_LOW);
    ck_assert_int_eq(err, 0);
    /* feed-forward alone past the limit */
    ck_assert_double_eq(pd(&g, 0.0, 0.0, 0.0, 0.0, 250.0, &err, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    ck_assert_int_eq(err, 0);
    /* exactly at the limit is not saturated; just past it is */
    ck_assert_double_eq_tol(pd(&g, 0.2, 0.0, 0.0, 0.0, 0.0, &err, &st), 200.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_int_eq(err, 0);
    ck_assert_double_eq(pd(&g, 0.0, 0.0, 0.0, 10.0001, 0.0, &err, &st), -200.0);
    ck_assert_int_eq(st, PD_SAT_LOW);
    ck_assert_int_eq(err, 0);
    /* huge but finite inputs overflow to +-inf inside: still the limit */
    ck_assert_double_eq(pd(&g, DBL_MAX, 0.0, -DBL_MAX, 0.0, 0.0, &err, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    ck_assert_int_eq(err, 0);
    /* inf - inf inside (kp term +inf, kd term -inf): refused, 0 */
    pd_gains_t big = gains(DBL_MAX, DBL_MAX, 200.0);
    ck_assert_double_eq(pd(&big, 2.0, -2.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
    ck_assert_int_eq(err, -EINVAL);
    ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
    /* the table's limits saturate each joint at its own value */
    const robot_t *rb = robot_table();
    for (unsigned j = 0; j < 12u; j++) {
        pd_gains_t t = gains(rb->joint[j].kp_Nm_per_rad, rb->joint[j].kd_Nms_per_rad,
                             rb->joint[j].tau_max_Nm);
        ck_assert_double_eq(pd(&t, 10.0, 0.0, 0.0, 0.0, 0.0, &err, &st), rb->joint[j].tau_max_Nm);
        ck_assert_int_eq(st, PD_SAT_HIGH);
        ck_assert_int_eq(err, 0);
        ck_assert_double_eq(pd(&t, 0.0, -100.0, 0.0, 0.0, 0.0, &err, &st),
                            -rb->joint[j].tau_max_Nm);
        ck_assert_int_eq(st, PD_SAT_LOW);
        ck_assert_int_eq(err, 0);
    }
}
END_TEST

START_TEST(test_pd_non_finite)
{
    pd_gains_t g = gains(100.0, 2.0, 50.0);
    const double bad[3] = { NAN, INFINITY, -INFINITY };
    for (int b = 0; b < 3; b++) {
        for (int arg = 0; arg < 5; arg++) {
            double v[5] = { 0.1, 0.0, 0.0, 0.0, 0.0 };
            v[arg] = bad[b];
            int st = 0;
            int err = 99;
            double tau = pd(&g, v[0], v[1], v[2], v[3], v[4], &err, &st);
            ck_assert_double_eq(tau, 0.0);
            ck_assert_int_eq(err, -EINVAL);
            ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
        }
        for (int k = 0; k < 3; k++) {
            pd_gains_t h = g;
            if (k == 0) h.kp_Nm_per_rad = bad[b];
            if (k == 1) h.kd_Nms_per_rad = bad[b];
            if (k == 2) h.tau_max_Nm = bad[b];
            int st = 0;
            int err = 99;
            ck_assert_double_eq(pd(&h, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
            ck_assert_int_eq(err, -EINVAL);
            ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
        }
    }
    int st = 0;
    int err = 99;
    pd_gains_t n = gains(-1.0, 2.0, 50.0);
    ck_assert_double_eq(pd(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
    ck_assert_int_eq(err, -EINVAL);
    ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
    n = gains(1.0, -2.0, 50.0);
    ck_assert_double_eq(pd(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
    ck_assert_int_eq(err, -EINVAL);
    ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
    n = gains(1.0, 2.0, 0.0);
    ck_assert_double_eq(pd(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
    ck_assert_int_eq(err, -EINVAL);
    ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
    ck_assert_double_eq(pd(NULL, 0.1, 0.0, 0.0, 0.0, 0.0, &err, &st), 0.0);
    ck_assert_int_eq(pd_torque(&g, 0.1, 0.0, 0.0, 0.0, 0.0, NULL, &st), -EINVAL);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_int_eq(err, -EINVAL);
    ck_assert_int_eq(st, PD_OK); /* an error is not a saturation */
}
END_TEST

static Suite *pd_suite(void)
{
    Suite *s = suite_create("pd");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_pd_sign_and_gains);
    tcase_add_test(tc, test_pd_saturation);
    tcase_add_test(tc, test_pd_non_finite);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(pd_suite)
