/* Check suite: the 3D-LIPM (firmware/core/lipm.h).
 *
 * Goldens come from an independent method: a classical RK4 integration of the equations of
 * motion ((20)-(21), the ZMP-offset form, and the inclined-plane dynamics (12)-(13) solved for
 * the accelerations at every stage) at 1e-5 s, and brute-force scans of the rotated energy. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "lipm.h"
#include "stride_config.h"

#define TP 3.14159265358979323846
#define ZC 0.542
#define G STRIDE_GRAVITY_MPS2
#define H 1e-5

static double tc(void)
{
    return sqrt(ZC / G);
}

/* RK4 of x'' = w2 (x - p0 - pv t) for both axes; state s = {x, y, vx, vy}. */
static void deriv(double w2, double t, const double s[4], const double p0[2], const double pv[2],
                  double d[4])
{
    d[0] = s[2];
    d[1] = s[3];
    d[2] = w2 * (s[0] - p0[0] - pv[0] * t);
    d[3] = w2 * (s[1] - p0[1] - pv[1] * t);
}

static void rk4(double w2, double t_end, double s[4], const double p0[2], const double pv[2])
{
    long n = lround(t_end / H), i;
    for (i = 0; i < n; i++) {
        double t = (double)i * H, k1[4], k2[4], k3[4], k4[4], u[4];
        int j;
        deriv(w2, t, s, p0, pv, k1);
        for (j = 0; j < 4; j++) u[j] = s[j] + 0.5 * H * k1[j];
        deriv(w2, t + 0.5 * H, u, p0, pv, k2);
        for (j = 0; j < 4; j++) u[j] = s[j] + 0.5 * H * k2[j];
        deriv(w2, t + 0.5 * H, u, p0, pv, k3);
        for (j = 0; j < 4; j++) u[j] = s[j] + H * k3[j];
        deriv(w2, t + H, u, p0, pv, k4);
        for (j = 0; j < 4; j++) s[j] += H / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
}

static void rel_eq(double got, double want, double rel)
{
    double tol = rel * fmax(fabs(want), 1e-3);
    ck_assert_msg(fabs(got - want) <= tol, "got %.15g want %.15g (tol %.3g)", got, want, tol);
}

START_TEST(time_constant)
{
    double t = -1.0;
    ck_assert_int_eq(lipm_time_constant(ZC, G, &t), 0);
    ck_assert_double_eq_tol(t * t * G, ZC, 1e-15);
    t = 7.0;
    ck_assert_int_eq(lipm_time_constant(0.0, G, &t), -EINVAL);
    ck_assert_int_eq(lipm_time_constant(-0.5, G, &t), -EINVAL);
    ck_assert_int_eq(lipm_time_constant(NAN, G, &t), -EINVAL);
    ck_assert_int_eq(lipm_time_constant(INFINITY, G, &t), -EINVAL);
    ck_assert_int_eq(lipm_time_constant(ZC, 0.0, &t), -EINVAL);
    ck_assert_double_eq(t, 7.0);
}
END_TEST

START_TEST(propagation_matches_rk4)
{
    /* several starts, 1 s each, relative 1e-9 */
    static const double starts[3][4] = {
        {-0.08, 0.05, 0.45, -0.12}, {0.02, -0.04, -0.1, 0.3}, {0.0, 0.06, 0.6, 0.0}};
    const double zero[2] = {0.0, 0.0};
    int i;
    for (i = 0; i < 3; i++) {
        double s[4];
        lipm_state_t s0, s1;
        memcpy(s, starts[i], sizeof s);
        s0.x_m = s[0];
        s0.y_m = s[1];
        s0.vx_mps = s[2];
        s0.vy_mps = s[3];
        rk4(1.0 / (tc() * tc()), 1.0, s, zero, zero);
        ck_assert_int_eq(lipm_propagate(tc(), 1.0, &s0, &s1), 0);
        rel_eq(s1.x_m, s[0], 1e-9);
        rel_eq(s1.y_m, s[1], 1e-9);
        rel_eq(s1.vx_mps, s[2], 1e-9);
        rel_eq(s1.vy_mps, s[3], 1e-9);
    }
}
END_TEST

START_TEST(propagation_backward_and_bad_input)
{
    lipm_state_t s0 = {0.03, -0.02, 0.4, 0.1}, s1, s2, keep;
    ck_assert_int_eq(lipm_propagate(tc(), 0.37, &s0, &s1), 0);
    ck_assert_int_eq(lipm_propagate(tc(), -0.37, &s1, &s2), 0);
    ck_assert_double_eq_tol(s2.x_m, s0.x_m, 1e-14);
    ck_assert_double_eq_tol(s2.vy_mps, s0.vy_mps, 1e-14);
    keep = s2;
    s0.x_m = NAN;
    ck_assert_int_eq(lipm_propagate(tc(), 0.1, &s0, &s2), -EINVAL);
    s0.x_m = 0.0;
    ck_assert_int_eq(lipm_propagate(tc(), INFINITY, &s0, &s2), -EINVAL);
    ck_assert_int_eq(lipm_propagate(0.0, 0.1, &s0, &s2), -EINVAL);
    ck_assert_int_eq(lipm_propagate(-tc(), 0.1, &s0, &s2), -EINVAL);
    ck_assert_mem_eq(&s2, &keep, sizeof keep);
}
END_TEST

START_TEST(zmp_offset_matches_rk4)
{
    /* constant and linearly moving ZMP, per axis, 1 s */
    const double p0[2] = {0.03, -0.05}, pv[2] = {0.2, 0.0};
    double s[4] = {0.01, -0.02, 0.3, 0.1}, r[3];
    const double x0 = s[0], y0 = s[1], vx0 = s[2], vy0 = s[3];
    double w2 = 1.0 / (tc() * tc());
    rk4(w2, 1.0, s, p0, pv);
    ck_assert_int_eq(lipm_axis_zmp(tc(), 1.0, x0, vx0, p0[0], pv[0], r), 0);
    rel_eq(r[0], s[0], 1e-9);
    rel_eq(r[1], s[2], 1e-9);
    rel_eq(r[2], w2 * (s[0] - p0[0] - pv[0]), 1e-8);
    ck_assert_int_eq(lipm_axis_zmp(tc(), 1.0, y0, vy0, p0[1], pv[1], r), 0);
    rel_eq(r[0], s[1], 1e-9);
    rel_eq(r[1], s[3], 1e-9);
    /* constant-velocity double support: the COM rides on the ZMP */
    ck_assert_int_eq(lipm_axis_zmp(tc(), 0.1, 0.2, 0.5, 0.2, 0.5, r), 0);
    ck_assert_double_eq_tol(r[0], 0.25, 1e-15);
    ck_assert_double_eq_tol(r[1], 0.5, 1e-15);
    ck_assert_double_eq_tol(r[2], 0.0, 1e-15);
    r[0] = 9.0;
    ck_assert_int_eq(lipm_axis_zmp(tc(), NAN, 0.0, 0.0, 0.0, 0.0, r), -EINVAL);
    ck_assert_int_eq(lipm_axis_zmp(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, r), -EINVAL);
    ck_assert_double_eq(r[0], 9.0);
}
END_TEST

START_TEST(energies_constant_along_rk4)
{
    const double zero[2] = {0.0, 0.0};
    double s[4] = {-0.07, 0.04, 0.5, -0.15}, ex0, ey0, erx0, ery0, th = 0.7;
    lipm_state_t st = {s[0], s[1], s[2], s[3]};
    int k;
    ex0 = lipm_orbital_energy(tc(), s[0], s[2]);
    ey0 = lipm_orbital_energy(tc(), s[1], s[3]);
    lipm_rotated_energies(tc(), &st, th, &erx0, &ery0);
    /* (32): the rotated energies sum to the same total */
    ck_assert_double_eq_tol(erx0 + ery0, ex0 + ey0, 1e-14);
    /* (28), (29) by hand for the first state */
    ck_assert_double_eq_tol(ex0, -G / (2.0 * ZC) * 0.0049 + 0.125, 1e-14);
    for (k = 0; k < 10; k++) {
        double ex, ey, erx, ery;
        rk4(1.0 / (tc() * tc()), 0.1, s, zero, zero);
        st.x_m = s[0];
        st.y_m = s[1];
        st.vx_mps = s[2];
        st.vy_mps = s[3];
        ex = lipm_orbital_energy(tc(), s[0], s[2]);
        ey = lipm_orbital_energy(tc(), s[1], s[3]);
        lipm_rotated_energies(tc(), &st, th, &erx, &ery);
        ck_assert_double_eq_tol(ex, ex0, 1e-11);
        ck_assert_double_eq_tol(ey, ey0, 1e-11);
        ck_assert_double_eq_tol(ex + ey, ex0 + ey0, 1e-11);
        ck_assert_double_eq_tol(erx, erx0, 1e-11);
        ck_assert_double_eq_tol(ery, ery0, 1e-11);
    }
}
END_TEST

/* E'_x by the test's own formula (30). */
static double ex_rot(const lipm_state_t *s, double th)
{
    double c = cos(th), sn = sin(th), w2 = G / ZC;
    double x = c * s->x_m + sn * s->y_m, v = c * s->vx_mps + sn * s->vy_mps;
    return -0.5 * w2 * x * x + 0.5 * v * v;
}

static double scan_max(const lipm_state_t *s)
{
    double best = -1e300, arg = 0.0, th;
    for (th = -0.5 * TP; th < 0.5 * TP; th += 1e-5) {
        double e = ex_rot(s, th);
        if (e > best) {
            best = e;
            arg = th;
        }
    }
    return arg;
}

static double angle_diff_mod_pi(double a, double b)
{
    double d = fmod(a - b, TP);
    if (d > 0.5 * TP) d -= TP;
    if (d < -0.5 * TP) d += TP;
    return fabs(d);
}

START_TEST(symmetry_axis_is_max_of_rotated_energy)
{
    static const lipm_state_t cases[] = {
        {-0.08, 0.05, 0.45, -0.12}, {0.05, 0.06, -0.3, 0.2}, {0.1, -0.02, 0.05, 0.5},
        {-0.03, -0.09, 0.2, 0.25}, {0.1, 0.1, 0.3, -0.3} /* B = 0, A != 0: (37) */};
    unsigned i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double th = lipm_symmetry_angle(tc(), &cases[i]);
        double ref = scan_max(&cases[i]);
        ck_assert_msg(angle_diff_mod_pi(th, ref) < 2e-5, "case %u: %.6f vs scan %.6f", i, th, ref);
        ck_assert(ex_rot(&cases[i], th) >= ex_rot(&cases[i], ref) - 1e-12);
    }
    {
        double a, b;
        lipm_symmetry_coeffs(tc(), &cases[4], &a, &b);
        ck_assert_double_eq_tol(b, 0.0, 1e-15);
        ck_assert(fabs(a) > 0.01);
        ck_assert(angle_diff_mod_pi(lipm_symmetry_angle(tc(), &cases[4]), 0.25 * TP) < 1e-12 ||
                  angle_diff_mod_pi(lipm_symmetry_angle(tc(), &cases[4]), -0.25 * TP) < 1e-12);
    }
    {
        /* A = B = 0: on the divergent eigen-direction E'_x is the same for every angle; (38) */
        double w = 1.0 / tc();
        lipm_state_t s = {0.04, 0.03, 0.04 * w, 0.03 * w};
        ck_assert_double_eq_tol(lipm_symmetry_angle(tc(), &s), atan2(0.03, 0.04), 1e-15);
        ck_assert_double_eq_tol(ex_rot(&s, 0.3), ex_rot(&s, -1.1), 1e-15);
    }
}
END_TEST

