/* walkctl — command-line options (walkctl.h). Bad options: one line on stderr, exit status 2. */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parse.h"
#include "tlm.h"
#include "walkctl.h"

/* ---- options ----------------------------------------------------------------------------- */

void walkctl_usage(FILE *out)
{
    fprintf(out,
"usage: walkctl (--can IF0,IF1,IF2,IF3 | --loopback) [options]\n"
"  --can LIST          SocketCAN interfaces, bus 0 first (the robot table uses 4 buses)\n"
"  --loopback          no CAN: the in-memory bus with in-process stand-in drives\n"
"  --clock sync|monotonic  tick on the simulator's SYNC frame, or on our own clock (default)\n"
"  --scenario NAME     built-in scenario (stand, straight, circle, ...; default circle)\n"
"  --steps FILE        step file instead of a scenario (length lateral turn per line)\n"
"  --results FILE      write walkctl's results (JSON) at exit\n"
"  --rate HZ           tick rate (default 1000)\n"
"  --bitrate BPS       nominal CAN bitrate for the load check (default 1000000)\n"
"  --prio N            SCHED_FIFO priority 1..99, 0 = none (default 80)\n"
"  --cpu N             pin to CPU N (default: no affinity)\n"
"  --kp-scale X        multiply the robot table's kp (default 1)\n"
"  --kd-scale X        multiply the robot table's kd (default 1)\n"
"  --drive-pd          let the drives run the PD (send q_ref, qd_ref, kp, kd, tau_ff)\n"
"  --ff MODE           PD feed-forward: dynamics (the reference motion's inverse dynamics,\n"
"                      default), gravity (its gravity torques only) or none\n"
"  --no-zmp-comp       leave the legs' dynamics out of the COM reference (plain 3D-LIPM COM)\n"
"  --torso-k X         torso attitude feedback gain, 0 = off (default: the controller's)\n"
"  --no-imu            ignore the IMU frames (no tilt check)\n"
"  --no-est            no state estimate (walk_state's estimated COM from the pattern's support\n"
"                      foot and the measured angles instead, as without the estimator)\n"
"  --stab, --no-stab   the stabiliser (DCM feedback on the ZMP, needs the estimate) on / off\n"
"                      (default: the controller's, off)\n"
"  --step-adjust, --no-step-adjust  footholds re-planned by (42) from the estimate when the\n"
"                      ZMP would leave the foot, on / off (default: the controller's, off)\n"
"  --duration S        ask for the orderly stop after S seconds of controller time\n"
"  --sync-timeout MS   sync clock: give up after MS without a SYNC (default 5000)\n"
"  --lcm URL           LCM telemetry URL\n"
"  --lcm-rate LIST     telemetry rates per channel, e.g. JOINTS=100,WALK=50 (0 = off; default:\n"
"                      joints every tick, walk 100 Hz, timing and CAN 10 Hz)\n"
"  --commands          accept walk commands over LCM (steps keep coming until a stop;\n"
"                      with the ZMP compensation a step is walked 0.8 s after it came while\n"
"                      walking; from standing the walk starts at the command);\n"
"                      needs --key FILE or --insecure-commands\n"
"  --key FILE          take only commands signed with this key (HMAC-SHA256; FILE: 64 hex\n"
"                      digits on one line, mode 600); the rest are refused and counted\n"
"  --max-clock-skew S  with --key: a signed command must be dated (its utime) between walkctl's\n"
"                      start and now, each widened by S seconds (0..600, default 2): a\n"
"                      command recorded in an earlier run is refused\n"
"  --insecure-commands take unsigned commands: anyone who reaches the LCM group can walk\n"
"                      the robot. Refused on a URL whose ttl lets packets leave the machine\n"
);
    fprintf(out,
"  --joint NAME        bring-up: hold only this joint (the stand scenario: its measured angle,\n"
"                      then a 2 s ramp to its walking posture, 5.2 s hold, damping), every\n"
"                      other joint limp (zero torque); no feed-forward; gains x0.1 unless\n"
"                      --gain-scale\n"
"  --harness           bring-up, the robot hanging: the stand posture, no feed-forward (the\n"
"                      feet carry nothing), gains x0.3 unless --gain-scale, the IMU's tilt\n"
"                      latch on (not with --no-imu)\n"
"  --stand             the stand scenario: stand up and hold, full gains (same as --scenario\n"
"                      stand); the walk in place after it is --scenario inplace\n"
"  --gain-scale X      multiply the table's kp and kd by X (0..1)\n"
"  --probe             bring-up: send every drive of the table \"exit motor mode\" (nothing is\n"
"                      enabled), print each joint's angle against its limits and calibration,\n"
"                      flag a drive silent, answering twice (duplicate id), on a wrong reply id\n"
"                      or bus, or out of its limits; refuses to send while other frames to or\n"
"                      from the drives are on the buses. Exit 0 all fine, 3 something flagged\n"
"  --zero J1,J2,...    bring-up: probe, then make the named joints' present positions their\n"
"                      drives' zero (the protocol's zero command), then probe again; only with\n"
"                      --yes-set-zero, and refused unless every drive answered the probe (so\n"
"                      none is in motor mode) and only out-of-limits was flagged\n"
"  --yes-set-zero      the confirmation --zero needs\n"
"  --quiet             print only warnings and the summary\n"
"  --help              this text\n"
"exit status: 0 the run ended normally (drives out of motor mode), 1 a run-time error, 2 a bad\n"
"command line or a refused bus layout, 3 the run ended through a fault (damping latched) or a\n"
"lost SYNC\n");
}

