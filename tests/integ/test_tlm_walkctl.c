/* Check suite for firmware/linux/tlm_walkctl.c: walkctl's telemetry from a real controller run.
 * The controller (ctrl.h) walks the "straight" scenario with the in-process ideal stand-in drives
 * (fakedrv.h: each joint is where the last command put it), so the COM estimated from the
 * measured joints must reproduce the commanded COM to within the one-tick lag and the 16-bit
 * position quantisation (a few millimetres), and every placed foothold must lie on a planned
 * one. The commanded COM is the pattern's plus the controller's compensation of the legs'
 * dynamics (ctrl_t.mb_off_m, up to about 2 cm), which the walk state carries as com_offset_m. The records are read back from the telemetry ring and decoded with the generated
 * decoders, exactly as the publisher would send them. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "../support/fakedrv_answer.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "robot.h"
#include "scenario.h"
#include "tlm_walkctl.h"

static tlm_t T;
static tlm_walkctl_t W;
static ctrl_t C;
static fakedrv_t D;
static uint8_t rec[TLM_SLOT_BYTES];

static int stats_zero(void *ctx, hal_can_stats_t *out)
{
    (void)ctx;
    memset(out, 0, sizeof *out);
    out->tx_frames = 7;
    return 0;
}

START_TEST(walk_telemetry_matches_the_pattern)
{
    scenario_t s;
    ctrl_config_t cfg;
    ck_assert_int_eq(scenario_by_name("straight", &s), 0);
    ctrl_default_config(&cfg);
    ck_assert_int_eq(ctrl_init(&C, &cfg, robot_table(), &s), 0);
    fakedrv_init(&D, robot_table(), NULL);

    tlm_config_t tc;
    tlm_default_config(&tc, 1000.0);
    tc.url = "memq://";
    ck_assert_int_eq(tlm_open(&T, &tc), 0); /* not started: we drain the ring ourselves */
    tlm_walkctl_init(&W);
    rt_hist_t lat, comp;
    rt_hist_init(&lat);
    rt_hist_init(&comp);
    static hal_can_ops_t ops;
    ops.stats = stats_zero;
    hal_can_bus_t bus[4] = {{&ops, NULL}, {&ops, NULL}, {&ops, NULL}, {&ops, NULL}};
    double load[4] = {0.75, 0.78, 0.75, 0.78};
    uint64_t zero[4] = {0, 0, 0, 0};
    tlm_walkctl_loop_t l;
    memset(&l, 0, sizeof l);
    l.period_ns = 1000000;
    l.lat = &lat;
    l.compute = &comp;
    l.n_bus = 4;
    l.bus = bus;
    l.load_worst = load;
    l.tx_failed = zero;
    l.rx_failed = zero;
    l.bitrate_bps = 1000000;

    static ctrl_frame_t rx[STRIDE_MAX_RX_PER_TICK], tx[STRIDE_MAX_TX_PER_TICK];
    uint32_t nrx = 0, ntx = 0;
    double max_err = 0.0, max_off = 0.0;
    unsigned n_walk = 0, n_joints = 0, n_timing = 0, n_can = 0, n_mode_events = 0;
    int last_mode_seen = -1, mode_order_ok = 1;
    stride_walk_state last_ws;
    memset(&last_ws, 0, sizeof last_ws);
    ctrl_mode_t prev = C.mode;
    uint64_t k;
    for (k = 0; k < 60000u && !ctrl_done(&C); k++) {
        double t_s = (double)k * 0.001;
        ck_assert_int_eq(ctrl_tick(&C, t_s, rx, nrx, tx, STRIDE_MAX_TX_PER_TICK, &ntx), 0);
        nrx = fakedrv_answer(&D, k, tx, ntx, rx, STRIDE_MAX_RX_PER_TICK);
        rt_hist_add(&lat, 1000 + (int64_t)(k % 49u) * 1000); /* 1..49 us */
        rt_hist_add(&comp, 5000);
        if (C.mode != prev) {
            tlm_walkctl_mode_event(&T, &C, k, t_s, prev);
            prev = C.mode;
        }
        ck_assert_uint_eq(tlm_walkctl_tick(&T, &W, &C, k, t_s, &l), 0);
        uint32_t tag;
        int n;
        while ((n = tlm_ring_pop(&T.ring, &tag, rec, sizeof rec)) >= 0) {
            if (tag == TLM_CH_JOINTS) {
                stride_joint_state js;
                ck_assert_int_eq(stride_joint_state_decode(rec, 0, n, &js), n);
                ck_assert_int_eq(js.tick, (int64_t)k);
                for (unsigned j = 0; j < 12; j++) {
                    ck_assert_double_eq_tol(js.q_rad[j], C.joint[j].q_rad, 1e-15);
                    ck_assert(isfinite(js.tau_cmd_Nm[j]));
                }
                n_joints++;
            } else if (tag == TLM_CH_WALK) {
                stride_walk_state ws;
                ck_assert_int_eq(stride_walk_state_decode(rec, 0, n, &ws), n);
                /* the compensation is this tick's, as the controller used it */
                ck_assert_double_eq_tol(ws.com_offset_m[0], C.pattern_valid ? C.mb_off_m[0] : 0.0,
                                        1e-15);
                ck_assert_double_eq_tol(ws.com_offset_m[1], C.pattern_valid ? C.mb_off_m[1] : 0.0,
                                        1e-15);
                if (ws.ctrl_mode == CTRL_MODE_WALK && ws.walking) {
                    /* commanded COM = pattern COM + compensation */
                    double e = hypot(ws.com_est_m[0] - (ws.com_pattern_m[0] + ws.com_offset_m[0]),
                                     ws.com_est_m[1] - (ws.com_pattern_m[1] + ws.com_offset_m[1]));
                    if (e > max_err) max_err = e;
                    max_off = fmax(max_off, hypot(ws.com_offset_m[0], ws.com_offset_m[1]));
                    n_walk++;
                }
                last_ws = ws;
            } else if (tag == TLM_CH_TIMING) {
                stride_loop_timing lt;
                ck_assert_int_eq(stride_loop_timing_decode(rec, 0, n, &lt), n);
                int64_t sum = 0;
                for (int b = 0; b < 32; b++) sum += lt.latency_hist[b];
                ck_assert_int_eq(sum, (int64_t)lat.n); /* every sample folded into 32 bins */
                /* 1..49 us in 10 us bins: bins 0..4 hold them all */
                ck_assert_int_eq(lt.latency_hist[5], 0);
                n_timing++;
            } else if (tag == TLM_CH_CAN) {
                stride_can_stats cs;
                ck_assert_int_eq(stride_can_stats_decode(rec, 0, n, &cs), n);
                ck_assert_int_eq(cs.n_buses, 4);
                ck_assert_int_eq(cs.tx_frames[3], 7);
                ck_assert_double_eq_tol(cs.load_worst[1], 0.78, 1e-15);
                n_can++;
            } else if (tag == TLM_CH_EVENT) {
                stride_event ev;
                ck_assert_int_eq(stride_event_decode(rec, 0, n, &ev), n);
                if (ev.code == STRIDE_EVENT_EV_MODE) {
                    if ((int)ev.value <= last_mode_seen) mode_order_ok = 0;
                    last_mode_seen = (int)ev.value;
                    n_mode_events++;
                    ck_assert_ptr_nonnull(strstr(ev.text, "->"));
                }
                stride_event_decode_cleanup(&ev);
            }
        }
    }
    ck_assert_msg(ctrl_done(&C), "the walk did not finish");
    ck_assert_uint_eq(n_joints, (unsigned)k);
    ck_assert_uint_gt(n_walk, 300);
    ck_assert_uint_eq(n_timing, (unsigned)((k + 99u) / 100u));
    ck_assert_uint_eq(n_can, n_timing);
    /* enable, stand, walk, stop, damping, exit, done: in order */
    ck_assert_uint_eq(n_mode_events, 7);
    ck_assert(mode_order_ok);
    printf("tlm_walkctl: estimated COM at most %.4f m from the commanded one; compensation up to"
           " %.4f m\n", max_err, max_off);
    ck_assert_msg(max_err < 0.005, "estimated COM %.4f m from the commanded one", max_err);
    /* every placed foothold lies on a planned one of the same leg */
    ck_assert_int_ge(last_ws.n_placed, 8);
    for (int i = 0; i < last_ws.n_placed; i++) {
        double best = 1e9;
        for (int p = 0; p < last_ws.n_planned; p++)
            if (last_ws.planned_leg[p] == last_ws.placed_leg[i])
                best = fmin(best, hypot(last_ws.placed_m[i][0] - last_ws.planned_m[p][0],
                                        last_ws.placed_m[i][1] - last_ws.planned_m[p][1]));
        ck_assert_msg(best < 0.005, "placed foothold %d is %.4f m from any planned one", i, best);
    }
    tlm_close(&T);
}
END_TEST

static Suite *tlm_walkctl_suite(void)
{
    Suite *s = suite_create("tlm_walkctl");
    TCase *tc = tcase_create("walk");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, walk_telemetry_matches_the_pattern);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(tlm_walkctl_suite)
