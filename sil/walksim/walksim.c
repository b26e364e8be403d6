/* walksim — the SIL simulator: the ODE robot, its twelve drives and IMU on CAN, the time master.
 *
 *   walksim --can vcan0,vcan1,vcan2,vcan3 --scenario NAME|--steps FILE --results FILE.json
 *           [--lcm URL] [--realtime] [--rate HZ] ...
 *   walksim --inproc --scenario NAME ...     the controller tick (ctrl.h) in this process, the
 *                                            same frames handed over in memory, no sockets
 *   walksim --inproc --steps FILE --push SCHEDULE   and operator commands at given instants
 *   walksim ... --world FILE                 a real robot's imperfections, pushes and terrain
 *                                            (sim_worldfile.h); a bad file: exit status 2
 *                                            (its can lines' error frames go out over
 *                                            SocketCAN as CAN_ERR_FLAG frames)
 *   walksim ... --scenario stairs|slope     the scenario's terrain (sim_terrain.h) added to
 *                                            the world (--no-terrain: flat ground); every
 *                                            touchdown off its tread gets a line on stderr
 *
 * Lockstep over CAN (firmware/DESIGN.md section 10.1): before the controller's first frame, a
 * SYNC every 20 ms of wall time and no physics. Then, per tick: wait until every drive has its
 * frame (at most --timeout-ms, default 2000: a lockstep miss, the drives keep their last
 * command), step the physics one period, send the replies and the IMU frames when due, then
 * the next SYNC.
 * --realtime paces the ticks on CLOCK_MONOTONIC instead: whatever has arrived by the tick's
 * deadline is applied (a drive without a frame is a miss), SYNC is still sent.
 * The run ends when every drive has left motor mode, or when nothing arrives for --idle-s
 * (default 10 s wall; before the first frame --start-s, default 120 s), or at --max-s of
 * simulated time.
 *
 * Outputs: a one-line summary on stdout; --results FILE.json (sim_write_results' stable keys);
 * --traj FILE.csv every --traj-every ticks (default 10) and at each push's first tick; --snap
 * FILE robot snapshots for gnuplot at --snap-times T1,T2,... (default: 8 instants over the
 * walk); --profile FILE the ground's height under the pelvis path; --lcm URL publishes the ground truth (stride.sim_truth on STRIDE_SIM_TRUTH) every
 * --lcm-every ticks.
 * Progress on stderr (--progress MODE): simulated seconds out of the scenario's planned length
 * (its pattern's end + t_rest_s + the controller's damping hold), as one line rewritten in place
 * ("\r", every 0.2 s wall) on a terminal, as a plain "walksim: progress ..." line every 5 s wall
 * otherwise; the first after that interval, so a short run prints none; off with --quiet or
 * --no-progress.
 * Exit status: 0 the run ended with every drive out of motor mode, 1 it did not (timeout,
 * error), 2 bad options.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <lcm/lcm.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "ctrl.h"
#include "hal_socketcan.h"
#include "parse.h"
#include "robot.h"
#include "scenario.h"
#include "scenario_file.h"
#include "sim.h"
#include "sim_io.h"
#include "sim_terrain.h"
#include "stride_sim_truth.h"
#include "walksim_opts.h"
#include "walksim_push.h"

#define MAX_IF_NAME 32u

/* --progress: how the run reports simulated time on stderr */
typedef enum { PROGRESS_OFF = 0, PROGRESS_TTY, PROGRESS_LINES } progress_mode_t;

/* --push: commands for the in-process controller at controller instants (walksim_push.h). */
#define MAX_PUSH WALKSIM_MAX_PUSH
typedef walksim_push_t push_t;