START_TEST(hyperbola_holds_on_trajectory)
{
    const double zero[2] = {0.0, 0.0};
    double s[4] = {-0.09, 0.03, 0.42, 0.18}, th, ex, ey, c, sn;
    lipm_state_t st = {s[0], s[1], s[2], s[3]};
    int k;
    th = lipm_symmetry_angle(tc(), &st);
    lipm_rotated_energies(tc(), &st, th, &ex, &ey);
    c = cos(th);
    sn = sin(th);
    ck_assert(ex > 0.0 && ey < 0.0); /* a hyperbola */
    for (k = 0; k <= 8; k++) {
        double xr = c * s[0] + sn * s[1], yr = -sn * s[0] + c * s[1], res = 1.0;
        ck_assert_int_eq(lipm_hyperbola_residual(tc(), ex, ey, xr, yr, &res), 0);
        ck_assert_msg(fabs(res) < 1e-9, "k=%d residual %.3g", k, res);
        rk4(1.0 / (tc() * tc()), 0.1, s, zero, zero);
    }
    {
        double res = 5.0;
        ck_assert_int_eq(lipm_hyperbola_residual(tc(), 0.0, ey, 0.1, 0.1, &res), -EDOM);
        ck_assert_int_eq(lipm_hyperbola_residual(tc(), ex, NAN, 0.1, 0.1, &res), -EINVAL);
        ck_assert_double_eq(res, 5.0);
        /* off the curve it does not vanish */
        ck_assert_int_eq(lipm_hyperbola_residual(tc(), ex, ey, 0.5, 0.0, &res), 0);
        ck_assert(fabs(res) > 0.1);
    }
}
END_TEST

