/* Unit tests for the step adjustment (stepadj.h) and the re-plan it drives (gait_replan).
 * Golden values by hand (the limits, the trigger), and the control law's promise checked by an
 * independent method: the re-planned landing G minimises (42)'s N = a (x_d - x_f)^2 +
 * b (v_d - v_f)^2 over G, with the next support's end state (x_f, v_f) integrated numerically
 * (RK4 of x'' = x / T_c^2) and the aim (x_d, v_d) the paper's walk primitive written out here. */
#include <check.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "stepadj.h"

static stepadj_config_t cfg_hand(void)
{
    stepadj_config_t c;
    c.omega_per_s = 4.0;
    c.t_conv_s = 0.15;
    c.margin_m = 0.01;
    c.e_min_m = 0.005;
    c.max_u = 0.6;
    c.min_gap_s = 0.1;
    c.max_dx_m = 0.35;
    c.max_sep_m = 0.35;
    c.margin_coll_m = 0.01;
    c.reach_m = 0.42;
    c.foot_length_m = 0.2;
    c.foot_width_m = 0.1;
    return c;
}

static gait_foot_t foot(double x, double y, double yaw)
{
    gait_foot_t f;
    f.x_m = x;
    f.y_m = y;
    f.z_m = 0.0;
    f.yaw_rad = yaw;
    f.pitch_rad = 0.0;
    f.roll_rad = 0.0;
    return f;
}

START_TEST(limits_by_hand)
{
    stepadj_config_t c = cfg_hand();
    gait_foot_t sup = foot(0.0, 0.0, 0.0), l;
    /* inside every limit: untouched */
    l = foot(0.1, 0.2, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), 0u);
    ck_assert_double_eq_tol(l.x_m, 0.1, 1e-15);
    ck_assert_double_eq_tol(l.y_m, 0.2, 1e-15);
    /* too close for equal yaws: 0.05 + 0.01 + 0.05 = 0.11 to the left of the support */
    l = foot(0.1, 0.05, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_COLLISION);
    ck_assert_double_eq_tol(l.x_m, 0.1, 1e-12);
    ck_assert_double_eq_tol(l.y_m, 0.11, 1e-12);
    /* a left foot that would cross to the right side */
    l = foot(0.0, -0.1, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_COLLISION);
    ck_assert_double_eq_tol(l.y_m, 0.11, 1e-12);
    /* a right foot: its side is -y */
    l = foot(0.0, 0.0, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 1u, &l), STEPADJ_LIM_COLLISION);
    ck_assert_double_eq_tol(l.y_m, -0.11, 1e-12);
    /* too long: 0.35, then within reach (hypot(0.35, 0.2) = 0.403) */
    l = foot(0.5, 0.2, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_LENGTH);
    ck_assert_double_eq_tol(l.x_m, 0.35, 1e-12);
    /* too far: hypot(0.3, 0.34) > 0.42, x = sqrt(0.42^2 - 0.34^2) = 0.246577 */
    l = foot(-0.3, 0.34, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_REACH);
    ck_assert_double_eq_tol(l.x_m, -0.246577, 1e-6);
    ck_assert_double_eq_tol(l.y_m, 0.34, 1e-12);
    /* too wide */
    l = foot(0.0, 0.5, 0.0);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_LATERAL);
    ck_assert_double_eq_tol(l.y_m, 0.35, 1e-12);
    /* a turned landing takes more room: 0.06 + 0.1 sin 0.4 + 0.05 cos 0.4 = 0.144995 */
    l = foot(0.0, 0.12, 0.4);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 0u, &l), STEPADJ_LIM_COLLISION);
    ck_assert_double_eq_tol(l.y_m, 0.144995, 1e-6);
    /* in a yawed support's frame: facing +y, its right is +x */
    sup = foot(1.0, 1.0, 1.5707963267948966);
    l = foot(1.05, 1.1, 1.5707963267948966);
    ck_assert_uint_eq(stepadj_limit(&c, &sup, 1u, &l), STEPADJ_LIM_COLLISION);
    ck_assert_double_eq_tol(l.x_m, 1.11, 1e-12);
    ck_assert_double_eq_tol(l.y_m, 1.1, 1e-12);
}
END_TEST