static struct {
    walksim_opts_t o;
    const robot_t *robot;
    scenario_t scn;
    sim_config_t cfg;
    sim_worldfile_t wf;       /* --world, alive for the run */
    sim_t sim;
    /* in-process controller */
    ctrl_config_t ccfg;
    ctrl_t ctrl;
    /* sockets */
    unsigned n_bus;
    char ifname[STRIDE_MAX_BUSES][MAX_IF_NAME];
    hal_socketcan_t sc[STRIDE_MAX_BUSES];
    hal_can_bus_t bus[STRIDE_MAX_BUSES];
    sim_io_stats_t io;
    /* outputs */
    FILE *traj;
    lcm_t *lcm;
    /* --push schedule */
    push_t push[MAX_PUSH];
    unsigned n_push, next_push, push_refused;
    /* progress */
    progress_mode_t prog_mode;
    double prog_total_s;      /* planned length of the run, < 0 unknown */
    double prog_every_s, prog_t0_s, prog_next_s;
    int prog_printed;         /* a report has been printed */
    int prog_open;            /* tty: the report's line is not ended yet */
    /* --profile: the pelvis path, every PATH_EVERY ticks */
    double path_m[65536][2];
    unsigned n_path;
} W;

#define PATH_EVERY 10u
#define PROFILE_STEP_M 0.005

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


static int load_scenario(void)
{
    char why[256];
    int err = scenario_file_load(W.o.steps_file, W.o.scenario, &W.scn, why, sizeof why);
    if (err) fprintf(stderr, "walksim: %s\n", why);
    return err;
}

/* The --push schedule (walksim_push.h). */
static int load_push(void)
{
    char msg[512];
    int err = walksim_push_load(W.o.push_file, W.push, MAX_PUSH, &W.n_push, msg, sizeof msg);
    if (err) fprintf(stderr, "walksim: %s\n", msg);
    return err;
}

/* ---- progress ------------------------------------------------------------------------------ */
/* The run's planned length in controller seconds: a copy of the simulation's pattern (the
 * controller's own plan) sampled every 10 ms until it has come to rest (as sim.c's
 * walk_end_t_s), then t_rest_s, the controller's damping hold and a tick to leave motor mode.
 * -1 when unknown: a --push schedule (the walk goes on until its stop) or no pattern.
 * Start-up only (up to max_s / 10 ms samples). */
static double planned_length_s(void)
{
    static gait_t g; /* large; used once */
    gait_sample_t smp;
    ctrl_config_t cc;
    int moved = 0;
    if (W.o.push_file || !W.sim.m.pattern_ok) return -1.0;
    ctrl_default_config(&cc);
    g = W.sim.gait;
    for (unsigned k = 0;; ++k) {
        double t = W.scn.t_walk_s + 0.01 * (double)k;
        if (t > W.o.max_s) return W.o.max_s;
        if (gait_sample(&g, t, &smp) != 0) return -1.0;
        if (smp.walking) moved = 1;
        else if (moved || W.scn.n_steps == 0) return t + W.scn.t_rest_s + cc.t_damp_s + W.cfg.period_s;
    }
}

static void progress_init(void)
{
    const char *m = W.o.quiet ? "off" : W.o.progress ? W.o.progress : "auto";
    if (!strcmp(m, "auto")) m = isatty(STDERR_FILENO) ? "tty" : "lines";
    W.prog_mode = !strcmp(m, "tty") ? PROGRESS_TTY : !strcmp(m, "lines") ? PROGRESS_LINES : PROGRESS_OFF;
    if (W.prog_mode == PROGRESS_OFF) return;
    W.prog_every_s = W.o.progress_every_s > 0.0 ? W.o.progress_every_s : W.prog_mode == PROGRESS_TTY ? 0.2 : 5.0;
    W.prog_total_s = planned_length_s();
    W.prog_t0_s = now_s();
    W.prog_next_s = W.prog_t0_s + W.prog_every_s;
}

static void progress_print(double wall_s)
{
    double t = sim_time_s(&W.sim);
    char text[128];
    if (W.prog_total_s > 0.0)
        snprintf(text, sizeof text, "walksim: progress %.1f / %.1f s simulated (%.0f%%), %.0f s wall", t,
                 W.prog_total_s, fmin(100.0, 100.0 * t / W.prog_total_s), wall_s - W.prog_t0_s);
    else
        snprintf(text, sizeof text, "walksim: progress %.1f s simulated, %.0f s wall", t, wall_s - W.prog_t0_s);
    if (W.prog_mode == PROGRESS_TTY) fprintf(stderr, "\r%s\033[K", text);
    else fprintf(stderr, "%s\n", text);
    fflush(stderr);
    W.prog_printed = 1;
    W.prog_open = W.prog_mode == PROGRESS_TTY;
}

