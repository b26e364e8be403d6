/* Unit tests for the stabiliser (stab.h). Golden values by hand (a 0.2 x 0.1 m sole shrunk by
 * 1 cm: half-sizes 0.09 x 0.04 m; omega 4 /s and t_conv 0.25 s: k = 2), the gain's promise by
 * integrating the LIPM with the corrected ZMP. */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "stab.h"

static stab_config_t cfg_hand(void)
{
    stab_config_t c;
    c.omega_per_s = 4.0;
    c.t_conv_s = 0.25;
    c.margin_m = 0.01;
    c.foot_length_m = 0.2;
    c.foot_width_m = 0.1;
    c.mass_kg = 50.0;
    c.g_mps2 = 10.0;
    c.hip_max_Nm = 0.0;
    return c;
}

/* A pattern at rest: feet at (lx, ly) and (rx, ry), both with yaw, the ZMP at (zx, zy). */
static gait_sample_t sample(gait_support_t sup, double lx, double ly, double rx, double ry,
                            double yaw, double zx, double zy)
{
    gait_sample_t p;
    memset(&p, 0, sizeof p);
    p.support = sup;
    p.foot[0].x_m = lx;
    p.foot[0].y_m = ly;
    p.foot[0].yaw_rad = yaw;
    p.foot[1].x_m = rx;
    p.foot[1].y_m = ry;
    p.foot[1].yaw_rad = yaw;
    p.zmp_m[0] = zx;
    p.zmp_m[1] = zy;
    return p;
}

static const double zero2[2] = {0.0, 0.0};

START_TEST(sign_and_size)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_LEFT, 0.0, 0.05, 0.0, -0.05, 0.0, 0.0, 0.05);
    const double c_ref[2] = {0.0, 0.05};
    double c[2] = {0.005, 0.05}, cd[2] = {0.02, -0.04};
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_double_eq_tol(s.k, 2.0, 1e-12);
    ck_assert_int_eq(stab_update(&s, c, cd, c_ref, zero2, &p, &o), 0);
    /* xi - xi_ref = 0.005 + 0.02 / 4 = 0.01 forward, -0.04 / 4 = -0.01 to the right */
    ck_assert_double_eq_tol(o.xi_m[0], 0.01, 1e-12);
    ck_assert_double_eq_tol(o.xi_m[1], 0.04, 1e-12);
    ck_assert_double_eq_tol(o.dp_m[0], 0.02, 1e-12);  /* the ZMP goes ahead of a robot ahead */
    ck_assert_double_eq_tol(o.dp_m[1], -0.02, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.02, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.03, 1e-12);
    ck_assert_uint_eq(o.flags, 0u);
    ck_assert_double_eq_tol(o.ldot_Nm[0], 0.0, 1e-12);
    ck_assert_double_eq_tol(o.ldot_Nm[1], 0.0, 1e-12);
}
END_TEST

/* The law's promise: the LIPM driven by the corrected ZMP, the pattern at rest (xi_ref = 0),
 * loses its DCM error as exp(-t / t_conv): after t_conv it is 1/e of what it was. */
START_TEST(dcm_error_decays_with_t_conv)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_DOUBLE, 0.0, 0.1, 0.0, -0.1, 0.0, 0.0, 0.0);
    double c[2] = {0.01, 0.0}, cd[2] = {0.0, 0.0}, e0, e1;
    const double h = 1e-5, w2 = 16.0;
    unsigned i;
    cfg.margin_m = 0.0;
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    e0 = c[0] + cd[0] / 4.0;
    for (i = 0; i < 25000u; i++) { /* 0.25 s, semi-implicit Euler */
        ck_assert_int_eq(stab_update(&s, c, cd, zero2, zero2, &p, &o), 0);
        cd[0] += h * w2 * (c[0] - o.zmp_m[0]);
        c[0] += h * cd[0];
    }
    e1 = c[0] + cd[0] / 4.0;
    ck_assert_double_eq_tol(e1 / e0, exp(-1.0), 1e-3);
}
END_TEST

