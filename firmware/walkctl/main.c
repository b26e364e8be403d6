/* walkctl — the hard real-time walking controller process.
 *
 * Start-up (may allocate, print, block): options, scenario, bus load check, buses, telemetry,
 * then rt_setup (mlockall, stack prefault, affinity, SCHED_FIFO). The loop (no malloc, no
 * printf, no blocking call but the tick wait): drain replies, ctrl_tick, send, measure.
 * A tick the controller refuses is counted and sends nothing; refusals that persist end the loop
 * after the drives got their damping frames (tickguard.h).
 * After the loop: histograms, counters, results file.
 *
 * Clocks: --clock monotonic paces each tick with clock_nanosleep(TIMER_ABSTIME) (the robot);
 * --clock sync starts each tick on a SYNC frame (id 0x080) on bus 0 (the simulator's lockstep).
 * Buses: --can IF0,IF1,... (SocketCAN), or --loopback: the in-memory bus with the twelve
 * in-process stand-in drives of fakedrv.h (benchmarks, runs without hardware or simulator).
 *
 * Telemetry hook points (LCM, firmware/linux/tlm.h) are marked "TLM:".
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "busload.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "hal_membus.h"
#include "hal_socketcan.h"
#include "robot.h"
#include "rt.h"
#include "scenario.h"
#include "tickguard.h"
#include "tlm_walkctl.h"
#include "walkctl.h"

/* Pattern COM samples kept for the results file: every 10 ms, up to 20 minutes. */
#define COM_EVERY_S 0.01
#define COM_MAX_SAMPLES 120000u
/* Mode changes kept for the results file. */
#define MODE_LOG_MAX 32u

typedef struct {
    double t_s;
    double com_m[3];
} com_sample_t;

typedef struct {
    double t_s;
    ctrl_mode_t mode;
} mode_change_t;

/* Everything the process owns. Static: large, and locked by mlockall once. */
static struct {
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
    com_sample_t com[COM_MAX_SAMPLES];
    uint32_t n_com;
    uint64_t com_dropped;
    mode_change_t modes[MODE_LOG_MAX];
    uint32_t n_modes;
    ctrl_mode_t last_mode;
} W;

/* LCM telemetry and commands (firmware/linux/tlm_walkctl.h), on with --lcm or --commands. */
static tlm_t TLM;
static tlm_walkctl_t TLMW;
static int tlm_on;
static int64_t tlm_lat_ns, tlm_compute_ns;
static double tlm_load[STRIDE_MAX_BUSES];

/* ---- start-up ----------------------------------------------------------------------------- */

static int load_scenario(void)
{
    const walkctl_opts_t *o = &W.opt;
    if (o->steps_file) {
        static char text[65536];
        uint32_t err_line = 0;
        size_t n;
        int err;
        FILE *f = fopen(o->steps_file, "r");
        if (!f) {
            fprintf(stderr, "walkctl: cannot open step file %s: %s\n", o->steps_file, strerror(errno));
            return 2;
        }
        n = fread(text, 1, sizeof text, f);
        if (ferror(f) || n == sizeof text) {
            fprintf(stderr, "walkctl: step file %s: %s\n", o->steps_file,
                    ferror(f) ? "read error" : "too long (64 KiB at most)");
            fclose(f);
            return 2;
        }
        fclose(f);
        err = scenario_parse_steps(text, (uint32_t)n, &W.scn, &err_line);
        if (err) {
            fprintf(stderr, "walkctl: step file %s line %u: %s\n", o->steps_file, (unsigned)err_line,
                    err == -ERANGE ? "value beyond the gait limits"
                    : err == -ENOSPC ? "too many steps" : "bad line");
            return 2;
        }
        return 0;
    }
    {
        const char *name = o->scenario ? o->scenario : "circle";
        if (scenario_by_name(name, &W.scn) != 0) {
            const char *const *n = scenario_names();
            fprintf(stderr, "walkctl: unknown scenario %s (known:", name);
            for (; *n; n++) fprintf(stderr, " %s", *n);
            fprintf(stderr, ")\n");
            return 2;
        }
    }
    return 0;
}

/* The worst-case bus load of the robot layout at our rate and bitrate, printed; 2 when a bus is
 * over the limit (with what would fit). The SIL's SYNC frame (1 byte every tick on bus 0) is
 * shown on its own: it exists only in simulation and does not count against the layout. */
