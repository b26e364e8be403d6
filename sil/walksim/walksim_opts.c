/* walksim — its command-line options (walksim_opts.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "scenario.h"
#include "walksim_opts.h"

void walksim_usage(FILE *f)
{
    fprintf(f,
            "usage: walksim (--can IF0,IF1,IF2,IF3 | --inproc) (--scenario NAME | --steps FILE)\n"
            "               [--results FILE.json] [--traj FILE.csv] [--traj-every N]\n"
            "               [--snap FILE] [--snap-times T1,T2,...] [--lcm URL] [--lcm-every N]\n"
            "               [--realtime] [--rate HZ] [--substeps N] [--timeout-ms MS]\n"
            "               [--idle-s S] [--start-s S] [--max-s S] [--watchdog-ms MS]\n"
            "               [--no-footsep] [--drive-pd] [--no-est] [--stab] [--no-stab]\n"
            "               [--no-ff] [--joint NAME]\n"
            "               [--stab-tc S] [--stab-hip NM] [--step-adjust] [--no-step-adjust]\n"
            "               [--push FILE] [--world FILE] [--no-terrain] [--profile FILE]\n"
            "               [--progress MODE] [--progress-every S] [--no-progress]\n"
            "               [--quiet] [--help]\n"
            "  --can LIST      the buses, bus 0 first (SocketCAN; vcan in SIL)\n"
            "  --inproc        run the controller tick in this process (no sockets)\n"
            "  --scenario NAME a built-in scenario:");
    for (const char *const *n = scenario_names(); *n; ++n) fprintf(f, " %s", *n);
    fprintf(f, "\n"
               "  --steps FILE    a step file (scenario.h format)\n"
               "  --results FILE  results as JSON;  --traj FILE  trajectory CSV every N ticks (10)\n"
               "  --snap FILE     robot snapshots (gnuplot boxes) at the given controller times\n"
               "  --lcm URL       publish ground truth on STRIDE_SIM_TRUTH every N ticks (1)\n"
               "  --realtime      pace on CLOCK_MONOTONIC instead of lockstep\n"
               "  --rate HZ       tick rate (1000); --substeps N physics steps per tick (1)\n"
               "  --timeout-ms    lockstep wait for a tick's frames (2000)\n"
               "  --idle-s S      end when nothing arrives for S s (10); --start-s S before the\n"
               "                  first frame (120); --max-s S simulated seconds at most (600)\n"
               "  --watchdog-ms   drive watchdog (50);  --no-footsep  skip the foot clearance\n"
               "  --drive-pd, --gravity-ff, --kp-scale X, --kd-scale X   (--inproc) the\n"
               "                  controller's PD on the drives, gravity feed-forward (instead of\n"
               "                  the reference motion's inverse dynamics), gain scales\n"
               "  --no-ff, --joint NAME  (--inproc) bring-up as walkctl's: no feed-forward;\n"
               "                  only joint NAME held, every other limp (zero torque)\n"
               "  --no-est        (--inproc) no state estimate in the controller; with it (the\n"
               "                  default) the summary and results carry its error against the\n"
               "                  ground truth (est COM rms/max, vel rms/max, horizontal)\n"
               "  --stab, --no-stab  (--inproc) the stabiliser (stab.h: the DCM feedback on\n"
               "                  the ZMP) on / off (default: the controller's, off); --stab-tc S\n"
               "                  its DCM time constant (0.15), --stab-hip NM its hip strategy's\n"
               "                  torque cap (0: off)\n"
               "  --step-adjust, --no-step-adjust  (--inproc) the step adjustment (stepadj.h:\n"
               "                  footholds re-planned by (42) from the estimate when the ZMP\n"
               "                  would leave the foot) on / off (default: the controller's, off)\n"
               "  --push FILE     (--inproc) operator commands at controller times, one per line:\n"
               "                  'T step LENGTH_M LATERAL_M TURN_RAD' or 'T stop' (T ascending,\n"
               "                  '#' comments); the controller keeps walking until the stop\n"
               "  --world FILE    the simulated robot's imperfections, pushes and terrain, one\n"
               "                  directive a line: seed, push, link, ground, encoder, imu, drive,\n"
               "                  can, slope, box, stairs, ramp (sim/sim_worldfile.h); the results\n"
               "                  JSON names the file and its seed; a bad file is an error\n"
               "                  (status 2)\n"
               "  --no-terrain    flat ground for a scenario that has terrain (stairs, slope:\n"
               "                  sim/sim_terrain.h; by default it is added to the world)\n"
               "  --profile FILE  the ground's height under the pelvis path, 'x_m y_m s_m z_m'\n"
               "                  every 5 mm of path (s: distance along it), then (gnuplot index\n"
               "                  1) the terrain boxes' top faces 'x y z dx dy dz', for pictures\n"
               "  --progress MODE simulated seconds out of the scenario's on stderr: tty (one\n"
               "                  line rewritten in place), lines (a line at a time), off, auto\n"
               "                  (the default: tty on a terminal, else lines); --progress-every S\n"
               "                  wall seconds between reports (tty 0.2, lines 5); --no-progress\n"
               "                  or --quiet: off\n");
}

int walksim_parse_args(int argc, char **argv, walksim_opts_t *out)
{
    walksim_opts_t opts, *o = &opts;
    memset(o, 0, sizeof *o);
    o->traj_every = 10;
    o->lcm_every = 1;
    o->rate_hz = 1000.0;
    o->substeps = 1;
    o->timeout_ms = 2000;
    o->idle_s = 10.0;
    o->start_s = 120.0;
    o->max_s = 600.0;
    o->watchdog_ms = 50;
    o->kp_scale = o->kd_scale = 1.0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int err = 0, takes = 1;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            o->help = 1;
            break;
        } else if (!strcmp(a, "--inproc")) { o->inproc = 1; takes = 0; }
        else if (!strcmp(a, "--realtime")) { o->realtime = 1; takes = 0; }
        else if (!strcmp(a, "--no-footsep")) { o->no_footsep = 1; takes = 0; }
        else if (!strcmp(a, "--drive-pd")) { o->drive_pd = 1; takes = 0; }
        else if (!strcmp(a, "--gravity-ff")) { o->gravity_ff = 1; takes = 0; }
        else if (!strcmp(a, "--no-ff")) { o->no_ff = 1; takes = 0; }
        else if (!strcmp(a, "--no-est")) { o->no_est = 1; takes = 0; }
        else if (!strcmp(a, "--no-stab")) { o->no_stab = 1; takes = 0; }
        else if (!strcmp(a, "--stab")) { o->stab = 1; takes = 0; }
        else if (!strcmp(a, "--step-adjust")) { o->stepadj = 1; takes = 0; }
        else if (!strcmp(a, "--no-step-adjust")) { o->no_stepadj = 1; takes = 0; }
        else if (!strcmp(a, "--quiet")) { o->quiet = 1; takes = 0; }
        else if (!strcmp(a, "--no-progress")) { o->progress = "off"; takes = 0; }
        else if (!strcmp(a, "--no-terrain")) { o->no_terrain = 1; takes = 0; }
        else if (!v) err = -EINVAL;
        else if (!strcmp(a, "--can")) o->can_list = v;
        else if (!strcmp(a, "--scenario")) o->scenario = v;
        else if (!strcmp(a, "--steps")) o->steps_file = v;
        else if (!strcmp(a, "--results")) o->results = v;
        else if (!strcmp(a, "--traj")) o->traj = v;
        else if (!strcmp(a, "--traj-every")) err = parse_uint(v, 1, 1000000, &o->traj_every);
        else if (!strcmp(a, "--snap")) o->snap = v;
        else if (!strcmp(a, "--snap-times")) o->snap_times = v;
        else if (!strcmp(a, "--lcm")) o->lcm_url = v;
        else if (!strcmp(a, "--lcm-every")) err = parse_uint(v, 1, 1000000, &o->lcm_every);
        else if (!strcmp(a, "--rate")) err = parse_double(v, 50.0, 20000.0, &o->rate_hz);
        else if (!strcmp(a, "--stab-tc")) err = parse_double(v, 0.01, 10.0, &o->stab_tc_s);
        else if (!strcmp(a, "--stab-hip")) err = parse_double(v, 0.0, 500.0, &o->stab_hip_Nm);
        else if (!strcmp(a, "--substeps")) err = parse_uint(v, 1, 100, &o->substeps);
        else if (!strcmp(a, "--timeout-ms")) err = parse_uint(v, 1, 600000, &o->timeout_ms);
        else if (!strcmp(a, "--idle-s")) err = parse_double(v, 0.01, 86400.0, &o->idle_s);
        else if (!strcmp(a, "--start-s")) err = parse_double(v, 0.01, 86400.0, &o->start_s);
        else if (!strcmp(a, "--max-s")) err = parse_double(v, 0.001, 86400.0, &o->max_s);
        else if (!strcmp(a, "--kp-scale")) err = parse_double(v, 0.0, 10.0, &o->kp_scale);
        else if (!strcmp(a, "--kd-scale")) err = parse_double(v, 0.0, 10.0, &o->kd_scale);
        else if (!strcmp(a, "--watchdog-ms")) err = parse_uint(v, 1, 60000, &o->watchdog_ms);
        else if (!strcmp(a, "--push")) o->push_file = v;
        else if (!strcmp(a, "--joint")) o->joint = v;
        else if (!strcmp(a, "--world")) o->world = v;
        else if (!strcmp(a, "--profile")) o->profile = v;
        else if (!strcmp(a, "--progress")) {
            o->progress = v;
            if (strcmp(v, "auto") && strcmp(v, "tty") && strcmp(v, "lines") && strcmp(v, "off")) err = -EINVAL;
        } else if (!strcmp(a, "--progress-every")) err = parse_double(v, 0.05, 3600.0, &o->progress_every_s);
        else {
            fprintf(stderr, "walksim: unknown option %s (see --help)\n", a);
            return -EINVAL;
        }
        if (err) {
            fprintf(stderr, "walksim: bad or missing value for %s (see --help)\n", a);
            return -EINVAL;
        }
        i += takes;
    }
    if (o->help) {
        *out = *o;
        return 0;
    }
    if (!o->inproc == !o->can_list) {
        fprintf(stderr, "walksim: give exactly one of --can LIST and --inproc\n");
        return -EINVAL;
    }
    if (!o->scenario == !o->steps_file) {
        fprintf(stderr, "walksim: give exactly one of --scenario NAME and --steps FILE\n");
        return -EINVAL;
    }
    if (o->push_file && !o->inproc) {
        fprintf(stderr, "walksim: --push needs --inproc (over CAN, walkctl --commands takes them)\n");
        return -EINVAL;
    }
    if ((o->no_ff || o->joint) && !o->inproc) {
        fprintf(stderr, "walksim: --no-ff and --joint need --inproc (over CAN they are walkctl's)\n");
        return -EINVAL;
    }
    if (o->inproc && o->realtime) {
        fprintf(stderr, "walksim: --realtime needs --can\n");
        return -EINVAL;
    }
    *out = *o;
    return 0;
}
