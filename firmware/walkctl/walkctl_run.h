/* walkctl — the state of one controller run and the steps main() calls on it.
 *
 * main.c owns one walkctl_run_t (static: large, locked by mlockall once) and calls, in order:
 * its own start-up (options, scenario, bus load, ctrl_init, telemetry), walkctl_buses_open, one
 * of the two loops, walkctl_print_summary, walkctl_write_results, walkctl_buses_close.
 *
 *   buses.c    the buses: open (SocketCAN or the in-memory loopback with its stand-in drives),
 *              drain, bus-off polling, send, the stand-in drives' answers, close
 *   loop.c     the two loops (--clock monotonic, --clock sync) and the tick between them
 *   results.c  what the run leaves behind: the summary on stdout and the results JSON
 *
 * The loop functions and the bus functions marked RT-safe call nothing that allocates, prints
 * or blocks (but the tick's own wait). Design: firmware/DESIGN.md sections 1 and 5.
 */
#ifndef STRIDE_WALKCTL_RUN_H
#define STRIDE_WALKCTL_RUN_H

#include <stdint.h>
#include <stdio.h>

#include "busload.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "hal_membus.h"
#include "hal_socketcan.h"
#include "robot.h"
#include "rt.h"
#include "scenario.h"
#include "stride_config.h"
#include "tickguard.h"
#include "tlm_walkctl.h"
#include "walkctl.h"

/* Pattern COM samples kept for the results file: every 10 ms, up to 20 minutes. */
#define WALKCTL_COM_EVERY_S 0.01
#define WALKCTL_COM_MAX_SAMPLES 120000u
/* Mode changes kept for the results file. */
#define WALKCTL_MODE_LOG_MAX 32u

typedef struct {
    double t_s;
    double com_m[3];
} walkctl_com_sample_t;

typedef struct {
    double t_s;
    ctrl_mode_t mode;
} walkctl_mode_change_t;

/* Everything one run owns. */
typedef struct {
    walkctl_opts_t opt;
    const robot_t *robot;
    scenario_t scn;
    ctrl_config_t cfg;
    ctrl_t ctrl;
    tickguard_t guard;       /* ctrl_tick's refusals (tickguard.h) */
    unsigned n_bus;
    hal_can_bus_t bus[STRIDE_MAX_BUSES];
    busload_result_t load;   /* the layout's worst-case load at start-up */
    /* --can: SocketCAN */
    hal_socketcan_t sock[STRIDE_MAX_BUSES];
    /* --loopback: per bus a medium, our endpoint and the stand-in drives' endpoint */
    hal_membus_t mb[STRIDE_MAX_BUSES];
    hal_membus_ep_t ep_ctl[STRIDE_MAX_BUSES], ep_drv[STRIDE_MAX_BUSES];
    hal_can_bus_t drv_bus[STRIDE_MAX_BUSES];
    fakedrv_t drv;
    /* loop I/O */
    ctrl_frame_t rx[STRIDE_MAX_RX_PER_TICK];
    ctrl_frame_t tx[STRIDE_MAX_TX_PER_TICK];
    uint32_t n_rx;
    /* measurements */
    rt_hist_t lat, compute, sync_wait;
    uint64_t overruns;
    uint64_t skipped_ticks; /* monotonic clock: periods skipped after a late wake-up */
    uint64_t missed_sync;
    uint64_t early_sync;    /* start-up SYNCs (queued before our first tick, or repeated before
                               the simulator saw our first frames): skipped, not missed */
    uint64_t rx_overflow;   /* frames left for the next tick: more than STRIDE_MAX_RX_PER_TICK */
    uint64_t tx_failed[STRIDE_MAX_BUSES];
    uint64_t rx_failed[STRIDE_MAX_BUSES];
    uint32_t busoff_seen;   /* bit per bus: bus-off already reported to the controller */
    int sync_lost;
    int stop_signal;
    walkctl_com_sample_t com[WALKCTL_COM_MAX_SAMPLES];
    uint32_t n_com;
    uint64_t com_dropped;
    walkctl_mode_change_t modes[WALKCTL_MODE_LOG_MAX];
    uint32_t n_modes;
    ctrl_mode_t last_mode;
    /* LCM telemetry and commands (firmware/linux/tlm_walkctl.h), on with --lcm or --commands */
    tlm_t tlm;
    tlm_walkctl_t tlmw;
    int tlm_on;
    int64_t tlm_lat_ns, tlm_compute_ns; /* the last tick's, for its telemetry record */
    double tlm_load[STRIDE_MAX_BUSES];
} walkctl_run_t;

