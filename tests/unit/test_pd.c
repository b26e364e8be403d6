/* Check suite for pd.h: sign and gains against hand-computed torques, saturation at both ends,
 * non-finite inputs and bad gains. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <float.h>

#include "check_main.h"
#include "pd.h"
#include "robot.h"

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
    /* reference ahead: positive torque; 100 * 0.1 = 10 Nm */
    ck_assert_double_eq_tol(pd_torque(&g, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 10.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    /* reference behind: negative */
    ck_assert_double_eq_tol(pd_torque(&g, -0.2, 0.0, 0.0, 0.0, 0.0, &st), -20.0, 1e-12);
    /* the measurement ahead of the reference pulls back */
    ck_assert_double_eq_tol(pd_torque(&g, 0.5, 0.0, 0.6, 0.0, 0.0, &st), -10.0, 1e-12);
    /* damping: moving faster than the reference brakes; 2 * (1 - 3) = -4 */
    ck_assert_double_eq_tol(pd_torque(&g, 0.0, 1.0, 0.0, 3.0, 0.0, &st), -4.0, 1e-12);
    /* all terms: 100 (0.3 - 0.1) + 2 (0.5 - (-1.5)) + 7 = 20 + 4 + 7 = 31 */
    ck_assert_double_eq_tol(pd_torque(&g, 0.3, 0.5, 0.1, -1.5, 7.0, &st), 31.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    /* per-joint gains: the same error, another joint's gains */
    pd_gains_t h = gains(1000.0, 20.0, 300.0);
    /* 1000 (0.2) + 20 (2) + 7 = 247 */
    ck_assert_double_eq_tol(pd_torque(&h, 0.3, 0.5, 0.1, -1.5, 7.0, &st), 247.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    /* status pointer may be NULL */
    ck_assert_double_eq_tol(pd_torque(&g, 0.1, 0.0, 0.0, 0.0, 0.0, NULL), 10.0, 1e-12);
    /* zero gains pass the feed-forward through */
    pd_gains_t z = gains(0.0, 0.0, 50.0);
    ck_assert_double_eq_tol(pd_torque(&z, 3.0, 3.0, 0.0, 0.0, -12.5, &st), -12.5, 1e-12);
}
END_TEST

START_TEST(test_pd_saturation)
{
    pd_gains_t g = gains(1000.0, 20.0, 200.0);
    int st = 0;
    /* 1000 * 0.5 = 500 > 200 */
    ck_assert_double_eq(pd_torque(&g, 0.5, 0.0, 0.0, 0.0, 0.0, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    ck_assert_double_eq(pd_torque(&g, -0.5, 0.0, 0.0, 0.0, 0.0, &st), -200.0);
    ck_assert_int_eq(st, PD_SAT_LOW);
    /* feed-forward alone past the limit */
    ck_assert_double_eq(pd_torque(&g, 0.0, 0.0, 0.0, 0.0, 250.0, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    /* exactly at the limit is not saturated; just past it is */
    ck_assert_double_eq_tol(pd_torque(&g, 0.2, 0.0, 0.0, 0.0, 0.0, &st), 200.0, 1e-12);
    ck_assert_int_eq(st, PD_OK);
    ck_assert_double_eq(pd_torque(&g, 0.0, 0.0, 0.0, 10.0001, 0.0, &st), -200.0);
    ck_assert_int_eq(st, PD_SAT_LOW);
    /* huge but finite inputs overflow to +-inf inside: still the limit */
    ck_assert_double_eq(pd_torque(&g, DBL_MAX, 0.0, -DBL_MAX, 0.0, 0.0, &st), 200.0);
    ck_assert_int_eq(st, PD_SAT_HIGH);
    /* inf - inf inside (kp term +inf, kd term -inf): refused, 0 */
    pd_gains_t big = gains(DBL_MAX, DBL_MAX, 200.0);
    ck_assert_double_eq(pd_torque(&big, 2.0, -2.0, 0.0, 0.0, 0.0, &st), 0.0);
    ck_assert_int_eq(st, -EINVAL);
    /* the table's limits saturate each joint at its own value */
    const robot_t *rb = robot_table();
    for (unsigned j = 0; j < 12u; j++) {
        pd_gains_t t = gains(rb->joint[j].kp_Nm_per_rad, rb->joint[j].kd_Nms_per_rad,
                             rb->joint[j].tau_max_Nm);
        ck_assert_double_eq(pd_torque(&t, 10.0, 0.0, 0.0, 0.0, 0.0, &st), rb->joint[j].tau_max_Nm);
        ck_assert_int_eq(st, PD_SAT_HIGH);
        ck_assert_double_eq(pd_torque(&t, 0.0, -100.0, 0.0, 0.0, 0.0, &st),
                            -rb->joint[j].tau_max_Nm);
        ck_assert_int_eq(st, PD_SAT_LOW);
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
            double tau = pd_torque(&g, v[0], v[1], v[2], v[3], v[4], &st);
            ck_assert_double_eq(tau, 0.0);
            ck_assert_int_eq(st, -EINVAL);
        }
        for (int k = 0; k < 3; k++) {
            pd_gains_t h = g;
            if (k == 0) h.kp_Nm_per_rad = bad[b];
            if (k == 1) h.kd_Nms_per_rad = bad[b];
            if (k == 2) h.tau_max_Nm = bad[b];
            int st = 0;
            ck_assert_double_eq(pd_torque(&h, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 0.0);
            ck_assert_int_eq(st, -EINVAL);
        }
    }
    int st = 0;
    pd_gains_t n = gains(-1.0, 2.0, 50.0);
    ck_assert_double_eq(pd_torque(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 0.0);
    ck_assert_int_eq(st, -EINVAL);
    n = gains(1.0, -2.0, 50.0);
    ck_assert_double_eq(pd_torque(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 0.0);
    ck_assert_int_eq(st, -EINVAL);
    n = gains(1.0, 2.0, 0.0);
    ck_assert_double_eq(pd_torque(&n, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 0.0);
    ck_assert_int_eq(st, -EINVAL);
    ck_assert_double_eq(pd_torque(NULL, 0.1, 0.0, 0.0, 0.0, 0.0, &st), 0.0);
    ck_assert_int_eq(st, -EINVAL);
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
