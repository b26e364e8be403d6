/* A robot whose drives are not its joints walks as the one whose drives are.
 *
 * The paper's table with every drive behind a gear (6 to 50), half of them reversed and each
 * with its own zero offset, the drives' ranges the shaft's (position and velocity times the
 * gear, gains over its square, torque over it, so the joint sees the same ranges): the
 * controller converts on its side of the codec (servo.h), the simulated drives report and take
 * shaft values through the same table (sim_drive.h). The straight walk in process must come out
 * as the identity robot's (the two differ only by the quantisation grid's offset and rounding),
 * and what the controller measured must be the joints' angles, not the shafts'. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "ctrl.h"
#include "scenario.h"
#include "servo.h"
#include "sim.h"
#include "sim_io.h"

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;
static robot_t R;

typedef struct {
    double fwd_m, lat_m, yaw_rad, com_rms_m, tilt_max_rad;
    double q_err_max_rad; /* |controller's q - the simulator's true q| at the end, worst joint */
} walk_t;

static void calibrate(robot_t *r)
{
    static const double gear[STRIDE_NUM_JOINTS] = {6, 9, 50, 23.4, 9, 12, 6, 9, 50, 23.4, 9, 12};
    static const double off[STRIDE_NUM_JOINTS] = {0.3,  -0.2, 0.7, -1.1, 0.05, 0.0,
                                                  -0.3, 0.2,  -0.7, 1.1, -0.05, 0.4};
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        robot_drive_t *d = &r->joint[j].drive;
        const double g = gear[j];
        d->direction = (int8_t)((j % 2u) ? -1 : 1);
        d->gear_ratio = g;
        d->zero_offset_rad = off[j];
        d->p_min_rad *= g;
        d->p_max_rad *= g;
        d->v_min_rad_s *= g;
        d->v_max_rad_s *= g;
        d->kp_max /= g * g;
        d->kd_max /= g * g;
        d->t_min_Nm /= g;
        d->t_max_Nm /= g;
    }
}

static walk_t walk(const robot_t *r)
{
    scenario_t scn;
    ctrl_config_t cc;
    sim_config_t sc;
    walk_t w;
    ck_assert_int_eq(scenario_by_name("straight", &scn), 0);
    ctrl_default_config(&cc);
    ck_assert_int_eq(ctrl_init(&C, &cc, r, &scn), 0);
    sim_default_config(&sc);
    ck_assert_int_eq(sim_init(&S, &sc, r, &scn), 0);
    ck_assert_int_eq(sim_inproc_run(&IP, &S, &C, 60.0, NULL, NULL), 0);
    char line[512];
    sim_summary(&S, line, sizeof line);
    printf("%s\n", line);
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    ck_assert_int_eq(sim_all_exited(&S), 1);
    ck_assert_uint_eq(S.m.nan_ticks, 0);
    ck_assert_uint_eq(S.m.frames_bad, 0);
    const double dx = S.m.final_pelvis_m[0] - S.m.start_pelvis_m[0];
    const double dy = S.m.final_pelvis_m[1] - S.m.start_pelvis_m[1];
    w.fwd_m = dx * cos(S.m.start_yaw_rad) + dy * sin(S.m.start_yaw_rad);
    w.lat_m = -dx * sin(S.m.start_yaw_rad) + dy * cos(S.m.start_yaw_rad);
    w.yaw_rad = S.m.final_yaw_rad - S.m.start_yaw_rad;
    w.com_rms_m = sqrt(S.m.com_sq_sum / (double)S.m.com_n);
    w.tilt_max_rad = S.m.tilt_max_rad;
    w.q_err_max_rad = 0.0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const double e = fabs(C.joint[j].q_rad - S.q_rad[j]);
        if (e > w.q_err_max_rad) w.q_err_max_rad = e;
    }
    sim_free(&S);
    return w;
}

START_TEST(test_calibrated_walks_as_identity)
{
    R = *robot_table();
    const walk_t a = walk(&R);
    calibrate(&R);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        ck_assert_int_eq(servo_profile_check(&R.joint[j].drive), 0);
        ck_assert_int_eq(servo_joint_check(&R.joint[j]), 0);
    }
    const walk_t b = walk(&R);
    printf("  identity:   forward %.4f m lateral %.4f m yaw %.5f rad COM rms %.5f m tilt %.5f rad q err %.2e rad\n"
           "  calibrated: forward %.4f m lateral %.4f m yaw %.5f rad COM rms %.5f m tilt %.5f rad q err %.2e rad\n",
           a.fwd_m, a.lat_m, a.yaw_rad, a.com_rms_m, a.tilt_max_rad, a.q_err_max_rad, b.fwd_m, b.lat_m,
           b.yaw_rad, b.com_rms_m, b.tilt_max_rad, b.q_err_max_rad);
    fflush(stdout);
    ck_assert_double_gt(a.fwd_m, 1.0);
    ck_assert_double_eq_tol(b.fwd_m, a.fwd_m, 0.002);
    ck_assert_double_eq_tol(b.lat_m, a.lat_m, 0.002);
    ck_assert_double_eq_tol(b.yaw_rad, a.yaw_rad, 0.002);
    ck_assert_double_eq_tol(b.com_rms_m, a.com_rms_m, 0.0005);
    ck_assert_double_eq_tol(b.tilt_max_rad, a.tilt_max_rad, 0.002);
    /* the controller's angles are the joints': as close to the true ones as the identity robot's
     * (a reply is a tick old, the drives damping as the walk ends); a shaft angle read as the
     * joint's would be off by its gear times the angle, tenths of a radian */
    ck_assert_double_lt(b.q_err_max_rad, a.q_err_max_rad + 0.001);
}
END_TEST

static Suite *sim_calib_suite(void)
{
    Suite *s = suite_create("sim_calib");
    TCase *tc = tcase_create("calibration");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_calibrated_walks_as_identity);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_calib_suite)
