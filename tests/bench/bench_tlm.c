/* bench_tlm — does LCM telemetry change the loop's timing? The controller tick with its
 * in-process stand-in drives (fakedrv.h), paced by clock_nanosleep, run in alternating segments
 * without and with the telemetry of walkctl (tlm_walkctl_tick: joint states every tick, walk
 * state 100 Hz, timing and CAN 10 Hz, through the ring to the publisher thread and LCM):
 * tlm_bench_run() from tests/support/tlm_bench.h. A benchmark, not a test: it prints the two
 * latency and compute distributions and their ratio; it fails only when it cannot run.
 *
 *   bench_tlm [--seconds S] [--rate HZ] [--prio N] [--cpu N] [--url URL]
 *
 * udpm needs a multicast route: run it inside a network namespace with lo up and 224.0.0.0/4
 * on lo (tests/bench/bench.sh does), or give --url memq:// (in-process, no socket).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../support/fakedrv_answer.h"
#include "../support/tlm_bench.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "robot.h"
#include "rt.h"
#include "scenario.h"
#include "tlm_walkctl.h"

static ctrl_t C;
static fakedrv_t D;
static scenario_t S;
static ctrl_config_t CFG;
static ctrl_frame_t RX[STRIDE_MAX_RX_PER_TICK], TX[STRIDE_MAX_TX_PER_TICK];
static uint32_t NRX;
static uint64_t K0; /* the controller's tick 0 in the bench's tick count */
static tlm_t TLM;
static tlm_walkctl_t TW;
static rt_hist_t LAT, COMP; /* what tlm_walkctl puts in loop_timing (not the bench's own) */
static hal_can_bus_t NOBUS[STRIDE_MAX_BUSES];
static double LOAD[STRIDE_MAX_BUSES];
static uint64_t ZERO[STRIDE_MAX_BUSES];
static double RATE = 1000.0;

static void restart(uint64_t k)
{
    if (ctrl_init(&C, &CFG, robot_table(), &S) != 0) {
        fprintf(stderr, "bench_tlm: ctrl_init failed\n");
        exit(1);
    }
    fakedrv_init(&D, robot_table(), NULL);
    NRX = 0;
    K0 = k;
}

static void one_tick(void *ctx, uint64_t k, tlm_t *tlm)
{
    (void)ctx;
    if (ctrl_done(&C))
        restart(k); /* walk the circle again and again */
    uint64_t kc = k - K0;
    double t_s = (double)kc / RATE;
    uint32_t ntx = 0;
    if (ctrl_tick(&C, t_s, RX, NRX, TX, STRIDE_MAX_TX_PER_TICK, &ntx) != 0) {
        fprintf(stderr, "bench_tlm: ctrl_tick failed\n");
        exit(1);
    }
    /* the drives' replies and the stand-in IMU (an upright torso, every 4 ticks) */
    NRX = fakedrv_answer(&D, kc, TX, ntx, RX, STRIDE_MAX_RX_PER_TICK);
    if (tlm != NULL) {
        tlm_walkctl_loop_t l;
        memset(&l, 0, sizeof l);
        l.period_ns = (int64_t)(1e9 / RATE);
        l.lat = &LAT;
        l.compute = &COMP;
        l.n_bus = 4;
        l.bus = NOBUS;
        l.load_worst = LOAD;
        l.tx_failed = ZERO;
        l.rx_failed = ZERO;
        l.bitrate_bps = 1000000u;
        (void)tlm_walkctl_tick(tlm, &TW, &C, kc, t_s, &l);
    }
}

static int stats_none(void *ctx, hal_can_stats_t *out)
{
    (void)ctx;
    memset(out, 0, sizeof *out);
    return 0;
}

int main(int argc, char **argv)
{
    tlm_bench_config_t bc;
    rt_config_t rc;
    rt_status_t rs;
    static hal_can_ops_t ops;
    memset(&bc, 0, sizeof bc);
    memset(&rc, 0, sizeof rc);
    bc.seconds = 10.0;
    bc.segments = 4;
    rc.prio = 0;
    rc.cpu = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--seconds") && v) bc.seconds = atof(argv[++i]);
        else if (!strcmp(a, "--rate") && v) RATE = atof(argv[++i]);
        else if (!strcmp(a, "--prio") && v) rc.prio = atoi(argv[++i]);
        else if (!strcmp(a, "--cpu") && v) rc.cpu = atoi(argv[++i]);
        else if (!strcmp(a, "--url") && v) bc.url = argv[++i];
        else {
            fprintf(stderr, "usage: bench_tlm [--seconds S] [--rate HZ] [--prio N] [--cpu N] [--url URL]\n");
            return 2;
        }
    }
    bc.rate_hz = RATE;
    bc.loop_cpu = rc.cpu; /* the telemetry threads keep off the loop's CPU */
    if (scenario_by_name("circle", &S) != 0) {
        fprintf(stderr, "bench_tlm: no circle scenario\n");
        return 1;
    }
    ctrl_default_config(&CFG);
    CFG.period_s = 1.0 / RATE;
    restart(0);
    ops.stats = stats_none;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; b++) {
        NOBUS[b].ops = &ops;
        LOAD[b] = 0.75;
    }
    rt_hist_init(&LAT);
    rt_hist_init(&COMP);
    tlm_walkctl_init(&TW);
    rc.prefault_stack_bytes = 256u * 1024u;
    if (rt_setup(&rc, &rs) != 0) {
        fprintf(stderr, "bench_tlm: bad --prio or --cpu\n");
        return 2;
    }
    rt_report(stderr, &rc, &rs);
    printf("bench_tlm: controller tick (circle, stand-in drives) at %.0f Hz for %.1f s in %u "
           "alternating segments, telemetry on %s\n", RATE, bc.seconds, bc.segments,
           bc.url ? bc.url : TLM_DEFAULT_URL);
    tlm_bench_side_t off, on;
    int err = tlm_bench_run(&bc, &TLM, one_tick, NULL, &off, &on);
    if (err) {
        fprintf(stderr, "bench_tlm: %s (udpm needs a multicast route: run it in a netns with "
                "224.0.0.0/4 on lo, or --url memq://)\n", strerror(-err));
        return 1;
    }
    tlm_bench_report(stdout, &off, &on);
    return 0;
}
