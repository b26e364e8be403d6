/* walkctl — what a run leaves behind: the summary and the results JSON (walkctl_run.h). */
#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "walkctl_run.h"

/* Every counter of the run, once: its key in the results file's "counters" (in this order),
 * where it lives in walkctl_run_t (a uint64_t), and where the summary prints it: on counter
 * line 1 or 2, after the text `before` (0 and NULL: the results file only; ticks heads the
 * summary's first line). */
typedef struct {
    const char *key;
    size_t offset;
    unsigned line;
    const char *before;
} counter_t;

#define CNT(name) offsetof(walkctl_run_t, ctrl.cnt.name)
#define RUN(name) offsetof(walkctl_run_t, name)
static const counter_t COUNTERS[] = {
    {"ticks", CNT(ticks), 0, NULL},
    {"rx_frames", CNT(rx_frames), 1, "rx "},
    {"rx_replies", CNT(rx_replies), 1, " (replies "},
    {"rx_imu", CNT(rx_imu), 1, ", imu "},
    {"rx_sync", CNT(rx_sync), 1, ", sync "},
    {"rx_garbage", CNT(rx_garbage), 1, ", garbage "},
    {"rx_err_frames", CNT(rx_err_frames), 1, ", error frames "},
    {"rx_nonfinite", CNT(rx_nonfinite), 0, NULL},
    {"tx_frames", CNT(tx_frames), 1, "), tx "},
    {"tx_clamped", CNT(tx_clamped), 1, " (clamped "},
    {"tau_saturated", CNT(tau_saturated), 1, "), torque saturated "},
    {"kin_clamped", CNT(kin_clamped), 0, NULL},
    {"rate_clamped", CNT(rate_clamped), 0, NULL},
    {"stale_joint_ticks", CNT(stale_joint_ticks), 1, ", stale joint-ticks "},
    {"exit_unconfirmed", CNT(exit_unconfirmed), 1, ", exit unconfirmed "},
    {"overruns", RUN(overruns), 2, "overruns "},
    {"skipped_ticks", RUN(skipped_ticks), 2, ", skipped ticks "},
    {"missed_sync", RUN(missed_sync), 2, ", missed SYNC "},
    {"early_sync", RUN(early_sync), 0, NULL},
    {"rx_overflow", RUN(rx_overflow), 2, ", rx overflow "},
};
#undef CNT
#undef RUN
#define N_COUNTERS (sizeof COUNTERS / sizeof COUNTERS[0])

static unsigned long long counter_value(const walkctl_run_t *w, const counter_t *c)
{
    uint64_t v;
    memcpy(&v, (const char *)w + c->offset, sizeof v);
    return (unsigned long long)v;
}

/* Counter line `line` of the summary, without "walkctl: " and the newline. */
static void print_counter_line(const walkctl_run_t *w, FILE *out, unsigned line)
{
    size_t i;
    for (i = 0; i < N_COUNTERS; i++)
        if (COUNTERS[i].line == line) fprintf(out, "%s%llu", COUNTERS[i].before, counter_value(w, &COUNTERS[i]));
}

/* The "counters" object of the results file. */
static void json_counters(const walkctl_run_t *w, FILE *f)
{
    size_t i;
    fprintf(f, "{");
    for (i = 0; i < N_COUNTERS; i++)
        fprintf(f, "%s\"%s\": %llu", i ? ", " : "", COUNTERS[i].key, counter_value(w, &COUNTERS[i]));
    fprintf(f, "}");
}

