/* Check suite for mbzmp.h: no correction before the walk or standing still, the running filter
 * against a brute-force sum over the whole walk, and the point of it all: the corrected motion's
 * multibody ZMP (computed here from link positions, by its own finite differences) lies much
 * closer to the pattern's ZMP than the uncorrected one's. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check_main.h"
#include "gait.h"
#include "invdyn.h"
#include "kin.h"
#include "mbzmp.h"
#include "robot.h"
#include "scenario.h"

#define DT 0.001
#define N_TICKS 9000

static mbzmp_t mb;
static gait_t pat;
static double off[N_TICKS][2];

static void start(const char *name, scenario_t *s)
{
    uint32_t i;
    ck_assert_int_eq(scenario_by_name(name, s), 0);
    ck_assert_int_eq(gait_init(&pat, &s->gait, 0.0, 0.0, 0.0, s->t_walk_s), 0);
    for (i = 0; i < s->n_steps; i++) ck_assert_int_eq(gait_push(&pat, &s->steps[i]), 0);
    ck_assert_int_eq(gait_stop(&pat), 0);
    ck_assert_int_eq(mbzmp_init(&mb, robot_table(), &pat, s->t_walk_s), 0);
}

/* Run the filter tick by tick as the controller does; keep every Dp as it appears. */
static void run(const scenario_t *s, double dp_all[][2], uint32_t *n_all)
{
    int n;
    for (n = 0; n < N_TICKS; n++) {
        double t = n * DT;
        if (t >= s->t_walk_s - MBZMP_AHEAD_S) ck_assert_int_eq(mbzmp_update(&mb, t), 0);
        mbzmp_offset(&mb, t, off[n]);
        if (mb.n_dp > 0u) {
            uint32_t k = mb.n_dp - 1u;
            dp_all[k][0] = mb.dp[k % MBZMP_RING][0];
            dp_all[k][1] = mb.dp[k % MBZMP_RING][1];
            *n_all = mb.n_dp;
        }
    }
}

static double dp_all[4000][2];

START_TEST(test_nothing_before_the_walk_nor_standing)
{
    scenario_t s;
    uint32_t n_all = 0;
    int n;
    start("stand", &s);
    run(&s, dp_all, &n_all);
    for (n = 0; n < N_TICKS; n++) {
        /* standing still: only the COM tracking's micrometre residue moves the links */
        ck_assert_double_eq_tol(off[n][0], 0.0, 1e-6);
        ck_assert_double_eq_tol(off[n][1], 0.0, 1e-6);
    }
    start("straight", &s);
    run(&s, dp_all, &n_all);
    for (n = 0; n * DT < s.t_walk_s - MBZMP_AHEAD_S; n++) {
        ck_assert_double_eq(off[n][0], 0.0);
        ck_assert_double_eq(off[n][1], 0.0);
    }
    ck_assert(mb.max_dp_m > 0.05); /* the swing legs do move the multibody ZMP */
}
END_TEST

START_TEST(test_filter_equals_brute_force_sum)
{
    scenario_t s;
    uint32_t n_all = 0, k;
    int n;
    double w, worst = 0.0;
    start("straight", &s);
    run(&s, dp_all, &n_all);
    ck_assert_uint_gt(n_all, 1000u);
    w = mb.w_rad_s;
    for (n = (int)(s.t_walk_s / DT); n < N_TICKS - 1000; n += 7) {
        double t = n * DT, bx = 0.0, by = 0.0;
        for (k = 0; k < n_all; k++) {
            double tau = s.t_walk_s + k * MBZMP_DT_S;
            double e = exp(-w * fabs(t - tau));
            bx += e * dp_all[k][0];
            by += e * dp_all[k][1];
        }
        bx *= -0.5 * w * MBZMP_DT_S;
        by *= -0.5 * w * MBZMP_DT_S;
        worst = fmax(worst, hypot(off[n][0] - bx, off[n][1] - by));
    }
    /* the running filter drops what lies beyond its windows: exp(-w 0.8 s) ~ 3% of the tail */
    ck_assert_double_le(worst, 2e-3);
}
END_TEST