/* A single support on the left foot at the origin, the pattern's COM and ZMP there, at rest. */
static gait_sample_t ss_sample(void)
{
    gait_sample_t p;
    memset(&p, 0, sizeof p);
    p.support = GAIT_LEFT;
    p.foot[0] = foot(0.0, 0.0, 0.0);
    p.foot[1] = foot(0.0, -0.18, 0.0);
    p.walking = 1;
    p.phase = 0.3;
    return p;
}

START_TEST(trigger_by_hand)
{
    stepadj_config_t c = cfg_hand();
    gait_params_t gp;
    stepadj_t s;
    gait_sample_t p = ss_sample();
    const double c0[2] = {0.0, 0.0};
    double v[2];
    gait_default_params(&gp);
    ck_assert_int_eq(stepadj_init(&s, &c, &gp), 0);
    /* the capture point 0.09 ahead: inside the 0.09 half-length (0.1 less the margin) */
    v[0] = 4.0 * 0.089;
    v[1] = 0.0;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 0);
    /* 0.1 ahead: 1 cm beyond, more than e_min */
    v[0] = 4.0 * 0.1;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 1);
    /* sideways the foot is narrower: 0.047 to the left is 7 mm beyond 0.04 */
    v[0] = 0.0;
    v[1] = 4.0 * 0.047;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 1);
    v[1] = 4.0 * 0.043;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 0); /* 3 mm beyond: under e_min */
    /* not in single support, or a non-finite estimate: never */
    v[1] = 1.0;
    p.support = GAIT_DOUBLE;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 0);
    p.support = GAIT_LEFT;
    v[0] = NAN;
    ck_assert_int_eq(stepadj_need(&s, &p, c0, v), 0);
}
END_TEST

/* A straight walk of six 0.15 m steps, sampled (with a look-ahead 0.8 s further, as the
 * controller's compensation does) up to the first instant at or after phase ph of the single
 * support that ends step n (the foothold index n + 1: the two standing feet come first). */
static double walk_to(gait_t *g, uint32_t n, double ph, gait_sample_t *s)
{
    gait_params_t p;
    gait_step_cmd_t c = {0.15, 0.0, 0.0, 0.0, 0.0, 0.0};
    gait_sample_t a;
    double t;
    unsigned i;
    gait_default_params(&p);
    ck_assert_int_eq(gait_init(g, &p, 0.0, 0.0, 0.0, 0.0), 0);
    for (i = 0; i < 6u; i++) ck_assert_int_eq(gait_push(g, &c), 0);
    ck_assert_int_eq(gait_stop(g), 0);
    for (t = 0.0; t < 20.0; t += 0.001) {
        ck_assert_int_eq(gait_sample(g, t + 0.8, &a), 0);
        ck_assert_int_eq(gait_sample(g, t, s), 0);
        if (s->support != GAIT_DOUBLE && s->step_index + 1u == n && s->phase >= ph) return t;
    }
    ck_abort_msg("the walk never reached step %u", (unsigned)n);
    return 0.0;
}

static gait_foothold_t hold_of(const gait_t *g, uint32_t i)
{
    gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    uint32_t n = gait_footholds(g, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_gt(n, i);
    return h[i];
}

START_TEST(own_state_changes_nothing)
{
    gait_t g;
    gait_sample_t s, s2;
    double t = walk_to(&g, 3u, 0.3, &s);
    gait_foothold_t before = hold_of(&g, 4u), after;
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, s.com_vel_mps, NULL, NULL), 0);
    after = hold_of(&g, 4u);
    ck_assert_double_eq_tol(after.foot.x_m, before.foot.x_m, 1e-9);
    ck_assert_double_eq_tol(after.foot.y_m, before.foot.y_m, 1e-9);
    ck_assert_int_eq(gait_sample(&g, t + 0.2, &s2), 0);
    ck_assert_int_eq(gait_sample(&g, t, &s2), 0);
    ck_assert_double_eq_tol(s2.com_m[0], s.com_m[0], 1e-12);
    ck_assert_double_eq_tol(s2.foot[1].x_m, s.foot[1].x_m, 1e-12);
}
END_TEST

