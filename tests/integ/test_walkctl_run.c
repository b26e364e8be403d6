/* tests/integ/test_walkctl_run.c — walkctl's buses, loops and results (walkctl_run.h) in
 * process, without CAN: the controller's four buses are in-memory ones, and a second thread
 * plays the simulator's part on them as walksim does over vcan: it sends SYNC on bus 0, waits
 * for the tick's frames, answers them with the stand-in drives (fakedrv.h) and sends the IMU's
 * frames. So --clock sync runs tick for tick as in the SIL: start-up SYNCs repeated, a counter
 * gap, the master gone. And the summary and the results file's counters, from a table of
 * counters, against text written out by hand.
 */
#define _GNU_SOURCE
#include <check.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../unit/check_main.h"
#include "fakedrv.h"
#include "hal_membus.h"
#include "robot.h"
#include "../../firmware/walkctl/walkctl_run.h"

static walkctl_run_t W;

/* The simulator's side: its endpoint on each of the controller's buses, its drives. */
static struct {
    hal_membus_ep_t ep[STRIDE_MAX_BUSES];
    fakedrv_t drv;
    unsigned syncs;       /* stop after this many SYNCs (the master goes away) */
    unsigned gap_at;      /* before SYNC number gap_at (0: never) the counter skips gap ... */
    unsigned gap;         /* ... values: missed SYNCs */
    unsigned sent;        /* SYNCs sent */
    unsigned ticks_seen;  /* SYNCs after which frames came back */
} S;

/* walkctl's options from a command line, then the start-up main() does, on in-memory buses
 * (S.ep[b] beside each) instead of SocketCAN. */
static void start(const char *scenario, double duration_s, int sync_timeout_ms)
{
    char a0[] = "walkctl", a1[] = "--loopback", a2[] = "--quiet", a3[] = "--prio", a4[] = "0";
    char *argv[] = {a0, a1, a2, a3, a4, NULL};
    unsigned b;
    memset(&W, 0, sizeof W);
    memset(&S, 0, sizeof S);
    optind = 1;
    ck_assert_int_eq(walkctl_parse_args(5, argv, &W.opt), 0);
    W.opt.loopback = 0; /* the buses below, served by the other thread */
    W.opt.clock_sync = 1;
    W.opt.duration_s = duration_s;
    W.opt.sync_timeout_ms = sync_timeout_ms;
    W.robot = robot_table();
    ck_assert_int_eq(scenario_by_name(scenario, &W.scn), 0);
    ctrl_default_config(&W.cfg);
    W.cfg.period_s = 1.0 / W.opt.rate_hz;
    ck_assert_int_eq(ctrl_init(&W.ctrl, &W.cfg, W.robot, &W.scn), 0);
    W.n_bus = 4;
    fakedrv_init(&S.drv, W.robot, NULL);
    for (b = 0; b < W.n_bus; b++) {
        hal_can_config_t cfg;
        memset(&cfg, 0, sizeof cfg);
        cfg.ifname = "mem";
        hal_membus_init(&W.mb[b]);
        hal_membus_ep_init(&W.ep_ctl[b], &W.mb[b]);
        hal_membus_ep_init(&S.ep[b], &W.mb[b]);
        W.bus[b].ops = &hal_membus_ops;
        W.bus[b].ctx = &W.ep_ctl[b];
        ck_assert_int_eq(hal_membus_ops.open(&W.ep_ctl[b], &cfg), 0);
        ck_assert_int_eq(hal_membus_ops.open(&S.ep[b], &cfg), 0);
    }
    tickguard_init(&W.guard);
    rt_hist_init(&W.lat);
    rt_hist_init(&W.compute);
    rt_hist_init(&W.sync_wait);
    W.last_mode = W.ctrl.mode;
}

static void send_sync(uint8_t counter)
{
    hal_can_frame_t f;
    hal_can_frame_init(&f, CTRL_SYNC_ID, 1);
    f.data[0] = counter;
    ck_assert_int_eq(hal_membus_ops.send(&S.ep[0], &f), 0);
}

