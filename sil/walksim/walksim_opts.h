/* walksim — its command-line options (walksim_opts.c), apart from walksim.c so that a fuzz
 * target (tests/fuzz/fuzz_walksim_args.c) can call the parser. Not RT code: the simulator's
 * start-up. */
#ifndef STRIDE_WALKSIM_OPTS_H
#define STRIDE_WALKSIM_OPTS_H

#include <stdio.h>

/* What the command line asked for; the strings point into argv. Ranges: --help's text. */
typedef struct {
    const char *can_list;
    int inproc;
    const char *scenario;
    const char *steps_file;
    const char *results;
    const char *traj;
    unsigned traj_every;
    const char *snap;
    const char *snap_times;
    const char *lcm_url;
    unsigned lcm_every;
    int realtime;
    double rate_hz;
    unsigned substeps;
    unsigned timeout_ms;
    double idle_s, start_s, max_s;
    unsigned watchdog_ms;
    int no_footsep;
    int drive_pd;
    int gravity_ff;
    int no_est;
    int no_stab, stab;
    int no_stepadj, stepadj;  /* --no-step-adjust, --step-adjust */
    double stab_tc_s, stab_hip_Nm;
    double kp_scale, kd_scale;
    int no_ff;                /* --no-ff (--inproc): no feed-forward (bring-up) */
    const char *joint;        /* --joint NAME (--inproc): only this joint held, the others limp */
    const char *push_file;
    const char *world;
    int no_terrain;           /* --no-terrain: not the scenario's terrain (sim_terrain.h) */
    const char *profile;      /* --profile FILE: the ground's height along the walk */
    int quiet;
    const char *progress;     /* --progress: auto, tty, lines, off (--no-progress: off) */
    double progress_every_s;  /* 0: the mode's default */
    int help;                 /* --help: print walksim_usage, nothing else set */
} walksim_opts_t;

/* The --help text. */
void walksim_usage(FILE *f);

/* Parse argv[1..argc-1]. Returns 0 with *o set (o->help: --help was met, the rest as far as it
 * had come), or -EINVAL after one line on stderr naming the option or the rule broken, *o then
 * untouched. Rules beside each option's range: exactly one of --can and --inproc, exactly one of
 * --scenario and --steps, --push only with --inproc, --realtime only with --can. */
int walksim_parse_args(int argc, char **argv, walksim_opts_t *o);

#endif /* STRIDE_WALKSIM_OPTS_H */