/* ---- buses.c ---- */

/* Open the buses the robot table needs: --loopback the in-memory ones and the stand-in drives
 * (fakedrv.h), else --can's SocketCAN interfaces with kernel receive filters. Not RT-safe.
 * Returns 0, or an exit status after a one-line error on stderr: 2 when --can names fewer
 * interfaces than the table uses, 1 when a bus does not open (those opened are closed). */
int walkctl_buses_open(walkctl_run_t *w);

/* Close every bus (and the stand-in drives' ends). Not RT-safe. */
void walkctl_buses_close(walkctl_run_t *w);

/* Receive from every bus without waiting, into w->rx after what is there; frames beyond
 * STRIDE_MAX_RX_PER_TICK stay queued (rx_overflow), receive errors count rx_failed. RT-safe. */
void walkctl_buses_drain(walkctl_run_t *w);

/* Report each bus that the HAL latched bus-off to the controller, once per bus-off. RT-safe. */
void walkctl_buses_poll_state(walkctl_run_t *w);

/* Send w->tx[0..n_tx); a frame that does not go counts tx_failed of its bus. RT-safe. */
void walkctl_buses_send(walkctl_run_t *w, uint32_t n_tx);

/* --loopback: the stand-in drives answer what was sent, the stand-in IMU sends its frames due
 * at tick k (unless --no-imu). RT-safe. */
void walkctl_buses_serve_loopback(walkctl_run_t *w, uint64_t k);

/* ---- probe_run.c ---- */

/* --probe and --zero (walkctl.h), on open buses: listen first and refuse (3) while frames to or
 * from the drives are on them; one round of "exit motor mode" to every drive, its findings
 * printed per joint (probe.h); for --zero, refused (3) unless every drive answered cleanly (only
 * out of limits may be flagged), then one round of ZERO to the named joints (exit to the
 * others) and a second probe that must read each named joint at its table zero offset. Returns
 * the exit status: 0 all fine, 3 something flagged or refused, 2 a bad --zero list, 1 frames
 * that could not be sent. Not RT-safe (prints, sleeps). */
int walkctl_probe_main(walkctl_run_t *w);

/* ---- loop.c ---- */

/* --clock monotonic: tick k starts at t0 + k period (clock_nanosleep TIMER_ABSTIME); periods a
 * late tick overran are skipped, not caught up. Runs until the controller is done or the tick
 * guard latched. RT-safe. */
void walkctl_loop_monotonic(walkctl_run_t *w);

/* --clock sync: tick k starts when the k-th SYNC arrives on bus 0. No SYNC for
 * --sync-timeout-ms sets sync_lost and leaves the drives damped and out of motor mode as far
 * as possible without the master's ticks. RT-safe. */
void walkctl_loop_sync(walkctl_run_t *w);

/* ---- results.c ---- */

/* --ff's name: "dynamics", "gravity" or "none". */
const char *walkctl_ff_name(int ff);

/* The summary after the loop: ticks and modes, the damping reason, the counters, the loop's
 * histograms. */
void walkctl_print_summary(const walkctl_run_t *w, FILE *out);

/* The results JSON (options, modes, counters, bus statistics, histograms, the pattern's COM).
 * Returns 0, or -errno after a line on stderr when the file cannot be written. */
int walkctl_write_results(const walkctl_run_t *w, const char *path);

#endif /* STRIDE_WALKCTL_RUN_H */
