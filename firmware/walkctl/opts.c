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
"                      with the ZMP compensation a step is walked 0.8 s after it came);\n"
"                      needs --key FILE or --insecure-commands\n"
"  --key FILE          take only commands signed with this key (HMAC-SHA256; FILE: 64 hex\n"
"                      digits on one line, mode 600); the rest are refused and counted\n"
"  --insecure-commands take unsigned commands: anyone who reaches the LCM group can walk\n"
"                      the robot. Refused on a URL whose ttl lets packets leave the machine\n"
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
        return 0;
    }
    if (o->key_file && o->insecure_commands)
        return bad_option("give --key or --insecure-commands, not both", NULL);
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
           O_COMMANDS, O_KEY, O_INSECURE_COMMANDS, O_QUIET, O_HELP };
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
            break;
        case O_KD:
            if (parse_double(optarg, 0.0, 10.0, &o->kd_scale)) return bad_option("--kd-scale must be 0..10", optarg);
            break;
        case O_DRIVE_PD: o->drive_pd = 1; break;
        case O_FF:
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
    return check_command_auth(o);
}