/* Per tick: a report when its wall-clock interval has passed (a clock read every 16 ticks). */
static void progress_tick(void)
{
    if (W.prog_mode == PROGRESS_OFF || W.sim.tick % 16u) return;
    double w = now_s();
    if (w < W.prog_next_s) return;
    W.prog_next_s = w + W.prog_every_s;
    progress_print(w);
}

/* Before another message on stderr: end the in-place line. */
static void progress_break(void)
{
    if (W.prog_open) fputc('\n', stderr);
    W.prog_open = 0;
}

/* At the end of the run: the last report, when there was one before (a short run prints none). */
static void progress_end(void)
{
    if (W.prog_mode == PROGRESS_OFF) return;
    if (W.prog_printed) progress_print(now_s());
    progress_break();
    W.prog_mode = PROGRESS_OFF;
}

/* Hand the controller the commands due by controller time t_s (before its tick at t_s). */
static void apply_push(double t_s)
{
    while (W.next_push < W.n_push && W.push[W.next_push].t_s <= t_s + 1e-9) {
        const push_t *p = &W.push[W.next_push++];
        int err = p->stop ? ctrl_walk_stop(&W.ctrl) : ctrl_push_steps(&W.ctrl, &p->cmd, 1u, NULL);
        progress_break();
        if (err) {
            W.push_refused++;
            fprintf(stderr, "walksim: --push at %.3f s: the controller refused the %s: %s\n", p->t_s,
                    p->stop ? "stop" : "step", strerror(-err));
        } else if (!W.o.quiet) {
            fprintf(stderr, "walksim: --push at %.3f s: %s\n", p->t_s, p->stop ? "stop" : "step queued");
        }
    }
}

/* Snapshot instants: the option's list, or 8 over the planned walk. */
static int snap_times(sim_config_t *c)
{
    if (W.o.snap_times) {
        const char *p = W.o.snap_times;
        c->n_snap = 0;
        while (*p) {
            char *end;
            double t = strtod(p, &end);
            if (end == p || !isfinite(t) || t < 0.0 || c->n_snap >= SIM_MAX_SNAPSHOTS ||
                (c->n_snap && t <= c->snap_t_s[c->n_snap - 1])) {
                fprintf(stderr, "walksim: --snap-times wants up to %u increasing times >= 0\n", SIM_MAX_SNAPSHOTS);
                return -EINVAL;
            }
            c->snap_t_s[c->n_snap++] = t;
            p = end;
            if (*p == ',') p++;
            else if (*p) {
                fprintf(stderr, "walksim: --snap-times: bad list\n");
                return -EINVAL;
            }
        }
        return 0;
    }
    double walk = (double)W.scn.n_steps * (W.scn.gait.t_single_s + W.scn.gait.t_double_s);
    if (!(walk > 0.0)) walk = W.scn.t_rest_s;
    c->n_snap = 8;
    for (unsigned i = 0; i < c->n_snap; ++i) c->snap_t_s[i] = W.scn.t_walk_s + walk * (double)i / 7.0;
    return 0;
}

/* ---- outputs per tick --------------------------------------------------------------------- */
static void publish_truth(void)
{
    const sim_t *s = &W.sim;
    const sim_truth_t *t = &s->truth;
    stride_sim_truth m;
    memset(&m, 0, sizeof m);
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    m.utime = (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
    m.tick = (int64_t)s->tick;
    m.t_s = sim_time_s(s);
    for (int i = 0; i < 3; ++i) {
        m.pelvis_m[i] = t->pelvis_m[i];
        m.com_m[i] = t->com_m[i];
        m.com_vel_mps[i] = t->com_vel_mps[i];
        m.com_pattern_m[i] = s->pattern.com_m[i];
    }
    for (int i = 0; i < 4; ++i) m.pelvis_quat[i] = t->pelvis_quat[i];
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        for (int i = 0; i < 3; ++i) {
            m.foot_m[l][i] = t->sole_m[l][i];
            m.force_N[l][i] = t->foot_force_N[l][i];
        }
        m.foot_m[l][3] = t->foot_yaw_rad[l];
        m.contact[l] = (int8_t)(t->foot_contact[l] > 0);
    }
    m.min_foot_sep_m = isfinite(s->m.foot_sep_min_m) ? s->m.foot_sep_min_m : -1.0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        m.q_rad[j] = s->q_rad[j];
        m.tau_Nm[j] = s->drive[j].tau_Nm;
    }
    if (s->est_valid) {
        m.est_valid = 1;
        m.est_t_s = s->est_t_s;
        for (int i = 0; i < 3; ++i) {
            m.com_est_m[i] = s->est_com_m[i];
            m.com_vel_est_mps[i] = s->est_vel_mps[i];
        }
        m.est_com_err_m = s->est_com_err_m;
        m.est_vel_err_mps = s->est_vel_err_mps;
    }
    stride_sim_truth_publish(W.lcm, "STRIDE_SIM_TRUTH", &m);
}

