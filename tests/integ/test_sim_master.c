/* The simulator as time master, driven by hand-made frames (no controller): SYNC counter, one
 * reply per drive on its own bus and id, IMU frames every period_ticks on the table's buses,
 * lockstep misses, foreign frames, the harness, drive-side PD through encoded commands holding
 * the robot up, and the end of the run when every drive has left motor mode. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "imu.h"
#include "servo.h"
#include "sim.h"

static sim_t S; /* large: static */

static void test_scenario(scenario_t *scn)
{
    memset(scn, 0, sizeof *scn);
    strcpy(scn->name, "test");
    gait_default_params(&scn->gait);
    scn->t_enable_s = 0.1;
    scn->t_stand_s = 0.2;
    scn->t_walk_s = 0.3;
    scn->t_rest_s = 1.0;
    scn->start_x_m = 0.5;
    scn->start_y_m = -0.25;
    scn->start_yaw_rad = 0.3;
}

static void setup(void)
{
    sim_config_t cfg;
    scenario_t scn;
    sim_default_config(&cfg);
    test_scenario(&scn);
    ck_assert_int_eq(sim_init(&S, &cfg, robot_table(), &scn), 0);
}

static void teardown(void)
{
    sim_free(&S);
}

static void send_special(servo_msg_kind_t kind)
{
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        hal_can_frame_t f;
        ck_assert_int_eq(servo_encode_special(&r->joint[j].drive, kind, &f), 0);
        ck_assert_int_eq(sim_rx(&S, r->joint[j].drive.bus, &f), 0);
    }
}

/* Drive-side PD holding q_hold with the table's gains. */
static void send_hold(const double q_hold[STRIDE_NUM_JOINTS])
{
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        hal_can_frame_t f;
        servo_cmd_t c = {q_hold[j], 0.0, r->joint[j].kp_Nm_per_rad, r->joint[j].kd_Nms_per_rad, 0.0};
        ck_assert_int_eq(servo_encode_cmd(&r->joint[j].drive, &c, &f, NULL), 0);
        ck_assert_int_eq(sim_rx(&S, r->joint[j].drive.bus, &f), 0);
    }
}

START_TEST(test_sync_before_start)
{
    sim_frame_t f;
    for (unsigned i = 0; i < 300; ++i) {
        sim_sync_frame(&S, &f);
        ck_assert_uint_eq(f.bus, 0);
        ck_assert_uint_eq(f.f.id, 0x080);
        ck_assert_uint_eq(f.f.len, 1);
        ck_assert_uint_eq(f.f.data[0], 0); /* start-up SYNCs are no ticks */
    }
    ck_assert_int_eq(S.started, 0);
    ck_assert_uint_eq(S.tick, 0);
}
END_TEST

START_TEST(test_tick_frames)
{
    const robot_t *r = robot_table();
    sim_frame_t out[SIM_MAX_OUT];
    unsigned n = 0;
    ck_assert_int_eq(sim_ready(&S), 0);
    send_special(SERVO_MSG_ENTER);
    ck_assert_int_eq(sim_ready(&S), 1);
    ck_assert_int_eq(sim_step(&S, out, &n), 0);
    /* 12 replies, the two IMU frames (tick 0 is an IMU tick), the SYNC last */
    ck_assert_uint_eq(n, 15);
    unsigned seen = 0;
    for (unsigned i = 0; i < 12; ++i) {
        servo_reply_t rep;
        int j = servo_decode_reply(r, out[i].bus, &out[i].f, &rep, NULL);
        ck_assert_int_ge(j, 0);
        ck_assert_uint_eq(out[i].f.id, 0x100u + (unsigned)j + 1u);
        seen |= 1u << j;
    }
    ck_assert_uint_eq(seen, 0xFFF);
    imu_quat_t q;
    double w[3];
    ck_assert_int_eq(imu_decode(&r->imu, out[12].bus, &out[12].f, &q, w, NULL), IMU_FRAME_QUAT);
    ck_assert_uint_eq(out[12].bus, 1);
    ck_assert_int_eq(imu_decode(&r->imu, out[13].bus, &out[13].f, &q, w, NULL), IMU_FRAME_RATE);
    ck_assert_uint_eq(out[13].bus, 3);
    ck_assert_uint_eq(out[14].f.id, 0x080);
    ck_assert_uint_eq(out[14].bus, 0);
    ck_assert_uint_eq(out[14].f.data[0], 1); /* the first tick's SYNC */
    /* the harness still holds the torso: it is at the start heading, upright:
     * q = (cos 0.15, 0, 0, sin 0.15) */
    imu_decode(&r->imu, out[12].bus, &out[12].f, &q, w, NULL);
    ck_assert_double_eq_tol(q.w, cos(0.15), 1e-4);
    ck_assert_double_eq_tol(q.z, sin(0.15), 1e-4);
    ck_assert_double_eq_tol(q.x, 0.0, 1e-4);
    ck_assert_uint_eq(S.m.lockstep_misses, 0);
    ck_assert(S.world.harness_on);
    /* the next three ticks carry no IMU frame, the fourth does */
    for (unsigned t = 1; t < 4; ++t) {
        send_special(SERVO_MSG_ENTER);
        sim_step(&S, out, &n);
        ck_assert_uint_eq(n, 13);
    }
    send_special(SERVO_MSG_ENTER);
    sim_step(&S, out, &n);
    ck_assert_uint_eq(n, 15);
}
END_TEST

