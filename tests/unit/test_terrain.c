/* Check suite: the walking pattern on stairs and slopes (gait.h terrain, scenarios stairs and
 * slope), against the paper's inclined constraint plane, eqs. (10)-(19).
 *
 * Everything is checked from the sampled output with the test's own geometry: the plane of a
 * single support is rebuilt from the support foot and the foothold its step lands on (z_c above
 * each, sloped along the walking direction over the step's length), (19) is evaluated with the
 * inputs of (16)-(17) written out here, and the terrain the scenarios walk is the one stated in
 * firmware/core/scenario.c, coded here as a height function of x. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check_main.h"
#include "gait.h"
#include "kin_fk.h"
#include "kin_track.h"
#include "lipm.h"
#include "mbzmp.h"
#include "robot.h"
#include "scenario.h"

#define TP 3.14159265358979323846
#define DT 0.001
#define N_MAX 20000u

static gait_t g_a, g_b;
static scenario_t sc, sc_flat;
static gait_sample_t s_a[N_MAX], s_b[N_MAX];

/* The pattern of scenario s at 1 kHz from t = 0 until it has come to rest; returns the count. */
static unsigned run(const scenario_t *s, gait_t *g, gait_sample_t *out)
{
    unsigned n = 0;
    int walked = 0;
    ck_assert_int_eq(gait_init(g, &s->gait, 0.0, 0.0, 0.0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(s, g), 0);
    for (n = 0; n < N_MAX; n++) {
        ck_assert_int_eq(gait_sample(g, DT * (double)n, &out[n]), 0);
        if (out[n].walking) walked = 1;
        if (walked && !out[n].walking) return n + 1u;
    }
    ck_abort_msg("the walk did not come to rest");
    return n;
}

/* The terrain of the scenarios (scenario.c), world x. */
static double stairs_z(double x)
{
    int i;
    if (x >= 1.375) return 0.5;
    for (i = 4; i >= 1; i--)
        if (x >= 0.125 + 0.25 * i) return 0.1 * i;
    return 0.0;
}

static double slope_z(double x)
{
    double tn = tan(10.0 * TP / 180.0);
    if (x <= 0.375) return 0.0;
    if (x >= 1.625) return 1.25 * tn;
    return (x - 0.375) * tn;
}

/* The swing foot's landing: the swing leg's foot at the first double-support sample after i. */
static const gait_foot_t *landing(const gait_sample_t *s, unsigned n, unsigned i, unsigned leg)
{
    for (; i < n; i++)
        if (s[i].support == GAIT_DOUBLE) return &s[i].foot[leg];
    return 0;
}

/* The height change of step j of s (0 past the last step). */
static double step_dz(const scenario_t *s, uint32_t j)
{
    return j < s->n_steps ? s->steps[j].dz_m : 0.0;
}

/* In every single support: the COM on the plane (10) through z_c above the support foot and
 * z_c above the landing foothold (their height difference over the step's nominal length L
 * along the walking direction), its velocity and acceleration the plane's (11); on an inclined
 * plane also the ZMP on the pivot and (19) for the inputs of (16)-(17). Left out: the first
 * and last GAIT_SLOPE_BLEND of T_s of a support whose plane's slope differs from the support's
 * before or after it (the height blends there, gait.h). Returns the number of single-support
 * samples with a sloped plane. */
static unsigned check_planes(const scenario_t *s, const gait_sample_t *smp, unsigned n, double len)
{
    const double zc = s->gait.z_c_m, gr = s->gait.g_mps2, m = 56.0;
    const double tb = GAIT_SLOPE_BLEND * s->gait.t_single_s;
    unsigned i, sloped = 0, blended = 0;
    double t_ss0 = 0.0;
    for (i = 0; i < n; i++) {
        const gait_sample_t *p = &smp[i];
        const gait_foot_t *f, *l;
        double e[2], k[2], x, y, dz, z, ur, up, tau;
        unsigned sl;
        if (p->support == GAIT_DOUBLE) continue;
        /* the support's start: the sample before its first (that instant is the double
         * support's, gait.h) */
        if (i == 0u || smp[i - 1u].support != p->support) t_ss0 = p->t_s - DT;
        tau = p->t_s - t_ss0;
        dz = step_dz(s, p->step_index);
        if ((tau < tb - 1e-9 && p->step_index > 0u &&
             fabs(step_dz(s, p->step_index - 1u) - dz) > 1e-12) ||
            (tau > s->gait.t_single_s - tb + 1e-9 &&
             fabs(step_dz(s, p->step_index + 1u) - dz) > 1e-12)) {
            blended++;
            continue;
        }
        sl = p->support == GAIT_LEFT ? 0u : 1u;
        f = &p->foot[sl];
        l = landing(smp, n, i, 1u - sl);
        ck_assert_ptr_nonnull(l);
        e[0] = cos(l->yaw_rad);
        e[1] = sin(l->yaw_rad);
        /* the step's height change as commanded (on a ramp the foothold's height follows where
         * (42) put it, by the ramp's slope times a few millimetres) */
        ck_assert_uint_lt(p->step_index, s->n_steps + 1u);
        k[0] = fabs(dz) > 1e-12 ? dz / len * e[0] : 0.0;
        k[1] = fabs(dz) > 1e-12 ? dz / len * e[1] : 0.0;
        if (fabs(dz) > 1e-12) sloped++;
        x = p->com_m[0] - f->x_m;
        y = p->com_m[1] - f->y_m;
        z = f->z_m + zc + k[0] * x + k[1] * y;
        ck_assert_msg(fabs(p->com_m[2] - z) < 1e-9, "t %.3f: COM z %.12f, plane %.12f", p->t_s,
                      p->com_m[2], z);
        ck_assert_double_eq_tol(p->com_vel_mps[2], k[0] * p->com_vel_mps[0] + k[1] * p->com_vel_mps[1], 1e-9);
        ck_assert_double_eq_tol(p->com_acc_mps2[2], k[0] * p->com_acc_mps2[0] + k[1] * p->com_acc_mps2[1], 1e-9);
        if (fabs(dz) <= 1e-12) continue; /* a level plane (the closing support's ZMP is off
                                            the pivot, which a level plane allows) */
        ck_assert_double_eq_tol(p->zmp_m[0], f->x_m, 1e-12);
        ck_assert_double_eq_tol(p->zmp_m[1], f->y_m, 1e-12);
        /* (16)-(17) solved for the inputs: u_r = m (g y - z_c y''), u_p = m (z_c x'' - g x) */
        ur = m * (gr * y - zc * p->com_acc_mps2[1]);
        up = m * (zc * p->com_acc_mps2[0] - gr * x);
        ck_assert_msg(fabs(ur * x + up * y) <= 1e-9 * m * gr * zc * (fabs(x) + fabs(y) + 1e-3),
                      "t %.3f: (19) fails by %g", p->t_s, ur * x + up * y);
        {
            lipm_plane_t pl = {k[0], k[1], zc};
            double pos[2] = {x, y}, u1, u2;
            ck_assert_int_eq(lipm_plane_inputs(&pl, m, gr, pos, p->com_acc_mps2, &u1, &u2), 0);
        }
    }
    /* the blends: two windows of tb at each change of height between steps, no more */
    {
        unsigned changes = 0;
        uint32_t j;
        for (j = 1; j <= s->n_steps; j++)
            if (fabs(step_dz(s, j) - step_dz(s, j - 1u)) > 1e-12) changes++;
        ck_assert_uint_gt(blended, 0u);
        ck_assert_uint_le(blended, changes * 2u * (unsigned)(tb / DT + 1.0));
    }
    return sloped;
}

/* The COM height is C1 everywhere (blends in double support): the sampled velocity matches
 * the central difference of the sampled heights, and neither jumps between samples. */
static void check_continuity(const gait_sample_t *smp, unsigned n)
{
    unsigned i;
    double amax = 0.0;
    for (i = 0; i < n; i++)
        if (fabs(smp[i].com_acc_mps2[2]) > amax) amax = fabs(smp[i].com_acc_mps2[2]);
    /* no flight: the vertical acceleration well under g (a change of slope blended within
     * the double support alone asked for 29 m/s^2 on the stairs) */
    printf("terrain: largest COM vertical acceleration %.2f m/s^2\n", amax);
    ck_assert_msg(amax < 0.3 * 9.81, "COM z'' up to %.2f m/s^2", amax);
    for (i = 1; i + 1u < n; i++) {
        double fd = (smp[i + 1u].com_m[2] - smp[i - 1u].com_m[2]) / (2.0 * DT);
        ck_assert_msg(fabs(fd - smp[i].com_vel_mps[2]) < 2e-3, "t %.3f: z' %.6f, difference %.6f",
                      smp[i].t_s, smp[i].com_vel_mps[2], fd);
        ck_assert_msg(fabs(smp[i + 1u].com_vel_mps[2] - smp[i].com_vel_mps[2]) < 30.0 * DT,
                      "t %.3f: z' jumps", smp[i].t_s);
    }
}

/* The same walk on flat ground: the terrain fields zeroed. */
static void flatten(const scenario_t *s, scenario_t *out)
{
    uint32_t i;
    *out = *s;
    for (i = 0; i < out->n_steps; i++) {
        out->steps[i].dz_m = 0.0;
        out->steps[i].pitch_rad = 0.0;
        out->steps[i].roll_rad = 0.0;
    }
}

START_TEST(stairs_com_on_plane_and_horizontal_unchanged)
{
    unsigned n, nf, i, sloped;
    double worst = 0.0;
    ck_assert_int_eq(scenario_by_name("stairs", &sc), 0);
    n = run(&sc, &g_a, s_a);
    sloped = check_planes(&sc, s_a, n, 0.25);
    ck_assert_uint_gt(sloped, 1000u); /* ten steps up and down, 0.4 s each */
    check_continuity(s_a, n);
    /* the horizontal motion is the flat walk's */
    flatten(&sc, &sc_flat);
    nf = run(&sc_flat, &g_b, s_b);
    ck_assert_uint_eq(n, nf);
    for (i = 0; i < n; i++) {
        unsigned a, l;
        for (a = 0; a < 2u; a++) {
            double d = fabs(s_a[i].com_m[a] - s_b[i].com_m[a]);
            if (d > worst) worst = d;
            ck_assert_double_eq_tol(s_a[i].zmp_m[a], s_b[i].zmp_m[a], 1e-9);
        }
        ck_assert_double_eq_tol(s_b[i].com_m[2], sc.gait.z_c_m, 1e-12);
        if (s_a[i].support == GAIT_DOUBLE)
            for (l = 0; l < 2u; l++) {
                ck_assert_double_eq_tol(s_a[i].foot[l].x_m, s_b[i].foot[l].x_m, 1e-9);
                ck_assert_double_eq_tol(s_a[i].foot[l].y_m, s_b[i].foot[l].y_m, 1e-9);
            }
    }
    ck_assert_msg(worst <= 1e-9, "horizontal COM differs by %g m", worst);
    /* up five stairs and down again: the top support 0.5 m up, the end back on the floor */
    {
        double top = 0.0;
        for (i = 0; i < n; i++)
            if (s_a[i].foot[0].z_m > top) top = s_a[i].foot[0].z_m;
        ck_assert_double_eq_tol(top, 0.5 + sc.gait.lift_m, 1e-9);
        ck_assert_double_eq_tol(s_a[n - 1u].foot[0].z_m, 0.0, 1e-12);
        ck_assert_double_eq_tol(s_a[n - 1u].com_m[2], sc.gait.z_c_m, 1e-12);
    }
}
END_TEST

/* The extent along world x of a sole (length 0.21, width 0.10) yawed by yaw and pitched by
 * pitch: its heel and toe x and their heights. */
static void sole_ends(const gait_foot_t *f, double hx[2], double hz[2])
{
    const robot_t *r = robot_table();
    double d = 0.5 * r->foot_length_m, c = cos(f->yaw_rad);
    unsigned j;
    for (j = 0; j < 2u; j++) {
        double sgn = j ? 1.0 : -1.0;
        hx[j] = f->x_m + sgn * d * cos(f->pitch_rad) * c;
        hz[j] = f->z_m - sgn * d * sin(f->pitch_rad);
    }
}

/* Every support foot stands fully on its tread (heel and toe, and the half-width beyond a turned
 * foot's corners, on one level); every swing foot stays above the terrain under its sole. */
START_TEST(stairs_feet_on_treads_and_clear_of_edges)
{
    const robot_t *r = robot_table();
    unsigned n, i, l, j, landed = 0;
    double clear = 1.0;
    ck_assert_int_eq(scenario_by_name("stairs", &sc), 0);
    n = run(&sc, &g_a, s_a);
    for (i = 0; i < n; i++) {
        for (l = 0; l < 2u; l++) {
            const gait_foot_t *f = &s_a[i].foot[l];
            int down = s_a[i].support == GAIT_DOUBLE || (s_a[i].support == GAIT_LEFT) == (l == 0u);
            double ext = 0.5 * r->foot_length_m * fabs(cos(f->yaw_rad)) +
                         0.5 * r->foot_width_m * fabs(sin(f->yaw_rad));
            double lo = 1e9, hi = -1e9;
            for (j = 0; j <= 20u; j++) {
                double z = stairs_z(f->x_m - ext + 2.0 * ext * (double)j / 20.0);
                if (z < lo) lo = z;
                if (z > hi) hi = z;
            }
            if (down) {
                ck_assert_msg(fabs(lo - f->z_m) < 1e-9 && fabs(hi - f->z_m) < 1e-9,
                              "t %.3f: foot %u at x %.3f z %.3f not on one tread (%.2f..%.2f)",
                              s_a[i].t_s, l, f->x_m, f->z_m, lo, hi);
                landed++;
            } else {
                if (f->z_m - hi < clear) clear = f->z_m - hi;
                ck_assert_msg(f->z_m >= hi - 1e-9, "t %.3f: swing foot %u at x %.3f z %.4f under the tread at %.2f",
                              s_a[i].t_s, l, f->x_m, f->z_m, hi);
            }
        }
    }
    ck_assert_uint_gt(landed, n);
    ck_assert(clear >= 0.0);
}
END_TEST

START_TEST(slope_soles_on_the_ramp)
{
    unsigned n, i, l, j, sloped, tilted = 0;
    ck_assert_int_eq(scenario_by_name("slope", &sc), 0);
    n = run(&sc, &g_a, s_a);
    sloped = check_planes(&sc, s_a, n, 0.25);
    ck_assert_uint_gt(sloped, 1000u);
    check_continuity(s_a, n);
    for (i = 0; i < n; i++) {
        for (l = 0; l < 2u; l++) {
            const gait_foot_t *f = &s_a[i].foot[l];
            int down = s_a[i].support == GAIT_DOUBLE || (s_a[i].support == GAIT_LEFT) == (l == 0u);
            double hx[2], hz[2];
            sole_ends(f, hx, hz);
            for (j = 0; j < 2u; j++) {
                if (down)
                    ck_assert_msg(fabs(hz[j] - slope_z(hx[j])) < 1e-9,
                                  "t %.3f: foot %u end at x %.4f z %.4f, ground %.4f", s_a[i].t_s, l,
                                  hx[j], hz[j], slope_z(hx[j]));
                else
                    ck_assert_msg(hz[j] >= slope_z(hx[j]) - 1e-9, "t %.3f: swing foot %u in the ramp",
                                  s_a[i].t_s, l);
            }
            if (down && fabs(f->pitch_rad) > 0.17) tilted++;
        }
    }
    ck_assert_uint_gt(tilted, 1000u);
}
END_TEST

/* A step the legs cannot reach is refused at push time, with the reason, and changes nothing. */
START_TEST(refused_at_push_with_a_reason)
{
    gait_params_t p;
    gait_step_cmd_t c;
    gait_step_check_t why;
    gait_default_params(&p);
    ck_assert_int_eq(gait_init(&g_a, &p, 0, 0, 0, 0.0), 0);
    memset(&c, 0, sizeof c);
    c.length_m = 0.3; /* the longest flat step: within reach at the walking height */
    ck_assert_int_eq(gait_check_step(&p, &c, &why), 0);
    ck_assert_int_eq(why, GAIT_STEP_OK);
    c.length_m = 0.25;
    c.dz_m = 0.1; /* a 0.10 m stair at the table's COM height: the rear leg cannot follow */
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_REACH);
    ck_assert_int_eq(gait_push(&g_a, &c), -ERANGE);
    ck_assert_uint_eq(gait_queued(&g_a), 0u);
    c.dz_m = -0.1;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_REACH);
    p.z_c_m = 0.46; /* crouched: both are walkable */
    ck_assert_int_eq(gait_check_step(&p, &c, &why), 0);
    c.dz_m = 0.1;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), 0);
    c.dz_m = 0.2;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_UP);
    c.dz_m = -0.2;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_DOWN);
    c.dz_m = 0.05;
    c.length_m = 0.02;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_CLIMB);
    c.length_m = 0.25;
    c.pitch_rad = -0.35;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_SLOPE);
    c.pitch_rad = 0.0;
    c.roll_rad = NAN;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -EINVAL);
    ck_assert_int_eq(why, GAIT_STEP_NONFINITE);
    ck_assert_int_eq(gait_push(&g_a, &c), -EINVAL);
    c.roll_rad = 0.0;
    c.length_m = 0.31;
    ck_assert_int_eq(gait_check_step(&p, &c, &why), -ERANGE);
    ck_assert_int_eq(why, GAIT_STEP_LENGTH);
    ck_assert_uint_eq(gait_queued(&g_a), 0u);
    ck_assert_str_eq(gait_step_check_str(GAIT_STEP_REACH), "beyond the legs' reach");
    ck_assert_str_eq(gait_step_check_str(GAIT_STEP_NUM), "unknown");
    /* the built-in terrain scenarios pass their own checks */
    ck_assert_int_eq(scenario_by_name("stairs", &sc), 0);
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
    ck_assert_int_eq(scenario_by_name("slope", &sc), 0);
    ck_assert_int_eq(gait_init(&g_a, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g_a), 0);
}
END_TEST

