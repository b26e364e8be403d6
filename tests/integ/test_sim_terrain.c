/* The built-in scenarios' terrain (sim_terrain.h) against the scenarios' own footholds: every
 * foothold the pattern plans for `stairs` and `slope` lies on the ground walksim builds for it,
 * the whole sole and 1.5 cm around it on one tread (the ground's height under each corner, and
 * under a point 1.5 cm past it, is the tilted sole's own), and the climb reaches the top; the
 * terrain text gives the same world as the same lines in a world file; a flat scenario has
 * none; too many boxes are refused. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "gait.h"
#include "robot.h"
#include "scenario.h"
#include "sim_terrain.h"
#include "sim_world.h"
#include "sim_worldfile.h"

#define MARGIN_M 0.015

static sim_worldfile_t WF;
static gait_t G;
static gait_foothold_t H[STRIDE_MAX_FOOTHOLDS];

/* The scenario's footholds, the whole plan sampled to its rest. */
static uint32_t plan_footholds(const char *name)
{
    scenario_t s;
    gait_sample_t smp;
    ck_assert_int_eq(scenario_by_name(name, &s), 0);
    ck_assert_int_eq(gait_init(&G, &s.gait, s.start_x_m, s.start_y_m, s.start_yaw_rad, s.t_walk_s), 0);
    ck_assert_int_eq(scenario_queue(&s, &G), 0);
    int moved = 0;
    for (double t = s.t_walk_s; t < s.t_walk_s + 120.0; t += 0.01) {
        ck_assert_int_eq(gait_sample(&G, t, &smp), 0);
        if (smp.walking) moved = 1;
        else if (moved) break;
    }
    ck_assert_int_eq(moved, 1);
    ck_assert_int_eq(smp.walking, 0);
    return gait_footholds(&G, H, STRIDE_MAX_FOOTHOLDS);
}

/* Every foothold's sole, and MARGIN_M around it, on the ground: the highest sole is returned. */
static double check_footholds(const sim_world_t *w, uint32_t n)
{
    const robot_t *r = robot_table();
    double top = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        const gait_foot_t *f = &H[i].foot;
        double cy = cos(f->yaw_rad), sy = sin(f->yaw_rad), cp = cos(f->pitch_rad), sp = sin(f->pitch_rad);
        double cr = cos(f->roll_rad), sr = sin(f->roll_rad);
        /* R = Rz(yaw) Ry(pitch) Rx(roll), applied to a point of the sole plane (lx, ly, 0) */
        for (int k = 0; k < 9; ++k) {
            double ax = (double)(k % 3 - 1), ay = (double)(k / 3 - 1);
            for (int out = 0; out < 2; ++out) {
                double lx = ax * (0.5 * r->foot_length_m + (out ? MARGIN_M : 0.0));
                double ly = ay * (0.5 * r->foot_width_m + (out ? MARGIN_M : 0.0));
                double px = cp * lx + sp * sr * ly, py = cr * ly, pz = -sp * lx + cp * sr * ly;
                double x = f->x_m + cy * px - sy * py, y = f->y_m + sy * px + cy * py, z = f->z_m + pz;
                double g = sim_world_ground_z(w, x, y);
                ck_assert_msg(fabs(g - z) < 2e-3,
                              "foothold %u (leg %u at %.3f %.3f %.3f): ground %.4f at (%.3f, %.3f), the sole's "
                              "plane %.4f", i, H[i].leg, f->x_m, f->y_m, f->z_m, g, x, y, z);
            }
        }
        if (f->z_m > top) top = f->z_m;
    }
    return top;
}

static void scenario_world(const char *name, sim_world_t *w)
{
    const robot_t *r = robot_table();
    sim_world_params_t p;
    char err[256];
    sim_worldfile_default(&WF);
    ck_assert_int_eq(sim_terrain_add(&WF, r, name, err, sizeof err), 0);
    sim_world_default_params(r, &p);
    p.harness = 1;
    p.wf = &WF;
    ck_assert_int_eq(sim_world_create(w, r, &p), 0);
}

START_TEST(test_stairs_footholds)
{
    sim_world_t w;
    uint32_t n = plan_footholds("stairs");
    ck_assert_uint_ge(n, 20u);
    scenario_world("stairs", &w);
    ck_assert_uint_eq(WF.n_box, 5u);
    ck_assert_double_eq_tol(check_footholds(&w, n), 0.5, 1e-9);
    /* back down: the last footholds on the start's level */
    ck_assert_double_eq_tol(H[n - 1u].foot.z_m, 0.0, 1e-9);
    ck_assert_double_eq_tol(H[n - 2u].foot.z_m, 0.0, 1e-9);
    sim_world_destroy(&w);
}
END_TEST

START_TEST(test_slope_footholds)
{
    sim_world_t w;
    uint32_t n = plan_footholds("slope");
    ck_assert_uint_ge(n, 20u);
    scenario_world("slope", &w);
    ck_assert_uint_eq(WF.n_ramp, 1u);
    ck_assert_double_eq_tol(check_footholds(&w, n), 1.25 * tan(10.0 * 3.14159265358979323846 / 180.0), 1e-9);
    ck_assert_double_eq_tol(H[n - 1u].foot.z_m, 0.0, 1e-9);
    sim_world_destroy(&w);
}
END_TEST

START_TEST(test_text_and_counts)
{
    const robot_t *r = robot_table();
    char err[256];
    static sim_worldfile_t a, b;
    /* flat scenarios have no terrain and add nothing */
    ck_assert_ptr_null(sim_terrain_text("circle"));
    ck_assert_ptr_null(sim_terrain_text(NULL));
    sim_worldfile_default(&a);
    b = a;
    ck_assert_int_eq(sim_terrain_add(&a, r, "straight", err, sizeof err), 0);
    ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
    /* the text parsed as a world file gives the same terrain */
    for (int k = 0; k < 2; ++k) {
        const char *name = k ? "slope" : "stairs";
        ck_assert_ptr_nonnull(sim_terrain_text(name));
        ck_assert_int_eq(sim_worldfile_parse(&b, r, "f", sim_terrain_text(name), err, sizeof err), 0);
        sim_worldfile_default(&a);
        ck_assert_int_eq(sim_terrain_add(&a, r, name, err, sizeof err), 0);
        ck_assert_uint_eq(a.n_box, b.n_box);
        ck_assert_uint_eq(a.n_ramp, b.n_ramp);
        ck_assert_int_eq(memcmp(a.box, b.box, sizeof a.box), 0);
        ck_assert_int_eq(memcmp(a.ramp, b.ramp, sizeof a.ramp), 0);
    }
    /* a world already full of boxes: refused, unchanged, with a message */
    sim_worldfile_default(&a);
    a.n_box = SIM_WF_MAX_BOXES - 2u;
    b = a;
    ck_assert_int_eq(sim_terrain_add(&a, r, "stairs", err, sizeof err), -ENOSPC);
    ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
    ck_assert_ptr_nonnull(strstr(err, "more than 32 boxes"));
}
END_TEST

static Suite *terrain_suite(void)
{
    Suite *s = suite_create("sim_terrain");
    TCase *tc = tcase_create("scenarios");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_stairs_footholds);
    tcase_add_test(tc, test_slope_footholds);
    tcase_add_test(tc, test_text_and_counts);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(terrain_suite)