/* End state of single support from (x_i, v) by RK4 (ZMP at the foot). */
static double cost_rk4(double ts, double a, double b, double xd, double vd, double v1, double xi)
{
    const double zero[2] = {0.0, 0.0};
    double s[4] = {xi, 0.0, v1, 0.0};
    rk4(1.0 / (tc() * tc()), ts, s, zero, zero);
    return a * (xd - s[0]) * (xd - s[0]) + b * (vd - s[2]) * (vd - s[2]);
}

START_TEST(control_law_minimises_n)
{
    static const double cases[][5] = {
        /* a, b, x_d, v_d, v_f1 */
        {10.0, 1.0, 0.08, 0.45, 0.5}, {1.0, 1.0, 0.1, 0.6, 0.3}, {1.0, 10.0, -0.05, 0.2, 0.4},
        {10.0, 1.0, 0.0, 0.0, 0.45}};
    unsigned i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double xi = 99.0, n0, np, nm, n1;
        const double *c = cases[i];
        ck_assert_int_eq(lipm_control_law(tc(), 0.4, c[0], c[1], c[2], c[3], c[4], &xi), 0);
        n0 = cost_rk4(0.4, c[0], c[1], c[2], c[3], c[4], xi);
        np = cost_rk4(0.4, c[0], c[1], c[2], c[3], c[4], xi + 1e-3);
        nm = cost_rk4(0.4, c[0], c[1], c[2], c[3], c[4], xi - 1e-3);
        ck_assert_msg(np > n0 && nm > n0, "case %u: N %.9g, +1mm %.9g, -1mm %.9g", i, n0, np, nm);
        n1 = lipm_control_cost(tc(), 0.4, c[0], c[1], c[2], c[3], c[4], xi);
        ck_assert_double_eq_tol(n1, n0, 1e-10);
    }
    {
        double xi = 3.0;
        ck_assert_int_eq(lipm_control_law(tc(), 0.4, 0.0, 1.0, 0.1, 0.1, 0.1, &xi), -EINVAL);
        ck_assert_int_eq(lipm_control_law(tc(), 0.4, 1.0, -1.0, 0.1, 0.1, 0.1, &xi), -EINVAL);
        ck_assert_int_eq(lipm_control_law(tc(), 0.0, 1.0, 1.0, 0.1, 0.1, 0.1, &xi), -EINVAL);
        ck_assert_int_eq(lipm_control_law(tc(), 0.4, 1.0, 1.0, NAN, 0.1, 0.1, &xi), -EINVAL);
        ck_assert_int_eq(lipm_control_law(tc(), 0.4, INFINITY, 1.0, 0.1, 0.1, 0.1, &xi), -EINVAL);
        ck_assert_double_eq(xi, 3.0);
    }
}
END_TEST