START_TEST(test_correction_brings_the_multibody_zmp_back)
{
    const robot_t *r = robot_table();
    scenario_t s;
    uint32_t n_all = 0;
    static gait_t look;
    static kin_tracker_t kt;
    static invdyn_links_t p[2][3];
    double w2, worst[2] = { 0.0, 0.0 }, sq[2] = { 0.0, 0.0 }, cnt[2] = { 0.0, 0.0 }, m[INVDYN_LINKS];
    int n, pass;
    unsigned i;
    start("straight", &s);
    look = pat;
    run(&s, dp_all, &n_all);
    w2 = STRIDE_GRAVITY_MPS2 / s.gait.z_c_m;
    m[0] = r->body.mass_kg;
    for (i = 0; i < STRIDE_NUM_JOINTS; i++) m[1u + i] = r->leg[i % STRIDE_JOINTS_PER_LEG].mass_kg;
    /* pass 0: the pattern's COM as it is; pass 1: with the correction added */
    for (pass = 0; pass < 2; pass++) {
        gait_t g = look;
        ck_assert_int_eq(kin_tracker_init(&kt, r), 0);
        for (n = (int)(s.t_walk_s / DT); n < N_TICKS - 1; n++) {
            gait_sample_t ps;
            kin_track_target_t tgt;
            kin_track_solution_t sol;
            unsigned l;
            ck_assert_int_eq(gait_sample(&g, n * DT, &ps), 0);
            tgt.com_m[0] = ps.com_m[0] + (pass ? off[n][0] : 0.0);
            tgt.com_m[1] = ps.com_m[1] + (pass ? off[n][1] : 0.0);
            tgt.pelvis_z_m = r->stand_pelvis_z_m;
            tgt.pelvis_rpy_rad[0] = tgt.pelvis_rpy_rad[1] = 0.0;
            tgt.pelvis_rpy_rad[2] = ps.body_yaw_rad;
            for (l = 0; l < STRIDE_NUM_LEGS; l++) {
                tgt.sole[l].p_m[0] = ps.foot[l].x_m;
                tgt.sole[l].p_m[1] = ps.foot[l].y_m;
                tgt.sole[l].p_m[2] = ps.foot[l].z_m;
                kin_rot_rpy(0.0, 0.0, ps.foot[l].yaw_rad, &tgt.sole[l].R);
            }
            ck_assert_int_eq(kin_track_com(&kt, r, &tgt, &sol), 0);
            p[pass][0] = p[pass][1];
            p[pass][1] = p[pass][2];
            ck_assert_int_eq(invdyn_link_coms(r, &sol.pelvis, sol.q_rad, &p[pass][2]), 0);
            if (n >= (int)(s.t_walk_s / DT) + 2) {
                /* multibody ZMP at the middle sample, against the pattern's c - c_dd / w^2 there
                 * (the pattern is evaluated again one tick back: it is pure in t) */
                double nx = 0.0, ny = 0.0, d = 0.0;
                gait_sample_t pm;
                gait_t g2 = look;
                for (i = 0; i < INVDYN_LINKS; i++) {
                    double a[3];
                    unsigned c;
                    for (c = 0; c < 3u; c++)
                        a[c] = (p[pass][2].v[i][c] - 2.0 * p[pass][1].v[i][c] + p[pass][0].v[i][c]) / (DT * DT);
                    nx += m[i] * (p[pass][1].v[i][0] * (a[2] + STRIDE_GRAVITY_MPS2) - p[pass][1].v[i][2] * a[0]);
                    ny += m[i] * (p[pass][1].v[i][1] * (a[2] + STRIDE_GRAVITY_MPS2) - p[pass][1].v[i][2] * a[1]);
                    d += m[i] * (a[2] + STRIDE_GRAVITY_MPS2);
                }
                if ((n % 10) != 0) continue; /* the pattern re-evaluation below is the slow part */
                ck_assert_int_eq(gait_sample(&g2, (n - 1) * DT, &pm), 0);
                {
                    double e = hypot(nx / d - (pm.com_m[0] - pm.com_acc_mps2[0] / w2),
                                     ny / d - (pm.com_m[1] - pm.com_acc_mps2[1] / w2));
                    worst[pass] = fmax(worst[pass], e);
                    sq[pass] += e * e;
                    cnt[pass] += 1.0;
                }
            }
        }
    }
    printf("mbzmp: multibody ZMP off the pattern's: uncorrected rms %.4f max %.4f m, corrected rms %.4f max %.4f m\n",
           sqrt(sq[0] / cnt[0]), worst[0], sqrt(sq[1] / cnt[1]), worst[1]);
    ck_assert_double_gt(worst[0], 0.10);
    /* measured: rms 7.6 cm uncorrected, 3.9 cm corrected (the rest is the jumps of the
     * pattern ZMP at support changes, which no smooth COM shift follows) */
    ck_assert_double_lt(sqrt(sq[1] / cnt[1]), 0.6 * sqrt(sq[0] / cnt[0]));
}
END_TEST

START_TEST(test_bad_input)
{
    scenario_t s;
    double o[2] = { 1.0, 1.0 }, d[2];
    start("straight", &s);
    ck_assert_int_eq(mbzmp_init(NULL, robot_table(), &pat, 0.0), -EINVAL);
    ck_assert_int_eq(mbzmp_init(&mb, robot_table(), &pat, NAN), -EINVAL);
    ck_assert_int_eq(mbzmp_update(&mb, INFINITY), -EINVAL);
    mbzmp_offset(&mb, NAN, o);
    ck_assert_double_eq(o[0], 0.0);
    ck_assert_double_eq(o[1], 0.0);
    ck_assert_int_eq(mbzmp_dp_at(&mb, s.t_walk_s, d), -EAGAIN);
}
END_TEST

static Suite *mbzmp_suite(void)
{
    Suite *s = suite_create("mbzmp");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_nothing_before_the_walk_nor_standing);
    tcase_add_test(tc, test_filter_equals_brute_force_sum);
    tcase_add_test(tc, test_correction_brings_the_multibody_zmp_back);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(mbzmp_suite)
