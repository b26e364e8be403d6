/* The simulated drive's imperfections (sim_drive.h), each on its own on the knee drive (torque
 * +-250 Nm), against values worked out by hand:
 *   lag: a torque step through a first-order lag reaches 1 - 1/e of the step after one time
 *   constant (f = 1 / (2 pi 10 ms): 20 substeps of 0.5 ms), 1 - e^-2 after two;
 *   command delay: the torque of tick k is the command sent in tick k - N, nothing before;
 *   friction: - viscous qd - coulomb tanh(qd / 0.02 rad/s);
 *   backlash: a constant torque reaches the joint only once the motor, free in the gap, has
 *   crossed it (semi-implicit Euler: a h^2 k (k + 1) / 2 after k substeps, a = tau / J);
 *   ripple: +-r of the torque, period 2 pi / 126 rad of motor angle;
 *   silent: from the tick at S no reply, frames ignored, no torque;
 *   late: the reply to tick k's frame comes out after tick k + N, with tick k's state;
 *   all off: the ideal drive bit for bit; out-of-range settings refused, nothing changed. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "sim_drive.h"

#define KNEE 3u
#define H 0.0005  /* substep */
#define T 0.001   /* tick */
#define PI 3.14159265358979323846
#define E_ 2.718281828459045 /* e */

static sim_drive_err_t off(void)
{
    sim_drive_err_t e;
    memset(&e, 0, sizeof e);
    e.silent_t_s = -1.0;
    return e;
}

static void frame_special(const sim_drive_t *d, servo_msg_kind_t k, hal_can_frame_t *f)
{
    ck_assert_int_eq(servo_encode_special(d->prof, k, f), 0);
}

/* A torque-only command (kp = kd = 0): returns the torque as the drive decodes it. */
static double send_torque(sim_drive_t *d, double t_Nm)
{
    servo_cmd_t c = {0.0, 0.0, 0.0, 0.0, t_Nm};
    hal_can_frame_t f;
    ck_assert_int_eq(servo_encode_cmd(d->prof, &c, &f, NULL), 0);
    ck_assert_int_eq(sim_drive_rx(d, &f, 0.0), 0);
    return d->rx_cmd.t_Nm;
}

static void setup(sim_drive_t *d, const sim_drive_err_t *e)
{
    hal_can_frame_t f;
    ck_assert_int_eq(sim_drive_init(d, robot_table(), KNEE, 50), 0);
    ck_assert_int_eq(sim_drive_set_err(d, e, H, T), 0);
    frame_special(d, SERVO_MSG_ENTER, &f);
    ck_assert_int_eq(sim_drive_rx(d, &f, 0.0), 0);
}

START_TEST(test_lag_step_response)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.bandwidth_hz = 1.0 / (2.0 * PI * 0.010); /* time constant 10 ms */
    setup(&d, &e);
    double step = send_torque(&d, 100.0);
    ck_assert_double_gt(step, 99.0);
    double tau = 0.0;
    for (int k = 1; k <= 40; ++k) {
        tau = sim_drive_torque(&d, 0.0, 0.0);
        if (k == 1) ck_assert_double_eq_tol(tau, step * (1.0 - exp(-H / 0.010)), 1e-9);
        if (k == 20) ck_assert_double_eq_tol(tau, step * (1.0 - 1.0 / E_), 1e-9); /* 63.2% */
    }
    ck_assert_double_eq_tol(tau, step * (1.0 - 1.0 / (E_ * E_)), 1e-9);
    /* the reply reports the lagged torque; the joint gets the same (nothing else is on) */
    ck_assert_double_eq(d.tau_Nm, tau);
    ck_assert_double_eq(d.tau_joint_Nm, tau);
}
END_TEST