/* The tick's frames from the controller, each answered by the drives: one per drive (the tick
 * is complete), or what came until 2 ms passed without one (ticks that send less), or nothing
 * for 500 ms (the controller is done). Returns how many came. */
static unsigned serve_tick(void)
{
    unsigned n = 0, quiet_polls = 0;
    int64_t t0 = rt_now_ns();
    for (;;) {
        unsigned b, got = 0;
        for (b = 0; b < W.n_bus; b++) {
            hal_can_frame_t in, out;
            while (hal_membus_ops.recv(&S.ep[b], &in, 0) == 1) {
                got++;
                if (fakedrv_handle(&S.drv, b, &in, &out)) (void)hal_membus_ops.send(&S.ep[b], &out);
            }
        }
        n += got;
        if (n >= STRIDE_NUM_JOINTS) return n;
        if (got) quiet_polls = 0;
        else if (n > 0 && ++quiet_polls >= 20) return n;
        else if (n == 0 && rt_now_ns() - t0 > 500000000) return 0;
        usleep(100);
    }
}

/* The simulator's thread: SYNC 0 twice (a start-up repeat), then one SYNC per tick after the
 * tick's frames were answered, until S.syncs were sent or the controller stopped sending. */
static void *master(void *arg)
{
    uint8_t counter = 0;
    (void)arg;
    send_sync(0);
    send_sync(0);
    S.sent = 2;
    for (;;) {
        hal_can_frame_t imu[2];
        unsigned bus[2], i, n_imu;
        if (serve_tick() == 0) break;
        S.ticks_seen++;
        n_imu = fakedrv_imu(&S.drv, S.ticks_seen - 1u, imu, bus);
        for (i = 0; i < n_imu; i++) (void)hal_membus_ops.send(&S.ep[bus[i]], &imu[i]);
        if (S.sent >= S.syncs) break;
        counter++;
        if (S.gap_at != 0u && S.sent == S.gap_at) counter = (uint8_t)(counter + S.gap);
        send_sync(counter);
        S.sent++;
    }
    return NULL;
}

/* Run the sync loop against the master thread; the summary into out[cap]. */
static void run_sync(char *out, size_t cap)
{
    pthread_t th;
    FILE *f;
    ck_assert_int_eq(pthread_create(&th, NULL, master, NULL), 0);
    walkctl_loop_sync(&W);
    ck_assert_int_eq(pthread_join(th, NULL), 0);
    f = fmemopen(out, cap, "w");
    ck_assert_ptr_nonnull(f);
    walkctl_print_summary(&W, f);
    fclose(f);
}

START_TEST(sync_loop_ticks_on_each_sync)
{
    static char sum[4096];
    start("stand", 1.2, 5000);
    S.syncs = 100000;
    S.gap_at = 500; /* counter jumps by 3 before the 501st SYNC: 3 missed */
    S.gap = 3;
    run_sync(sum, sizeof sum);
    ck_assert_msg(ctrl_done(&W.ctrl), "%s", sum);
    ck_assert_int_eq(W.ctrl.fault, CTRL_FAULT_NONE);
    ck_assert_int_eq(W.sync_lost, 0);
    /* one tick per SYNC but the repeated start-up one */
    ck_assert_uint_eq(W.ctrl.cnt.ticks, S.sent - 1u);
    ck_assert_uint_eq(W.early_sync, 1u);
    ck_assert_uint_eq(W.missed_sync, 3u);
    ck_assert_uint_eq(W.rx_overflow, 0u);
    ck_assert_uint_eq(W.ctrl.cnt.rx_sync, 0u); /* SYNC frames are the loop's, not the tick's */
    ck_assert_uint_eq(fakedrv_in_motor_mode(&S.drv), 0u);
    ck_assert_uint_eq(W.n_modes, 5u); /* enable, stand, damping (--duration), exit, done */
    ck_assert_int_eq(W.modes[1].mode, CTRL_MODE_STAND);
    ck_assert_msg(strstr(sum, "reached stand, ended in done; damping: stop requested (--duration)") != NULL,
                  "%s", sum);
    ck_assert_msg(strstr(sum, "missed SYNC 3, rx overflow 0\n") != NULL, "%s", sum);
}
END_TEST

