/* Check suite: the walking pattern generator (firmware/core/gait.h).
 *
 * Dynamic consistency is checked from the sampled output only: the ZMP implied by central
 * second differences of the sampled COM positions, p = c - c'' / omega^2, must lie in the
 * support polygon of the sample (the support foot's rectangle, yawed, in single support; the
 * convex hull of both feet in double support). The polygon test here is the test's own: a
 * brute-force hull (every pair of corners with all corners on one side is an edge). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check_main.h"
#include "gait.h"
#include "scenario.h"

#define TP 3.14159265358979323846

static gait_t g_a, g_b; /* big: keep them off the stack */

static void corners(const gait_params_t *p, const gait_foot_t *f, double out[4][2])
{
    int i;
    for (i = 0; i < 4; i++) {
        double dx = (i == 0 || i == 3 ? 0.5 : -0.5) * p->foot_length_m;
        double dy = (i < 2 ? 0.5 : -0.5) * p->foot_width_m;
        out[i][0] = f->x_m + cos(f->yaw_rad) * dx - sin(f->yaw_rad) * dy;
        out[i][1] = f->y_m + sin(f->yaw_rad) * dx + cos(f->yaw_rad) * dy;
    }
}

/* Signed distance of q inside the convex hull of pts (positive inside), brute force. */
static double hull_margin(const double (*pts)[2], int n, const double q[2])
{
    double m = 1e9;
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double ex = pts[j][0] - pts[i][0], ey = pts[j][1] - pts[i][1], len;
            int pos = 0, neg = 0;
            if (i == j) continue;
            len = sqrt(ex * ex + ey * ey);
            if (len < 1e-12) continue;
            for (k = 0; k < n; k++) {
                double c = ex * (pts[k][1] - pts[i][1]) - ey * (pts[k][0] - pts[i][0]);
                if (c > 1e-12) pos++;
                if (c < -1e-12) neg++;
            }
            if (neg == 0 && pos > 0) {
                double d = (ex * (q[1] - pts[i][1]) - ey * (q[0] - pts[i][0])) / len;
                if (d < m) m = d;
            }
        }
    return m;
}

static double support_margin(const gait_params_t *p, const gait_sample_t *s, const double q[2])
{
    double pts[8][2];
    if (s->support == GAIT_LEFT || s->support == GAIT_RIGHT) {
        corners(p, &s->foot[s->support == GAIT_LEFT ? 0 : 1], (double(*)[2])pts);
        return hull_margin((const double(*)[2])pts, 4, q);
    }
    corners(p, &s->foot[0], (double(*)[2])pts);
    corners(p, &s->foot[1], (double(*)[2])(pts + 4));
    return hull_margin((const double(*)[2])pts, 8, q);
}

/* Walk a scenario at rate_hz; returns the worst finite-difference ZMP margin, the number of
 * samples; fills the last sample. */
static double walk(gait_t *g, const scenario_t *sc, double rate_hz, gait_sample_t *last,
                   double *worst_vel_err)
{
    gait_sample_t w[3];
    double h = 1.0 / rate_hz, worst = 1e9, w2 = sc->gait.g_mps2 / sc->gait.z_c_m;
    long k, t_rest = -1;
    int moved = 0;
    *worst_vel_err = 0.0;
    ck_assert_int_eq(gait_init(g, &sc->gait, sc->start_x_m, sc->start_y_m, sc->start_yaw_rad, 0.0), 0);
    ck_assert_int_eq(scenario_queue(sc, g), 0);
    for (k = 0; k < (long)(120.0 * rate_hz); k++) {
        w[0] = w[1];
        w[1] = w[2];
        ck_assert_int_eq(gait_sample(g, (double)k * h, &w[2]), 0);
        if (w[2].walking) moved = 1;
        if (k >= 2) {
            double q[2], m, ve;
            int a;
            for (a = 0; a < 2; a++)
                q[a] = w[1].com_m[a] - (w[2].com_m[a] - 2.0 * w[1].com_m[a] + w[0].com_m[a]) / (h * h) / w2;
            m = support_margin(&sc->gait, &w[1], q);
            ck_assert_msg(m > 0.0, "%s at %.0f Hz: t=%.4f ZMP (%.4f, %.4f) outside support %d (margin %.4f)",
                          sc->name, rate_hz, w[1].t_s, q[0], q[1], (int)w[1].support, m);
            if (m < worst) worst = m;
            /* the velocity field agrees with the positions */
            ve = fabs((w[2].com_m[0] - w[0].com_m[0]) / (2.0 * h) - w[1].com_vel_mps[0]) +
                 fabs((w[2].com_m[1] - w[0].com_m[1]) / (2.0 * h) - w[1].com_vel_mps[1]);
            if (ve > *worst_vel_err) *worst_vel_err = ve;
        }
        if (!w[2].walking && (moved || sc->n_steps == 0u)) {
            if (t_rest < 0) t_rest = k;
            if (k > t_rest + (long)(0.5 * rate_hz)) break;
        }
    }
    /* cppcheck-suppress uninitvar ; the loop always samples w[2] (it runs 120 s of ticks) */
    ck_assert_msg(!w[2].walking, "%s did not come to rest", sc->name);
    *last = w[2];
    return worst;
}

START_TEST(zmp_inside_support_every_scenario)
{
    const char *const *n;
    for (n = scenario_names(); *n; n++) {
        scenario_t sc;
        gait_sample_t last;
        double ve, m;
        ck_assert_int_eq(scenario_by_name(*n, &sc), 0);
        m = walk(&g_a, &sc, 1000.0, &last, &ve);
        printf("gait: %-12s worst finite-difference ZMP margin %.4f m (velocity vs positions %.1e m/s)\n",
               *n, m, ve);
        ck_assert(m > 0.005);
        ck_assert(ve < 2e-3); /* central differences across the acceleration steps */
        ck_assert(fabs(last.com_vel_mps[0]) + fabs(last.com_vel_mps[1]) < 1e-9);
    }
}
END_TEST