START_TEST(zero_on_the_pattern)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_RIGHT, 0.3, 0.1, 0.25, -0.1, 0.2, 0.26, -0.09);
    const double c[2] = {0.27, -0.03}, cd[2] = {0.3, 0.1};
    cfg.hip_max_Nm = 50.0;
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_int_eq(stab_update(&s, c, cd, c, cd, &p, &o), 0);
    ck_assert_double_eq_tol(o.dp_m[0], 0.0, 1e-15);
    ck_assert_double_eq_tol(o.dp_m[1], 0.0, 1e-15);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.26, 1e-15);
    ck_assert_double_eq_tol(o.zmp_m[1], -0.09, 1e-15);
    ck_assert_uint_eq(o.flags, 0u);
}
END_TEST

START_TEST(clamp_to_the_foot)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_LEFT, 0.0, 0.05, 0.0, -0.05, 0.0, 0.0, 0.05);
    const double c_ref[2] = {0.0, 0.05};
    double c[2] = {0.2, 0.05};
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    /* wanted dp 0.4 m forward: the shrunk sole's front edge, 0.09 m ahead of its centre */
    ck_assert_int_eq(stab_update(&s, c, zero2, c_ref, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.dp_want_m[0], 0.4, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.09, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.05, 1e-12);
    ck_assert_uint_eq(o.flags, STAB_FLAG_CLAMPED | STAB_FLAG_SATURATED);
    ck_assert_double_eq_tol(o.ldot_Nm[1], 0.0, 1e-12); /* no hip strategy by default */
    ck_assert_uint_eq(s.cnt.clamped, 1u);
    /* diagonally out: the corner (0.09, 0.05 - 0.04) */
    c[0] = 0.2;
    c[1] = -0.2;
    ck_assert_int_eq(stab_update(&s, c, zero2, c_ref, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.09, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.01, 1e-12);
    /* the sole turned 90 deg left: its width now lies along x */
    p = sample(GAIT_LEFT, 0.0, 0.0, 0.0, -0.1, 1.5707963267948966, 0.0, 0.0);
    c[0] = 0.15;
    c[1] = 0.0;
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.04, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.0, 1e-12);
}
END_TEST

START_TEST(clamp_to_double_support)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_DOUBLE, 0.0, 0.1, 0.0, -0.1, 0.0, 0.0, 0.0);
    double c[2] = {0.0, 0.15}, poly[8][2];
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_int_eq(stab_support_polygon(&cfg, &p, poly), 4); /* side by side: a rectangle */
    /* 0.3 m to the left: the left sole's outer edge, 0.1 + 0.04 */
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.0, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.14, 1e-12);
    /* between the feet, inside the hull but on neither sole: kept */
    c[0] = 0.025;
    c[1] = 0.01;
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.05, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.02, 1e-12);
    ck_assert_uint_eq(o.flags, 0u);
    /* the left foot 0.1 m ahead: the hull's slanted edge from the right sole's back-left corner
     * (-0.09, -0.06) to the left sole's (0.01, 0.14); (0, 0.14) lies outside it and goes to
     * (-0.09, -0.06) + 0.98 (0.1, 0.2) */
    p = sample(GAIT_DOUBLE, 0.1, 0.1, 0.0, -0.1, 0.0, 0.0, 0.0);
    ck_assert_int_eq(stab_support_polygon(&cfg, &p, poly), 6);
    c[0] = 0.0;
    c[1] = 0.07;
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.008, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.136, 1e-12);
    ck_assert_uint_eq(o.flags & STAB_FLAG_CLAMPED, STAB_FLAG_CLAMPED);
}
END_TEST