START_TEST(test_miss_and_foreign)
{
    const robot_t *r = robot_table();
    sim_frame_t out[SIM_MAX_OUT];
    unsigned n;
    hal_can_frame_t f;
    /* the knee's enter frame on the wrong bus (0 instead of 1) is nobody's */
    ck_assert_int_eq(servo_encode_special(&r->joint[3].drive, SERVO_MSG_ENTER, &f), 0);
    ck_assert_int_eq(sim_rx(&S, 0, &f), -ENOENT);
    ck_assert_uint_eq(S.m.frames_foreign, 1);
    /* a truncated frame to a drive is bad and changes nothing */
    ck_assert_int_eq(servo_encode_special(&r->joint[0].drive, SERVO_MSG_ENTER, &f), 0);
    f.len = 3;
    ck_assert_int_lt(sim_rx(&S, 0, &f), 0);
    ck_assert_uint_eq(S.m.frames_bad, 1);
    ck_assert_int_eq(S.drive[0].motor_mode, 0);
    ck_assert_int_eq(S.started, 0);
    /* eleven drives, not the knee: a lockstep miss */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        if (j == 3) continue;
        servo_encode_special(&r->joint[j].drive, SERVO_MSG_ENTER, &f);
        sim_rx(&S, r->joint[j].drive.bus, &f);
    }
    ck_assert_int_eq(sim_ready(&S), 0);
    sim_step(&S, out, &n);
    ck_assert_uint_eq(S.m.lockstep_misses, 1);
    ck_assert_uint_eq(S.m.drive_frames_missing, 1);
    ck_assert_uint_eq(n, 11 + 2 + 1);
}
END_TEST

START_TEST(test_drive_pd_holds_robot_then_exit)
{
    sim_frame_t out[SIM_MAX_OUT];
    unsigned n;
    double q0[STRIDE_NUM_JOINTS];
    ck_assert_int_eq(sim_world_stand_posture(robot_table(), q0), 0);
    send_special(SERVO_MSG_ENTER);
    sim_step(&S, out, &n);
    ck_assert(S.world.harness_on);
    /* 1.5 s on the drives' own PD, the harness released on the first command tick */
    for (unsigned t = 0; t < 1500; ++t) {
        send_hold(q0);
        sim_step(&S, out, &n);
        ck_assert_uint_eq(n, (t + 1u) % 4u == 0u ? 15u : 13u);
    }
    ck_assert(!S.world.harness_on);
    ck_assert_double_eq_tol(S.m.release_t_s, 0.001, 1e-12);
    ck_assert_double_eq_tol(S.truth.pelvis_m[2], 0.66, 0.01);
    ck_assert_double_eq_tol(S.truth.pelvis_m[0], 0.5, 0.01);
    ck_assert_double_eq_tol(S.truth.pelvis_m[1], -0.25, 0.01);
    ck_assert_double_lt(S.m.tilt_max_rad, 0.03);
    ck_assert_uint_eq(S.m.nan_ticks, 0);
    ck_assert_uint_eq(S.m.lockstep_misses, 0);
    /* feet apart: sole centres 2 stand_foot_y_m apart (0.18 m), 0.10 m wide -> 0.08 m */
    const robot_t *rb = robot_table();
    double sep = 2.0 * rb->stand_foot_y_m - rb->foot_width_m;
    ck_assert_double_eq_tol(sep, 0.08, 1e-12);
    ck_assert_double_eq_tol(S.m.foot_sep_min_m, sep, 1e-3);
    ck_assert_int_eq(sim_all_exited(&S), 0);
    send_special(SERVO_MSG_EXIT);
    sim_step(&S, out, &n);
    ck_assert_int_eq(sim_all_exited(&S), 1);
}
END_TEST

