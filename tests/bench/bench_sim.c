/* bench_sim — how fast the simulator runs in process (walksim --inproc), and where the time goes.
 *
 *  1. physics alone: the robot standing under joint PD on the true state, 10 s simulated at
 *     2 x 0.5 ms substeps per 1 ms tick (dWorldStep);
 *  2. the in-process SIL: the controller tick (ctrl.h) walking SCENARIO (default circle) over
 *     the in-memory bus, with the drives, the IMU, the measurements and the foot clearance;
 *  3. the same without the foot clearance (libccd), to show its cost.
 * Prints simulated seconds per wall second and the shares of ODE (time inside dWorldStep) and
 * of the controller. A benchmark, not a test: it fails only when a run cannot start.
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

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;

static int physics_only(void)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    double q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS], tau[STRIDE_NUM_JOINTS];
    sim_world_default_params(r, &p);
    if (sim_world_create(&w, r, &p) != 0) return 1;
    const unsigned steps = 20000; /* 10 s at 0.5 ms */
    double t0 = now_s();
    for (unsigned s = 0; s < steps; ++s) {
        sim_world_joints(&w, q, qd);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            double t = r->joint[j].kp_Nm_per_rad * (p.q0_rad[j] - q[j]) - r->joint[j].kd_Nms_per_rad * qd[j];
            tau[j] = fmax(-r->joint[j].tau_max_Nm, fmin(r->joint[j].tau_max_Nm, t));
        }
        sim_world_step(&w, tau);
    }
    double wall = now_s() - t0;
    printf("  physics only, standing:   %6.2f s simulated in %6.3f s wall: x%6.1f real time, "
           "ODE %4.1f%%, %.1f us per dWorldStep\n",
           w.t_s, wall, w.t_s / wall, 100.0 * w.ode_wall_s / wall, 1e6 * w.ode_wall_s / (double)steps);
    sim_world_destroy(&w);
    return 0;
}

static int inproc(const char *name, int footsep)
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
    sc.footsep = footsep;
    if (sim_init(&S, &sc, robot_table(), &scn) != 0) return 1;
    memset(&IP, 0, sizeof IP);
    if (sim_inproc_run(&IP, &S, &C, 600.0, NULL, NULL) != 0) return 1;
    double simt = sim_time_s(&S);
    printf("  in-process %-8s %s %6.2f s simulated in %6.3f s wall: x%6.1f real time, ODE %4.1f%%, "
           "controller %4.1f%%, %.1f us per tick (ended: %s, fault %s)\n",
           name, footsep ? "      " : "no ccd", simt, IP.wall_s, simt / IP.wall_s,
           100.0 * S.world.ode_wall_s / IP.wall_s, 100.0 * IP.ctrl_wall_s / IP.wall_s,
           1e6 * IP.wall_s / (double)S.tick, ctrl_mode_name(C.mode), ctrl_fault_name(C.fault));
    sim_free(&S);
    return 0;
}

int main(int argc, char **argv)
{
    const char *name = argc > 1 ? argv[1] : "circle";
    printf("== walksim in process: simulated seconds per wall second\n");
    if (physics_only()) return 1;
    if (inproc(name, 1)) return 1;
    if (inproc(name, 0)) return 1;
    return 0;
}