START_TEST(zmp_inside_support_varied_steps)
{
    /* turns both ways, sideways, backward, short and long steps */
    static const double st[][3] = {{0.1, 0, 0},    {0.25, 0, 0.2},   {0.3, 0, -0.3}, {0.0, 0.008, 0},
                                   {-0.1, 0, 0},   {0.15, -0.008, 0}, {0.2, 0, 0.4},  {0.05, 0, 0},
                                   {0.3, 0, 0},    {0.3, 0, 0},      {0.0, 0, 0.4},  {0.1, 0, -0.1}};
    scenario_t sc;
    gait_sample_t last;
    double ve, m;
    unsigned i;
    ck_assert_int_eq(scenario_by_name("stand", &sc), 0);
    for (i = 0; i < sizeof st / sizeof st[0]; i++) {
        sc.steps[i].length_m = st[i][0];
        sc.steps[i].lateral_m = st[i][1];
        sc.steps[i].turn_rad = st[i][2];
    }
    sc.n_steps = i;
    sc.pause_after_s[5] = 0.3;
    m = walk(&g_a, &sc, 1000.0, &last, &ve);
    printf("gait: varied steps worst finite-difference ZMP margin %.4f m\n", m);
    ck_assert(m > 0.0);
}
END_TEST

static void foothold_of_leg(const gait_t *g, uint8_t leg, int first, gait_foothold_t *out)
{
    static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    uint32_t n = gait_footholds(g, h, STRIDE_MAX_FOOTHOLDS), i;
    int found = 0;
    for (i = 0; i < n; i++)
        if (h[i].leg == leg) {
            *out = h[i];
            found = 1;
            if (first) break;
        }
    ck_assert(found);
}

START_TEST(circle_closes)
{
    scenario_t sc;
    gait_sample_t last;
    gait_foothold_t l0, r0, l1, r1;
    double ve, el, er, ec;
    ck_assert_int_eq(scenario_by_name("circle", &sc), 0);
    ck_assert_uint_eq(sc.n_steps, 20u);
    (void)walk(&g_a, &sc, 1000.0, &last, &ve);
    foothold_of_leg(&g_a, 0, 1, &l0);
    foothold_of_leg(&g_a, 1, 1, &r0);
    foothold_of_leg(&g_a, 0, 0, &l1);
    foothold_of_leg(&g_a, 1, 0, &r1);
    el = hypot(l1.foot.x_m - l0.foot.x_m, l1.foot.y_m - l0.foot.y_m);
    er = hypot(r1.foot.x_m - r0.foot.x_m, r1.foot.y_m - r0.foot.y_m);
    ec = hypot(last.com_m[0] - sc.start_x_m, last.com_m[1] - sc.start_y_m);
    printf("gait: circle closure: left foot %.4f m, right foot %.4f m, COM %.4f m, yaw %.3g rad\n",
           el, er, ec, l1.foot.yaw_rad - l0.foot.yaw_rad - 2.0 * TP);
    ck_assert(el < 0.005 && er < 0.005);
    ck_assert(ec < 0.01);
    ck_assert_double_eq_tol(l1.foot.yaw_rad - l0.foot.yaw_rad, 2.0 * TP, 1e-9);
    ck_assert_double_eq_tol(last.body_yaw_rad, 2.0 * TP, 1e-9);
    /* 2 standing feet, 20 steps and the closing step */
    {
        static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
        ck_assert_uint_eq(gait_footholds(&g_a, h, STRIDE_MAX_FOOTHOLDS), 23u);
    }
}
END_TEST

START_TEST(footholds_independent_of_rate)
{
    static const double rates[3] = {200.0, 500.0, 1000.0};
    static gait_foothold_t ref[STRIDE_MAX_FOOTHOLDS], h[STRIDE_MAX_FOOTHOLDS];
    const char *names[2] = {"circle", "stop-and-go"};
    int s, r;
    for (s = 0; s < 2; s++) {
        uint32_t nref = 0;
        for (r = 0; r < 3; r++) {
            scenario_t sc;
            gait_sample_t last;
            double ve;
            uint32_t n, i;
            ck_assert_int_eq(scenario_by_name(names[s], &sc), 0);
            (void)walk(&g_a, &sc, rates[r], &last, &ve);
            n = gait_footholds(&g_a, r == 0 ? ref : h, STRIDE_MAX_FOOTHOLDS);
            if (r == 0) {
                nref = n;
                continue;
            }
            ck_assert_uint_eq(n, nref);
            for (i = 0; i < n; i++) {
                ck_assert_double_eq_tol(h[i].foot.x_m, ref[i].foot.x_m, 1e-9);
                ck_assert_double_eq_tol(h[i].foot.y_m, ref[i].foot.y_m, 1e-9);
                ck_assert_double_eq_tol(h[i].foot.yaw_rad, ref[i].foot.yaw_rad, 1e-9);
                ck_assert_double_eq_tol(h[i].t_touchdown_s, ref[i].t_touchdown_s, 1e-9);
            }
        }
    }
}
END_TEST

START_TEST(samples_independent_of_sampling)
{
    /* a generator sampled at 1 kHz and one asked only at a few instants agree */
    static const double ts[] = {0.3137, 1.2345, 2.71828, 4.0, 6.6661, 9.99};
    scenario_t sc;
    gait_params_t p;
    unsigned i;
    ck_assert_int_eq(scenario_by_name("circle", &sc), 0);
    p = sc.gait;
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(gait_init(&g_b, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_b), 0);
    for (i = 0; i < sizeof ts / sizeof ts[0]; i++) {
        gait_sample_t a, b;
        long k;
        for (k = lround(ts[i] > 1.0 ? (ts[i] - 1.0) * 1000.0 : 0.0); (double)k * 1e-3 < ts[i]; k++)
            ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &a), 0);
        ck_assert_int_eq(gait_sample(&g_a, ts[i], &a), 0);
        ck_assert_int_eq(gait_sample(&g_b, ts[i], &b), 0);
        ck_assert_double_eq_tol(a.com_m[0], b.com_m[0], 1e-12);
        ck_assert_double_eq_tol(a.com_m[1], b.com_m[1], 1e-12);
        ck_assert_double_eq_tol(a.foot[0].x_m, b.foot[0].x_m, 1e-12);
        ck_assert_double_eq_tol(a.foot[1].z_m, b.foot[1].z_m, 1e-12);
        ck_assert_double_eq_tol(a.body_yaw_rad, b.body_yaw_rad, 1e-12);
        ck_assert_int_eq((int)a.support, (int)b.support);
    }
}
END_TEST