/* x'' = x / tc^2 over dt by RK4 in n steps. */
static void rk4(double tc, double dt, unsigned n, double *x, double *v)
{
    double h = dt / (double)n, w = 1.0 / (tc * tc);
    unsigned i;
    for (i = 0; i < n; i++) {
        double k1x = *v, k1v = w * *x;
        double k2x = *v + 0.5 * h * k1v, k2v = w * (*x + 0.5 * h * k1x);
        double k3x = *v + 0.5 * h * k2v, k3v = w * (*x + 0.5 * h * k2x);
        double k4x = *v + h * k3v, k4v = w * (*x + h * k3x);
        *x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        *v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
}

/* (42)'s N for a landing at G (forward axis): the COM at touchdown (ctd, vtd) crosses double
 * support at vtd, the next support on G ends at (x_f, v_f); the aim is the primitive of the
 * step from G to the nominal foothold at xn. */
static double cost_at(const gait_params_t *p, double ctd, double vtd, double xn, double G)
{
    double tc = sqrt(p->z_c_m / p->g_mps2), C = cosh(p->t_single_s / tc), S = sinh(p->t_single_s / tc);
    double x = ctd + vtd * p->t_double_s - G, v = vtd;
    double xd = (xn - G) / (2.0 + (1.0 + C) * p->t_double_s / (tc * S));
    double vd = xd * (1.0 + C) / (tc * S);
    rk4(tc, p->t_single_s, 400u, &x, &v);
    return p->weight_a * (xd - x) * (xd - x) + p->weight_b * (vd - v) * (vd - v);
}

START_TEST(landing_follows_42)
{
    gait_t g;
    gait_sample_t s, td;
    gait_params_t p;
    double t = walk_to(&g, 3u, 0.3, &s), v[2], G, n0, dG;
    gait_foothold_t before = hold_of(&g, 4u), after;
    gait_default_params(&p);
    /* pushed forward: 0.1 m/s faster than planned */
    v[0] = s.com_vel_mps[0] + 0.1;
    v[1] = s.com_vel_mps[1];
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, v, NULL, NULL), 0);
    after = hold_of(&g, 4u);
    G = after.foot.x_m;
    ck_assert_double_gt(G - before.foot.x_m, 0.02); /* the foot lands further ahead */
    ck_assert_int_eq(gait_sample(&g, after.t_touchdown_s - 1e-6, &td), 0);
    /* step 3 lands at G, step 4's nominal foothold is at 4 x 0.15 */
    n0 = cost_at(&p, td.com_m[0], td.com_vel_mps[0], 0.6, G);
    for (dG = -0.004; dG <= 0.0041; dG += 0.001) {
        if (fabs(dG) < 1e-6) continue;
        ck_assert_double_ge(cost_at(&p, td.com_m[0], td.com_vel_mps[0], 0.6, G + dG), n0 - 1e-12);
    }
}
END_TEST

/* gait_replan's landing limit for the test: the hand configuration's stepadj_limit. */
static void hand_limit(void *ctx, const gait_foot_t *support, unsigned swing_leg, gait_foot_t *land)
{
    (void)stepadj_limit((const stepadj_config_t *)ctx, support, swing_leg, land);
}

START_TEST(inward_push_respects_collision)
{
    gait_t g;
    gait_sample_t s;
    stepadj_config_t c = cfg_hand();
    double t = walk_to(&g, 3u, 0.3, &s), v[2];
    gait_foothold_t h;
    unsigned sw = s.support == GAIT_LEFT ? 1u : 0u;
    const gait_foot_t *sup = &s.foot[1u - sw];
    double side = sw == 0u ? 1.0 : -1.0;
    /* pushed hard toward the support leg: (42) alone would cross the legs */
    v[0] = s.com_vel_mps[0];
    v[1] = s.com_vel_mps[1] - side * 0.6;
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, v, NULL, NULL), 0);
    h = hold_of(&g, 4u);
    ck_assert_double_lt(side * (h.foot.y_m - sup->y_m), 0.11);
    walk_to(&g, 3u, 0.3, &s);
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, v, hand_limit, &c), 0);
    h = hold_of(&g, 4u);
    ck_assert_double_ge(side * (h.foot.y_m - sup->y_m), 0.11 - 1e-12);
}
END_TEST