static int check_bus_load(void)
{
    busload_layout_t l, ls;
    busload_result_t r, rs;
    char line[BUSLOAD_MSG_MAX];
    uint32_t b;
    int err = busload_layout_from_robot(W.robot, &l);
    int over;
    if (err == 0) {
        err = busload_compute(&l, W.opt.rate_hz, W.opt.bitrate_bps, &r);
        if (err == -ERANGE) err = 0, over = 1;
        else over = 0;
    }
    if (err) {
        fprintf(stderr, "walkctl: cannot compute the bus load of the robot layout (%s)\n",
                strerror(-err));
        return 2;
    }
    W.load = r;
    for (b = 0; b < r.n_buses; b++) {
        if (busload_message(&r, b, line, sizeof line) < 0) continue;
        if (!r.bus[b].ok) fprintf(stderr, "walkctl: refusing the layout: %s\n", line);
        else if (!W.opt.quiet) printf("walkctl: load %s\n", line);
    }
    if (over) return 2;
    if (!W.opt.quiet && W.opt.clock_sync) {
        ls = l;
        if (busload_add_stream(&ls, 0, 1, 0, 1) == 0 &&
            busload_compute(&ls, W.opt.rate_hz, W.opt.bitrate_bps, &rs) != -EINVAL)
            printf("walkctl: load with the SIL's SYNC frame (simulation only, not counted against "
                   "the layout): bus 0 %.1f%% (+%.1f%%)\n",
                   100.0 * rs.bus[0].load, 100.0 * (rs.bus[0].load - r.bus[0].load));
    }
    return 0;
}

/* Buses the robot table uses: one past the highest bus of any drive or IMU frame. */
static unsigned buses_needed(void)
{
    unsigned j, n = 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (W.robot->joint[j].drive.bus + 1u > n) n = W.robot->joint[j].drive.bus + 1u;
    if (!W.opt.no_imu) {
        if (W.robot->imu.quat_bus + 1u > n) n = W.robot->imu.quat_bus + 1u;
        if (W.robot->imu.rate_bus + 1u > n) n = W.robot->imu.rate_bus + 1u;
    }
    return n;
}

/* Kernel receive filter for bus b: the reply ids of its drives, its IMU frames, SYNC on bus 0. */
static size_t rx_filter(unsigned b, uint32_t *ids)
{
    size_t n = 0;
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (W.robot->joint[j].drive.bus == b) ids[n++] = W.robot->joint[j].drive.reply_id;
    if (!W.opt.no_imu && W.robot->imu.quat_bus == b) ids[n++] = W.robot->imu.quat_id;
    if (!W.opt.no_imu && W.robot->imu.rate_bus == b) ids[n++] = W.robot->imu.rate_id;
    if (b == 0) ids[n++] = CTRL_SYNC_ID;
    return n;
}

static int open_buses(void)
{
    unsigned b, need = buses_needed();
    if (W.opt.loopback) {
        W.n_bus = need;
        fakedrv_init(&W.drv, W.robot, NULL);
        for (b = 0; b < W.n_bus; b++) {
            hal_can_config_t cfg;
            int err;
            memset(&cfg, 0, sizeof cfg);
            cfg.ifname = "loopback";
            cfg.bitrate_bps = W.opt.bitrate_bps;
            hal_membus_init(&W.mb[b]);
            hal_membus_ep_init(&W.ep_ctl[b], &W.mb[b]);
            hal_membus_ep_init(&W.ep_drv[b], &W.mb[b]);
            W.bus[b].ops = W.drv_bus[b].ops = &hal_membus_ops;
            W.bus[b].ctx = &W.ep_ctl[b];
            W.drv_bus[b].ctx = &W.ep_drv[b];
            if ((err = hal_membus_ops.open(&W.ep_ctl[b], &cfg)) != 0 ||
                (err = hal_membus_ops.open(&W.ep_drv[b], &cfg)) != 0) {
                fprintf(stderr, "walkctl: in-memory bus %u: %s\n", b, strerror(-err));
                return 1;
            }
        }
        return 0;
    }
    if (W.opt.n_can < need) {
        fprintf(stderr, "walkctl: the robot table uses %u buses, --can names %u\n", need, W.opt.n_can);
        return 2;
    }
    W.n_bus = W.opt.n_can;
    for (b = 0; b < W.n_bus; b++) {
        uint32_t ids[HAL_CAN_MAX_FILTERS];
        hal_can_config_t cfg;
        int err;
        memset(&cfg, 0, sizeof cfg);
        cfg.ifname = W.opt.ifname[b];
        cfg.rx_ids = ids;
        cfg.n_rx_ids = rx_filter(b, ids);
        cfg.bitrate_bps = W.opt.bitrate_bps;
        W.bus[b].ops = &hal_socketcan_ops;
        W.bus[b].ctx = &W.sock[b];
        err = W.bus[b].ops->open(W.bus[b].ctx, &cfg);
        if (err) {
            fprintf(stderr, "walkctl: cannot open CAN interface %s (bus %u): %s\n", cfg.ifname, b,
                    strerror(-err));
            while (b-- > 0) W.bus[b].ops->close(W.bus[b].ctx);
            return 1;
        }
    }
    return 0;
}

static void close_buses(void)
{
    unsigned b;
    for (b = 0; b < W.n_bus; b++) {
        W.bus[b].ops->close(W.bus[b].ctx);
        if (W.opt.loopback) W.drv_bus[b].ops->close(W.drv_bus[b].ctx);
    }
}

static int loop_drive_recv(unsigned b, hal_can_frame_t *f)
{
    return W.drv_bus[b].ops->recv(W.drv_bus[b].ctx, f, 0);
}