/* Why the drives ended damped (a fault, the tick guard, a lost SYNC, a stop request), or "". */
static void damping_reason(const walkctl_run_t *w, char *buf, size_t cap)
{
    const ctrl_t *c = &w->ctrl;
    if (w->guard.latched) {
        snprintf(buf, cap, "the controller refused %u ticks in a row (%s): every drive was sent its "
                 "damping frame and the loop ended", (unsigned)w->guard.run, strerror(-w->guard.last_err));
        return;
    }
    if (c->fault != CTRL_FAULT_NONE) {
        const char *jn = (c->fault_joint >= 0 && c->fault_joint < (int)STRIDE_NUM_JOINTS)
                             ? w->robot->joint[c->fault_joint].name : NULL;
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
                     c->fault_value, jn ? w->robot->joint[c->fault_joint].q_min_rad : 0.0,
                     jn ? w->robot->joint[c->fault_joint].q_max_rad : 0.0);
            break;
        case CTRL_FAULT_TILT:
            snprintf(buf, cap, "torso tilt %.3f rad past the limit %.3f rad", c->fault_value,
                     w->robot->tilt_limit_rad);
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
    if (w->sync_lost) snprintf(buf, cap, "no SYNC for %d ms: the simulator is gone", w->opt.sync_timeout_ms);
    else if (w->stop_signal) snprintf(buf, cap, "stop requested (signal %d)", w->stop_signal);
    else if (w->ctrl.stop_requested) snprintf(buf, cap, "stop requested (--duration)");
    else buf[0] = '\0';
}

/* The furthest mode of the normal sequence the run reached (walk order). */
static ctrl_mode_t mode_reached(const walkctl_run_t *w)
{
    ctrl_mode_t best = CTRL_MODE_DISABLED;
    uint32_t i;
    for (i = 0; i < w->n_modes; i++)
        if (w->modes[i].mode <= CTRL_MODE_STOP && w->modes[i].mode > best) best = w->modes[i].mode;
    return best;
}

const char *walkctl_ff_name(int ff)
{
    return ff == WALKCTL_FF_DYNAMICS ? "dynamics" : ff == WALKCTL_FF_GRAVITY ? "gravity" : "none";
}