START_TEST(swing_lands_on_foothold_at_rest)
{
    scenario_t sc;
    static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    uint32_t n, i;
    ck_assert_int_eq(scenario_by_name("circle", &sc), 0);
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    /* walk it once so every foothold is planned (sampling in order) */
    for (i = 0; i < 14000u; i++) {
        gait_sample_t s;
        ck_assert_int_eq(gait_sample(&g_a, (double)i * 1e-3, &s), 0);
    }
    n = gait_footholds(&g_a, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_eq(n, 2u + 21u);
    ck_assert_int_eq(gait_init(&g_b, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_b), 0);
    for (i = 2; i < n; i++) {
        /* 10 ns either side of lift-off and touchdown: the lift's rate grows linearly from 0
         * there (16 u^2 (1 - u)^2), so at 10 ns it is 8e-8 m/s, far under the 1e-6 bound */
        double td = h[i].t_touchdown_s, tl = td - sc.gait.t_single_s, eps = 1e-8;
        unsigned leg = h[i].leg;
        gait_sample_t a, b, c, mid;
        ck_assert_int_eq(gait_sample(&g_b, tl - eps, &a), 0);
        ck_assert_int_eq(gait_sample(&g_b, tl + eps, &b), 0);
        ck_assert_int_eq(gait_sample(&g_b, tl + 0.5 * sc.gait.t_single_s, &mid), 0);
        ck_assert_int_eq(gait_sample(&g_b, td - eps, &c), 0);
        /* lift-off: still, on the ground */
        ck_assert(b.support != GAIT_DOUBLE);
        ck_assert(fabs(b.foot_vel_mps[leg][0]) + fabs(b.foot_vel_mps[leg][1]) + fabs(b.foot_vel_mps[leg][2]) < 1e-6);
        ck_assert_double_eq_tol(b.foot[leg].x_m, a.foot[leg].x_m, 1e-9);
        ck_assert(b.foot[leg].z_m < 1e-12);
        /* apex at mid-swing */
        ck_assert_double_eq_tol(mid.foot[leg].z_m, sc.gait.lift_m, 1e-12);
        /* touchdown: on the planned foothold, at rest */
        ck_assert_double_eq_tol(c.foot[leg].x_m, h[i].foot.x_m, 1e-9);
        ck_assert_double_eq_tol(c.foot[leg].y_m, h[i].foot.y_m, 1e-9);
        ck_assert_double_eq_tol(c.foot[leg].yaw_rad, h[i].foot.yaw_rad, 1e-9);
        ck_assert(c.foot[leg].z_m < 1e-12);
        ck_assert(fabs(c.foot_vel_mps[leg][0]) + fabs(c.foot_vel_mps[leg][1]) + fabs(c.foot_vel_mps[leg][2]) < 1e-6);
        ck_assert(fabs(c.foot_yaw_rate_rad_s[leg]) < 1e-6);
        {
            gait_sample_t d;
            ck_assert_int_eq(gait_sample(&g_b, td + eps, &d), 0);
            ck_assert_double_eq_tol(d.foot[leg].x_m, h[i].foot.x_m, 1e-12);
            ck_assert_uint_eq(d.step_index, c.step_index + 1u);
        }
    }
}
END_TEST

/* The instant of touchdown belongs to the double support after it. Piece boundaries are sums
 * of durations, so a grid instant meant to be a touchdown can fall a rounding error before it;
 * there the second difference of the COM straddles the ZMP's jump from the support foot to the
 * double support, and a sample labelled single support would put that ZMP outside the foot
 * (wide stance, sideways and backward steps). One ulp before each touchdown: double support,
 * both feet down on their footholds, and the finite-difference ZMP over +-1 ms inside. */
START_TEST(touchdown_instant_is_double_support)
{
    scenario_t sc;
    static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    uint32_t n, i;
    int k;
    double w2;
    ck_assert_int_eq(scenario_by_name("stand", &sc), 0);
    for (k = 0; k < 8; k++) {
        sc.steps[k].length_m = (k % 2 ? -0.9 : 0.9) * sc.gait.max_length_m;
        sc.steps[k].lateral_m = (k % 4 < 2 ? -0.999 : 0.999) * sc.gait.max_lateral_m;
        sc.steps[k].turn_rad = (k % 3 ? 0.7 : -0.7) * sc.gait.max_turn_rad;
    }
    sc.n_steps = 8u;
    w2 = sc.gait.g_mps2 / sc.gait.z_c_m;
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    for (i = 0; i < 10000u; i++) {
        gait_sample_t s;
        ck_assert_int_eq(gait_sample(&g_a, (double)i * 1e-3, &s), 0);
    }
    n = gait_footholds(&g_a, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_eq(n, 2u + 8u + 1u);
    ck_assert_int_eq(gait_init(&g_b, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_b), 0);
    for (i = 2; i < n; i++) {
        double td = h[i].t_touchdown_s, hh = 1e-3, q[2];
        unsigned leg = h[i].leg, a;
        gait_sample_t before, s0, s1, s2;
        ck_assert_int_eq(gait_sample(&g_b, td - 2e-3, &before), 0);
        ck_assert_int_eq(gait_sample(&g_b, td - hh, &s0), 0);
        ck_assert_int_eq(gait_sample(&g_b, nextafter(td, 0.0), &s1), 0);
        ck_assert_int_eq(gait_sample(&g_b, td + hh, &s2), 0);
        ck_assert(before.support != GAIT_DOUBLE);
        ck_assert(s0.support != GAIT_DOUBLE);
        ck_assert_int_eq((int)s1.support, (int)GAIT_DOUBLE);
        ck_assert_double_eq_tol(s1.foot[leg].x_m, h[i].foot.x_m, 1e-12);
        ck_assert_double_eq_tol(s1.foot[leg].y_m, h[i].foot.y_m, 1e-12);
        ck_assert(s1.foot[0].z_m < 1e-12 && s1.foot[1].z_m < 1e-12);
        for (a = 0; a < 2u; a++)
            q[a] = s1.com_m[a] - (s2.com_m[a] - 2.0 * s1.com_m[a] + s0.com_m[a]) / (hh * hh) / w2;
        ck_assert_msg(support_margin(&sc.gait, &s1, q) > 0.0, "touchdown %u: ZMP (%.4f, %.4f) outside",
                      i, q[0], q[1]);
    }
}
END_TEST

START_TEST(body_yaw_faces_walking_direction)
{
    scenario_t sc;
    gait_sample_t s, prev;
    double max_jump = 0.0;
    long k;
    int first = 1;
    uint32_t seen = 0;
    ck_assert_int_eq(scenario_by_name("circle", &sc), 0);
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    for (k = 0; k < 14000; k++) {
        ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &s), 0);
        if (!first) {
            /* cppcheck-suppress uninitvar ; prev is read only after the first sample set it (first) */
            double j = fabs(s.body_yaw_rate_rad_s - prev.body_yaw_rate_rad_s);
            if (j > max_jump) max_jump = j;
            /* the rate is the derivative of the yaw */
            ck_assert(fabs((s.body_yaw_rad - prev.body_yaw_rad) / 1e-3 -
                           0.5 * (s.body_yaw_rate_rad_s + prev.body_yaw_rate_rad_s)) < 1e-4);
        }
        /* middle of single support j: facing frame j (j pi/10 on the circle) */
        if (s.support != GAIT_DOUBLE && fabs(s.phase - 0.5) < 1e-9) {
            ck_assert_double_eq_tol(s.body_yaw_rad, (double)(s.step_index + 1u) * TP / 10.0 > 2.0 * TP ? 2.0 * TP : (double)(s.step_index + 1u) * TP / 10.0, 1e-9);
            seen++;
        }
        prev = s;
        first = 0;
    }
    ck_assert_uint_eq(seen, 21u);
    ck_assert(max_jump < 0.05); /* smooth: no rate steps */
}
END_TEST