static void loop_drive_send(unsigned b, const hal_can_frame_t *f)
{
    (void)W.drv_bus[b].ops->send(W.drv_bus[b].ctx, f);
}

/* ---- the loop ----------------------------------------------------------------------------- */

/* Drain every bus without waiting (into W.rx after what is already there). RT-safe. */
static void drain_buses(void)
{
    unsigned b;
    for (b = 0; b < W.n_bus; b++) {
        for (;;) {
            hal_can_frame_t f;
            int r;
            if (W.n_rx >= STRIDE_MAX_RX_PER_TICK) {
                W.rx_overflow++;
                return;
            }
            r = W.bus[b].ops->recv(W.bus[b].ctx, &f, 0);
            if (r == 1) {
                W.rx[W.n_rx].bus = (uint8_t)b;
                W.rx[W.n_rx].f = f;
                W.n_rx++;
                continue;
            }
            if (r < 0 && r != -EAGAIN && r != -EINTR) W.rx_failed[b]++;
            break;
        }
    }
}

/* Bus-off as the HAL latched it (the backends may report it only in their state). RT-safe. */
static void poll_bus_state(void)
{
    unsigned b;
    for (b = 0; b < W.n_bus; b++) {
        hal_can_stats_t st;
        uint32_t bit = 1u << b;
        if (W.bus[b].ops->stats(W.bus[b].ctx, &st) != 0) continue;
        if ((st.state & HAL_CAN_ERR_BUSOFF) != 0u) {
            if ((W.busoff_seen & bit) == 0u) {
                W.busoff_seen |= bit;
                (void)ctrl_note_bus_off(&W.ctrl, b);
            }
        } else {
            W.busoff_seen &= ~bit;
        }
    }
}

static void send_frames(uint32_t n_tx)
{
    uint32_t i;
    for (i = 0; i < n_tx; i++) {
        const ctrl_frame_t *t = &W.tx[i];
        if (t->bus >= W.n_bus || W.bus[t->bus].ops->send(W.bus[t->bus].ctx, &t->f) != 0)
            W.tx_failed[t->bus < STRIDE_MAX_BUSES ? t->bus : 0]++;
    }
}

/* Loopback: the stand-in drives answer what was just sent, and the stand-in IMU sends its
 * frames when due (unless --no-imu). RT-safe. */
static void serve_fake_drives(uint64_t k)
{
    unsigned b, i, n, bus[2];
    hal_can_frame_t imu[2];
    for (b = 0; b < W.n_bus; b++) {
        hal_can_frame_t in, out;
        while (loop_drive_recv(b, &in) == 1)
            if (fakedrv_handle(&W.drv, b, &in, &out)) loop_drive_send(b, &out);
    }
    n = W.opt.no_imu ? 0u : fakedrv_imu(&W.drv, k, imu, bus);
    for (i = 0; i < n; i++)
        if (bus[i] < W.n_bus) loop_drive_send(bus[i], &imu[i]);
}

/* One controller tick at tick index k: the frames in W.rx, the frames out sent. RT-safe. */
static void tick(uint64_t k)
{
    uint32_t n_tx = 0;
    double t_s = (double)k / W.opt.rate_hz;
    int sig = rt_stop_signal();
    if (sig && !W.stop_signal) {
        W.stop_signal = sig;
        ctrl_request_stop(&W.ctrl);
    }
    if (W.opt.duration_s > 0.0 && t_s >= W.opt.duration_s) ctrl_request_stop(&W.ctrl);
    poll_bus_state();
    if (tlm_on && W.opt.commands) (void)tlm_walkctl_commands(&TLM, &TLMW, &W.ctrl, k, t_s);
    /* a refused tick sends nothing (n_tx 0), the latching one the damping frames */
    (void)tickguard_tick(&W.guard, W.cfg.stale_ticks, &W.ctrl, t_s, W.rx, W.n_rx, W.tx,
                         STRIDE_MAX_TX_PER_TICK, &n_tx);
    W.n_rx = 0;
    send_frames(n_tx);
    if (W.opt.loopback) serve_fake_drives(k);

    if (W.ctrl.mode != W.last_mode) {
        if (W.n_modes < MODE_LOG_MAX) {
            W.modes[W.n_modes].t_s = t_s;
            W.modes[W.n_modes].mode = W.ctrl.mode;
            W.n_modes++;
        }
        if (tlm_on) tlm_walkctl_mode_event(&TLM, &W.ctrl, k, t_s, W.last_mode);
        W.last_mode = W.ctrl.mode;
    }
    if ((W.ctrl.mode == CTRL_MODE_WALK || W.ctrl.mode == CTRL_MODE_STOP) && k % (uint64_t)lround(COM_EVERY_S * W.opt.rate_hz) == 0u) {
        if (W.n_com < COM_MAX_SAMPLES) {
            W.com[W.n_com].t_s = t_s;
            memcpy(W.com[W.n_com].com_m, W.ctrl.pattern.com_m, sizeof W.com[0].com_m);
            W.n_com++;
        } else {
            W.com_dropped++;
        }
    }
    if (tlm_on) {
        tlm_walkctl_loop_t l;
        l.period_ns = (int64_t)llround(1e9 / W.opt.rate_hz);
        l.latency_ns = tlm_lat_ns;
        l.compute_ns = tlm_compute_ns;
        l.lat = &W.lat;
        l.compute = &W.compute;
        l.overruns = W.overruns;
        l.missed_sync = W.missed_sync;
        l.n_bus = W.n_bus;
        l.bus = W.bus;
        l.load_worst = tlm_load;
        l.tx_failed = W.tx_failed;
        l.rx_failed = W.rx_failed;
        l.bitrate_bps = W.opt.bitrate_bps;
        (void)tlm_walkctl_tick(&TLM, &TLMW, &W.ctrl, k, t_s, &l);
    }
}

