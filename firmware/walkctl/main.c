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
 * This file is the start-up and main(); the buses, the loops and the results are in buses.c,
 * loop.c and results.c (walkctl_run.h). Telemetry hook points (LCM, firmware/linux/tlm.h) are
 * marked "TLM:".
 */
#define _GNU_SOURCE
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario_file.h"
#include "walkctl_run.h"

/* Everything the process owns. Static: large, and locked by mlockall once. */
static walkctl_run_t W;

/* ---- start-up ----------------------------------------------------------------------------- */

/* --steps FILE, or --scenario NAME (default circle). Returns 0, or 2 after a line on stderr. */
static int load_scenario(walkctl_run_t *w)
{
    char why[256];
    if (scenario_file_load(w->opt.steps_file, w->opt.scenario ? w->opt.scenario : "circle", &w->scn, why,
                           sizeof why) != 0) {
        fprintf(stderr, "walkctl: %s\n", why);
        return 2;
    }
    return 0;
}

/* The worst-case bus load of the robot layout at our rate and bitrate, printed; 2 when a bus is
 * over the limit (with what would fit). The SIL's SYNC frame (1 byte every tick on bus 0) is
 * shown on its own: it exists only in simulation and does not count against the layout. */
static int check_bus_load(walkctl_run_t *w)
{
    busload_layout_t l, ls;
    busload_result_t r, rs;
    char line[BUSLOAD_MSG_MAX];
    uint32_t b;
    int err = busload_layout_from_robot(w->robot, &l);
    int over;
    if (err == 0) {
        err = busload_compute(&l, w->opt.rate_hz, w->opt.bitrate_bps, &r);
        if (err == -ERANGE) err = 0, over = 1;
        else over = 0;
    }
    if (err) {
        fprintf(stderr, "walkctl: cannot compute the bus load of the robot layout (%s)\n",
                strerror(-err));
        return 2;
    }
    w->load = r;
    for (b = 0; b < r.n_buses; b++) {
        if (busload_message(&r, b, line, sizeof line) < 0) continue;
        if (!r.bus[b].ok) fprintf(stderr, "walkctl: refusing the layout: %s\n", line);
        else if (!w->opt.quiet) printf("walkctl: load %s\n", line);
    }
    if (over) return 2;
    if (!w->opt.quiet && w->opt.clock_sync) {
        ls = l;
        if (busload_add_stream(&ls, 0, 1, 0, 1) == 0 &&
            busload_compute(&ls, w->opt.rate_hz, w->opt.bitrate_bps, &rs) != -EINVAL)
            printf("walkctl: load with the SIL's SYNC frame (simulation only, not counted against "
                   "the layout): bus 0 %.1f%% (+%.1f%%)\n",
                   100.0 * rs.bus[0].load, 100.0 * (rs.bus[0].load - r.bus[0].load));
    }
    return 0;
}

/* The controller's configuration from the options, and ctrl_init on the scenario. Returns 0,
 * or 1 after a line on stderr when the scenario cannot be planned. */
static int init_controller(walkctl_run_t *w)
{
    int err;
    ctrl_default_config(&w->cfg);
    w->cfg.period_s = 1.0 / w->opt.rate_hz;
    w->cfg.kp_scale = w->opt.kp_scale;
    w->cfg.kd_scale = w->opt.kd_scale;
    w->cfg.drive_pd = w->opt.drive_pd;
    w->cfg.dyn_ff = w->opt.ff == WALKCTL_FF_DYNAMICS;
    w->cfg.gravity_ff = w->opt.ff == WALKCTL_FF_GRAVITY;
    w->cfg.zmp_comp = !w->opt.no_zmp_comp;
    if (w->opt.torso_k_set) w->cfg.torso_k = w->opt.torso_k;
    w->cfg.use_imu = !w->opt.no_imu;
    w->cfg.use_est = !w->opt.no_est;
    if (w->opt.stab >= 0) w->cfg.use_stab = w->opt.stab;
    if (w->opt.stepadj >= 0) w->cfg.use_stepadj = w->opt.stepadj;
    w->cfg.keep_walking = w->opt.commands;
    if (w->opt.joint_name) { /* --joint: every other joint limp */
        unsigned j;
        for (j = 0; j < STRIDE_NUM_JOINTS; j++)
            if (strcmp(w->robot->joint[j].name, w->opt.joint_name) == 0) break;
        if (j == STRIDE_NUM_JOINTS) {
            fprintf(stderr, "walkctl: --joint: no joint named '%s' in the robot table\n", w->opt.joint_name);
            return 2;
        }
        w->cfg.limp_mask = ((1u << STRIDE_NUM_JOINTS) - 1u) & ~(1u << j);
    }
    err = ctrl_init(&w->ctrl, &w->cfg, w->robot, &w->scn);
    if (err) {
        fprintf(stderr, "walkctl: cannot plan scenario %s: %s\n", w->scn.name, strerror(-err));
        return 1;
    }
    return 0;
}