START_TEST(test_command_delay_whole_ticks)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.delay_ticks = 3;
    setup(&d, &e);
    double sent[12];
    for (unsigned k = 0; k < 12; ++k) {
        sent[k] = send_torque(&d, 10.0 * (double)(k + 1u));
        sim_drive_begin_tick(&d);
        double a = sim_drive_torque(&d, 0.0, 0.0), b = sim_drive_torque(&d, 0.0, 0.0);
        double want = k < 3u ? 0.0 : sent[k - 3u];
        ck_assert_double_eq(a, want);
        ck_assert_double_eq(b, want);
        sim_drive_end_tick(&d);
    }
    ck_assert_uint_eq(d.st.cmds_delayed, 9);
    ck_assert_uint_eq(d.st.rx_cmd, 12);
    /* EXIT then ENTER forgets the commands on their way: nothing arrives 3 ticks later */
    hal_can_frame_t f;
    send_torque(&d, 50.0);
    frame_special(&d, SERVO_MSG_EXIT, &f);
    sim_drive_rx(&d, &f, 0.0);
    frame_special(&d, SERVO_MSG_ENTER, &f);
    sim_drive_rx(&d, &f, 0.0);
    for (unsigned k = 0; k < 5; ++k) {
        sim_drive_begin_tick(&d);
        ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
        sim_drive_end_tick(&d);
    }
}
END_TEST

START_TEST(test_friction_opposes_motion)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.viscous_Nms = 2.0;
    e.coulomb_Nm = 3.0;
    setup(&d, &e);
    /* motor mode, no command: the motor gives nothing, the joint feels only its friction */
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.0, 0.5), -(2.0 * 0.5 + 3.0), 1e-12);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.0, -0.5), 2.0 * 0.5 + 3.0, 1e-12);
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    /* at the smoothing speed 0.02 rad/s: tanh(1) = 0.76159 of the Coulomb torque */
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.0, 0.02), -(2.0 * 0.02 + 3.0 * 0.7615941559557649), 1e-12);
    /* from 0.06 rad/s on over 99.5% of it */
    ck_assert_double_lt(sim_drive_torque(&d, 0.0, 0.06) + 2.0 * 0.06, -0.995 * 3.0);
    /* with a torque command: the friction comes off it; the reply keeps the motor's torque */
    double t = send_torque(&d, 20.0);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 0.0, 1.0), t - 2.0 - 3.0, 1e-9);
    ck_assert_double_eq(d.tau_Nm, t);
}
END_TEST

/* Substeps a torque of tau_Nm needs to carry the motor, from rest, over dist_rad: the smallest
 * k with a h^2 k (k + 1) / 2 >= dist. */
static int crossing_substeps(double tau_Nm, double dist_rad)
{
    double a = tau_Nm / SIM_DRIVE_MOTOR_INERTIA_KGM2;
    int k = 0;
    while (a * H * H * (double)k * (double)(k + 1) / 2.0 < dist_rad) k++;
    return k;
}

START_TEST(test_backlash_dead_band)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.backlash_rad = 0.02;
    setup(&d, &e);
    /* 10 Nm from the middle of the gap: a = 2000 rad/s^2 crosses 0.01 rad in 6 substeps
     * (continuous: sqrt(2 0.01 J / 10) = 3.2 ms) */
    double t = send_torque(&d, 10.0);
    int k0 = crossing_substeps(t, 0.01);
    ck_assert_int_eq(k0, 6);
    for (int k = 0; k < k0; ++k) ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    ck_assert_uint_eq(d.st.gap_substeps, (uint64_t)k0);
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), t); /* at the flank: all of it */
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), t);
    /* reversed: the motor leaves its flank and crosses the whole gap, 0.02 rad, 9 substeps
     * (continuous 4.5 ms) with nothing on the joint */
    double tn = send_torque(&d, -10.0);
    int k1 = crossing_substeps(-tn, 0.02);
    ck_assert_int_eq(k1, 9);
    for (int k = 0; k < k1; ++k) ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), 0.0);
    ck_assert_double_eq(sim_drive_torque(&d, 0.0, 0.0), tn);
    ck_assert_uint_eq(d.st.gap_substeps, (uint64_t)(k0 + k1));
    /* the joint moving away from the motor at its flank carries it (contact kept): still all
     * of the torque while it pushes into the flank */
    ck_assert_double_eq(sim_drive_torque(&d, -0.3, -1.0), tn);
}
END_TEST