static void after_step(void)
{
    /* a row every traj_every ticks, and one at each push's start (fig10.gp draws it there) */
    if (W.traj && (W.sim.tick % W.o.traj_every == 0 || W.sim.push.tick_started)) sim_traj_row(&W.sim, W.traj);
    if (W.lcm && W.sim.tick % W.o.lcm_every == 0) publish_truth();
    if (W.o.profile && W.sim.tick % PATH_EVERY == 0 && W.n_path < sizeof W.path_m / sizeof W.path_m[0]) {
        W.path_m[W.n_path][0] = W.sim.truth.pelvis_m[0];
        W.path_m[W.n_path][1] = W.sim.truth.pelvis_m[1];
        W.n_path++;
    }
    progress_tick();
}

/* --profile: index 0 the ground under the pelvis path, a row every PROFILE_STEP_M of path;
 * index 1 the terrain boxes' top faces (for drawing). */
static int write_profile(FILE *f)
{
    double s = 0.0, next = 0.0;
    fprintf(f, "# stride walksim ground profile under the pelvis path: x_m y_m s_m z_m\n");
    for (unsigned i = 1; i < W.n_path; ++i) {
        double x0 = W.path_m[i - 1][0], y0 = W.path_m[i - 1][1];
        double dx = W.path_m[i][0] - x0, dy = W.path_m[i][1] - y0, d = hypot(dx, dy);
        while (d > 0.0 && next <= s + d) {
            double u = (next - s) / d, x = x0 + u * dx, y = y0 + u * dy;
            double z = sim_world_ground_z(&W.sim.world, x, y);
            fprintf(f, "%.4f %.4f %.4f %.4f\n", x, y, next, isfinite(z) ? z : -1.0);
            next += PROFILE_STEP_M;
        }
        s += d;
    }
    /* index 1: the terrain boxes' top faces and their corners' drop to z = 0 (a slope's 100 m
     * slabs left out) */
    fprintf(f, "\n\n# terrain boxes: top face edges and corner drops, x y z dx dy dz\n");
    for (unsigned t = 0; t < W.sim.world.n_terrain; ++t) {
        dGeomID g = W.sim.world.terrain[t];
        dVector3 len;
        double cn[4][3];
        static const double sx[4] = {-0.5, 0.5, 0.5, -0.5}, sy[4] = {-0.5, -0.5, 0.5, 0.5};
        if (dGeomGetClass(g) != dBoxClass) continue;
        dGeomBoxGetLengths(g, len);
        if (len[0] > 30 || len[1] > 30) continue;
        const dReal *c = dGeomGetPosition(g), *R = dGeomGetRotation(g);
        for (int k = 0; k < 4; ++k) {
            double l[3] = {sx[k] * (double)len[0], sy[k] * (double)len[1], 0.5 * (double)len[2]};
            for (int i = 0; i < 3; ++i)
                cn[k][i] = (double)c[i] + (double)R[i * 4] * l[0] + (double)R[i * 4 + 1] * l[1] +
                           (double)R[i * 4 + 2] * l[2];
        }
        for (int k = 0; k < 4; ++k) {
            const double *p0 = cn[k], *p1 = cn[(k + 1) % 4];
            fprintf(f, "%.4f %.4f %.4f %.4f %.4f %.4f\n", p0[0], p0[1], p0[2], p1[0] - p0[0], p1[1] - p0[1],
                    p1[2] - p0[2]);
            if (p0[2] > 1e-6) fprintf(f, "%.4f %.4f %.4f 0 0 %.4f\n", p0[0], p0[1], p0[2], -p0[2]);
        }
    }
    return ferror(f) ? -EIO : 0;
}