START_TEST(hip_strategy_takes_the_rest)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_LEFT, 0.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0);
    double c[2] = {0.05, 0.0};
    cfg.hip_max_Nm = 100.0;
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    /* wanted 0.1 m ahead, 0.09 fits: 0.01 m left over, m g 0.01 = 5 N m about y */
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.ldot_Nm[1], 5.0, 1e-9);
    ck_assert_double_eq_tol(o.ldot_Nm[0], 0.0, 1e-9);
    ck_assert_uint_eq(o.flags, STAB_FLAG_CLAMPED | STAB_FLAG_HIP);
    /* wanted 0.06 m to the left of a 0.04 m half-width: 0.02 left over, -10 N m about x */
    c[0] = 0.0;
    c[1] = 0.03;
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.ldot_Nm[0], -10.0, 1e-9);
    /* 0.31 m left over: 155 N m capped at 100, the rest for a step */
    c[0] = 0.2;
    c[1] = 0.0;
    ck_assert_int_eq(stab_update(&s, c, zero2, zero2, zero2, &p, &o), 0);
    ck_assert_double_eq_tol(o.ldot_Nm[1], 100.0, 1e-9);
    ck_assert_uint_eq(o.flags, STAB_FLAG_CLAMPED | STAB_FLAG_HIP | STAB_FLAG_SATURATED);
}
END_TEST

START_TEST(non_finite_gives_no_correction)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_LEFT, 0.0, 0.05, 0.0, -0.05, 0.0, 0.01, 0.05);
    double c[2] = {NAN, 0.0}, cd[2] = {0.1, 0.0};
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_int_eq(stab_update(&s, c, cd, zero2, zero2, &p, &o), -EDOM);
    ck_assert_uint_eq(o.flags, STAB_FLAG_BAD_INPUT);
    ck_assert_double_eq(o.zmp_m[0], 0.01);
    ck_assert_double_eq(o.zmp_m[1], 0.05);
    ck_assert_double_eq(o.dp_m[0], 0.0);
    ck_assert_double_eq(o.dp_m[1], 0.0);
    c[0] = 0.0;
    cd[1] = INFINITY;
    ck_assert_int_eq(stab_update(&s, c, cd, zero2, zero2, &p, &o), -EDOM);
    cd[1] = 0.0;
    p.foot[0].yaw_rad = NAN;
    ck_assert_int_eq(stab_update(&s, c, cd, zero2, zero2, &p, &o), -EDOM);
    ck_assert_uint_eq(o.flags, STAB_FLAG_BAD_INPUT);
    ck_assert_uint_eq(s.cnt.bad_input, 3u);
    ck_assert_uint_eq(s.cnt.updates, 0u);
}
END_TEST

/* One stabiliser through a sequence of supports and feet (the polygon kept while they stay)
 * against a fresh one per tick: the same clamped ZMP every time, hand-checked at two. */
START_TEST(kept_polygon_follows_the_feet)
{
    stab_config_t cfg = cfg_hand();
    stab_t s, f;
    stab_out_t o, of;
    const double c[2] = {0.3, 0.3}, c_ref[2] = {0.0, 0.0}; /* far out: always clamped */
    gait_sample_t seq[6];
    unsigned i;
    seq[0] = sample(GAIT_LEFT, 0.0, 0.05, 0.0, -0.05, 0.0, 0.0, 0.05);
    seq[1] = seq[0];                                           /* the same: kept */
    seq[2] = sample(GAIT_LEFT, 0.0, 0.05, 0.3, -0.05, 0.0, 0.0, 0.05); /* the swing foot moved */
    seq[3] = sample(GAIT_LEFT, 0.1, 0.05, 0.3, -0.05, 0.0, 0.1, 0.05); /* the support foot moved */
    seq[4] = sample(GAIT_DOUBLE, 0.1, 0.05, 0.3, -0.05, 0.0, 0.2, 0.0); /* double support */
    seq[5] = sample(GAIT_RIGHT, 0.1, 0.05, 0.3, -0.05, 0.0, 0.3, -0.05);
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    for (i = 0; i < 6u; i++) {
        ck_assert_int_eq(stab_init(&f, &cfg), 0);
        ck_assert_int_eq(stab_update(&s, c, zero2, c_ref, zero2, &seq[i], &o), 0);
        ck_assert_int_eq(stab_update(&f, c, zero2, c_ref, zero2, &seq[i], &of), 0);
        ck_assert_msg(memcmp(o.zmp_m, of.zmp_m, sizeof o.zmp_m) == 0, "tick %u: kept polygon differs", i);
        ck_assert(o.flags & STAB_FLAG_CLAMPED);
    }
    /* the last, by hand: the right foot's shrunk corner nearest (+, +) is (0.3 + 0.09, -0.01) */
    ck_assert_double_eq_tol(o.zmp_m[0], 0.39, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], -0.01, 1e-12);
    /* after the support foot moved (seq[3]): the left foot's corner (0.1 + 0.09, 0.05 + 0.04) */
    ck_assert_int_eq(stab_update(&s, c, zero2, c_ref, zero2, &seq[3], &o), 0);
    ck_assert_double_eq_tol(o.zmp_m[0], 0.19, 1e-12);
    ck_assert_double_eq_tol(o.zmp_m[1], 0.09, 1e-12);
}
END_TEST