static void sample_set(gait_t *g, double *out, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        gait_sample_t s;
        ck_assert_int_eq(gait_sample(g, 0.01 + 0.37 * i, &s), 0);
        out[3 * i] = s.com_m[0];
        out[3 * i + 1] = s.com_m[1];
        out[3 * i + 2] = s.foot[1].x_m + s.foot[0].y_m + s.body_yaw_rad;
    }
}

START_TEST(bad_input_rejected_plan_intact)
{
    gait_params_t p, bad;
    gait_step_cmd_t st = {0.2, 0.0, 0.1, 0.0, 0.0, 0.0};
    double ref[90], got[90];
    unsigned i;
    int err;
    gait_default_params(&p);
    /* bad parameters: error, generator untouched */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    memcpy(&g_b, &g_a, sizeof g_a);
    for (i = 0; i < 12u; i++) {
        bad = p;
        switch (i) {
        case 0: bad.z_c_m = 0.0; break;
        case 1: bad.z_c_m = -0.5; break;
        case 2: bad.z_c_m = NAN; break;
        case 3: bad.t_single_s = 0.0; break;
        case 4: bad.t_double_s = -0.1; break;
        case 5: bad.weight_a = 0.0; break;
        case 6: bad.weight_b = -1.0; break;
        case 7: bad.t_single_s = INFINITY; break;
        case 8: bad.g_mps2 = 0.0; break;
        case 9: bad.foot_sep_m = NAN; break;
        case 10: bad.weight_a = INFINITY; break;
        default: bad.lift_m = -0.01; break;
        }
        ck_assert_int_eq(gait_init(&g_a, &bad, 0, 0, 0, 0.0), -EINVAL);
        ck_assert_mem_eq(&g_a, &g_b, sizeof g_a);
    }
    ck_assert_int_eq(gait_init(&g_a, &p, NAN, 0, 0, 0.0), -EINVAL);
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, INFINITY), -EINVAL);

    /* a plan: 6 steps, walking; then rejected pushes leave every sample unchanged */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    for (i = 0; i < 6u; i++) ck_assert_int_eq(gait_push(&g_a, &st), 0);
    ck_assert_int_eq(gait_stop(&g_a), 0);
    memcpy(&g_b, &g_a, sizeof g_a);
    sample_set(&g_b, ref, 30);
    for (i = 0; i < 8u; i++) {
        gait_step_cmd_t b = st;
        int want = -ERANGE;
        switch (i) {
        case 0: b.length_m = NAN; want = -EINVAL; break;
        case 1: b.turn_rad = INFINITY; want = -EINVAL; break;
        case 2: b.lateral_m = -INFINITY; want = -EINVAL; break;
        case 3: b.length_m = p.max_length_m + 0.01; break;
        case 4: b.length_m = -p.max_length_m - 0.01; break;
        case 5: b.lateral_m = p.max_lateral_m + 0.001; break;
        case 6: b.turn_rad = p.max_turn_rad + 0.01; break;
        default: want = -EPIPE; break; /* a valid step after gait_stop */
        }
        memcpy(&g_b, &g_a, sizeof g_a);
        err = gait_push(&g_b, &b);
        ck_assert_int_eq(err, want);
        ck_assert_mem_eq(&g_b, &g_a, sizeof g_a);
        sample_set(&g_b, got, 30);
        ck_assert_mem_eq(got, ref, sizeof ref);
    }
    memcpy(&g_b, &g_a, sizeof g_a);
    ck_assert_int_eq(gait_push_pause(&g_b, 0.0), -EINVAL);
    ck_assert_int_eq(gait_push_pause(&g_b, NAN), -EINVAL);
    ck_assert_int_eq(gait_push_pause(&g_b, 1.0), -EPIPE);
    ck_assert_mem_eq(&g_b, &g_a, sizeof g_a);

    /* a full queue */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    for (i = 0; i < STRIDE_MAX_STEPS; i++) ck_assert_int_eq(gait_push(&g_a, &st), 0);
    ck_assert_uint_eq(gait_queued(&g_a), STRIDE_MAX_STEPS);
    memcpy(&g_b, &g_a, sizeof g_a);
    sample_set(&g_b, ref, 30);
    memcpy(&g_b, &g_a, sizeof g_a);
    ck_assert_int_eq(gait_push(&g_b, &st), -ENOSPC);
    ck_assert_int_eq(gait_push_pause(&g_b, 1.0), -ENOSPC);
    sample_set(&g_b, got, 30);
    ck_assert_mem_eq(got, ref, sizeof ref);

    /* bad sample times */
    {
        gait_sample_t s;
        ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 5.0), 0);
        ck_assert_int_eq(gait_sample(&g_a, NAN, &s), -EINVAL);
        ck_assert_int_eq(gait_sample(&g_a, 4.999, &s), -EINVAL);
        ck_assert_int_eq(gait_sample(&g_a, INFINITY, &s), -EINVAL);
        ck_assert_int_eq(gait_sample(&g_a, 5.0, &s), 0);
        ck_assert_int_eq(s.walking, 0);
    }
}
END_TEST

