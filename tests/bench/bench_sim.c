/* bench_sim — how fast the simulator runs in process (walksim --inproc), and where the time goes.
 *
 *  1. physics alone: the robot standing under joint PD on the true state, 10 s simulated, with
 *     the former 2 x 0.5 ms steps per 1 ms tick and with today's one 1 ms step (dWorldStep);
 *  2. the in-process SIL: the controller tick (ctrl.h) walking SCENARIO (default circle) over
 *     the in-memory bus, with the drives, the IMU, the measurements and the foot clearance:
 *     "before" is the former configuration (2 x 0.5 ms, the clearance by libccd's bisection),
 *     "now" the default one (sim_default_config); the two alternate, each run twice, and the
 *     faster of each pair is shown, with the walk's figures (they must agree);
 *  3. the default without the foot clearance, to show its cost.
 * Prints simulated seconds per wall second and per CPU second of this process (the machine is
 * shared: CPU time is what the simulator itself costs), the shares of ODE (time inside
 * dWorldStep) and of the controller, and the speed-up now / before. A benchmark, not a test: it
 * fails only when a run cannot start.
 *
 * usage: bench_sim [SCENARIO]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "ctrl.h"
#include "robot.h"
#include "scenario.h"
#include "sim.h"
#include "sim_io.h"
#include "sim_world.h"

#define BENCH_PI 3.14159265358979323846

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;

static int physics_only(unsigned substeps, const char *label)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    double q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS], tau[STRIDE_NUM_JOINTS];
    sim_world_default_params(r, &p);
    p.substep_s = 0.001 / (double)substeps;
    if (sim_world_create(&w, r, &p) != 0) return 1;
    const unsigned steps = 10000u * substeps; /* 10 s */
    double t0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
    for (unsigned s = 0; s < steps; ++s) {
        sim_world_joints(&w, q, qd);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            double t = r->joint[j].kp_Nm_per_rad * (p.q0_rad[j] - q[j]) - r->joint[j].kd_Nms_per_rad * qd[j];
            tau[j] = fmax(-r->joint[j].tau_max_Nm, fmin(r->joint[j].tau_max_Nm, t));
        }
        sim_world_step(&w, tau);
    }
    double wall = clock_s(CLOCK_MONOTONIC) - t0, cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
    printf("  physics only, standing, %-22s %5.2f s simulated: x%6.1f real time (wall), "
           "x%6.1f (cpu), %.1f us per dWorldStep\n",
           label, w.t_s, w.t_s / wall, w.t_s / cpu, 1e6 * w.ode_wall_s / (double)steps);
    sim_world_destroy(&w);
    return 0;
}

typedef struct {
    double sim_s, wall_s, cpu_s, ode_s, ctrl_s;
    unsigned long ticks;
    double closure_m, com_rms_m, tilt_max_deg, foot_sep_min_m;
    const char *mode, *fault;
} run_t;

static int inproc(const char *name, unsigned substeps, int footsep, run_t *out)
{
    scenario_t scn;
    ctrl_config_t cc;
    sim_config_t sc;
    if (scenario_by_name(name, &scn) != 0) {
        fprintf(stderr, "bench_sim: unknown scenario %s\n", name);
        return 1;
    }
    ctrl_default_config(&cc);
    if (ctrl_init(&C, &cc, robot_table(), &scn) != 0) return 1;
    sim_default_config(&sc);
    if (substeps) sc.substeps = substeps;
    sc.footsep = footsep;
    if (sim_init(&S, &sc, robot_table(), &scn) != 0) return 1;
    memset(&IP, 0, sizeof IP);
    double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
    if (sim_inproc_run(&IP, &S, &C, 600.0, NULL, NULL) != 0) return 1;
    out->cpu_s = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
    out->sim_s = sim_time_s(&S);
    out->wall_s = IP.wall_s;
    out->ode_s = S.world.ode_wall_s;
    out->ctrl_s = IP.ctrl_wall_s;
    out->ticks = (unsigned long)S.tick;
    const sim_metrics_t *m = &S.m;
    out->closure_m = hypot(m->final_pelvis_m[0] - m->start_pelvis_m[0],
                           m->final_pelvis_m[1] - m->start_pelvis_m[1]);
    out->com_rms_m = m->com_n ? sqrt(m->com_sq_sum / (double)m->com_n) : -1.0;
    out->tilt_max_deg = m->tilt_max_rad * 180.0 / BENCH_PI;
    out->foot_sep_min_m = isfinite(m->foot_sep_min_m) ? m->foot_sep_min_m : -1.0;
    out->mode = ctrl_mode_name(C.mode);
    out->fault = ctrl_fault_name(C.fault);
    sim_free(&S);
    return 0;
}

static void print_run(const char *name, const char *label, const run_t *r)
{
    printf("  in-process %-8s %-36s %6.2f s simulated: x%6.1f real time (wall), x%6.1f (cpu), "
           "ODE %4.1f%%, controller %4.1f%%, %.1f us per tick (ended: %s, fault %s)\n",
           name, label, r->sim_s, r->sim_s / r->wall_s, r->sim_s / r->cpu_s,
           100.0 * r->ode_s / r->wall_s, 100.0 * r->ctrl_s / r->wall_s,
           1e6 * r->wall_s / (double)r->ticks, r->mode, r->fault);
    printf("  %-47s walk: closure %.3f m  COM rms %.4f m  max tilt %.1f deg  min foot sep %.4f m\n",
           "", r->closure_m, r->com_rms_m, r->tilt_max_deg, r->foot_sep_min_m);
}

int main(int argc, char **argv)
{
    const char *name = argc > 1 ? argv[1] : "circle";
    printf("== walksim in process: simulated seconds per wall second, and per CPU second\n");
    if (physics_only(2, "2 x 0.5 ms (before):")) return 1;
    if (physics_only(1, "1 x 1 ms (now):")) return 1;
    run_t before = {0}, now = {0};
    for (int rep = 0; rep < 2; ++rep) {
        run_t b, n;
        if (inproc(name, 2, 2, &b)) return 1;
        if (inproc(name, 0, 1, &n)) return 1;
        if (rep == 0 || b.cpu_s < before.cpu_s) before = b;
        if (rep == 0 || n.cpu_s < now.cpu_s) now = n;
    }
    print_run(name, "before (2 x 0.5 ms, libccd bisection)", &before);
    print_run(name, "now (1 x 1 ms, closed-form clearance)", &now);
    run_t bare;
    if (inproc(name, 0, 0, &bare)) return 1;
    print_run(name, "now without the foot clearance", &bare);
    printf("  speed-up now / before: x%.2f (cpu), x%.2f (wall); now x%.1f real time (cpu), "
           "x%.1f (wall)%s\n",
           before.cpu_s / now.cpu_s, before.wall_s / now.wall_s, now.sim_s / now.cpu_s,
           now.sim_s / now.wall_s, now.sim_s / now.cpu_s >= 20.0 ? "" : "  (aim: x20)");
    return 0;
}