START_TEST(sync_lost_damps_without_the_master)
{
    static char sum[4096];
    start("stand", 0.0, 200);
    S.syncs = 1500; /* standing by then: enable 1 s */
    run_sync(sum, sizeof sum);
    ck_assert_int_eq(W.sync_lost, 1);
    ck_assert_uint_ge(W.ctrl.cnt.ticks, 1000u);
    ck_assert_int_eq(W.ctrl.mode, CTRL_MODE_EXIT); /* the exit frames went out; no one confirmed */
    ck_assert_msg(strstr(sum, "damping: no SYNC for 200 ms: the simulator is gone") != NULL, "%s", sum);
}
END_TEST

START_TEST(summary_and_results_counters)
{
    static char sum[4096];
    char path[] = "/tmp/stride-test-walkctl-run.XXXXXX", line[1024];
    FILE *f;
    int fd, found = 0;
    ctrl_counters_t *n = &W.ctrl.cnt;
    memset(&W, 0, sizeof W);
    W.robot = robot_table();
    W.opt.sync_timeout_ms = 5000;
    ck_assert_int_eq(scenario_by_name("stand", &W.scn), 0);
    n->ticks = 1; n->rx_frames = 2; n->rx_replies = 3; n->rx_imu = 4; n->rx_sync = 5;
    n->rx_garbage = 6; n->rx_err_frames = 7; n->rx_nonfinite = 8; n->tx_frames = 9;
    n->tx_clamped = 10; n->tau_saturated = 11; n->kin_clamped = 12; n->rate_clamped = 13;
    n->stale_joint_ticks = 14; n->exit_unconfirmed = 15;
    W.overruns = 16; W.skipped_ticks = 17; W.missed_sync = 18; W.early_sync = 19; W.rx_overflow = 20;
    f = fmemopen(sum, sizeof sum, "w");
    ck_assert_ptr_nonnull(f);
    walkctl_print_summary(&W, f);
    fclose(f);
    ck_assert_msg(strstr(sum, "walkctl: 1 ticks, reached disabled, ended in disabled\n"
                              "walkctl: rx 2 (replies 3, imu 4, sync 5, garbage 6, error frames 7), "
                              "tx 9 (clamped 10), torque saturated 11, stale joint-ticks 14, exit "
                              "unconfirmed 15\n"
                              "walkctl: overruns 16, skipped ticks 17, missed SYNC 18, rx overflow 20\n") == sum,
                  "%s", sum);
    fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    close(fd);
    ck_assert_int_eq(walkctl_write_results(&W, path), 0);
    f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "  \"counters\": ", 14) == 0) {
            found = 1;
            ck_assert_str_eq(line, "  \"counters\": {\"ticks\": 1, \"rx_frames\": 2, \"rx_replies\": 3, "
                                   "\"rx_imu\": 4, \"rx_sync\": 5, \"rx_garbage\": 6, \"rx_err_frames\": 7, "
                                   "\"rx_nonfinite\": 8, \"tx_frames\": 9, \"tx_clamped\": 10, "
                                   "\"tau_saturated\": 11, \"kin_clamped\": 12, \"rate_clamped\": 13, "
                                   "\"stale_joint_ticks\": 14, \"exit_unconfirmed\": 15, \"overruns\": 16, "
                                   "\"skipped_ticks\": 17, \"missed_sync\": 18, \"early_sync\": 19, "
                                   "\"rx_overflow\": 20},\n");
        }
    fclose(f);
    unlink(path);
    ck_assert_int_eq(found, 1);
}
END_TEST

static Suite *walkctl_run_suite(void)
{
    Suite *s = suite_create("walkctl_run");
    TCase *tc = tcase_create("run");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, summary_and_results_counters);
    tcase_add_test(tc, sync_loop_ticks_on_each_sync);
    tcase_add_test(tc, sync_lost_damps_without_the_master);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(walkctl_run_suite)