START_TEST(test_ripple_amplitude_and_period)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.ripple = 0.2;
    setup(&d, &e);
    double t = send_torque(&d, 100.0);
    const double period = 2.0 * PI / 126.0; /* 0.0499 rad */
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < 1000; ++i) {
        double q = period * (double)i / 1000.0;
        double tau = sim_drive_torque(&d, q, 0.0);
        lo = fmin(lo, tau);
        hi = fmax(hi, tau);
        ck_assert_double_eq_tol(sim_drive_torque(&d, q + period, 0.0), tau, 1e-9); /* periodic */
        ck_assert_double_eq(d.tau_Nm, t); /* the reply does not see it */
    }
    ck_assert_double_eq_tol(hi, 1.2 * t, 1e-9 * t);
    ck_assert_double_eq_tol(lo, 0.8 * t, 1e-9 * t);
    ck_assert_double_eq_tol(sim_drive_torque(&d, period / 4.0, 0.0), 1.2 * t, 1e-9);
    ck_assert_double_eq_tol(sim_drive_torque(&d, 3.0 * period / 4.0, 0.0), 0.8 * t, 1e-9);
}
END_TEST

START_TEST(test_silent_from_S)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.silent_t_s = 0.005; /* tick 5 */
    setup(&d, &e);
    hal_can_frame_t r;
    for (unsigned k = 0; k < 9; ++k) {
        double t = send_torque(&d, 30.0);
        sim_drive_begin_tick(&d);
        double tau = sim_drive_torque(&d, 0.0, 0.0);
        sim_drive_end_tick(&d);
        int got = sim_drive_reply(&d, 0.0, 0.0, &r);
        ck_assert_int_eq(got, k < 5u ? 1 : 0);
        ck_assert_double_eq(tau, (k < 5u ? t : 0.0));
        ck_assert_int_eq(sim_drive_silent(&d), k + 1u >= 5u);
    }
    ck_assert_uint_eq(d.st.replies, 5);
    ck_assert_uint_eq(d.st.rx_silent, 4); /* ticks 5..8 */
    /* ENTER / EXIT do nothing either */
    frame_special(&d, SERVO_MSG_EXIT, &r);
    ck_assert_int_eq(sim_drive_rx(&d, &r, 0.0), 0);
    ck_assert_int_eq(d.motor_mode, 1);
    ck_assert_uint_eq(d.st.rx_silent, 5);
}
END_TEST

START_TEST(test_late_by_N)
{
    sim_drive_t d;
    sim_drive_err_t e = off();
    e.late_ticks = 2;
    e.silent_t_s = 0.008; /* and silent from tick 8: the late replies on their way are lost */
    setup(&d, &e);
    hal_can_frame_t r;
    servo_reply_t rep;
    for (unsigned k = 0; k < 10; ++k) {
        double q = 0.1 * (double)(k + 1u);
        send_torque(&d, 0.0);
        sim_drive_begin_tick(&d);
        (void)sim_drive_torque(&d, q, 0.0);
        sim_drive_end_tick(&d);
        int got = sim_drive_reply(&d, q, 0.0, &r);
        if (k < 2u || k >= 8u) {
            ck_assert_int_eq(got, 0);
            continue;
        }
        ck_assert_int_eq(got, 1);
        ck_assert_int_eq(servo_decode_reply_for(d.prof, &r, &rep), 0);
        /* tick k's reply carries tick k - 2's angle (16-bit over 25 rad: within 0.4 mrad) */
        ck_assert_double_eq_tol(rep.p_rad, 0.1 * (double)(k - 1u), 4e-4);
    }
    ck_assert_uint_eq(d.st.replies_late, 6);
    ck_assert_uint_eq(d.st.replies_lost, 2); /* ticks 6 and 7's */
}
END_TEST