/* ---- telemetry ---------------------------------------------------------------------------- */

static int telemetry_open(walkctl_run_t *w)
{
    tlm_config_t tc;
    unsigned b;
    int err;
    tlm_default_config(&tc, w->opt.rate_hz);
    tc.url = w->opt.lcm_url;
    tc.commands = w->opt.commands;
    tc.loop_cpu = w->opt.cpu; /* the loop's pin (--cpu): the telemetry threads keep off it */
    (void)tlm_config_rates(&tc, w->opt.lcm_rates); /* checked when the options were parsed */
    /* Commands: the scenario's gait limits, at most 20 a second (bursts of 5). */
    if (w->opt.commands && cmd_limits_from_gait(&w->scn.gait, 20.0, 5.0, &tc.cmd_limits) != 0) {
        fprintf(stderr, "walkctl: the scenario's gait limits are not usable for commands\n");
        return 2;
    }
    if (w->opt.commands && w->opt.key_file) { /* signed commands only (tlm_auth.h) */
        char why[128];
        if (tlm_key_load(w->opt.key_file, &tc.key, why, sizeof why) != 0) {
            fprintf(stderr, "walkctl: --key %s: %s\n", w->opt.key_file, why);
            return 2;
        }
        tc.auth = 1;
        tc.clock_skew_s = w->opt.clock_skew_s;
    }
    for (b = 0; b < STRIDE_MAX_BUSES; b++) w->tlm_load[b] = b < w->load.n_buses ? w->load.bus[b].load : 0.0;
    tlm_walkctl_init(&w->tlmw);
    err = tlm_open(&w->tlm, &tc);
    tlm_key_wipe(&tc.key); /* w->tlm holds its own copy */
    if (err) {
        fprintf(stderr, "walkctl: cannot open LCM %s: %s (udpm needs a multicast route: "
                "ip route add 224.0.0.0/4 dev lo)\n", tc.url ? tc.url : TLM_DEFAULT_URL, strerror(-err));
        return 1;
    }
    err = tlm_start(&w->tlm);
    if (err) {
        fprintf(stderr, "walkctl: cannot start the telemetry threads: %s\n", strerror(-err));
        tlm_close(&w->tlm);
        return 1;
    }
    w->tlm_on = 1;
    if (!w->opt.quiet)
        printf("walkctl: LCM telemetry on %s%s%s\n", tc.url ? tc.url : TLM_DEFAULT_URL,
               w->opt.commands ? ", listening for commands on " TLM_CMD_CHANNEL : "",
               !w->opt.commands ? "" : tc.auth ? " (signed with the --key only)"
                                               : " (UNSIGNED: --insecure-commands)");
    return 0;
}

static void telemetry_close(walkctl_run_t *w, FILE *out)
{
    tlm_stats_t st;
    tlm_close(&w->tlm); /* the publisher drains what is queued first */
    tlm_get_stats(&w->tlm, &st);
    w->tlm_on = 0;
    fprintf(out, "walkctl: telemetry: %llu records, %llu dropped (ring full), %llu published, "
            "%llu publish errors, %llu encode errors\n", (unsigned long long)st.put,
            (unsigned long long)st.dropped, (unsigned long long)st.published,
            (unsigned long long)st.publish_errors, (unsigned long long)st.encode_errors);
    if (w->opt.commands)
        fprintf(out, "walkctl: commands: %llu received, %llu accepted, %llu rejected, "
                "%llu applied, %llu refused by the controller\n",
                (unsigned long long)st.cmd_received, (unsigned long long)st.cmd_accepted,
                (unsigned long long)st.cmd_rejected, (unsigned long long)w->tlmw.cmd_applied,
                (unsigned long long)w->tlmw.cmd_refused);
    if (w->opt.commands && w->opt.key_file)
        fprintf(out, "walkctl: commands refused by the MAC check: %llu unsigned, %llu another "
                "key, %llu bad MAC, %llu dated outside this run\n",
                (unsigned long long)st.cmd_unsigned, (unsigned long long)st.cmd_other_key,
                (unsigned long long)st.cmd_bad_mac, (unsigned long long)st.cmd_expired);
}