START_TEST(push_while_walking)
{
    gait_params_t p;
    gait_step_cmd_t st = {0.2, 0.0, 0.0, 0.0, 0.0, 0.0};
    static gait_foothold_t ha[STRIDE_MAX_FOOTHOLDS], hb[STRIDE_MAX_FOOTHOLDS];
    gait_sample_t s;
    uint32_t na, nb, i;
    long k;
    int pushed = 0;
    gait_default_params(&p);
    /* reference: all 8 steps queued up front */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    for (i = 0; i < 8u; i++) ck_assert_int_eq(gait_push(&g_a, &st), 0);
    ck_assert_int_eq(gait_stop(&g_a), 0);
    /* the same steps, 3 at first and 5 more pushed once walking (before they are needed) */
    ck_assert_int_eq(gait_init(&g_b, &p, 0, 0, 0, 0.0), 0);
    for (i = 0; i < 3u; i++) ck_assert_int_eq(gait_push(&g_b, &st), 0);
    for (k = 0; k < 12000; k++) {
        double t = (double)k * 1e-3;
        ck_assert_int_eq(gait_sample(&g_a, t, &s), 0);
        ck_assert_int_eq(gait_sample(&g_b, t, &s), 0);
        if (!pushed && s.step_index == 1u) { /* the first step is down */
            pushed = 1;
            ck_assert(s.walking);
            for (i = 0; i < 5u; i++) ck_assert_int_eq(gait_push(&g_b, &st), 0);
            ck_assert_int_eq(gait_stop(&g_b), 0);
            ck_assert_int_eq(gait_push(&g_b, &st), -EPIPE);
        }
    }
    ck_assert(pushed);
    ck_assert_int_eq(s.walking, 0);
    na = gait_footholds(&g_a, ha, STRIDE_MAX_FOOTHOLDS);
    nb = gait_footholds(&g_b, hb, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_eq(na, 2u + 9u);
    ck_assert_uint_eq(nb, na);
    for (i = 0; i < na; i++) {
        ck_assert_double_eq_tol(hb[i].foot.x_m, ha[i].foot.x_m, 1e-12);
        ck_assert_double_eq_tol(hb[i].foot.y_m, ha[i].foot.y_m, 1e-12);
    }
    ck_assert_double_eq_tol(s.com_m[0], 1.6, 0.005);
    /* after rest, pushes are accepted again and start a new walk */
    ck_assert_int_eq(gait_push(&g_b, &st), 0);
    ck_assert_int_eq(gait_sample(&g_b, 12.0, &s), 0);
    ck_assert_int_eq(s.walking, 1);
}
END_TEST

/* A controller that samples the pattern now and a look-ahead that samples it 0.8 s ahead (the
 * ZMP compensation, mbzmp.h) share one generator: whatever is pushed, whenever (at rest, with a
 * step under way, after the queue ran dry), the answer for an instant never changes between
 * the look-ahead's asking and the controller's. Pushes at pseudo-random instants; the
 * controller asks in between the look-ahead's grid instants, as in ctrl.c. */
#define AHEAD_TICKS 800
START_TEST(two_samplers_one_pattern)
{
    gait_params_t p;
    static gait_sample_t early[AHEAD_TICKS + 1];
    gait_sample_t s, a;
    long k, n_cmp = 0, n_walk = 0, n_rest = 0;
    unsigned seed = 12345u;
    int stopped = 0;
    gait_default_params(&p);
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 1.0), 0);
    for (k = 0; k < 36000; k++) {
        double t = (double)k * 1e-3;
        long ka = k + AHEAD_TICKS;
        /* the look-ahead asks every 5 ms (mbzmp's grid), the controller every 1 ms */
        if (t >= 1.0 && ka % 5 == 0) {
            ck_assert_int_eq(gait_sample(&g_a, (double)ka * 1e-3, &a), 0);
            early[ka % (AHEAD_TICKS + 1)] = a;
        }
        if (t >= 1.0 + AHEAD_TICKS * 1e-3) ck_assert_int_eq(gait_sample(&g_a, t, &s), 0);
        if (t >= 1.0 + AHEAD_TICKS * 1e-3 && k % 5 == 0) {
            const gait_sample_t *e = &early[k % (AHEAD_TICKS + 1)];
            unsigned l;
            ck_assert_double_eq(s.com_m[0], e->com_m[0]);
            ck_assert_double_eq(s.com_m[1], e->com_m[1]);
            ck_assert_msg(fabs(s.com_acc_mps2[0] - e->com_acc_mps2[0]) <= 0.0, "t %.3f acc %g early %g support %d %d walking %d phase %g %g", t, s.com_acc_mps2[0], e->com_acc_mps2[0], s.support, e->support, s.walking, s.phase, e->phase);
            ck_assert_int_eq(s.support, e->support);
            ck_assert_int_eq(s.walking, e->walking);
            for (l = 0; l < STRIDE_NUM_LEGS; l++) {
                ck_assert_double_eq(s.foot[l].x_m, e->foot[l].x_m);
                ck_assert_double_eq(s.foot[l].y_m, e->foot[l].y_m);
                ck_assert_double_eq(s.foot[l].z_m, e->foot[l].z_m);
            }
            n_cmp++;
            if (s.walking) n_walk++;
        }
        /* a command now and then: one to three steps, sometimes a long quiet spell */
        seed = seed * 1103515245u + 12345u;
        if (!stopped && k > 2500 && (seed >> 16) % 900u == 0u && gait_queued(&g_a) < 2u) {
            gait_step_cmd_t st;
            unsigned n = 1u + (seed >> 8) % 3u, i;
            memset(&st, 0, sizeof st);
            st.length_m = 0.02 * (double)((seed >> 4) % 8u);
            st.lateral_m = 0.0;
            st.turn_rad = 0.05 * ((double)((seed >> 12) % 5u) - 2.0);
            for (i = 0; i < n; i++) (void)gait_push(&g_a, &st);
        }
        /* stop at 12 s and walk again once at rest (steps pushed at rest), stop for good at 30 s */
        if (!stopped && (k == 12000 || k == 30000)) {
            ck_assert_int_eq(gait_stop(&g_a), 0);
            stopped = k == 12000 ? 1 : 2;
        }
        if (stopped == 1 && k > 12000 && !s.walking) {
            n_rest++;
            stopped = 0;
        }
    }
    ck_assert_int_eq(s.walking, 0);
    ck_assert(n_cmp > 6000);
    ck_assert(n_walk > 1000); /* the pushes did make it walk */
    ck_assert_int_eq(n_rest, 1);
}
END_TEST