/* --clock monotonic: tick k starts at t0 + k period. */
static void loop_monotonic(void)
{
    const int64_t period_ns = (int64_t)llround(1e9 / W.opt.rate_hz);
    int64_t t_next = rt_now_ns() + period_ns;
    uint64_t k = 0;
    while (!ctrl_done(&W.ctrl) && !W.guard.latched) {
        int64_t wake, end;
        while (rt_sleep_until_ns(t_next) == -EINTR) {
        }
        wake = rt_now_ns();
        rt_hist_add(&W.lat, wake - t_next);
        tlm_lat_ns = wake - t_next;
        drain_buses();
        tick(k);
        end = rt_now_ns();
        rt_hist_add(&W.compute, end - wake);
        tlm_compute_ns = end - wake;
        if (end > t_next + period_ns) W.overruns++;
        k++;
        t_next += period_ns;
        if (end > t_next + period_ns) {
            /* Woken or finished so late that whole periods have gone by: skip them rather than
             * send a burst of catch-up ticks onto the buses. Controller time stays wall time. */
            int64_t missed = (end - t_next) / period_ns;
            t_next += missed * period_ns;
            k += (uint64_t)missed;
            W.skipped_ticks += (uint64_t)missed;
        }
    }
}

/* --clock sync: tick k starts when the k-th SYNC arrives on bus 0. */
static void loop_sync(void)
{
    const int64_t timeout_ns = (int64_t)W.opt.sync_timeout_ms * 1000000;
    uint64_t k = 0;
    int have_counter = 0;
    uint8_t last_counter = 0;
    while (!ctrl_done(&W.ctrl) && !W.guard.latched) {
        int64_t t_wait = rt_now_ns(), t_start;
        int got_sync = 0;
        while (!got_sync) {
            hal_can_frame_t f;
            int64_t left = timeout_ns - (rt_now_ns() - t_wait);
            int r;
            if (left <= 0) break;
            r = W.bus[0].ops->recv(W.bus[0].ctx, &f, left);
            if (r == 1) {
                if (f.id == CTRL_SYNC_ID && (f.flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR |
                                                        HAL_CAN_FLAG_ERR)) == 0u && f.len == 1u) {
                    if (have_counter && f.data[0] == last_counter) {
                        /* the same counter again: a start-up SYNC the simulator sent before our
                         * first frames reached it (it repeats counter 0 every 20 ms until
                         * then), not a tick. Ticking on it would put us one tick ahead. */
                        W.early_sync++;
                        continue;
                    }
                    if (have_counter)
                        W.missed_sync += (uint8_t)(f.data[0] - last_counter - 1u);
                    last_counter = f.data[0];
                    have_counter = 1;
                    got_sync = 1;
                } else if (W.n_rx < STRIDE_MAX_RX_PER_TICK) {
                    W.rx[W.n_rx].bus = 0;
                    W.rx[W.n_rx].f = f;
                    W.n_rx++;
                } else {
                    W.rx_overflow++;
                }
            } else if (r < 0 && r != -EINTR && r != -EAGAIN) {
                W.rx_failed[0]++;
            }
        }
        if (!got_sync) {
            W.sync_lost = 1;
            break;
        }
        if (k == 0) {
            /* Before our first frame the simulator sends a SYNC every 20 ms without stepping:
             * several may be queued by now. Start on the newest; the older ones are not missed
             * ticks. */
            hal_can_frame_t f;
            while (W.bus[0].ops->recv(W.bus[0].ctx, &f, 0) == 1) {
                if (f.id == CTRL_SYNC_ID && (f.flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR |
                                                        HAL_CAN_FLAG_ERR)) == 0u && f.len == 1u) {
                    last_counter = f.data[0];
                    W.early_sync++;
                } else if (W.n_rx < STRIDE_MAX_RX_PER_TICK) {
                    W.rx[W.n_rx].bus = 0;
                    W.rx[W.n_rx].f = f;
                    W.n_rx++;
                }
            }
        }
        t_start = rt_now_ns();
        rt_hist_add(&W.sync_wait, t_start - t_wait);
        drain_buses();
        tick(k);
        tlm_compute_ns = rt_now_ns() - t_start;
        rt_hist_add(&W.compute, tlm_compute_ns);
        k++;
    }
    if (W.sync_lost) {
        /* The time master is gone: leave the drives damped and out of motor mode as far as we
         * can without its ticks. */
        uint32_t n_tx = 0;
        ctrl_request_stop(&W.ctrl);
        while (!ctrl_done(&W.ctrl) && W.ctrl.tick < k + 100000u) {
            (void)ctrl_tick(&W.ctrl, (double)k / W.opt.rate_hz, NULL, 0, W.tx,
                            STRIDE_MAX_TX_PER_TICK, &n_tx);
            if (W.ctrl.mode == CTRL_MODE_EXIT) {
                send_frames(n_tx);
                break;
            }
            k++;
        }
    }
}

