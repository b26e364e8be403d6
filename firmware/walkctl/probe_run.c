/* walkctl — --probe and --zero: the drives asked for their state before any torque
 * (walkctl_run.h; the judging is firmware/core/probe.h, the reasoning firmware/DESIGN.md 4.7).
 *
 * Not real-time and not the loop: start-up code that prints and sleeps. Every round is one frame
 * to every drive of the table (so the lockstep simulator steps once per round). */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "probe.h"
#include "servo.h"
#include "walkctl_run.h"

#define PROBE_LISTEN_MS 100 /* before the first frame: is anyone else talking to the drives? */
#define PROBE_WAIT_MS 100   /* after a round: a drive answers within a tick; the rest is margin (the
                               simulator in a VM takes milliseconds per tick) */

static void sleep_ms(long ms)
{
    struct timespec ts = { ms / 1000, (ms % 1000) * 1000000L };
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
}

/* Send f[j] on bus[j] for every joint. Returns the number that did not go. */
static unsigned send_round(walkctl_run_t *w, const hal_can_frame_t *f, const uint8_t *bus)
{
    unsigned j, failed = 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (bus[j] >= w->n_bus || w->bus[bus[j]].ops->send(w->bus[bus[j]].ctx, &f[j]) != 0) failed++;
    }
    if (w->opt.loopback) walkctl_buses_serve_loopback(w, 0);
    return failed;
}

/* Collect for ms milliseconds: into the probe (p non-NULL), or count the frames that are to or
 * from the drives (p NULL: the listen phase). */
static unsigned collect(walkctl_run_t *w, probe_t *p, long ms, uint32_t *busy_id, unsigned *busy_bus)
{
    unsigned busy = 0;
    long t;
    for (t = 0; t <= ms; t++) {
        uint32_t i;
        w->n_rx = 0;
        walkctl_buses_drain(w);
        for (i = 0; i < w->n_rx; i++) {
            const ctrl_frame_t *fr = &w->rx[i];
            if (p != NULL) {
                (void)probe_rx(p, fr->bus, &fr->f);
            } else if (probe_busy_frame(w->robot, &fr->f)) {
                if (busy++ == 0u) {
                    *busy_id = fr->f.id;
                    *busy_bus = fr->bus;
                }
            }
        }
        if (t < ms) sleep_ms(1);
    }
    return busy;
}

/* One round: "exit motor mode" to every drive, the replies judged. 0, or 1 after a line on
 * stderr when frames did not go out. */
static int probe_round(walkctl_run_t *w, probe_t *p)
{
    hal_can_frame_t f[STRIDE_NUM_JOINTS];
    uint8_t bus[STRIDE_NUM_JOINTS];
    unsigned failed;
    if (probe_init(p, w->robot) != 0 || probe_queries(p, f, bus) != (int)STRIDE_NUM_JOINTS) {
        fprintf(stderr, "walkctl: probe: the robot table's drive profiles are not usable\n");
        return 1;
    }
    failed = send_round(w, f, bus);
    if (failed) {
        fprintf(stderr, "walkctl: probe: %u of %u queries could not be sent\n", failed, STRIDE_NUM_JOINTS);
        return 1;
    }
    (void)collect(w, p, PROBE_WAIT_MS, NULL, NULL);
    (void)probe_finish(p);
    return 0;
}

static void print_flags(FILE *out, const robot_joint_t *rj, const probe_joint_t *pj)
{
    unsigned bit;
    const char *sep = "";
    if (pj->flags == 0u) {
        fprintf(out, "ok");
        return;
    }
    for (bit = 1u; bit <= PROBE_OUT_OF_LIMITS; bit <<= 1) {
        if ((pj->flags & bit) == 0u) continue;
        fprintf(out, "%s%s", sep, probe_flag_name(bit));
        if (bit == PROBE_DUPLICATE) fprintf(out, " (%u replies to one query)", (unsigned)pj->replies);
        if (bit == PROBE_WRONG_ID) fprintf(out, " (answers on 0x%03X)", (unsigned)pj->wrong_id_seen);
        if (bit == PROBE_WRONG_BUS) fprintf(out, " (answers on bus %u)", (unsigned)pj->wrong_bus_seen);
        if (bit == PROBE_OUT_OF_LIMITS)
            fprintf(out, " (%.3f rad %s)",
                    pj->q_rad < rj->q_min_rad ? rj->q_min_rad - pj->q_rad : pj->q_rad - rj->q_max_rad,
                    pj->q_rad < rj->q_min_rad ? "below" : "above");
        sep = ", ";
    }
}

static unsigned print_probe(FILE *out, const walkctl_run_t *w, const probe_t *p)
{
    unsigned j, flagged = 0;
    fprintf(out, "  %-15s %3s %3s %5s %9s %17s %4s %6s %8s  %s\n", "joint", "bus", "id", "reply",
            "angle", "limits (rad)", "dir", "gear", "zero", "status");
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_joint_t *rj = &w->robot->joint[j];
        const robot_drive_t *d = &rj->drive;
        const probe_joint_t *pj = &p->joint[j];
        char angle[24];
        if (pj->replies > 0u) snprintf(angle, sizeof angle, "%+9.4f", pj->q_rad);
        else snprintf(angle, sizeof angle, "%9s", "-");
        fprintf(out, "  %-15s %3u %3u 0x%03X %s %+7.3f .. %+7.3f %+4d %6.2f %+8.4f  ", rj->name,
                (unsigned)d->bus, (unsigned)d->motor_id, (unsigned)d->reply_id, angle, rj->q_min_rad,
                rj->q_max_rad, (int)d->direction, d->gear_ratio, d->zero_offset_rad);
        print_flags(out, rj, pj);
        fputc('\n', out);
        if (pj->flags) flagged++;
    }
    fprintf(out, "walkctl: probe: %u of %u drives flagged; %u other frames, %u error frames\n", flagged,
            STRIDE_NUM_JOINTS, (unsigned)p->foreign, (unsigned)p->err_frames);
    return flagged;
}