static int bad_option(const char *what, const char *arg)
{
    fprintf(stderr, "walkctl: %s%s%s (see --help)\n", what, arg ? ": " : "", arg ? arg : "");
    return 2;
}

/* Split "a,b,c" into o->ifname[]. */
static int parse_can_list(const char *s, walkctl_opts_t *o)
{
    size_t len = strlen(s);
    char *p;
    if (len == 0 || len >= sizeof o->can_list) return -EINVAL;
    memcpy(o->can_list, s, len + 1u);
    o->n_can = 0;
    p = o->can_list;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma) *comma = '\0';
        if (*p == '\0' || strlen(p) >= 16u || o->n_can >= STRIDE_MAX_BUSES) return -EINVAL;
        o->ifname[o->n_can++] = p;
        if (!comma) break;
        p = comma + 1;
    }
    return 0;
}

/* Who may send commands (tlm_auth.h): a key, or unsigned on purpose and on this machine only. */
static int check_command_auth(const walkctl_opts_t *o)
{
    if (!o->commands) {
        if (o->key_file) return bad_option("--key goes with --commands", NULL);
        if (o->insecure_commands) return bad_option("--insecure-commands goes with --commands", NULL);
        if (o->clock_skew_set) return bad_option("--max-clock-skew goes with --commands --key", NULL);
        return 0;
    }
    if (o->key_file && o->insecure_commands)
        return bad_option("give --key or --insecure-commands, not both", NULL);
    if (o->clock_skew_set && !o->key_file)
        return bad_option("--max-clock-skew goes with --key (unsigned commands carry no date)", NULL);
    switch (tlm_cmd_policy(o->lcm_url, o->key_file != NULL, o->insecure_commands)) {
    case 0: return 0;
    case -ENOKEY:
        return bad_option("--commands needs --key FILE (signed commands), or --insecure-commands "
                          "to take unsigned ones from anyone on this machine", NULL);
    default:
        return bad_option("--insecure-commands refused: packets on this --lcm URL can leave the "
                          "machine (ttl > 0); use --key FILE", o->lcm_url);
    }
}