/* ---- after the loop ----------------------------------------------------------------------- */

static void damping_reason(char *buf, size_t cap)
{
    const ctrl_t *c = &W.ctrl;
    if (W.guard.latched) {
        snprintf(buf, cap, "the controller refused %u ticks in a row (%s): every drive was sent its "
                 "damping frame and the loop ended", (unsigned)W.guard.run, strerror(-W.guard.last_err));
        return;
    }
    if (c->fault != CTRL_FAULT_NONE) {
        const char *jn = (c->fault_joint >= 0 && c->fault_joint < (int)STRIDE_NUM_JOINTS)
                             ? W.robot->joint[c->fault_joint].name : NULL;
        switch (c->fault) {
        case CTRL_FAULT_STALE_REPLY:
            snprintf(buf, cap, "joint %s (bus %d): no reply for %.0f ticks", jn ? jn : "?",
                     c->fault_bus, c->fault_value);
            break;
        case CTRL_FAULT_BUS_OFF:
            snprintf(buf, cap, "bus %d: bus-off", c->fault_bus);
            break;
        case CTRL_FAULT_JOINT_LIMIT:
            snprintf(buf, cap, "joint %s at %.3f rad is past its limit [%.3f, %.3f]", jn ? jn : "?",
                     c->fault_value, jn ? W.robot->joint[c->fault_joint].q_min_rad : 0.0,
                     jn ? W.robot->joint[c->fault_joint].q_max_rad : 0.0);
            break;
        case CTRL_FAULT_TILT:
            snprintf(buf, cap, "torso tilt %.3f rad past the limit %.3f rad", c->fault_value,
                     W.robot->tilt_limit_rad);
            break;
        case CTRL_FAULT_ENABLE_TIMEOUT:
            snprintf(buf, cap, "joint %s (bus %d) did not answer the enter-motor-mode frame",
                     jn ? jn : "?", c->fault_bus);
            break;
        case CTRL_FAULT_PATTERN:
            if (jn)
                snprintf(buf, cap, "joint %s: its command could not be made (%s)", jn,
                         strerror((int)-c->fault_value));
            else
                snprintf(buf, cap, "pattern or kinematics failed (%s)", strerror((int)-c->fault_value));
            break;
        case CTRL_FAULT_REQUESTED:
            snprintf(buf, cap, "damping requested by an operator command");
            break;
        case CTRL_FAULT_IMU_STALE:
            snprintf(buf, cap, "no IMU orientation frame (bus %d) for %.0f ticks (--no-imu to run "
                     "without one)", c->fault_bus, c->fault_value);
            break;
        case CTRL_FAULT_NONE:
            break;
        }
        return;
    }
    if (W.sync_lost) snprintf(buf, cap, "no SYNC for %d ms: the simulator is gone", W.opt.sync_timeout_ms);
    else if (W.stop_signal) snprintf(buf, cap, "stop requested (signal %d)", W.stop_signal);
    else if (W.ctrl.stop_requested) snprintf(buf, cap, "stop requested (--duration)");
    else buf[0] = '\0';
}

/* The furthest mode of the normal sequence the run reached (walk order). */
static ctrl_mode_t mode_reached(void)
{
    ctrl_mode_t best = CTRL_MODE_DISABLED;
    uint32_t i;
    for (i = 0; i < W.n_modes; i++)
        if (W.modes[i].mode <= CTRL_MODE_STOP && W.modes[i].mode > best) best = W.modes[i].mode;
    return best;
}