/* RK4 of the inclined-plane dynamics (12)-(13) with inputs u_r = kappa y, u_p = -kappa x
 * (which satisfy (19)); the accelerations solved from the implicit 2 x 2 system each stage. */
static void plane_acc(const lipm_plane_t *pl, double m, double kappa, const double s[4],
                      double acc[2])
{
    double x = s[0], y = s[1], zc = pl->z_c_m, w2 = G / zc;
    double ur = kappa * y, up = -kappa * x;
    /* ydd (1 + kx x / zc) - xdd (kx y / zc) = w2 y - ur / (m zc)
     * xdd (1 + ky y / zc) - ydd (ky x / zc) = w2 x + up / (m zc) */
    double a11 = 1.0 + pl->k_y * y / zc, a12 = -pl->k_y * x / zc; /* row for xdd, ydd */
    double a21 = -pl->k_x * y / zc, a22 = 1.0 + pl->k_x * x / zc;
    double r1 = w2 * x + up / (m * zc), r2 = w2 * y - ur / (m * zc);
    double det = a11 * a22 - a12 * a21;
    acc[0] = (r1 * a22 - a12 * r2) / det;
    acc[1] = (a11 * r2 - a21 * r1) / det;
}

static void rk4_plane(const lipm_plane_t *pl, double m, double kappa, double t_end, double s[4])
{
    long n = lround(t_end / H), i;
    for (i = 0; i < n; i++) {
        double k[4][4], u[4], a[2];
        int j, st;
        for (st = 0; st < 4; st++) {
            double f = st == 0 ? 0.0 : (st == 3 ? 1.0 : 0.5);
            for (j = 0; j < 4; j++) u[j] = st == 0 ? s[j] : s[j] + f * H * k[st - 1][j];
            plane_acc(pl, m, kappa, u, a);
            k[st][0] = u[2];
            k[st][1] = u[3];
            k[st][2] = a[0];
            k[st][3] = a[1];
        }
        for (j = 0; j < 4; j++) s[j] += H / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
    }
}