START_TEST(empty_queue_walks_in_place)
{
    gait_params_t p;
    gait_step_cmd_t st = {0.2, 0.0, 0.0, 0.0, 0.0, 0.0};
    gait_sample_t s;
    static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    uint32_t n, i;
    long k;
    gait_default_params(&p);
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(gait_push(&g_a, &st), 0);
    for (k = 0; k < 4000; k++) {
        ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &s), 0);
        ck_assert(s.walking);
    }
    ck_assert_int_eq(gait_stop(&g_a), 0);
    for (; k < 8000; k++) ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &s), 0);
    ck_assert_int_eq(s.walking, 0);
    n = gait_footholds(&g_a, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert(n > 6u);
    /* in place: after the first step no foothold moves forward of the body's rest */
    for (i = 3; i < n; i++) ck_assert(fabs(h[i].foot.x_m - 0.2) < 0.03);
    ck_assert_double_eq_tol(s.com_m[0], 0.2, 0.03);
}
END_TEST

START_TEST(stop_and_go_rests_in_the_pause)
{
    scenario_t sc;
    gait_sample_t s;
    long k, still = 0, walking_still = 0;
    ck_assert_int_eq(scenario_by_name("stop-and-go", &sc), 0);
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    for (k = 1; k < 14000; k++) {
        ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &s), 0);
        if (fabs(s.com_vel_mps[0]) + fabs(s.com_vel_mps[1]) < 1e-12) {
            still++;
            if (s.walking) {
                walking_still++;
                ck_assert_int_eq((int)s.support, (int)GAIT_DOUBLE);
                ck_assert_double_eq_tol(s.com_m[0], 0.8, 0.005); /* after 4 steps of 0.2 m */
            }
        }
    }
    /* the 1 s pause: at rest, the walk still going on */
    ck_assert_msg(labs(walking_still - 1000) <= 1, "at rest %ld ms inside the walk", walking_still);
    ck_assert(still > walking_still);
    ck_assert_int_eq(s.walking, 0);
    ck_assert_double_eq_tol(s.com_m[0], 1.6, 0.005);
}
END_TEST

/* A small LCG for reproducible random walks (not the C library's rand()). */
static double lcg(uint32_t *st)
{
    *st = *st * 1664525u + 1013904223u;
    return (double)(*st >> 8) / 16777216.0;
}

START_TEST(random_walks_stay_consistent)
{
    /* random step sequences within the limits (reversals, turns both ways, pauses) */
    uint32_t st = 12345u;
    double worst = 1e9;
    int w;
    for (w = 0; w < 40; w++) {
        scenario_t sc;
        gait_sample_t last;
        double ve, m;
        uint32_t i, n;
        ck_assert_int_eq(scenario_by_name("stand", &sc), 0);
        n = 1u + (uint32_t)(lcg(&st) * 10.0);
        for (i = 0; i < n; i++) {
            sc.steps[i].length_m = (2.0 * lcg(&st) - 1.0) * sc.gait.max_length_m;
            sc.steps[i].lateral_m = (2.0 * lcg(&st) - 1.0) * 0.999 * sc.gait.max_lateral_m;
            sc.steps[i].turn_rad = (2.0 * lcg(&st) - 1.0) * sc.gait.max_turn_rad;
            if (lcg(&st) < 0.15) sc.pause_after_s[i] = 0.4;
        }
        sc.n_steps = n;
        m = walk(&g_a, &sc, 1000.0, &last, &ve);
        if (m < worst) worst = m;
    }
    printf("gait: 40 random walks: worst finite-difference ZMP margin %.4f m\n", worst);
    ck_assert(worst > 0.0);
}
END_TEST

