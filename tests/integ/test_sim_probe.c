/* The bring-up probe (probe.h) against the simulated drives (sim.h) in process: the world file's
 * set-up errors seen as walkctl --probe sees them over vcan (tests/sil/test_vcan_probe.sh), and
 * the zero command acting on the drive (sim_drive.h). No controller: the rounds of frames are
 * made here, one frame per drive per round as walkctl sends them, one physics tick each. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "probe.h"
#include "scenario.h"
#include "servo.h"
#include "sim.h"

static sim_t S;
static sim_worldfile_t WF;
static probe_t P;

static void start(const char *world)
{
    sim_config_t cfg;
    scenario_t scn;
    char err[256];
    ck_assert_int_eq(scenario_by_name("stand", &scn), 0);
    ck_assert_msg(sim_worldfile_parse(&WF, robot_table(), "probe.wf", world, err, sizeof err) == 0, "%s", err);
    sim_default_config(&cfg);
    cfg.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &cfg, robot_table(), &scn), 0);
}

/* One round: kind[j] to every drive, a physics tick, the replies into P. */
static void round_of(const servo_msg_kind_t kind[STRIDE_NUM_JOINTS])
{
    const robot_t *r = robot_table();
    sim_frame_t out[SIM_MAX_OUT];
    unsigned n = 0;
    ck_assert_int_eq(probe_init(&P, r), 0);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        hal_can_frame_t f;
        ck_assert_int_eq(servo_encode_special(&r->joint[j].drive, kind[j], &f), 0);
        ck_assert_int_eq(sim_rx(&S, r->joint[j].drive.bus, &f), 0);
    }
    ck_assert_int_eq(sim_ready(&S), 1);
    ck_assert_int_eq(sim_step(&S, out, &n), 0);
    for (unsigned i = 0; i < n; i++) (void)probe_rx(&P, out[i].bus, &out[i].f);
    (void)probe_finish(&P);
}

static void probe_round(void)
{
    servo_msg_kind_t k[STRIDE_NUM_JOINTS];
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) k[j] = SERVO_MSG_EXIT;
    round_of(k);
}

#define L_HIP_PITCH 2u
#define L_ANKLE_ROLL 5u
#define R_KNEE 9u
#define R_ANKLE_PITCH 10u

START_TEST(test_set_up_errors_flagged)
{
    start("drive joint=r_knee silent=0\n"
          "drive joint=l_ankle_roll duplicate=1\n"
          "drive joint=l_hip_pitch zero=-1.2\n"
          "drive joint=r_ankle_pitch reply_id=1000\n");
    probe_round();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        unsigned want = 0u;
        if (j == R_KNEE) want = PROBE_SILENT;
        if (j == L_ANKLE_ROLL) want = PROBE_DUPLICATE;
        if (j == L_HIP_PITCH) want = PROBE_OUT_OF_LIMITS;
        if (j == R_ANKLE_PITCH) want = PROBE_WRONG_ID | PROBE_SILENT;
        ck_assert_msg(P.joint[j].flags == want, "joint %u: flags 0x%x, want 0x%x", j, P.joint[j].flags, want);
    }
    ck_assert_uint_eq(P.joint[L_ANKLE_ROLL].replies, 2u);
    ck_assert_uint_eq(P.joint[R_ANKLE_PITCH].wrong_id_seen, 1000u);
    /* the hip pitch stands at the posture's -0.408 rad; its drive's zero 1.2 rad below reads
     * -0.408 + 1.2 = 0.792, past the 0.6 limit */
    ck_assert_double_eq_tol(P.joint[L_HIP_PITCH].q_rad, S.q_rad[L_HIP_PITCH] + 1.2, 1e-3);
    ck_assert_double_gt(P.joint[L_HIP_PITCH].q_rad, 0.6);
    /* the probe enabled nothing */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) ck_assert_int_eq(S.drive[j].motor_mode, 0);
    sim_free(&S);
}
END_TEST

START_TEST(test_zero_sets_the_drive_zero)
{
    servo_msg_kind_t k[STRIDE_NUM_JOINTS];
    start("drive joint=l_hip_pitch zero=-1.2\n");
    probe_round();
    ck_assert_uint_eq(P.joint[L_HIP_PITCH].flags, PROBE_OUT_OF_LIMITS);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) k[j] = j == L_HIP_PITCH ? SERVO_MSG_ZERO : SERVO_MSG_EXIT;
    round_of(k);
    probe_round();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) ck_assert_uint_eq(P.joint[j].flags, 0u);
    /* it reads its table zero offset (0) where it stands now: the present position is the zero */
    ck_assert_double_eq_tol(P.joint[L_HIP_PITCH].q_rad, 0.0, 1e-3);
    ck_assert_double_eq_tol(S.drive[L_HIP_PITCH].zero_rad, S.q_rad[L_HIP_PITCH], 1e-3);
    /* and the joint itself stayed where it stood: the probe and the zero moved nothing */
    ck_assert_double_lt(fabs(S.q_rad[L_HIP_PITCH] + 0.408), 0.01);
    sim_free(&S);
}
END_TEST

START_TEST(test_world_file_refuses_bad_values) /* and takes the harness */
{
    static const char *const bad[] = {
        "drive joint=l_knee zero=3.3\n", "drive joint=l_knee reply_id=2048\n",
        "drive joint=l_knee reply_id=0x10\n", "drive joint=l_knee duplicate=2\n",
        "drive joint=l_knee zero=nan\n", "harness lift=0\n", "harness\n", "harness lift=1.5\n",
        "harness lift=0.2\nharness lift=0.3\n", "harness lift=0.2 z=1\n",
    };
    char err[256];
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        sim_worldfile_default(&WF);
        ck_assert_msg(sim_worldfile_parse(&WF, robot_table(), "bad.wf", bad[i], err, sizeof err) == -EINVAL,
                      "accepted: %s", bad[i]);
        ck_assert_uint_eq(WF.drive[3].duplicate, 0u);
        ck_assert_uint_eq(WF.drive[3].reply_id_on, 0u);
        ck_assert_double_eq(WF.harness_lift_m, 0.0);
    }
    ck_assert_int_eq(sim_worldfile_parse(&WF, robot_table(), "ok.wf", "harness lift=0.25\n", err, sizeof err), 0);
    ck_assert_double_eq_tol(WF.harness_lift_m, 0.25, 1e-12);
}
END_TEST

static Suite *sim_probe_suite(void)
{
    Suite *s = suite_create("sim_probe");
    TCase *tc = tcase_create("probe");
    tcase_add_test(tc, test_set_up_errors_flagged);
    tcase_add_test(tc, test_zero_sets_the_drive_zero);
    tcase_add_test(tc, test_world_file_refuses_bad_values);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_probe_suite)
