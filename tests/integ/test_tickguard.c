/* Check suite for firmware/linux/tickguard.h: what walkctl's loop does when ctrl_tick fails.
 * The controller walks the "straight" scenario with the in-process ideal stand-in drives
 * (fakedrv.h), ticked through the guard as walkctl ticks it. ctrl_tick's failures are its
 * argument errors; the loop's time is the one argument a running loop can get wrong, so the
 * failures here are a NaN time (once) and a clock gone backwards (for good). */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "../support/fakedrv_answer.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "robot.h"
#include "scenario.h"
#include "servo.h"
#include "tickguard.h"

#define LIMIT 5u /* walkctl's: the controller's default stale_ticks */

static ctrl_t C;
static fakedrv_t D;
static tickguard_t G;
static ctrl_frame_t RX[STRIDE_MAX_RX_PER_TICK], TX[STRIDE_MAX_TX_PER_TICK];
static uint32_t NRX;

static void setup(void)
{
    scenario_t s;
    ctrl_config_t cfg;
    ck_assert_int_eq(scenario_by_name("straight", &s), 0);
    ctrl_default_config(&cfg);
    ck_assert_uint_eq(cfg.stale_ticks, LIMIT);
    ck_assert_int_eq(ctrl_init(&C, &cfg, robot_table(), &s), 0);
    fakedrv_init(&D, robot_table(), NULL);
    tickguard_init(&G);
    NRX = 0;
}

/* One loop tick at time t_s for tick k: the guard, then the drives answer what was sent. */
static int loop_tick(uint64_t k, double t_s, uint32_t *n_tx)
{
    int err = tickguard_tick(&G, LIMIT, &C, t_s, RX, NRX, TX, STRIDE_MAX_TX_PER_TICK, n_tx);
    NRX = fakedrv_answer(&D, k, TX, *n_tx, RX, STRIDE_MAX_RX_PER_TICK);
    return err;
}

/* One refused tick: counted, nothing sent, the controller unmoved; the walk goes on to its end
 * without a fault (one missing reply is within the controller's stale budget). */
START_TEST(one_failed_tick_is_counted_and_sends_nothing)
{
    uint64_t k, k_bad = 0, tick0;
    uint32_t n_tx = 99;
    setup();
    for (k = 0; k < 60000u && !ctrl_done(&C); k++) {
        int err;
        if (k_bad == 0 && C.mode == CTRL_MODE_WALK && C.tick > 3000u) {
            k_bad = k;
            tick0 = C.tick;
            err = loop_tick(k, NAN, &n_tx);
            ck_assert_int_eq(err, -EINVAL);
            ck_assert_uint_eq(n_tx, 0u);
            ck_assert_uint_eq(C.tick, tick0);
            ck_assert_uint_eq(G.failed, 1u);
            ck_assert_uint_eq(G.run, 1u);
            ck_assert_int_eq(G.last_err, -EINVAL);
            ck_assert_int_eq(G.latched, 0);
            continue;
        }
        err = loop_tick(k, (double)k * 1e-3, &n_tx);
        ck_assert_int_eq(err, 0);
        if (k == k_bad + 1u && k_bad > 0u) ck_assert_uint_eq(G.run, 0u);
    }
    ck_assert_uint_gt(k_bad, 0u);
    ck_assert(ctrl_done(&C));
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    ck_assert_uint_eq(G.failed, 1u);
    ck_assert_int_eq(G.latched, 0);
}
END_TEST

/* The clock goes backwards for good while walking: LIMIT refusals in a row latch the guard,
 * and the latching tick hands over every drive's damping frame at its last measured position;
 * after that the guard refuses everything and sends nothing. */
START_TEST(persistent_failures_latch_and_damp_the_drives)
{
    const robot_t *r = robot_table();
    uint64_t k;
    uint32_t n_tx = 0, i;
    double t_last = 0.0;
    setup();
    for (k = 0; C.mode != CTRL_MODE_WALK || C.tick < 3000u; k++) {
        ck_assert_int_eq(loop_tick(k, (double)k * 1e-3, &n_tx), 0);
        t_last = (double)k * 1e-3;
        ck_assert_uint_lt(k, 20000u);
    }
    for (i = 1; i <= LIMIT; i++, k++) {
        int err = loop_tick(k, t_last - 1e-3 * i, &n_tx);
        ck_assert_int_eq(err, -EINVAL);
        ck_assert_uint_eq(G.failed, i);
        ck_assert_uint_eq(G.run, i);
        if (i < LIMIT) {
            ck_assert_int_eq(G.latched, 0);
            ck_assert_uint_eq(n_tx, 0u);
        }
    }
    ck_assert_int_eq(G.latched, 1);
    ck_assert_uint_eq(n_tx, STRIDE_NUM_JOINTS);
    for (i = 0; i < n_tx; i++) {
        const robot_drive_t *d = &r->joint[i].drive;
        servo_drive_msg_t m;
        ck_assert_uint_eq(TX[i].bus, d->bus);
        ck_assert_int_eq(servo_drive_decode(d, &TX[i].f, &m), 0);
        ck_assert_int_eq(m.kind, SERVO_MSG_CMD);
        ck_assert_double_eq_tol(m.cmd.kp_Nm_per_rad, 0.0, (d->kp_max - d->kp_min) / 4095.0);
        ck_assert_double_eq_tol(m.cmd.kd_Nms_per_rad, r->damping_kd_Nms_per_rad,
                                (d->kd_max - d->kd_min) / 4095.0);
        ck_assert_double_eq_tol(m.cmd.t_Nm, 0.0, (d->t_max_Nm - d->t_min_Nm) / 4095.0);
        ck_assert_double_eq_tol(m.cmd.v_rad_s, 0.0, (d->v_max_rad_s - d->v_min_rad_s) / 4095.0);
        ck_assert_double_eq_tol(m.cmd.p_rad, C.joint[i].q_rad, (d->p_max_rad - d->p_min_rad) / 65535.0);
    }
    /* latched: nothing more, even with a good time */
    ck_assert_int_eq(loop_tick(k, t_last + 1.0, &n_tx), -ESHUTDOWN);
    ck_assert_uint_eq(n_tx, 0u);
    ck_assert_int_eq(C.mode, CTRL_MODE_WALK); /* the controller never moved again */
}
END_TEST

static Suite *tickguard_suite(void)
{
    Suite *s = suite_create("tickguard");
    TCase *tc = tcase_create("loop");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, one_failed_tick_is_counted_and_sends_nothing);
    tcase_add_test(tc, persistent_failures_latch_and_damp_the_drives);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(tickguard_suite)