/* COM tracking puts the soles where the pattern has them on the stairs and the ramp: raised
 * and tilted, the pelvis following the COM height; where the IK clamps (rarely), close. */
START_TEST(tracking_reaches_raised_and_tilted_soles)
{
    static kin_tracker_t tr;
    const robot_t *r = robot_table();
    const char *names[2] = {"stairs", "slope"};
    unsigned k, i, l, a, checked = 0, n_limit = 0;
    double worst = 0.0;
    for (k = 0; k < 2u; k++) {
        unsigned n;
        ck_assert_int_eq(scenario_by_name(names[k], &sc), 0);
        n = run(&sc, &g_a, s_a);
        ck_assert_int_eq(kin_tracker_init(&tr, r), 0);
        for (i = 0; i < n; i += 10u) {
            kin_track_target_t tgt;
            kin_track_solution_t sol;
            kin_leg_frames_t fr[STRIDE_NUM_LEGS];
            mbzmp_track_target(r, &s_a[i], 0, &tgt);
            ck_assert_double_eq_tol(tgt.pelvis_z_m - r->stand_pelvis_z_m,
                                    s_a[i].com_m[2] - r->stand_com_z_m, 1e-12);
            ck_assert_int_eq(kin_track_com(&tr, r, &tgt, &sol), 0);
            ck_assert_int_eq(kin_legs_fk(r, &sol.pelvis, sol.q_rad, fr), 0);
            if (sol.flags) n_limit++;
            for (l = 0; l < 2u; l++) {
                kin_rot_t R;
                const gait_foot_t *f = &s_a[i].foot[l];
                double e = 0.0;
                kin_rot_rpy(f->roll_rad, f->pitch_rad, f->yaw_rad, &R);
                e = fmax(e, fabs(fr[l].sole.p_m[0] - f->x_m));
                e = fmax(e, fabs(fr[l].sole.p_m[1] - f->y_m));
                e = fmax(e, fabs(fr[l].sole.p_m[2] - f->z_m));
                for (a = 0; a < 9u; a++) e = fmax(e, 0.11 * fabs((&fr[l].sole.R.m[0][0])[a] - (&R.m[0][0])[a]));
                if (!sol.flags) {
                    /* nothing clamped: exactly where the pattern has it (position, and the
                     * rotation's entries scaled by the sole-ankle height) */
                    ck_assert_msg(e < 1e-6, "%s t %.3f foot %u: off by %g", names[k], s_a[i].t_s, l, e);
                } else if (e > worst) {
                    worst = e;
                }
            }
            checked++;
        }
    }
    ck_assert_uint_gt(checked, 2000u);
    /* a swing foot lifted high and still behind the hip folds the leg until the ankle pitch
     * meets its limit (-1.2 rad), and a long step down stretches the swing leg at touchdown
     * (as flat walking does: gait_check_step): the IK clamps, and the sole is off by: */
    printf("terrain: %u of %u postures clamped (swing ankle at its limit, a stretched leg), "
           "the sole off by %.4f m at most\n", n_limit, checked, worst);
    ck_assert_uint_lt(n_limit, checked / 10u);
    ck_assert(worst < 0.02);
}
END_TEST

static Suite *terrain_suite(void)
{
    Suite *s = suite_create("terrain");
    TCase *tc_ = tcase_create("core");
    tcase_set_timeout(tc_, 120);
    tcase_add_test(tc_, stairs_com_on_plane_and_horizontal_unchanged);
    tcase_add_test(tc_, stairs_feet_on_treads_and_clear_of_edges);
    tcase_add_test(tc_, slope_soles_on_the_ramp);
    tcase_add_test(tc_, refused_at_push_with_a_reason);
    tcase_add_test(tc_, tracking_reaches_raised_and_tilted_soles);
    suite_add_tcase(s, tc_);
    return s;
}

STRIDE_CHECK_MAIN(terrain_suite)