/* --zero's names into a mask of joints. 0, or 2 after a line on stderr. */
static int zero_mask(const walkctl_run_t *w, uint32_t *mask)
{
    char buf[256];
    char *tok, *save = NULL;
    size_t len = strlen(w->opt.zero_list);
    *mask = 0;
    if (len >= sizeof buf) {
        fprintf(stderr, "walkctl: --zero: list too long\n");
        return 2;
    }
    memcpy(buf, w->opt.zero_list, len + 1u);
    for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        unsigned j;
        for (j = 0; j < STRIDE_NUM_JOINTS; j++)
            if (strcmp(tok, w->robot->joint[j].name) == 0) break;
        if (j == STRIDE_NUM_JOINTS) {
            fprintf(stderr, "walkctl: --zero: no joint named '%s' in the robot table (", tok);
            for (j = 0; j < STRIDE_NUM_JOINTS; j++)
                fprintf(stderr, "%s%s", j ? ", " : "", w->robot->joint[j].name);
            fprintf(stderr, ")\n");
            return 2;
        }
        *mask |= 1u << j;
    }
    if (*mask == 0u) {
        fprintf(stderr, "walkctl: --zero needs joint names\n");
        return 2;
    }
    return 0;
}

/* The zero round: ZERO to the named joints, "exit motor mode" to the others (one frame per
 * drive, as every round). 0, or 1. */
static int zero_round(walkctl_run_t *w, uint32_t mask)
{
    hal_can_frame_t f[STRIDE_NUM_JOINTS];
    uint8_t bus[STRIDE_NUM_JOINTS];
    probe_t p;
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &w->robot->joint[j].drive;
        if (servo_encode_special(d, (mask >> j) & 1u ? SERVO_MSG_ZERO : SERVO_MSG_EXIT, &f[j]) != 0) return 1;
        bus[j] = d->bus;
    }
    if (send_round(w, f, bus) != 0u) {
        fprintf(stderr, "walkctl: zero: frames could not be sent\n");
        return 1;
    }
    (void)probe_init(&p, w->robot);
    (void)collect(w, &p, PROBE_WAIT_MS, NULL, NULL);
    return 0;
}

int walkctl_probe_main(walkctl_run_t *w)
{
    probe_t p;
    uint32_t mask = 0, busy_id = 0;
    unsigned busy_bus = 0, busy, j, flagged;
    int err;
    if (w->opt.zero_list && (err = zero_mask(w, &mask)) != 0) return err;
    printf("walkctl: probe: listening %d ms on %u buses before sending anything\n", PROBE_LISTEN_MS, w->n_bus);
    busy = collect(w, NULL, PROBE_LISTEN_MS, &busy_id, &busy_bus);
    if (busy) {
        fprintf(stderr, "walkctl: probe: %u frames to or from the drives are on the buses (first: id 0x%03X "
                "on bus %u): another controller is running them; nothing sent\n", busy, (unsigned)busy_id,
                busy_bus);
        return 3;
    }
    printf("walkctl: probe: \"exit motor mode\" to each of the %u drives (enables nothing), %d ms for "
           "the replies\n", STRIDE_NUM_JOINTS, PROBE_WAIT_MS);
    if ((err = probe_round(w, &p)) != 0) return err;
    flagged = print_probe(stdout, w, &p);
    if (!w->opt.zero_list) return flagged ? 3 : 0;

    {
        unsigned bad = 0;
        for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
            if ((p.joint[j].flags & ~PROBE_OUT_OF_LIMITS) == 0u) continue;
            fprintf(stderr, "%s%s (", bad++ ? ", " : "walkctl: zero refused: ", w->robot->joint[j].name);
            print_flags(stderr, &w->robot->joint[j], &p.joint[j]);
            fputc(')', stderr);
        }
        if (bad) {
            fprintf(stderr, " did not answer cleanly (fix the probe's findings first: a drive that "
                    "did not answer the exit command may still be in motor mode); nothing sent\n");
            return 3;
        }
    }
    printf("walkctl: zero: the present positions of");
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if ((mask >> j) & 1u) printf(" %s", w->robot->joint[j].name);
    printf(" become their drives' zero (the joint then reads its table zero offset)\n");
    if ((err = zero_round(w, mask)) != 0) return err;
    printf("walkctl: zero: done; probing again\n");
    if ((err = probe_round(w, &p)) != 0) return err;
    flagged = print_probe(stdout, w, &p);
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &w->robot->joint[j].drive;
        const double tol = 0.01;
        if (((mask >> j) & 1u) == 0u) continue;
        if (p.joint[j].replies == 0u || fabs(p.joint[j].q_rad - d->zero_offset_rad) > tol) {
            fprintf(stderr, "walkctl: zero: %s does not read its zero offset %+.4f rad after the zero "
                    "command (reads %+.4f)\n", w->robot->joint[j].name, d->zero_offset_rad, p.joint[j].q_rad);
            return 3;
        }
        printf("walkctl: zero: %s reads %+.4f rad (its zero offset %+.4f)\n", w->robot->joint[j].name,
               p.joint[j].q_rad, d->zero_offset_rad);
    }
    return flagged ? 3 : 0;
}