/* One axis of single support by RK4 at 1e-5 s (ZMP at the origin): (x, v) over t. */
static void ss_rk4(double w2, double t, double *x, double *v)
{
    long n = lround(t / 1e-5), i;
    const double h = 1e-5;
    for (i = 0; i < n; i++) {
        double k1x = *v, k1v = w2 * *x;
        double k2x = *v + 0.5 * h * k1v, k2v = w2 * (*x + 0.5 * h * k1x);
        double k3x = *v + 0.5 * h * k2v, k3v = w2 * (*x + 0.5 * h * k2x);
        double k4x = *v + h * k3v, k4v = w2 * (*x + h * k3x);
        *x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        *v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
}

START_TEST(footholds_minimise_n)
{
    /* A straight walk: every foothold G_j the generator placed minimises the control law's N
     * for the aim of the support on it, moving it 1 mm either way in x or y increases N. The
     * aim (the symmetric steady step from G_j to the next nominal foothold) and the end states
     * are computed here by RK4, the body state from the generator's samples. */
    scenario_t sc;
    static gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    gait_sample_t s;
    double w2, a1, b1, x, v, kx, ky, ts, td;
    uint32_t n, j;
    long k;
    ck_assert_int_eq(scenario_by_name("straight", &sc), 0);
    ts = sc.gait.t_single_s;
    td = sc.gait.t_double_s;
    w2 = sc.gait.g_mps2 / sc.gait.z_c_m;
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    for (k = 0; k < 8000; k++) ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &s), 0);
    n = gait_footholds(&g_a, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_eq(n, 2u + 11u);
    /* the linear map of single support: x(T_s) = a1 x0 + b1 v0 */
    x = 1.0; v = 0.0; ss_rk4(w2, ts, &x, &v); a1 = x;
    x = 0.0; v = 1.0; ss_rk4(w2, ts, &x, &v); b1 = x;
    kx = (1.0 + a1) / b1; /* symmetric x: from (-x_bar, v) to (x_bar, v): v = kx x_bar */
    ky = (a1 - 1.0) / b1; /* symmetric y: from (y_bar, -v) to (y_bar, v): v = ky y_bar */
    /* footholds 2..10 are steps 1..9 (step 10's aim is the stop); each is followed by a step */
    for (j = 2; j < 11u; j++) {
        const gait_foothold_t *gj = &h[j];
        uint32_t step = j - 1u; /* steps completed when G_j lands */
        double nom_next_x = sc.steps[0].length_m * (double)(step + 1u);
        double nom_next_y = (gj->leg == 0 ? -0.5 : 0.5) * sc.gait.foot_sep_m;
        double c[2], vel[2], aim[2][2];
        int axis;
        gait_sample_t lo;
        /* the body at the start of the support on G_j (end of the double support) */
        ck_assert_int_eq(gait_init(&g_b, &sc.gait, 0, 0, 0, 0.0), 0);
        ck_assert_int_eq(scenario_queue(&sc, &g_b), 0);
        ck_assert_int_eq(gait_sample(&g_b, gj->t_touchdown_s + td, &lo), 0);
        c[0] = lo.com_m[0]; c[1] = lo.com_m[1];
        vel[0] = lo.com_vel_mps[0]; vel[1] = lo.com_vel_mps[1];
        {
            double sx = nom_next_x - gj->foot.x_m, sy = nom_next_y - gj->foot.y_m;
            double xb = sx / (2.0 + kx * td), yb = sy / (2.0 + ky * td);
            aim[0][0] = xb; aim[0][1] = kx * xb;
            aim[1][0] = yb; aim[1][1] = ky * yb;
        }
        for (axis = 0; axis < 2; axis++) {
            double nv[3], g0 = axis == 0 ? gj->foot.x_m : gj->foot.y_m;
            int q;
            for (q = 0; q < 3; q++) {
                double gq = g0 + (q - 1) * 1e-3, xf = c[axis] - gq, vf = vel[axis];
                ss_rk4(w2, ts, &xf, &vf);
                nv[q] = sc.gait.weight_a * (aim[axis][0] - xf) * (aim[axis][0] - xf) +
                        sc.gait.weight_b * (aim[axis][1] - vf) * (aim[axis][1] - vf);
            }
            ck_assert_msg(nv[0] > nv[1] && nv[2] > nv[1], "foothold %u axis %d: N %.3g %.3g %.3g",
                          (unsigned)j, axis, nv[0], nv[1], nv[2]);
        }
    }
}
END_TEST

/* A pendulum whose exponential overflows within one support (z_c = 1 um: T_c = 0.32 ms, and
 * cosh(T_s / T_c) is past DBL_MAX): the plan's state is no longer finite. gait_sample must say
 * so (-EDOM, the sample untouched) rather than answer with a COM it could not compute. */