static void print_summary(FILE *out)
{
    const ctrl_counters_t *n = &W.ctrl.cnt;
    char why[160];
    unsigned b;
    damping_reason(why, sizeof why);
    fprintf(out, "walkctl: %llu ticks, reached %s, ended in %s%s%s\n", (unsigned long long)n->ticks,
            ctrl_mode_name(mode_reached()), ctrl_mode_name(W.ctrl.mode), why[0] ? "; damping: " : "",
            why);
    fprintf(out, "walkctl: rx %llu (replies %llu, imu %llu, sync %llu, garbage %llu, error frames %llu), "
            "tx %llu (clamped %llu), torque saturated %llu, stale joint-ticks %llu, exit unconfirmed %llu\n",
            (unsigned long long)n->rx_frames, (unsigned long long)n->rx_replies,
            (unsigned long long)n->rx_imu, (unsigned long long)n->rx_sync,
            (unsigned long long)n->rx_garbage, (unsigned long long)n->rx_err_frames,
            (unsigned long long)n->tx_frames, (unsigned long long)n->tx_clamped,
            (unsigned long long)n->tau_saturated, (unsigned long long)n->stale_joint_ticks,
            (unsigned long long)n->exit_unconfirmed);
    fprintf(out, "walkctl: overruns %llu, skipped ticks %llu, missed SYNC %llu, rx overflow %llu",
            (unsigned long long)W.overruns, (unsigned long long)W.skipped_ticks,
            (unsigned long long)W.missed_sync, (unsigned long long)W.rx_overflow);
    if (W.guard.failed)
        fprintf(out, ", ticks refused by the controller %llu (last: %s)",
                (unsigned long long)W.guard.failed, strerror(-W.guard.last_err));
    for (b = 0; b < W.n_bus; b++)
        if (W.tx_failed[b] || W.rx_failed[b])
            fprintf(out, ", bus %u tx failed %llu rx failed %llu", b, (unsigned long long)W.tx_failed[b],
                    (unsigned long long)W.rx_failed[b]);
    fprintf(out, "\n");
    if (W.opt.clock_sync) {
        fprintf(out, "walkctl: wake-up latency: not measured on the sync clock (ticks start on SYNC)\n");
        rt_hist_print(out, "walkctl: SYNC wait", &W.sync_wait);
    } else {
        rt_hist_print(out, "walkctl: wake-up latency", &W.lat);
    }
    rt_hist_print(out, "walkctl: compute per tick", &W.compute);
}

static const char *ff_name(void)
{
    return W.opt.ff == WALKCTL_FF_DYNAMICS ? "dynamics" : W.opt.ff == WALKCTL_FF_GRAVITY ? "gravity" : "none";
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned)(unsigned char)*s);
        else fputc(*s, f);
    }
    fputc('"', f);
}