START_TEST(test_all_off_is_the_ideal_drive)
{
    sim_drive_t a, b;
    sim_drive_err_t e = off();
    setup(&a, NULL);
    setup(&b, &e);
    servo_cmd_t c = {0.2, 0.1, 300.0, 4.0, 12.0};
    hal_can_frame_t f, ra, rb;
    ck_assert_int_eq(servo_encode_cmd(a.prof, &c, &f, NULL), 0);
    sim_drive_rx(&a, &f, 0.0);
    sim_drive_rx(&b, &f, 0.0);
    for (int k = 0; k < 50; ++k) {
        double q = 0.01 * k, v = 0.3 - 0.02 * k;
        sim_drive_begin_tick(&a);
        sim_drive_begin_tick(&b);
        double ta = sim_drive_torque(&a, q, v), tb = sim_drive_torque(&b, q, v);
        ck_assert_int_eq(memcmp(&ta, &tb, sizeof ta), 0);
        sim_drive_end_tick(&a);
        sim_drive_end_tick(&b);
    }
    ck_assert_int_eq(sim_drive_reply(&a, 0.3, 0.1, &ra), 1);
    ck_assert_int_eq(sim_drive_reply(&b, 0.3, 0.1, &rb), 1);
    ck_assert_int_eq(memcmp(&ra, &rb, sizeof ra), 0);
}
END_TEST

START_TEST(test_out_of_range_refused)
{
    sim_drive_t d;
    setup(&d, NULL);
    sim_drive_t before = d;
    sim_drive_err_t e;
#define REFUSED(field, value)                                           \
    e = off();                                                          \
    e.field = value;                                                    \
    ck_assert_int_eq(sim_drive_set_err(&d, &e, H, T), -EINVAL);         \
    ck_assert_int_eq(memcmp(&d, &before, sizeof d), 0)
    REFUSED(bandwidth_hz, 0.5);
    REFUSED(bandwidth_hz, 5001.0);
    REFUSED(bandwidth_hz, NAN);
    REFUSED(delay_ticks, 21u);
    REFUSED(late_ticks, 21u);
    REFUSED(viscous_Nms, -0.1);
    REFUSED(viscous_Nms, 10.5);
    REFUSED(coulomb_Nm, 20.5);
    REFUSED(backlash_rad, 0.051);
    REFUSED(ripple, 0.51);
    REFUSED(ripple, INFINITY);
    REFUSED(silent_t_s, NAN);
#undef REFUSED
    e = off();
    ck_assert_int_eq(sim_drive_set_err(&d, &e, 0.0, T), -EINVAL);
    ck_assert_int_eq(sim_drive_set_err(&d, &e, H, -1.0), -EINVAL);
    e.bandwidth_hz = 5000.0;
    e.delay_ticks = 20u;
    e.backlash_rad = 0.05;
    ck_assert_int_eq(sim_drive_set_err(&d, &e, H, T), 0);
}
END_TEST

static Suite *sim_drive_err_suite(void)
{
    Suite *s = suite_create("sim_drive_err");
    TCase *tc = tcase_create("models");
    tcase_add_test(tc, test_lag_step_response);
    tcase_add_test(tc, test_command_delay_whole_ticks);
    tcase_add_test(tc, test_friction_opposes_motion);
    tcase_add_test(tc, test_backlash_dead_band);
    tcase_add_test(tc, test_ripple_amplitude_and_period);
    tcase_add_test(tc, test_silent_from_S);
    tcase_add_test(tc, test_late_by_N);
    tcase_add_test(tc, test_all_off_is_the_ideal_drive);
    tcase_add_test(tc, test_out_of_range_refused);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_drive_err_suite)