START_TEST(test_watchdog_drops_robot)
{
    sim_frame_t out[SIM_MAX_OUT];
    unsigned n;
    double q0[STRIDE_NUM_JOINTS];
    sim_world_stand_posture(robot_table(), q0);
    send_special(SERVO_MSG_ENTER);
    sim_step(&S, out, &n);
    for (unsigned t = 0; t < 200; ++t) {
        send_hold(q0);
        sim_step(&S, out, &n);
    }
    /* the controller goes silent: misses, and after 50 ms every drive's watchdog trips */
    for (unsigned t = 0; t < 1000; ++t) sim_step(&S, out, &n);
    ck_assert_uint_eq(S.m.lockstep_misses, 1000);
    ck_assert_uint_eq(S.m.watchdog_trips, 12);
    ck_assert_double_lt(S.truth.pelvis_m[2], 0.55);
}
END_TEST

/* The controller answered one start-up SYNC too many: two frame sets before the first step. The
 * second set is kept for the next tick, and that tick goes without a SYNC of its own, so the
 * SYNC counter the controller sees has no gap. */
START_TEST(test_controller_ahead_resyncs)
{
    sim_frame_t out[SIM_MAX_OUT], pre;
    unsigned n;
    sim_sync_frame(&S, &pre); /* 0 */
    sim_sync_frame(&S, &pre); /* 0 again */
    send_special(SERVO_MSG_ENTER);
    send_special(SERVO_MSG_ENTER);
    ck_assert_uint_eq(S.m.frames_early, 12);
    sim_step(&S, out, &n);
    ck_assert_uint_eq(n, 14); /* replies + IMU, no SYNC */
    ck_assert_uint_ne(out[n - 1].f.id, 0x080);
    ck_assert_int_eq(sim_ready(&S), 1);
    ck_assert_uint_eq(S.m.sync_skipped, 1);
    sim_step(&S, out, &n);
    ck_assert_uint_eq(n, 13);
    ck_assert_uint_eq(out[n - 1].f.id, 0x080);
    ck_assert_uint_eq(out[n - 1].f.data[0], 1); /* 0 before the start, then 1: no gap */
    ck_assert_uint_eq(S.m.lockstep_misses, 0);
    /* more than SIM_MAX_EARLY sets ahead are dropped, not queued without bound */
    const robot_t *r = robot_table();
    unsigned refused = 0;
    for (unsigned k = 0; k < SIM_MAX_EARLY + 2u; ++k)
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            hal_can_frame_t f;
            servo_encode_special(&r->joint[j].drive, SERVO_MSG_ENTER, &f);
            if (sim_rx(&S, r->joint[j].drive.bus, &f) == -ENOSPC) refused++;
        }
    ck_assert_uint_eq(refused, 12);
    ck_assert_uint_eq(S.m.frames_early_dropped, 12);
}
END_TEST

START_TEST(test_bad_config)
{
    sim_t *s = &S;
    sim_config_t cfg;
    scenario_t scn;
    test_scenario(&scn);
    sim_free(s);
    sim_default_config(&cfg);
    cfg.period_s = NAN;
    ck_assert_int_eq(sim_init(s, &cfg, robot_table(), &scn), -EINVAL);
    sim_default_config(&cfg);
    cfg.substeps = 0;
    ck_assert_int_eq(sim_init(s, &cfg, robot_table(), &scn), -EINVAL);
    sim_default_config(&cfg);
    cfg.n_snap = SIM_MAX_SNAPSHOTS + 1;
    ck_assert_int_eq(sim_init(s, &cfg, robot_table(), &scn), -EINVAL);
    sim_default_config(&cfg);
    scn.start_x_m = INFINITY;
    ck_assert_int_eq(sim_init(s, &cfg, robot_table(), &scn), -EINVAL);
    /* leave a valid simulator for the teardown */
    test_scenario(&scn);
    ck_assert_int_eq(sim_init(s, &cfg, robot_table(), &scn), 0);
}
END_TEST

static Suite *sim_master_suite(void)
{
    Suite *s = suite_create("sim_master");
    TCase *tc = tcase_create("lockstep");
    tcase_add_checked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_sync_before_start);
    tcase_add_test(tc, test_tick_frames);
    tcase_add_test(tc, test_miss_and_foreign);
    tcase_add_test(tc, test_drive_pd_holds_robot_then_exit);
    tcase_add_test(tc, test_watchdog_drops_robot);
    tcase_add_test(tc, test_controller_ahead_resyncs);
    tcase_add_test(tc, test_bad_config);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_master_suite)