static int write_results(const char *path)
{
    const ctrl_t *c = &W.ctrl;
    const ctrl_counters_t *n = &c->cnt;
    char why[160];
    uint32_t i;
    unsigned b;
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "walkctl: cannot write %s: %s\n", path, strerror(errno));
        return -errno;
    }
    damping_reason(why, sizeof why);
    fprintf(f, "{\n  \"program\": \"walkctl\",\n  \"scenario\": ");
    json_str(f, W.scn.name);
    fprintf(f, ",\n  \"clock\": \"%s\",\n  \"rate_hz\": %.6g,\n  \"drive_pd\": %d,\n  \"feed_forward\": \"%s\",\n"
            "  \"zmp_comp\": %d,\n  \"torso_k\": %.6g,\n",
            W.opt.clock_sync ? "sync" : "monotonic", W.opt.rate_hz, W.opt.drive_pd, ff_name(),
            W.cfg.zmp_comp, W.cfg.torso_k);
    fprintf(f, "  \"mode_reached\": \"%s\",\n  \"mode_final\": \"%s\",\n  \"done\": %s,\n",
            ctrl_mode_name(mode_reached()), ctrl_mode_name(c->mode), ctrl_done(c) ? "true" : "false");
    fprintf(f, "  \"fault\": \"%s\",\n  \"fault_joint\": %d,\n  \"fault_bus\": %d,\n  \"fault_t_s\": %.6f,\n",
            ctrl_fault_name(c->fault), c->fault_joint, c->fault_bus, c->fault_t_s);
    fprintf(f, "  \"damping_reason\": ");
    json_str(f, why);
    fprintf(f, ",\n  \"stop_signal\": %d,\n  \"sync_lost\": %s,\n", W.stop_signal, W.sync_lost ? "true" : "false");
    fprintf(f, "  \"ticks_refused\": %llu,\n  \"tick_guard_latched\": %s,\n",
            (unsigned long long)W.guard.failed, W.guard.latched ? "true" : "false");
    if (W.opt.loopback)
        fprintf(f, "  \"loopback_drives_in_motor_mode\": %u,\n", fakedrv_in_motor_mode(&W.drv));
    fprintf(f, "  \"modes\": [");
    for (i = 0; i < W.n_modes; i++)
        fprintf(f, "%s{\"t_s\": %.6f, \"mode\": \"%s\"}", i ? ", " : "", W.modes[i].t_s,
                ctrl_mode_name(W.modes[i].mode));
    fprintf(f, "],\n  \"counters\": {\"ticks\": %llu, \"rx_frames\": %llu, \"rx_replies\": %llu, "
            "\"rx_imu\": %llu, \"rx_sync\": %llu, \"rx_garbage\": %llu, \"rx_err_frames\": %llu, "
            "\"rx_nonfinite\": %llu, \"tx_frames\": %llu, \"tx_clamped\": %llu, \"tau_saturated\": %llu, "
            "\"kin_clamped\": %llu, \"rate_clamped\": %llu, \"stale_joint_ticks\": %llu, "
            "\"exit_unconfirmed\": %llu, \"overruns\": %llu, \"skipped_ticks\": %llu, \"missed_sync\": %llu, \"early_sync\": %llu, \"rx_overflow\": %llu},\n",
            (unsigned long long)n->ticks, (unsigned long long)n->rx_frames,
            (unsigned long long)n->rx_replies, (unsigned long long)n->rx_imu,
            (unsigned long long)n->rx_sync, (unsigned long long)n->rx_garbage,
            (unsigned long long)n->rx_err_frames, (unsigned long long)n->rx_nonfinite,
            (unsigned long long)n->tx_frames, (unsigned long long)n->tx_clamped,
            (unsigned long long)n->tau_saturated, (unsigned long long)n->kin_clamped,
            (unsigned long long)n->rate_clamped, (unsigned long long)n->stale_joint_ticks,
            (unsigned long long)n->exit_unconfirmed, (unsigned long long)W.overruns,
            (unsigned long long)W.skipped_ticks, (unsigned long long)W.missed_sync, (unsigned long long)W.early_sync,
            (unsigned long long)W.rx_overflow);
    fprintf(f, "  \"buses\": [");
    for (b = 0; b < W.n_bus; b++) {
        hal_can_stats_t st;
        memset(&st, 0, sizeof st);
        (void)W.bus[b].ops->stats(W.bus[b].ctx, &st);
        fprintf(f, "%s{\"bus\": %u, \"load_worst\": %.6f, \"tx_frames\": %llu, \"tx_busy\": %llu, "
                "\"tx_errors\": %llu, \"tx_failed\": %llu, \"rx_frames\": %llu, \"rx_dropped\": %llu, "
                "\"rx_errors\": %llu, \"err_frames\": %llu, \"bus_off\": %llu, \"state\": %u}",
                b ? ", " : "", b, b < W.load.n_buses ? W.load.bus[b].load : 0.0,
                (unsigned long long)st.tx_frames, (unsigned long long)st.tx_busy,
                (unsigned long long)st.tx_errors, (unsigned long long)W.tx_failed[b],
                (unsigned long long)st.rx_frames, (unsigned long long)st.rx_dropped,
                (unsigned long long)st.rx_errors, (unsigned long long)st.err_frames,
                (unsigned long long)st.bus_off, (unsigned)st.state);
    }
    fprintf(f, "],\n  \"latency\": ");
    rt_hist_json(f, &W.lat);
    fprintf(f, ",\n  \"compute\": ");
    rt_hist_json(f, &W.compute);
    fprintf(f, ",\n  \"sync_wait\": ");
    rt_hist_json(f, &W.sync_wait);
    fprintf(f, ",\n  \"com_every_s\": %.3f,\n  \"com_dropped\": %llu,\n  \"com_pattern\": [",
            COM_EVERY_S, (unsigned long long)W.com_dropped);
    for (i = 0; i < W.n_com; i++)
        fprintf(f, "%s[%.4f, %.9f, %.9f, %.9f]", i ? ",\n    " : "\n    ", W.com[i].t_s,
                W.com[i].com_m[0], W.com[i].com_m[1], W.com[i].com_m[2]);
    fprintf(f, "]\n}\n");
    if (fclose(f) != 0) {
        fprintf(stderr, "walkctl: cannot write %s: %s\n", path, strerror(errno));
        return -EIO;
    }
    return 0;
}

/* ---- telemetry ---------------------------------------------------------------------------- */

static int telemetry_open(void)
{
    tlm_config_t tc;
    unsigned b;
    int err;
    tlm_default_config(&tc, W.opt.rate_hz);
    tc.url = W.opt.lcm_url;
    tc.commands = W.opt.commands;
    tc.loop_cpu = W.opt.cpu; /* the loop's pin (--cpu): the telemetry threads keep off it */
    (void)tlm_config_rates(&tc, W.opt.lcm_rates); /* checked when the options were parsed */
    /* Commands: the scenario's gait limits, at most 20 a second (bursts of 5). */
    if (W.opt.commands && cmd_limits_from_gait(&W.scn.gait, 20.0, 5.0, &tc.cmd_limits) != 0) {
        fprintf(stderr, "walkctl: the scenario's gait limits are not usable for commands\n");
        return 2;
    }
    for (b = 0; b < STRIDE_MAX_BUSES; b++) tlm_load[b] = b < W.load.n_buses ? W.load.bus[b].load : 0.0;
    tlm_walkctl_init(&TLMW);
    err = tlm_open(&TLM, &tc);
    if (err) {
        fprintf(stderr, "walkctl: cannot open LCM %s: %s (udpm needs a multicast route: "
                "ip route add 224.0.0.0/4 dev lo)\n", tc.url ? tc.url : TLM_DEFAULT_URL, strerror(-err));
        return 1;
    }
    err = tlm_start(&TLM);
    if (err) {
        fprintf(stderr, "walkctl: cannot start the telemetry threads: %s\n", strerror(-err));
        tlm_close(&TLM);
        return 1;
    }
    tlm_on = 1;
    if (!W.opt.quiet)
        printf("walkctl: LCM telemetry on %s%s\n", tc.url ? tc.url : TLM_DEFAULT_URL,
               W.opt.commands ? ", listening for commands on " TLM_CMD_CHANNEL : "");
    return 0;
}