/* The touchdowns not on their tread, one line each on stderr (the run's log; with terrain). */
static void log_touchdowns(void)
{
    unsigned ok = 0, n = sim_touchdowns(&W.sim, &ok, NULL);
    for (unsigned i = 0; i < n; ++i) {
        sim_touchdown_t td;
        if (sim_touchdown(&W.sim, i, &td) != 0 || td.on_tread) continue;
        fprintf(stderr, "walksim: touchdown %u (%s foot at %.3f s, sole %+.3f %+.3f %+.3f m) not on its tread: "
                "%s, overhang %.3f m, patch x %+.3f..%+.3f y %+.3f..%+.3f m, %d edge points%s\n",
                i + 1u, td.leg ? "right" : "left", td.t_s, td.sole_m[0], td.sole_m[1], td.sole_m[2],
                td.tread >= 0 ? "one tread" : "on two levels (or none)", td.overhang_max_m, td.patch_m[0],
                td.patch_m[1], td.patch_m[2], td.patch_m[3], td.edge_max, td.loaded ? "" : ", never loaded");
    }
}

/* ---- in process ------------------------------------------------------------------------------ */
static sim_inproc_t IP;

static void on_step(void *user, const sim_t *s)
{
    (void)user;
    /* the estimate of the tick just run: of the state before this step (compared first, so
     * that the ground truth published for this step carries it) */
    if (W.ctrl.cfg.use_est && W.ctrl.est.valid && !(W.ctrl.est.flags & EST_FLAGS_HELD))
        (void)sim_note_estimate(&W.sim, W.ctrl.t_s, W.ctrl.est.com_m, W.ctrl.est.com_vel_mps);
    else
        W.sim.est_valid = 0;
    if (W.ctrl.mode == CTRL_MODE_WALK || W.ctrl.mode == CTRL_MODE_STOP) {
        /* the COM the tick commanded: the pattern's plus the compensation's offset */
        const double cmd[2] = {W.ctrl.pattern.com_m[0] + W.ctrl.mb_off_m[0],
                               W.ctrl.pattern.com_m[1] + W.ctrl.mb_off_m[1]};
        (void)sim_note_command(&W.sim, W.ctrl.t_s, cmd);
    }
    after_step();
    if (W.n_push) apply_push(sim_time_s(s)); /* the controller's next tick is at this instant */
}

static int run_inproc(void)
{
    ctrl_default_config(&W.ccfg);
    W.ccfg.period_s = W.cfg.period_s;
    W.ccfg.drive_pd = W.o.drive_pd;
    W.ccfg.gravity_ff = W.o.gravity_ff;
    if (W.o.gravity_ff) W.ccfg.dyn_ff = 0; /* gravity instead of the inverse dynamics */
    W.ccfg.kp_scale = W.o.kp_scale;
    W.ccfg.kd_scale = W.o.kd_scale;
    if (W.o.no_ff) W.ccfg.dyn_ff = W.ccfg.gravity_ff = 0;
    for (unsigned j = 0; W.o.joint && j < STRIDE_NUM_JOINTS; j++) /* --joint: the others limp */
        if (strcmp(W.robot->joint[j].name, W.o.joint) != 0) W.ccfg.limp_mask |= 1u << j;
    if (W.o.joint && W.ccfg.limp_mask == (1u << STRIDE_NUM_JOINTS) - 1u) {
        fprintf(stderr, "walksim: --joint: no joint named '%s'\n", W.o.joint);
        return 2;
    }
    W.ccfg.keep_walking = W.o.push_file != NULL;
    W.ccfg.use_est = !W.o.no_est;
    if (W.o.stab) W.ccfg.use_stab = 1;
    if (W.o.no_stab) W.ccfg.use_stab = 0;
    if (W.o.stab_tc_s > 0.0) W.ccfg.stab_t_conv_s = W.o.stab_tc_s;
    W.ccfg.stab_hip_max_Nm = W.o.stab_hip_Nm;
    if (W.o.stepadj) W.ccfg.use_stepadj = 1;
    if (W.o.no_stepadj) W.ccfg.use_stepadj = 0;
    int err = ctrl_init(&W.ctrl, &W.ccfg, W.robot, &W.scn);
    if (err) {
        fprintf(stderr, "walksim: the controller cannot plan %s: %s\n", W.scn.name, strerror(-err));
        return 1;
    }
    err = sim_inproc_run(&IP, &W.sim, &W.ctrl, W.o.max_s, on_step, NULL);
    progress_end();
    if (err) fprintf(stderr, "walksim: in-process run: %s\n", strerror(-err));
    if (!W.o.quiet)
        fprintf(stderr, "walksim: controller ended in %s, fault %s; controller %.3f s of %.3f s wall\n",
                ctrl_mode_name(W.ctrl.mode), ctrl_fault_name(W.ctrl.fault), IP.ctrl_wall_s, IP.wall_s);
    if (!W.o.quiet && W.ctrl.cfg.use_stepadj)
        fprintf(stderr, "walksim: step adjustments %llu (refused %llu ticks, landings limited %llu)\n",
                (unsigned long long)W.ctrl.stepadj.cnt.replans,
                (unsigned long long)W.ctrl.stepadj.cnt.refused,
                (unsigned long long)W.ctrl.stepadj.cnt.limited);
    W.io = IP.st;
    return err ? 1 : 0;
}