START_TEST(replan_refusals)
{
    gait_t g;
    gait_sample_t s;
    double t = walk_to(&g, 3u, 0.3, &s), bad[2] = {NAN, 0.0};
    gait_t copy = g;
    ck_assert_int_eq(gait_replan(&g, t, bad, s.com_vel_mps, NULL, NULL), -EINVAL);
    ck_assert_int_eq(gait_replan(&g, g.t_last_s + 0.01, s.com_m, s.com_vel_mps, NULL, NULL), -EINVAL);
    ck_assert_int_eq(gait_replan(NULL, t, s.com_m, s.com_vel_mps, NULL, NULL), -EINVAL);
    ck_assert_int_eq(memcmp(&g, &copy, sizeof g), 0);
    /* in double support, late in the swing, or with the stop already planned: -EBUSY */
    t = walk_to(&g, 3u, 0.0, &s);
    while (s.support != GAIT_DOUBLE) ck_assert_int_eq(gait_sample(&g, t += 0.001, &s), 0);
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, s.com_vel_mps, NULL, NULL), -EBUSY);
    t = walk_to(&g, 3u, 0.8, &s);
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, s.com_vel_mps, NULL, NULL), -EBUSY);
    t = walk_to(&g, 6u, 0.3, &s);
    copy = g;
    ck_assert_int_eq(gait_replan(&g, t, s.com_m, s.com_vel_mps, NULL, NULL), -EBUSY);
    ck_assert_int_eq(memcmp(&g, &copy, sizeof g), 0);
}
END_TEST

START_TEST(update_acts_once_per_gap)
{
    gait_t g;
    gait_sample_t s;
    gait_params_t gp;
    stepadj_config_t c;
    stepadj_t sa;
    double t = walk_to(&g, 3u, 0.2, &s), v[2];
    gait_default_params(&gp);
    ck_assert_int_eq(stepadj_default_config(&c, &gp), 0);
    ck_assert_int_eq(stepadj_init(&sa, &c, &gp), 0);
    /* on the pattern: nothing */
    ck_assert_int_eq(stepadj_update(&sa, &g, &s, s.com_m, s.com_vel_mps), 0);
    v[0] = s.com_vel_mps[0] + 0.6;
    v[1] = s.com_vel_mps[1];
    ck_assert_int_eq(stepadj_update(&sa, &g, &s, s.com_m, v), 1);
    ck_assert_uint_eq(sa.cnt.replans, 1u);
    ck_assert_int_eq(gait_sample(&g, t + 0.05, &s), 0);
    v[0] = s.com_vel_mps[0] + 0.6;
    ck_assert_int_eq(stepadj_update(&sa, &g, &s, s.com_m, v), 0); /* within min_gap_s */
    ck_assert_int_eq(stepadj_update(NULL, &g, &s, s.com_m, v), -EINVAL);
    c.max_u = 0.9;
    ck_assert_int_eq(stepadj_init(&sa, &c, &gp), -EINVAL);
}
END_TEST

static Suite *stepadj_suite(void)
{
    Suite *s = suite_create("stepadj");
    TCase *tc_ = tcase_create("core");
    tcase_set_timeout(tc_, 30);
    tcase_add_test(tc_, limits_by_hand);
    tcase_add_test(tc_, trigger_by_hand);
    tcase_add_test(tc_, own_state_changes_nothing);
    tcase_add_test(tc_, landing_follows_42);
    tcase_add_test(tc_, inward_push_respects_collision);
    tcase_add_test(tc_, replan_refusals);
    tcase_add_test(tc_, update_acts_once_per_gap);
    suite_add_tcase(s, tc_);
    return s;
}

STRIDE_CHECK_MAIN(stepadj_suite)