/* ---- main --------------------------------------------------------------------------------- */

/* rt_setup for the loop's thread, its report on stderr, the buffers touched. Returns 0, or 2
 * after a line on stderr for a bad real-time configuration. */
static int enter_real_time(walkctl_run_t *w)
{
    rt_config_t rc;
    rt_status_t rs;
    memset(&rc, 0, sizeof rc);
    rc.prio = w->opt.prio;
    rc.cpu = w->opt.cpu;
    rc.prefault_stack_bytes = WALKCTL_PREFAULT_STACK_BYTES;
    if (rt_setup(&rc, &rs) != 0) {
        fprintf(stderr, "walkctl: bad real-time configuration\n");
        return 2;
    }
    rt_report(stderr, &rc, &rs);
    memset(w->com, 0, sizeof w->com); /* touch the buffer now: no page faults in the loop */
    return 0;
}

/* The exit status: 3 after a fault, a lost SYNC or a latched tick guard, 1 when the scenario
 * did not finish or the results file could not be written, else 0. */
static int exit_status(const walkctl_run_t *w, int results_failed)
{
    if (w->ctrl.fault != CTRL_FAULT_NONE || w->sync_lost || w->guard.latched) return 3;
    if (!ctrl_done(&w->ctrl) || results_failed) return 1;
    return 0;
}

int main(int argc, char **argv)
{
    walkctl_run_t *w = &W;
    int err, results_failed = 0;

    err = walkctl_parse_args(argc, argv, &w->opt);
    if (err) return err;
    if (w->opt.help) {
        walkctl_usage(stdout);
        return 0;
    }
    w->robot = robot_table();
    if (w->opt.probe || w->opt.zero_list) { /* bring-up: no controller, no real time */
        if ((err = walkctl_buses_open(w)) != 0) return err;
        err = walkctl_probe_main(w);
        walkctl_buses_close(w);
        return err;
    }
    if ((err = load_scenario(w)) != 0) return err;
    if ((err = check_bus_load(w)) != 0) return err;
    if ((err = init_controller(w)) != 0) return err;
    if ((err = walkctl_buses_open(w)) != 0) return err;
    if (rt_install_stop_signals() != 0) {
        fprintf(stderr, "walkctl: cannot install signal handlers: %s\n", strerror(errno));
        return 1;
    }
    tickguard_init(&w->guard);
    rt_hist_init(&w->lat);
    rt_hist_init(&w->compute);
    rt_hist_init(&w->sync_wait);
    w->last_mode = w->ctrl.mode;
    /* TLM: the threads start before rt_setup: they must not inherit SCHED_FIFO or the pin. */
    if ((w->opt.lcm_url || w->opt.commands) && (err = telemetry_open(w)) != 0) return err;
    if ((err = enter_real_time(w)) != 0) return err;
    if (!w->opt.quiet)
        printf("walkctl: %s, %s clock, %.0f Hz, %s, %s PD, feed-forward %s\n", w->scn.name,
               w->opt.clock_sync ? "sync" : "monotonic", w->opt.rate_hz,
               w->opt.loopback ? "loopback drives" : w->opt.can_list, w->opt.drive_pd ? "drive" : "firmware",
               walkctl_ff_name(w->opt.ff));
    if (!w->opt.quiet && (w->opt.joint_name || w->opt.harness))
        printf("walkctl: bring-up: %s%s, gains x%.2f\n", w->opt.joint_name ? "only " : "harness: the stand posture",
               w->opt.joint_name ? w->opt.joint_name : "", w->opt.kp_scale);
    fflush(stdout);

    if (w->opt.clock_sync) walkctl_loop_sync(w);
    else walkctl_loop_monotonic(w);

    if (w->tlm_on) telemetry_close(w, stdout);
    walkctl_print_summary(w, stdout);
    if (w->opt.results && walkctl_write_results(w, w->opt.results) != 0) results_failed = 1;
    walkctl_buses_close(w);
    return exit_status(w, results_failed);
}