int walkctl_parse_args(int argc, char **argv, walkctl_opts_t *o)
{
    enum { O_CAN = 256, O_LOOPBACK, O_CLOCK, O_SCENARIO, O_STEPS, O_RESULTS, O_RATE, O_BITRATE,
           O_PRIO, O_CPU, O_KP, O_KD, O_DRIVE_PD, O_FF, O_NO_ZMP_COMP, O_TORSO_K, O_NO_IMU, O_NO_EST, O_STAB, O_NO_STAB, O_STEPADJ, O_NO_STEPADJ, O_DURATION, O_SYNC_TIMEOUT, O_LCM, O_LCM_RATE,
           O_COMMANDS, O_KEY, O_INSECURE_COMMANDS, O_MAX_CLOCK_SKEW, O_PROBE, O_ZERO, O_YES_ZERO, O_JOINT, O_HARNESS, O_STAND, O_GAIN_SCALE,
           O_QUIET, O_HELP };
    static const struct option longopts[] = {
        { "can", required_argument, NULL, O_CAN },
        { "loopback", no_argument, NULL, O_LOOPBACK },
        { "clock", required_argument, NULL, O_CLOCK },
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "steps", required_argument, NULL, O_STEPS },
        { "results", required_argument, NULL, O_RESULTS },
        { "rate", required_argument, NULL, O_RATE },
        { "bitrate", required_argument, NULL, O_BITRATE },
        { "prio", required_argument, NULL, O_PRIO },
        { "cpu", required_argument, NULL, O_CPU },
        { "kp-scale", required_argument, NULL, O_KP },
        { "kd-scale", required_argument, NULL, O_KD },
        { "drive-pd", no_argument, NULL, O_DRIVE_PD },
        { "ff", required_argument, NULL, O_FF },
        { "no-zmp-comp", no_argument, NULL, O_NO_ZMP_COMP },
        { "torso-k", required_argument, NULL, O_TORSO_K },
        { "no-imu", no_argument, NULL, O_NO_IMU },
        { "no-est", no_argument, NULL, O_NO_EST },
        { "stab", no_argument, NULL, O_STAB },
        { "no-stab", no_argument, NULL, O_NO_STAB },
        { "step-adjust", no_argument, NULL, O_STEPADJ },
        { "no-step-adjust", no_argument, NULL, O_NO_STEPADJ },
        { "duration", required_argument, NULL, O_DURATION },
        { "sync-timeout", required_argument, NULL, O_SYNC_TIMEOUT },
        { "lcm", required_argument, NULL, O_LCM },
        { "lcm-rate", required_argument, NULL, O_LCM_RATE },
        { "commands", no_argument, NULL, O_COMMANDS },
        { "key", required_argument, NULL, O_KEY },
        { "insecure-commands", no_argument, NULL, O_INSECURE_COMMANDS },
        { "max-clock-skew", required_argument, NULL, O_MAX_CLOCK_SKEW },
        { "joint", required_argument, NULL, O_JOINT },
        { "harness", no_argument, NULL, O_HARNESS },
        { "stand", no_argument, NULL, O_STAND },
        { "gain-scale", required_argument, NULL, O_GAIN_SCALE },
        { "probe", no_argument, NULL, O_PROBE },
        { "zero", required_argument, NULL, O_ZERO },
        { "yes-set-zero", no_argument, NULL, O_YES_ZERO },
        { "quiet", no_argument, NULL, O_QUIET },
        { "help", no_argument, NULL, O_HELP },
        { NULL, 0, NULL, 0 },
    };
    int c;
    long l;
    memset(o, 0, sizeof *o);
    o->stab = -1;
    o->stepadj = -1;
    o->rate_hz = 1000.0;
    o->bitrate_bps = 1000000u;
    o->prio = 80;
    o->cpu = -1;
    o->kp_scale = 1.0;
    o->kd_scale = 1.0;
    o->sync_timeout_ms = 5000;
    o->clock_skew_s = TLM_CLOCK_SKEW_DEFAULT_S;
    o->scenario = NULL;

    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        switch (c) {
        case O_CAN:
            if (parse_can_list(optarg, o)) return bad_option("bad --can list (at most 4 names)", optarg);
            break;
        case O_LOOPBACK: o->loopback = 1; break;
        case O_CLOCK:
            if (strcmp(optarg, "sync") == 0) o->clock_sync = 1;
            else if (strcmp(optarg, "monotonic") == 0) o->clock_sync = 0;
            else return bad_option("--clock must be sync or monotonic", optarg);
            break;
        case O_SCENARIO: o->scenario = optarg; break;
        case O_STEPS: o->steps_file = optarg; break;
        case O_RESULTS: o->results = optarg; break;
        case O_RATE:
            if (parse_double(optarg, 1.0, 20000.0, &o->rate_hz)) return bad_option("--rate must be 1..20000 Hz", optarg);
            break;
        case O_BITRATE:
            if (parse_long(optarg, 10000, 1000000, &l)) return bad_option("--bitrate must be 10000..1000000", optarg);
            o->bitrate_bps = (uint32_t)l;
            break;
        case O_PRIO:
            if (parse_long(optarg, 0, 99, &l)) return bad_option("--prio must be 0..99", optarg);
            o->prio = (int)l;
            break;
        case O_CPU:
            if (parse_long(optarg, 0, 1023, &l)) return bad_option("--cpu must be 0..1023", optarg);
            o->cpu = (int)l;
            break;
        case O_KP:
            if (parse_double(optarg, 0.0, 10.0, &o->kp_scale)) return bad_option("--kp-scale must be 0..10", optarg);
            o->kp_kd_set = 1;
            break;
        case O_KD:
            if (parse_double(optarg, 0.0, 10.0, &o->kd_scale)) return bad_option("--kd-scale must be 0..10", optarg);
            o->kp_kd_set = 1;
            break;
        case O_DRIVE_PD: o->drive_pd = 1; break;
        case O_FF:
            o->ff_set = 1;
            if (strcmp(optarg, "dynamics") == 0) o->ff = WALKCTL_FF_DYNAMICS;
            else if (strcmp(optarg, "gravity") == 0) o->ff = WALKCTL_FF_GRAVITY;
            else if (strcmp(optarg, "none") == 0) o->ff = WALKCTL_FF_NONE;
            else return bad_option("--ff must be dynamics, gravity or none", optarg);
            break;
        case O_NO_ZMP_COMP: o->no_zmp_comp = 1; break;
        case O_TORSO_K:
            if (parse_double(optarg, 0.0, 1e6, &o->torso_k)) return bad_option("--torso-k must be >= 0", optarg);
            o->torso_k_set = 1;
            break;
        case O_NO_IMU: o->no_imu = 1; break;
        case O_NO_EST: o->no_est = 1; break;
        case O_STAB: o->stab = 1; break;
        case O_NO_STAB: o->stab = 0; break;
        case O_STEPADJ: o->stepadj = 1; break;
        case O_NO_STEPADJ: o->stepadj = 0; break;
        case O_DURATION:
            if (parse_double(optarg, 0.0, 86400.0, &o->duration_s) || !(o->duration_s > 0.0))
                return bad_option("--duration must be > 0 s", optarg);
            break;
        case O_SYNC_TIMEOUT:
            if (parse_long(optarg, 1, 600000, &l)) return bad_option("--sync-timeout must be 1..600000 ms", optarg);
            o->sync_timeout_ms = (int)l;
            break;
        case O_LCM: o->lcm_url = optarg; break;
        case O_LCM_RATE: {
            tlm_config_t probe;
            tlm_default_config(&probe, 1000.0);
            if (tlm_config_rates(&probe, optarg) != 0)
                return bad_option("--lcm-rate wants NAME=HZ,... with channels JOINTS, WALK, TIMING, CAN, EVENT, CMD_STATUS", optarg);
            o->lcm_rates = optarg;
            break;
        }
        case O_COMMANDS: o->commands = 1; break;
        case O_KEY:
            if (optarg[0] == '\0') return bad_option("--key needs a file name", NULL);
            o->key_file = optarg;
            break;
        case O_INSECURE_COMMANDS: o->insecure_commands = 1; break;
        case O_MAX_CLOCK_SKEW:
            if (parse_double(optarg, 0.0, 600.0, &o->clock_skew_s))
                return bad_option("--max-clock-skew must be 0..600 s", optarg);
            o->clock_skew_set = 1;
            break;
        case O_JOINT:
            if (optarg[0] == '\0') return bad_option("--joint needs a joint name", NULL);
            o->joint_name = optarg;
            break;
        case O_HARNESS: o->harness = 1; break;
        case O_STAND: o->stand = 1; break;
        case O_GAIN_SCALE:
            if (parse_double(optarg, 0.0, 1.0, &o->gain_scale)) return bad_option("--gain-scale must be 0..1", optarg);
            o->gain_scale_set = 1;
            break;
        case O_PROBE: o->probe = 1; break;
        case O_ZERO:
            if (optarg[0] == '\0') return bad_option("--zero needs joint names", NULL);
            o->zero_list = optarg;
            break;
        case O_YES_ZERO: o->yes_set_zero = 1; break;
        case O_QUIET: o->quiet = 1; break;
        case O_HELP: o->help = 1; return 0;
        default:
            if (optopt >= O_CAN) return bad_option("option needs a value", argv[optind - 1]);
            return bad_option("unknown option", argv[optind - 1]);
        }
    }
    if (optind < argc) return bad_option("unexpected argument", argv[optind]);
    if (o->loopback == (o->n_can > 0)) return bad_option("give exactly one of --can LIST and --loopback", NULL);
    if (o->loopback && o->clock_sync) return bad_option("--loopback runs on --clock monotonic", NULL);
    if (o->scenario && o->steps_file) return bad_option("give --scenario or --steps, not both", NULL);
    if ((o->joint_name != NULL) + o->harness + o->stand > 1)
        return bad_option("give one of --joint, --harness and --stand", NULL);
    if (o->joint_name || o->harness || o->stand) {
        if (o->scenario || o->steps_file || o->commands)
            return bad_option("--joint, --harness and --stand are their own scenario (no --scenario, --steps or --commands)", NULL);
        o->scenario = "stand";
    }
    if ((o->joint_name || o->harness) && o->ff_set)
        return bad_option("--joint and --harness run without feed-forward (no --ff)", NULL);
    if (o->harness && o->no_imu) return bad_option("--harness keeps the IMU's tilt latch on (no --no-imu)", NULL);
    if (o->gain_scale_set && o->kp_kd_set) return bad_option("give --gain-scale or --kp-scale / --kd-scale, not both", NULL);
    if (o->joint_name || o->harness) {
        o->ff = WALKCTL_FF_NONE;
        if (!o->gain_scale_set) o->gain_scale = o->harness ? WALKCTL_HARNESS_GAIN_SCALE : WALKCTL_JOINT_GAIN_SCALE;
        o->gain_scale_set = 1;
    }
    if (o->gain_scale_set) o->kp_scale = o->kd_scale = o->gain_scale;
    if (o->probe && o->zero_list) return bad_option("give --probe or --zero, not both (--zero probes)", NULL);
    if (o->zero_list && !o->yes_set_zero)
        return bad_option("--zero changes the drives' zero: add --yes-set-zero to confirm", o->zero_list);
    if (o->yes_set_zero && !o->zero_list) return bad_option("--yes-set-zero goes with --zero", NULL);
    if ((o->probe || o->zero_list) && (o->commands || o->lcm_url || o->clock_sync))
        return bad_option("--probe and --zero run alone (no --commands, --lcm or --clock sync)", NULL);
    return check_command_auth(o);
}