START_TEST(bad_config_and_arguments)
{
    stab_config_t cfg = cfg_hand();
    stab_t s;
    stab_out_t o;
    gait_sample_t p = sample(GAIT_LEFT, 0.0, 0.05, 0.0, -0.05, 0.0, 0.0, 0.05);
    gait_params_t gp;
    cfg.t_conv_s = 0.0;
    ck_assert_int_eq(stab_init(&s, &cfg), -EINVAL);
    cfg = cfg_hand();
    cfg.margin_m = 0.05; /* half the width: nothing left of the sole */
    ck_assert_int_eq(stab_init(&s, &cfg), -EINVAL);
    cfg = cfg_hand();
    cfg.omega_per_s = NAN;
    ck_assert_int_eq(stab_init(&s, &cfg), -EINVAL);
    cfg = cfg_hand();
    cfg.hip_max_Nm = -1.0;
    ck_assert_int_eq(stab_init(&s, &cfg), -EINVAL);
    ck_assert_int_eq(stab_init(NULL, &cfg), -EINVAL);
    cfg = cfg_hand();
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_int_eq(stab_update(&s, NULL, zero2, zero2, zero2, &p, &o), -EINVAL);
    p.support = (gait_support_t)3;
    ck_assert_int_eq(stab_update(&s, zero2, zero2, zero2, zero2, &p, &o), -EINVAL);
    /* the defaults: omega of a 0.8 m pendulum under 9.81 m/s^2 is 3.5018 /s */
    gait_default_params(&gp);
    gp.z_c_m = 0.8;
    gp.g_mps2 = 9.81;
    ck_assert_int_eq(stab_default_config(&cfg, &gp, 56.0), 0);
    ck_assert_double_eq_tol(cfg.omega_per_s, 3.5018, 1e-4);
    ck_assert_int_eq(stab_init(&s, &cfg), 0);
    ck_assert_double_eq_tol(s.k, 2.9037, 1e-4);
    gp.z_c_m = -1.0;
    ck_assert_int_eq(stab_default_config(&cfg, &gp, 56.0), -EINVAL);
}
END_TEST

static Suite *stab_suite(void)
{
    Suite *s = suite_create("stab");
    TCase *tc_ = tcase_create("core");
    tcase_add_test(tc_, sign_and_size);
    tcase_add_test(tc_, dcm_error_decays_with_t_conv);
    tcase_add_test(tc_, zero_on_the_pattern);
    tcase_add_test(tc_, clamp_to_the_foot);
    tcase_add_test(tc_, clamp_to_double_support);
    tcase_add_test(tc_, hip_strategy_takes_the_rest);
    tcase_add_test(tc_, non_finite_gives_no_correction);
    tcase_add_test(tc_, bad_config_and_arguments);
    tcase_add_test(tc_, kept_polygon_follows_the_feet);
    suite_add_tcase(s, tc_);
    return s;
}

STRIDE_CHECK_MAIN(stab_suite)
