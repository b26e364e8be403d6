/* walkctl — the options of the real-time controller process (main.c). */
#ifndef STRIDE_WALKCTL_H
#define STRIDE_WALKCTL_H

#include <stdint.h>
#include <stdio.h>
#include "stride_config.h"

/* The stack walkctl touches before going real-time (rt_setup's prefault_stack_bytes): the
 * loop must never need more (tests/sil/test_stack_budget.sh checks ctrl_tick's worst depth). */
#define WALKCTL_PREFAULT_STACK_BYTES (256u * 1024u)

/* --ff: the PD's feed-forward torque. */
#define WALKCTL_FF_DYNAMICS 0 /* inverse dynamics of the reference motion (the default) */
#define WALKCTL_FF_GRAVITY 1  /* its gravity torques only */
#define WALKCTL_FF_NONE 2

/* Bring-up gains when --gain-scale is not given: --joint and --harness. */
#define WALKCTL_JOINT_GAIN_SCALE 0.1
#define WALKCTL_HARNESS_GAIN_SCALE 0.3

typedef struct {
    char can_list[96];
    const char *ifname[STRIDE_MAX_BUSES]; /* into can_list */
    unsigned n_can;
    int loopback;            /* in-memory bus + in-process stand-in drives */
    int clock_sync;          /* 1: tick on SYNC; 0: CLOCK_MONOTONIC */
    const char *scenario;    /* NULL: "circle" unless steps_file */
    const char *steps_file;
    const char *results;
    double rate_hz;
    uint32_t bitrate_bps;
    int prio;
    int cpu;                 /* -1: no affinity */
    double kp_scale, kd_scale;
    int drive_pd;
    int ff;                  /* WALKCTL_FF_* */
    int no_zmp_comp;
    double torso_k;          /* with torso_k_set */
    int torso_k_set;
    int no_imu;
    int no_est;              /* ctrl_config_t.use_est = 0 */
    int stab;                /* ctrl_config_t.use_stab: 1 --stab, 0 --no-stab, -1 the default */
    int stepadj;             /* ctrl_config_t.use_stepadj: 1 --step-adjust, 0 --no-step-adjust,
                                -1 the default */
    double duration_s;       /* 0: run the scenario to its end */
    int sync_timeout_ms;
    const char *lcm_url;     /* NULL: no telemetry */
    const char *lcm_rates;   /* NULL: default channel rates; else "NAME=HZ,..." (tlm.h) */
    int commands;
    const char *key_file;    /* --key: commands must be signed with this key (tlm_auth.h) */
    int insecure_commands;   /* --insecure-commands: unsigned commands, on a ttl=0 URL only */
    double clock_skew_s;     /* --max-clock-skew: signed commands' date allowance (tlm_auth.h) */
    int clock_skew_set;
    const char *joint_name;  /* --joint NAME: bring-up, this joint held, the others limp */
    int harness;             /* --harness: bring-up, the stand posture at low gains, no ground */
    int stand;               /* --stand: the stand scenario */
    double gain_scale;       /* --gain-scale X (with gain_scale_set): kp and kd scale */
    int gain_scale_set;
    int kp_kd_set;           /* --kp-scale or --kd-scale given */
    int ff_set;              /* --ff given */
    int probe;               /* --probe: ask every drive for its state, enable nothing */
    const char *zero_list;   /* --zero J1,J2,...: set these drives' zero (needs yes_set_zero) */
    int yes_set_zero;        /* --yes-set-zero: the confirmation --zero needs */
    int quiet;
    int help;
} walkctl_opts_t;

/* The --help text. */
void walkctl_usage(FILE *out);

/* Parse the command line. Returns 0, or 2 after printing a one-line error to stderr. */
int walkctl_parse_args(int argc, char **argv, walkctl_opts_t *o);

#endif /* STRIDE_WALKCTL_H */