static void telemetry_close(FILE *out)
{
    tlm_stats_t st;
    tlm_close(&TLM); /* the publisher drains what is queued first */
    tlm_get_stats(&TLM, &st);
    tlm_on = 0;
    fprintf(out, "walkctl: telemetry: %llu records, %llu dropped (ring full), %llu published, "
            "%llu publish errors, %llu encode errors\n", (unsigned long long)st.put,
            (unsigned long long)st.dropped, (unsigned long long)st.published,
            (unsigned long long)st.publish_errors, (unsigned long long)st.encode_errors);
    if (W.opt.commands)
        fprintf(out, "walkctl: commands: %llu received, %llu accepted, %llu rejected, "
                "%llu applied, %llu refused by the controller\n",
                (unsigned long long)st.cmd_received, (unsigned long long)st.cmd_accepted,
                (unsigned long long)st.cmd_rejected, (unsigned long long)TLMW.cmd_applied,
                (unsigned long long)TLMW.cmd_refused);
}

/* ---- main --------------------------------------------------------------------------------- */

int main(int argc, char **argv)
{
    rt_config_t rc;
    rt_status_t rs;
    int err, rc_exit = 0;

    err = walkctl_parse_args(argc, argv, &W.opt);
    if (err) return err;
    if (W.opt.help) {
        walkctl_usage(stdout);
        return 0;
    }
    W.robot = robot_table();
    if ((err = load_scenario()) != 0) return err;
    if ((err = check_bus_load()) != 0) return err;

    ctrl_default_config(&W.cfg);
    W.cfg.period_s = 1.0 / W.opt.rate_hz;
    W.cfg.kp_scale = W.opt.kp_scale;
    W.cfg.kd_scale = W.opt.kd_scale;
    W.cfg.drive_pd = W.opt.drive_pd;
    W.cfg.dyn_ff = W.opt.ff == WALKCTL_FF_DYNAMICS;
    W.cfg.gravity_ff = W.opt.ff == WALKCTL_FF_GRAVITY;
    W.cfg.zmp_comp = !W.opt.no_zmp_comp;
    if (W.opt.torso_k_set) W.cfg.torso_k = W.opt.torso_k;
    W.cfg.use_imu = !W.opt.no_imu;
    W.cfg.use_est = !W.opt.no_est;
    if (W.opt.stab >= 0) W.cfg.use_stab = W.opt.stab;
    W.cfg.keep_walking = W.opt.commands;
    err = ctrl_init(&W.ctrl, &W.cfg, W.robot, &W.scn);
    if (err) {
        fprintf(stderr, "walkctl: cannot plan scenario %s: %s\n", W.scn.name, strerror(-err));
        return 1;
    }
    if ((err = open_buses()) != 0) return err;
    if (rt_install_stop_signals() != 0) {
        fprintf(stderr, "walkctl: cannot install signal handlers: %s\n", strerror(errno));
        return 1;
    }
    tickguard_init(&W.guard);
    rt_hist_init(&W.lat);
    rt_hist_init(&W.compute);
    rt_hist_init(&W.sync_wait);
    W.last_mode = W.ctrl.mode;
    /* Telemetry threads start before rt_setup: they must not inherit SCHED_FIFO or the pin. */
    if ((W.opt.lcm_url || W.opt.commands) && (err = telemetry_open()) != 0) return err;

    memset(&rc, 0, sizeof rc);
    rc.prio = W.opt.prio;
    rc.cpu = W.opt.cpu;
    rc.prefault_stack_bytes = WALKCTL_PREFAULT_STACK_BYTES;
    if (rt_setup(&rc, &rs) != 0) {
        fprintf(stderr, "walkctl: bad real-time configuration\n");
        return 2;
    }
    rt_report(stderr, &rc, &rs);
    memset(W.com, 0, sizeof W.com); /* touch the buffer now: no page faults in the loop */
    if (!W.opt.quiet)
        printf("walkctl: %s, %s clock, %.0f Hz, %s, %s PD, feed-forward %s\n", W.scn.name,
               W.opt.clock_sync ? "sync" : "monotonic", W.opt.rate_hz,
               W.opt.loopback ? "loopback drives" : W.opt.can_list, W.opt.drive_pd ? "drive" : "firmware",
               ff_name());
    fflush(stdout);

    if (W.opt.clock_sync) loop_sync();
    else loop_monotonic();

    if (tlm_on) telemetry_close(stdout);
    print_summary(stdout);
    if (W.opt.results && write_results(W.opt.results) != 0) rc_exit = 1;
    close_buses();
    if (W.ctrl.fault != CTRL_FAULT_NONE || W.sync_lost || W.guard.latched) rc_exit = 3;
    else if (!ctrl_done(&W.ctrl)) rc_exit = 1;
    return rc_exit;
}