void walkctl_print_summary(const walkctl_run_t *w, FILE *out)
{
    char why[160];
    unsigned b;
    damping_reason(w, why, sizeof why);
    fprintf(out, "walkctl: %llu ticks, reached %s, ended in %s%s%s\n", (unsigned long long)w->ctrl.cnt.ticks,
            ctrl_mode_name(mode_reached(w)), ctrl_mode_name(w->ctrl.mode), why[0] ? "; damping: " : "",
            why);
    fprintf(out, "walkctl: ");
    print_counter_line(w, out, 1);
    fprintf(out, "\nwalkctl: ");
    print_counter_line(w, out, 2);
    if (w->guard.failed)
        fprintf(out, ", ticks refused by the controller %llu (last: %s)",
                (unsigned long long)w->guard.failed, strerror(-w->guard.last_err));
    for (b = 0; b < w->n_bus; b++)
        if (w->tx_failed[b] || w->rx_failed[b])
            fprintf(out, ", bus %u tx failed %llu rx failed %llu", b, (unsigned long long)w->tx_failed[b],
                    (unsigned long long)w->rx_failed[b]);
    fprintf(out, "\n");
    if (w->opt.clock_sync) {
        fprintf(out, "walkctl: wake-up latency: not measured on the sync clock (ticks start on SYNC)\n");
        rt_hist_print(out, "walkctl: SYNC wait", &w->sync_wait);
    } else {
        rt_hist_print(out, "walkctl: wake-up latency", &w->lat);
    }
    rt_hist_print(out, "walkctl: compute per tick", &w->compute);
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

/* The run's options and how it ended: from "program" to "tick_guard_latched" (and the
 * loopback drives still in motor mode). */
static void json_run(const walkctl_run_t *w, FILE *f)
{
    const ctrl_t *c = &w->ctrl;
    char why[160];
    damping_reason(w, why, sizeof why);
    fprintf(f, "{\n  \"program\": \"walkctl\",\n  \"scenario\": ");
    json_str(f, w->scn.name);
    fprintf(f, ",\n  \"clock\": \"%s\",\n  \"rate_hz\": %.6g,\n  \"drive_pd\": %d,\n  \"feed_forward\": \"%s\",\n"
            "  \"zmp_comp\": %d,\n  \"torso_k\": %.6g,\n",
            w->opt.clock_sync ? "sync" : "monotonic", w->opt.rate_hz, w->opt.drive_pd,
            walkctl_ff_name(w->opt.ff), w->cfg.zmp_comp, c->cfg.torso_k);
    fprintf(f, "  \"mode_reached\": \"%s\",\n  \"mode_final\": \"%s\",\n  \"done\": %s,\n",
            ctrl_mode_name(mode_reached(w)), ctrl_mode_name(c->mode), ctrl_done(c) ? "true" : "false");
    fprintf(f, "  \"fault\": \"%s\",\n  \"fault_joint\": %d,\n  \"fault_bus\": %d,\n  \"fault_t_s\": %.6f,\n",
            ctrl_fault_name(c->fault), c->fault_joint, c->fault_bus, c->fault_t_s);
    fprintf(f, "  \"damping_reason\": ");
    json_str(f, why);
    fprintf(f, ",\n  \"stop_signal\": %d,\n  \"sync_lost\": %s,\n", w->stop_signal, w->sync_lost ? "true" : "false");
    fprintf(f, "  \"ticks_refused\": %llu,\n  \"tick_guard_latched\": %s,\n",
            (unsigned long long)w->guard.failed, w->guard.latched ? "true" : "false");
    if (w->opt.loopback)
        fprintf(f, "  \"loopback_drives_in_motor_mode\": %u,\n", fakedrv_in_motor_mode(&w->drv));
}

/* "buses": each bus's worst-case load, the HAL's counters and our failed sends. */
static void json_buses(const walkctl_run_t *w, FILE *f)
{
    unsigned b;
    fprintf(f, "[");
    for (b = 0; b < w->n_bus; b++) {
        hal_can_stats_t st;
        memset(&st, 0, sizeof st);
        (void)w->bus[b].ops->stats(w->bus[b].ctx, &st);
        fprintf(f, "%s{\"bus\": %u, \"load_worst\": %.6f, \"tx_frames\": %llu, \"tx_busy\": %llu, "
                "\"tx_errors\": %llu, \"tx_failed\": %llu, \"rx_frames\": %llu, \"rx_dropped\": %llu, "
                "\"rx_errors\": %llu, \"err_frames\": %llu, \"bus_off\": %llu, \"state\": %u}",
                b ? ", " : "", b, b < w->load.n_buses ? w->load.bus[b].load : 0.0,
                (unsigned long long)st.tx_frames, (unsigned long long)st.tx_busy,
                (unsigned long long)st.tx_errors, (unsigned long long)w->tx_failed[b],
                (unsigned long long)st.rx_frames, (unsigned long long)st.rx_dropped,
                (unsigned long long)st.rx_errors, (unsigned long long)st.err_frames,
                (unsigned long long)st.bus_off, (unsigned)st.state);
    }
    fprintf(f, "]");
}

int walkctl_write_results(const walkctl_run_t *w, const char *path)
{
    uint32_t i;
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "walkctl: cannot write %s: %s\n", path, strerror(errno));
        return -errno;
    }
    json_run(w, f);
    fprintf(f, "  \"modes\": [");
    for (i = 0; i < w->n_modes; i++)
        fprintf(f, "%s{\"t_s\": %.6f, \"mode\": \"%s\"}", i ? ", " : "", w->modes[i].t_s,
                ctrl_mode_name(w->modes[i].mode));
    fprintf(f, "],\n  \"counters\": ");
    json_counters(w, f);
    fprintf(f, ",\n  \"buses\": ");
    json_buses(w, f);
    fprintf(f, ",\n  \"latency\": ");
    rt_hist_json(f, &w->lat);
    fprintf(f, ",\n  \"compute\": ");
    rt_hist_json(f, &w->compute);
    fprintf(f, ",\n  \"sync_wait\": ");
    rt_hist_json(f, &w->sync_wait);
    fprintf(f, ",\n  \"com_every_s\": %.3f,\n  \"com_dropped\": %llu,\n  \"com_pattern\": [",
            WALKCTL_COM_EVERY_S, (unsigned long long)w->com_dropped);
    for (i = 0; i < w->n_com; i++)
        fprintf(f, "%s[%.4f, %.9f, %.9f, %.9f]", i ? ",\n    " : "\n    ", w->com[i].t_s,
                w->com[i].com_m[0], w->com[i].com_m[1], w->com[i].com_m[2]);
    fprintf(f, "]\n}\n");
    if (fclose(f) != 0) {
        fprintf(stderr, "walkctl: cannot write %s: %s\n", path, strerror(errno));
        return -EIO;
    }
    return 0;
}
