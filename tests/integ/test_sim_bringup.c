/* The README's first day on the simulated robot, in process: after the probe (test_sim_probe),
 *   1. one joint at low gain, the robot hanging in a harness, every other joint limp
 *      (walkctl --joint l_knee: gains x0.1, no feed-forward);
 *   2. the legs in the harness (walkctl --harness: the stand posture, gains x0.3, no
 *      feed-forward);
 *   3. stand (the stand scenario, full gains) and 4. walk in place (the inplace scenario).
 * Each step must end normally (no fault, every drive out of motor mode), and do what it is for:
 * the held knee reaches its walking posture while the limp joints get no torque; in the
 * harness the legs take the posture with the feet in the air; standing and walking in place
 * the robot stays up and where it was. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "ctrl.h"
#include "scenario.h"
#include "sim.h"
#include "sim_io.h"

#define L_KNEE 3u

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;
static sim_worldfile_t WF;

typedef struct {
    double t_sample_s;                  /* sample the joints at this controller time */
    double q_rad[STRIDE_NUM_JOINTS];
    double tau_max_limp_Nm;             /* largest |torque command| of a limp joint, STAND on */
    int sampled;
} watch_t;

static watch_t Wt;

static void on_step(void *user, const sim_t *s)
{
    watch_t *w = user;
    if (C.mode == CTRL_MODE_STAND || C.mode == CTRL_MODE_WALK || C.mode == CTRL_MODE_STOP) {
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++)
            if (((C.cfg.limp_mask >> j) & 1u) && fabs(C.tau_cmd_Nm[j]) > w->tau_max_limp_Nm)
                w->tau_max_limp_Nm = fabs(C.tau_cmd_Nm[j]);
    }
    if (!w->sampled && C.t_s >= w->t_sample_s) {
        memcpy(w->q_rad, s->q_rad, sizeof w->q_rad);
        w->sampled = 1;
    }
}

/* Run scenario `name` with the given controller set-up, hanging when lift > 0. */
static void run(const char *name, double gain, int no_ff, uint32_t limp_mask, double lift)
{
    scenario_t scn;
    ctrl_config_t cc;
    sim_config_t sc;
    char line[512];
    ck_assert_int_eq(scenario_by_name(name, &scn), 0);
    ctrl_default_config(&cc);
    cc.kp_scale = cc.kd_scale = gain;
    if (no_ff) cc.dyn_ff = cc.gravity_ff = 0;
    cc.limp_mask = limp_mask;
    ck_assert_int_eq(ctrl_init(&C, &cc, robot_table(), &scn), 0);
    sim_worldfile_default(&WF);
    WF.harness_lift_m = lift;
    sim_default_config(&sc);
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
    memset(&Wt, 0, sizeof Wt);
    Wt.t_sample_s = scn.t_walk_s + 1.0; /* a second into the hold (or the walk) */
    ck_assert_int_eq(sim_inproc_run(&IP, &S, &C, 60.0, on_step, &Wt), 0);
    sim_summary(&S, line, sizeof line);
    printf("%s\n", line);
    fflush(stdout);
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    ck_assert_int_eq(sim_all_exited(&S), 1);
    ck_assert_int_eq(Wt.sampled, 1);
}

START_TEST(test_one_joint_low_gain)
{
    const uint32_t limp = ((1u << STRIDE_NUM_JOINTS) - 1u) & ~(1u << L_KNEE);
    run("stand", 0.1, 1, limp, 0.3);
    const double err = Wt.q_rad[L_KNEE] - C.q_walk_rad[L_KNEE];
    printf("  one joint: l_knee %.4f rad against its posture %.4f (kp x0.1); limp joints' largest torque %.3g Nm\n",
           Wt.q_rad[L_KNEE], C.q_walk_rad[L_KNEE], Wt.tau_max_limp_Nm);
    /* the shank and foot (7 kg) hang on kp 2000 x 0.1 = 200 Nm/rad without feed-forward: a few
     * centiradians of sag (5.3 measured) */
    ck_assert_double_lt(fabs(err), 0.1);
    ck_assert_double_eq(Wt.tau_max_limp_Nm, 0.0);
    ck_assert_double_gt(S.m.pelvis_z_min_m, robot_table()->stand_pelvis_z_m + 0.29); /* hung */
    sim_free(&S);
}
END_TEST

START_TEST(test_harness)
{
    run("stand", 0.3, 1, 0u, 0.3);
    double worst = 0.0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const double e = fabs(Wt.q_rad[j] - C.q_walk_rad[j]);
        if (e > worst) worst = e;
    }
    printf("  harness: worst joint off its posture %.4f rad (kp x0.3); feet %.3f / %.3f m off the floor\n",
           worst, S.truth.sole_m[0][2], S.truth.sole_m[1][2]);
    ck_assert_double_lt(worst, 0.05);
    ck_assert_double_gt(S.m.pelvis_z_min_m, robot_table()->stand_pelvis_z_m + 0.29);
    ck_assert_double_gt(S.truth.sole_m[0][2], 0.2);
    ck_assert_double_gt(S.truth.sole_m[1][2], 0.2);
    ck_assert_uint_eq(S.m.body_touch_ticks, 0u);
    sim_free(&S);
}
END_TEST

START_TEST(test_stand_then_walk_in_place)
{
    run("stand", 1.0, 0, 0u, 0.0);
    ck_assert_double_lt(S.m.stand_err_max_m, 0.01);
    ck_assert_double_gt(S.m.pelvis_z_min_m, 0.8 * robot_table()->stand_pelvis_z_m);
    sim_free(&S);
    run("inplace", 1.0, 0, 0u, 0.0);
    const double d = hypot(S.m.final_pelvis_m[0] - S.m.start_pelvis_m[0], S.m.final_pelvis_m[1] - S.m.start_pelvis_m[1]);
    printf("  in place: 8 steps of 0 m, the pelvis ended %.3f m from its start, tilt at most %.2f deg\n", d,
           S.m.tilt_max_rad * 57.29577951308232);
    ck_assert_double_lt(d, 0.05);
    ck_assert_double_gt(S.m.pelvis_z_min_m, 0.8 * robot_table()->stand_pelvis_z_m);
    ck_assert_double_lt(S.m.tilt_max_rad, 0.05);
    ck_assert_double_gt(S.m.foot_sep_min_m, 0.0);
    sim_free(&S);
}
END_TEST

static Suite *sim_bringup_suite(void)
{
    Suite *s = suite_create("sim_bringup");
    TCase *tc = tcase_create("first day");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_one_joint_low_gain);
    tcase_add_test(tc, test_harness);
    tcase_add_test(tc, test_stand_then_walk_in_place);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_bringup_suite)