START_TEST(inclined_plane_keeps_horizontal_dynamics)
{
    const lipm_plane_t pl = {0.15, -0.1, ZC};
    double s[4] = {-0.06, 0.04, 0.4, -0.1}, z[3], acc[2], ur = 0.0, up = 0.0;
    lipm_state_t s0 = {s[0], s[1], s[2], s[3]}, s1;
    const double m = 56.0;
    /* zero input: the slope does not change the horizontal motion (16)-(17) */
    rk4_plane(&pl, m, 0.0, 1.0, s);
    ck_assert_int_eq(lipm_propagate(tc(), 1.0, &s0, &s1), 0);
    rel_eq(s1.x_m, s[0], 1e-9);
    rel_eq(s1.y_m, s[1], 1e-9);
    rel_eq(s1.vx_mps, s[2], 1e-9);
    rel_eq(s1.vy_mps, s[3], 1e-9);
    /* the height on the plane and the pendulum's y and x equations (8), (9) */
    plane_acc(&pl, m, 0.0, s, acc);
    {
        double pos[2] = {s[0], s[1]}, vel[2] = {s[2], s[3]};
        ck_assert_int_eq(lipm_plane_height(&pl, pos, vel, acc, z), 0);
        ck_assert_double_eq_tol(z[0], 0.15 * s[0] - 0.1 * s[1] + ZC, 1e-15);
        /* (8) with tau_r = 0: -z ydd + y zdd = -g y */
        ck_assert_double_eq_tol(-z[0] * acc[1] + s[1] * z[2], -G * s[1], 1e-9);
        /* (9) with tau_p = 0: z xdd - x zdd = g x */
        ck_assert_double_eq_tol(z[0] * acc[0] - s[0] * z[2], G * s[0], 1e-9);
        ck_assert_int_eq(lipm_plane_inputs(&pl, m, G, pos, acc, &ur, &up), 0);
        ck_assert_double_eq_tol(ur, 0.0, 1e-9);
        ck_assert_double_eq_tol(up, 0.0, 1e-9);
    }
    /* radial inputs (19): the inputs are recovered from the motion on the slope */
    {
        double s2[4] = {-0.06, 0.04, 0.4, -0.1}, kappa = 120.0, pos[2], a2[2];
        rk4_plane(&pl, m, kappa, 0.5, s2);
        plane_acc(&pl, m, kappa, s2, a2);
        pos[0] = s2[0];
        pos[1] = s2[1];
        ck_assert_int_eq(lipm_plane_inputs(&pl, m, G, pos, a2, &ur, &up), 0);
        ck_assert_double_eq_tol(ur, kappa * s2[1], 1e-9);
        ck_assert_double_eq_tol(up, -kappa * s2[0], 1e-9);
        /* an input breaking (19) on a slope is refused, outputs untouched */
        a2[0] += 0.5;
        ur = up = 42.0;
        ck_assert_int_eq(lipm_plane_inputs(&pl, m, G, pos, a2, &ur, &up), -EDOM);
        ck_assert_double_eq(ur, 42.0);
        ck_assert_int_eq(lipm_plane_inputs(&pl, 0.0, G, pos, a2, &ur, &up), -EINVAL);
        pos[0] = NAN;
        ck_assert_int_eq(lipm_plane_height(&pl, pos, pos, a2, z), -EINVAL);
    }
}
END_TEST

static Suite *lipm_suite(void)
{
    Suite *s = suite_create("lipm");
    TCase *tc_ = tcase_create("core");
    tcase_set_timeout(tc_, 60);
    tcase_add_test(tc_, time_constant);
    tcase_add_test(tc_, propagation_matches_rk4);
    tcase_add_test(tc_, propagation_backward_and_bad_input);
    tcase_add_test(tc_, zmp_offset_matches_rk4);
    tcase_add_test(tc_, energies_constant_along_rk4);
    tcase_add_test(tc_, symmetry_axis_is_max_of_rotated_energy);
    tcase_add_test(tc_, hyperbola_holds_on_trajectory);
    tcase_add_test(tc_, control_law_minimises_n);
    tcase_add_test(tc_, inclined_plane_keeps_horizontal_dynamics);
    suite_add_tcase(s, tc_);
    return s;
}

STRIDE_CHECK_MAIN(lipm_suite)