/* ---- over CAN ------------------------------------------------------------------------------ */
static int open_buses(void)
{
    const char *p = W.o.can_list;
    W.n_bus = 0;
    while (*p) {
        const char *c = strchr(p, ',');
        size_t len = c ? (size_t)(c - p) : strlen(p);
        if (len == 0 || len >= MAX_IF_NAME || W.n_bus >= STRIDE_MAX_BUSES) {
            fprintf(stderr, "walksim: --can wants 1..%u interface names separated by commas\n", STRIDE_MAX_BUSES);
            return -EINVAL;
        }
        memcpy(W.ifname[W.n_bus], p, len);
        W.ifname[W.n_bus][len] = 0;
        W.n_bus++;
        p += len;
        if (*p == ',') p++;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (W.robot->joint[j].drive.bus >= W.n_bus) {
            fprintf(stderr, "walksim: joint %s is on bus %u but only %u buses were given\n",
                    W.robot->joint[j].name, W.robot->joint[j].drive.bus, W.n_bus);
            return -EINVAL;
        }
    for (unsigned b = 0; b < W.n_bus; ++b) {
        hal_can_config_t cfg;
        memset(&cfg, 0, sizeof cfg);
        cfg.ifname = W.ifname[b];
        cfg.bitrate_bps = 1000000u;
        memset(&W.sc[b], 0, sizeof W.sc[b]);
        W.bus[b].ops = &hal_socketcan_ops;
        W.bus[b].ctx = &W.sc[b];
        int err = W.bus[b].ops->open(W.bus[b].ctx, &cfg);
        if (err) {
            fprintf(stderr, "walksim: cannot open %s: %s\n", W.ifname[b], strerror(-err));
            for (unsigned i = 0; i < b; ++i) W.bus[i].ops->close(W.bus[i].ctx);
            W.n_bus = 0;
            return err;
        }
    }
    return 0;
}

static void close_buses(void)
{
    for (unsigned b = 0; b < W.n_bus; ++b) W.bus[b].ops->close(W.bus[b].ctx);
    W.n_bus = 0;
}

/* An error frame of the world file's CAN faults (sim_canfault.h), written on the bus as the
 * CAN controller would report it (linux/can/error.h: CAN_ERR_FLAG, the class in the id;
 * vcan passes such frames to every socket whose error mask admits the class). */
static int write_err_frame(void *ctx, unsigned bus, uint32_t bits)
{
    (void)ctx;
    if (bus >= W.n_bus) return -EINVAL;
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_dlc = CAN_ERR_DLC;
    if (bits & HAL_CAN_ERR_BUSOFF) cf.can_id |= CAN_ERR_BUSOFF;
    if (bits & HAL_CAN_ERR_RESTARTED) cf.can_id |= CAN_ERR_RESTARTED;
    if (bits & HAL_CAN_ERR_WARNING) {
        cf.can_id |= CAN_ERR_CRTL;
        cf.data[1] = CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING;
    }
    cf.can_id |= CAN_ERR_FLAG;
    ssize_t n = write(hal_socketcan_fd(&W.sc[bus]), &cf, sizeof cf);
    return n == (ssize_t)sizeof cf ? 0 : -EIO;
}

/* Wait up to wait_s for a frame on any bus; take every waiting frame. Returns frames taken. */
static unsigned wait_frames(double wait_s)
{
    hal_socketcan_t *ptr[STRIDE_MAX_BUSES];
    uint32_t ready = 0;
    for (unsigned b = 0; b < W.n_bus; ++b) ptr[b] = &W.sc[b];
    int r = hal_socketcan_wait(ptr, W.n_bus, (int64_t)(wait_s * 1e9), &ready);
    if (r <= 0) return 0;
    return sim_io_drain(&W.sim, W.bus, W.n_bus, 0, &W.io);
}

static int run_can(void)
{
    sim_frame_t out[SIM_MAX_OUT], sync;
    /* before the controller's first frame: SYNC every 20 ms, no physics */
    double t0 = now_s();
    while (!W.sim.started) {
        sim_sync_frame(&W.sim, &sync);
        sim_io_send(W.bus, W.n_bus, &sync, 1, &W.io);
        wait_frames(0.020);
        if (now_s() - t0 > W.o.start_s) {
            fprintf(stderr, "walksim: no frame from the controller in %.0f s\n", W.o.start_s);
            return 1;
        }
    }
    double last_rx = now_s();
    double period = W.cfg.period_s, t_next = now_s() + period;
    while (!sim_all_exited(&W.sim) && sim_time_s(&W.sim) < W.o.max_s) {
        if (W.o.realtime) {
            double left;
            while ((left = t_next - now_s()) > 0.0) {
                if (wait_frames(left) > 0) last_rx = now_s();
            }
            t_next += period;
        } else {
            double t_wait = now_s();
            while (!sim_ready(&W.sim)) {
                double left = W.o.timeout_ms * 1e-3 - (now_s() - t_wait);
                if (left <= 0.0) break;
                if (wait_frames(left) > 0) last_rx = now_s();
            }
        }
        unsigned n = 0;
        sim_step(&W.sim, out, &n);
        sim_io_send_err(W.bus, W.n_bus, out, n, &W.io, write_err_frame, NULL);
        after_step();
        if (now_s() - last_rx > W.o.idle_s) {
            progress_break();
            fprintf(stderr, "walksim: nothing from the controller for %.1f s: ending\n", W.o.idle_s);
            return 1;
        }
    }
    /* the controller may still wait for its last SYNC answers: drain what is left */
    sim_io_drain(&W.sim, W.bus, W.n_bus, 0, &W.io);
    return sim_all_exited(&W.sim) ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (walksim_parse_args(argc, argv, &W.o) != 0) return 2;
    if (W.o.help) {
        walksim_usage(stdout);
        return 0;
    }
    W.robot = robot_table();
    if (load_scenario() != 0) return 2;
    if (W.o.push_file && load_push() != 0) return 2;
    if (W.o.world) {
        char msg[512];
        if (sim_worldfile_load(&W.wf, W.robot, W.o.world, msg, sizeof msg) != 0) {
            fprintf(stderr, "walksim: %s\n", msg);
            return 2;
        }
    }
    if (!W.o.no_terrain && sim_terrain_text(W.scn.name)) {
        char msg[512];
        if (!W.o.world) {
            sim_worldfile_default(&W.wf);
            snprintf(W.wf.name, sizeof W.wf.name, "scenario:%s", W.scn.name);
        }
        if (sim_terrain_add(&W.wf, W.robot, W.scn.name, msg, sizeof msg) != 0) {
            fprintf(stderr, "walksim: %s\n", msg);
            return 2;
        }
    }
    sim_default_config(&W.cfg);
    W.cfg.period_s = 1.0 / W.o.rate_hz;
    W.cfg.substeps = W.o.substeps;
    W.cfg.watchdog_ticks = (uint32_t)ceil(W.o.watchdog_ms * 1e-3 / W.cfg.period_s);
    W.cfg.footsep = !W.o.no_footsep;
    W.cfg.wf = W.o.world || (!W.o.no_terrain && sim_terrain_text(W.scn.name)) ? &W.wf : NULL;
    if (W.o.snap && snap_times(&W.cfg) != 0) return 2;
    int err = sim_init(&W.sim, &W.cfg, W.robot, &W.scn);
    if (err == -ERANGE && W.cfg.wf && W.sim.push.bad >= 0) {
        const sim_push_t *p = &W.wf.push[W.sim.push.bad];
        fprintf(stderr, "walksim: %s: push %d (step %u %s) is not in scenario %s's pattern\n", W.o.world,
                W.sim.push.bad + 1, p->step, p->phase == SIM_PHASE_SS ? "ss" : "ds", W.scn.name);
        return 2;
    }
    if (err) {
        fprintf(stderr, "walksim: cannot build the simulation: %s\n", strerror(-err));
        return 1;
    }
    if (!W.sim.m.pattern_ok) fprintf(stderr, "walksim: warning: the scenario's pattern cannot be planned\n");
    if (W.o.traj) {
        W.traj = fopen(W.o.traj, "w");
        if (!W.traj) {
            fprintf(stderr, "walksim: cannot write %s: %s\n", W.o.traj, strerror(errno));
            return 1;
        }
        sim_traj_header(W.traj);
    }
    if (W.o.lcm_url) {
        W.lcm = lcm_create(W.o.lcm_url);
        if (!W.lcm) {
            fprintf(stderr, "walksim: cannot open LCM %s\n", W.o.lcm_url);
            return 1;
        }
    }
    int rc;
    progress_init();
    double t0 = now_s();
    if (W.o.inproc) {
        rc = run_inproc();
    } else {
        if (open_buses() != 0) return 1;
        rc = run_can();
        close_buses();
    }
    progress_end();
    double wall = now_s() - t0;
    if (!sim_all_exited(&W.sim)) rc = 1;
    if (W.push_refused || W.next_push < W.n_push) {
        fprintf(stderr, "walksim: --push: %u of %u commands refused, %u never due\n", W.push_refused, W.n_push,
                W.n_push - W.next_push);
        rc = 1;
    }

    char line[768];
    if (W.cfg.wf && sim_worldfile_has_terrain(W.cfg.wf)) log_touchdowns();
    sim_summary(&W.sim, line, sizeof line);
    printf("%s\n", line);
    if (!W.o.quiet)
        fprintf(stderr, "walksim: %.3f s simulated in %.3f s wall (x%.2f), ODE %.0f%%, tx failed %llu, rx failed %llu\n",
                sim_time_s(&W.sim), wall, wall > 0 ? sim_time_s(&W.sim) / wall : 0.0,
                wall > 0 ? 100.0 * W.sim.world.ode_wall_s / wall : 0.0, (unsigned long long)W.io.tx_failed,
                (unsigned long long)W.io.rx_failed);
    if (W.io.err_unsent)
        fprintf(stderr, "walksim: %llu error frames could not be written\n", (unsigned long long)W.io.err_unsent);
    if (W.o.results) {
        FILE *f = fopen(W.o.results, "w");
        int werr = !f ? -EIO
                   : W.o.inproc ? sim_inproc_write_results(&IP, &W.sim, &W.ctrl, f, wall)
                                : sim_write_results(&W.sim, f, W.o.realtime ? "realtime" : "lockstep", wall);
        if (werr != 0) {
            fprintf(stderr, "walksim: cannot write %s\n", W.o.results);
            rc = 1;
        }
        if (f) fclose(f);
    }
    if (W.o.snap) {
        FILE *f = fopen(W.o.snap, "w");
        if (!f || sim_write_snapshots(&W.sim, f) != 0) {
            fprintf(stderr, "walksim: cannot write %s\n", W.o.snap);
            rc = 1;
        }
        if (f) fclose(f);
    }
    if (W.o.profile) {
        FILE *f = fopen(W.o.profile, "w");
        if (!f || write_profile(f) != 0) {
            fprintf(stderr, "walksim: cannot write %s\n", W.o.profile);
            rc = 1;
        }
        if (f) fclose(f);
    }
    if (W.traj) fclose(W.traj);
    if (W.lcm) lcm_destroy(W.lcm);
    sim_free(&W.sim);
    return rc;
}