START_TEST(overflowing_pendulum_refused)
{
    gait_params_t p;
    gait_step_cmd_t st = {0.1, 0.0, 0.0, 0.0, 0.0, 0.0};
    unsigned i, n_ok = 0, n_edom = 0;
    gait_default_params(&p);
    p.z_c_m = 1e-6;
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    for (i = 0; i < 400u; i++) {
        gait_sample_t s;
        int err;
        memset(&s, 0, sizeof s);
        s.com_m[0] = 123.0;
        if (i == 20u) { /* 0.2 s standing, then the walk */
            unsigned k;
            for (k = 0; k < 4u; k++) ck_assert_int_eq(gait_push(&g_a, &st), 0);
            ck_assert_int_eq(gait_stop(&g_a), 0);
        }
        err = gait_sample(&g_a, 0.01 * i, &s);
        if (err == 0) {
            ck_assert_msg(isfinite(s.com_m[0]) && isfinite(s.com_m[1]) &&
                              isfinite(s.com_vel_mps[0]) && isfinite(s.com_vel_mps[1]) &&
                              isfinite(s.com_acc_mps2[0]) && isfinite(s.com_acc_mps2[1]),
                          "t %.2f s: answered 0 with COM %g %g, vel %g %g, acc %g %g", 0.01 * i,
                          s.com_m[0], s.com_m[1], s.com_vel_mps[0], s.com_vel_mps[1],
                          s.com_acc_mps2[0], s.com_acc_mps2[1]);
            n_ok++;
        } else {
            ck_assert_int_eq(err, -EDOM);
            ck_assert_double_eq(s.com_m[0], 123.0); /* untouched */
            n_edom++;
        }
    }
    /* standing before the walk is exact (the COM on the ZMP); the walk itself is refused */
    ck_assert_uint_ge(n_ok, 20u);
    ck_assert_uint_gt(n_edom, 300u);
}
END_TEST

/* A walk restarted from rest at t by gait_restart_at, after a sampler ran ahead on the rest, is
 * the walk of a pattern that was never sampled past t; the answers up to t stay the rest's. */
START_TEST(restart_at_gives_up_the_answers_ahead)
{
    gait_params_t p;
    gait_step_cmd_t st = {0.1, 0.0, 0.0, 0.0, 0.0, 0.0};
    gait_sample_t a, b;
    double tr = -1.0;
    int i, k;
    gait_default_params(&p);
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(gait_init(&g_b, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(gait_push(&g_a, &st), 0);
    ck_assert_int_eq(gait_restart_at(&g_a, 0.5, &tr), 0); /* never sampled: the walk starts at t0 */
    ck_assert_double_eq(tr, 0.0);
    ck_assert_int_eq(gait_sample(&g_a, 0.5, &a), 0);
    ck_assert_int_eq(a.walking, 1);
    ck_assert_int_eq(gait_restart_at(&g_a, 0.5, &tr), -EAGAIN); /* walking: not at rest */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(gait_restart_at(&g_a, 0.5, &tr), -EAGAIN); /* at rest, nothing queued */
    for (k = 0; k <= 1300; k++) ck_assert_int_eq(gait_sample(&g_a, (double)k * 1e-3, &a), 0); /* ahead */
    for (k = 0; k <= 500; k++) ck_assert_int_eq(gait_sample(&g_b, (double)k * 1e-3, &b), 0);
    for (i = 0; i < 3; i++) {
        ck_assert_int_eq(gait_push(&g_a, &st), 0);
        ck_assert_int_eq(gait_push(&g_b, &st), 0);
    }
    ck_assert_int_eq(gait_stop(&g_a), 0);
    ck_assert_int_eq(gait_stop(&g_b), 0);
    ck_assert_int_eq(gait_restart_at(&g_a, NAN, &tr), -EINVAL);
    ck_assert_int_eq(gait_restart_at(NULL, 0.5, &tr), -EINVAL);
    ck_assert_int_eq(gait_restart_at(&g_a, 0.5, NULL), -EINVAL);
    ck_assert_int_eq(gait_restart_at(&g_a, 0.5, &tr), 0);
    ck_assert_double_eq(tr, 0.5);
    for (k = 500; k <= 6000; k++) {
        double t = (double)k * 1e-3;
        ck_assert_int_eq(gait_sample(&g_a, t, &a), 0);
        ck_assert_int_eq(gait_sample(&g_b, t, &b), 0);
        /* the same arithmetic on the same plan: the same bits */
        ck_assert_msg(memcmp(a.com_m, b.com_m, sizeof a.com_m) == 0 &&
                          memcmp(a.zmp_m, b.zmp_m, sizeof a.zmp_m) == 0 &&
                          memcmp(a.foot, b.foot, sizeof a.foot) == 0 && a.walking == b.walking,
                      "restarted walk differs at %.3f s", t);
        if (k == 500) ck_assert_int_eq(a.walking, 0);  /* t itself stays the rest's */
        if (k == 501) ck_assert_int_eq(a.walking, 1);  /* the walk starts right after it */
    }
    ck_assert_int_eq(gait_restart_at(&g_a, 6.0, &tr), -EAGAIN); /* at rest again, nothing queued */
    /* before the rest's start: the walk restarts at the rest's start */
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 2.0), 0);
    ck_assert_int_eq(gait_sample(&g_a, 2.5, &a), 0);
    ck_assert_int_eq(gait_push(&g_a, &st), 0);
    ck_assert_int_eq(gait_restart_at(&g_a, 1.0, &tr), 0);
    ck_assert_double_eq(tr, 2.0);
}
END_TEST

static Suite *gait_suite(void)
{
    Suite *s = suite_create("gait");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, zmp_inside_support_every_scenario);
    tcase_add_test(tc, zmp_inside_support_varied_steps);
    tcase_add_test(tc, random_walks_stay_consistent);
    tcase_add_test(tc, circle_closes);
    tcase_add_test(tc, footholds_minimise_n);
    tcase_add_test(tc, footholds_independent_of_rate);
    tcase_add_test(tc, samples_independent_of_sampling);
    tcase_add_test(tc, swing_lands_on_foothold_at_rest);
    tcase_add_test(tc, touchdown_instant_is_double_support);
    tcase_add_test(tc, body_yaw_faces_walking_direction);
    tcase_add_test(tc, bad_input_rejected_plan_intact);
    tcase_add_test(tc, push_while_walking);
    tcase_add_test(tc, empty_queue_walks_in_place);
    tcase_add_test(tc, two_samplers_one_pattern);
    tcase_add_test(tc, stop_and_go_rests_in_the_pause);
    tcase_add_test(tc, overflowing_pendulum_refused);
    tcase_add_test(tc, restart_at_gives_up_the_answers_ahead);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(gait_suite)
