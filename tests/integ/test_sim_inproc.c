/* The firmware's controller tick walking the simulated robot in process (walksim --inproc):
 * the same frames as over vcan, through the in-memory bus. The scenario acceptance:
 *   every scenario: no fall (pelvis above 80% of its nominal height, tilt under 15 deg), the
 *   feet never touch each other, no lockstep miss, no NaN, no fault (damping only at the
 *   scenario's end), every drive out of motor mode at the end;
 *   walks: the measured COM within 3 cm RMS of the pattern's;
 *   stand: the pelvis within 1 cm of its target;
 *   circle: back within 5 cm and 5 deg of the start. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "ctrl.h"
#include "scenario.h"
#include "sim.h"
#include "sim_io.h"

#define DEG (3.14159265358979323846 / 180.0)

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;

static void run(const char *name)
{
    scenario_t scn;
    ctrl_config_t cc;
    sim_config_t sc;
    ck_assert_int_eq(scenario_by_name(name, &scn), 0);
    ctrl_default_config(&cc);
    ck_assert_int_eq(ctrl_init(&C, &cc, robot_table(), &scn), 0);
    sim_default_config(&sc);
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
    ck_assert_int_eq(sim_inproc_run(&IP, &S, &C, 120.0, NULL, NULL), 0);
    char line[512];
    sim_summary(&S, line, sizeof line);
    printf("%s\n", line);
    printf("  ctrl %s fault %s; com rms xy %.4f max %.4f; walk end %.3f damping %.3f; stand err %.4f;"
           " %.1f s sim in %.2f s wall (ODE %.2f s, ctrl %.2f s)\n",
           ctrl_mode_name(C.mode), ctrl_fault_name(C.fault),
           S.m.com_n ? sqrt(S.m.com_xy_sq_sum / (double)S.m.com_n) : -1.0, S.m.com_err_max_m,
           S.m.walk_end_t_s, S.m.damping_t_s, S.m.stand_err_max_m, sim_time_s(&S), IP.wall_s,
           S.world.ode_wall_s, IP.ctrl_wall_s);
    fflush(stdout);
    /* common acceptance */
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    ck_assert_int_eq(sim_all_exited(&S), 1);
    ck_assert_uint_eq(S.m.lockstep_misses, 0);
    ck_assert_uint_eq(S.m.nan_ticks, 0);
    ck_assert_uint_eq(S.m.frames_bad, 0);
    ck_assert_uint_eq(S.m.frames_foreign, 0);
    ck_assert_uint_eq(S.m.watchdog_trips, 0);
    ck_assert_double_gt(S.m.pelvis_z_min_m, 0.8 * robot_table()->stand_pelvis_z_m);
    ck_assert_double_lt(S.m.tilt_max_rad, 15.0 * DEG);
    ck_assert_double_gt(S.m.foot_sep_min_m, 0.0);
    ck_assert_uint_eq(S.m.foot_collisions, 0);
    /* damping only as the scenario's end: after the walk came to rest and the rest hold */
    ck_assert_double_ge(S.m.walk_end_t_s, 0.0);
    ck_assert_double_ge(S.m.damping_t_s, S.m.walk_end_t_s + S.scn.t_rest_s - 0.01);
}

static void teardown(void)
{
    sim_free(&S);
}

START_TEST(test_stand)
{
    run("stand");
    /* the acceptance: 5 s of standing after the stand ramp, all of it measured but the first
     * 0.5 s of settling */
    double t_ramp_end = S.scn.t_enable_s + S.scn.t_stand_s;
    ck_assert_uint_gt(S.m.stand_n, 400);
    ck_assert_double_lt(S.m.stand_err_max_m, 0.01);
    /* the ground carries the robot's weight */
    ck_assert_double_eq_tol(S.m.fz_sum_N / (double)S.m.fz_n, 56.0 * 9.80665, 0.02 * 56.0 * 9.80665);
    ck_assert_double_ge(S.m.damping_t_s - t_ramp_end, 5.0);
}
END_TEST

START_TEST(test_straight)
{
    run("straight");
    ck_assert_uint_gt(S.m.com_n, 1000);
    ck_assert_double_lt(sqrt(S.m.com_sq_sum / (double)S.m.com_n), 0.03);
    /* it went forward: ten 0.15 m steps */
    double dx = S.m.final_pelvis_m[0] - S.m.start_pelvis_m[0], dy = S.m.final_pelvis_m[1] - S.m.start_pelvis_m[1];
    double fwd = dx * cos(S.m.start_yaw_rad) + dy * sin(S.m.start_yaw_rad);
    ck_assert_double_gt(fwd, 1.0);
}
END_TEST

START_TEST(test_circle)
{
    run("circle");
    ck_assert_uint_gt(S.m.com_n, 1000);
    ck_assert_double_lt(sqrt(S.m.com_sq_sum / (double)S.m.com_n), 0.03);
    double closure = hypot(S.m.final_pelvis_m[0] - S.m.start_pelvis_m[0], S.m.final_pelvis_m[1] - S.m.start_pelvis_m[1]);
    ck_assert_double_lt(closure, 0.05);
    double dyaw = remainder(S.m.final_yaw_rad - S.m.start_yaw_rad, 2.0 * 3.14159265358979323846);
    ck_assert_double_lt(fabs(dyaw), 5.0 * DEG);
    /* and it did turn all the way round: 20 x pi/10 */
    ck_assert_double_gt(fabs(S.m.yaw_unwrapped_rad - S.m.start_yaw_rad), 1.9 * 3.14159265358979323846);
}
END_TEST

static Suite *sim_inproc_suite(void)
{
    Suite *s = suite_create("sim_inproc");
    TCase *tc = tcase_create("walks");
    tcase_add_checked_fixture(tc, NULL, teardown);
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_stand);
    tcase_add_test(tc, test_straight);
    tcase_add_test(tc, test_circle);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_inproc_suite)
