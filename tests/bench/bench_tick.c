/* bench_tick — what one controller tick costs: the full ctrl_tick and its parts (pattern, COM
 * tracking, 12-joint inverse kinematics, PD, MIT encode/decode), in nanoseconds per tick.
 * A benchmark, not a test: it prints numbers and fails only if the controller cannot run.
 *
 *   bench_tick [--ticks N] [--scenario NAME]      time every part (clock_gettime, median of 5)
 *   ... --plain                                   the 3D-LIPM COM with PD only: no legs'
 *                                                 dynamics compensation, feed-forward, torso
 *                                                 feedback or state estimate (what the tick
 *                                                 costs without them)
 *   bench_tick --callgrind N                      run N walking ticks inside bench_walk_ticks()
 *                                                 only (for valgrind --tool=callgrind
 *                                                 --toggle-collect=bench_walk_ticks)
 *   bench_tick --worst CASE [--stab]              the ticks of one case, each alone: under
 *                                                 callgrind (--collect-atstart=no) a dump per
 *                                                 tick of ctrl_tick's instructions, labelled
 *                                                 "tick K MODE" (tests/bench/bench.sh reads the
 *                                                 dumps). CASE: cold (the first 4 s from
 *                                                 ctrl_init: enable, stand, the walk's start),
 *                                                 push (a step of PUSH_DQ_RAD in every measured
 *                                                 joint angle for PUSH_TICKS ticks mid-walk, and
 *                                                 the recovery), replan (a step command accepted
 *                                                 mid-walk, with keep_walking; its tick counts
 *                                                 ctrl_push_steps too), start (the same command
 *                                                 standing, scenario stand: the walk starts at
 *                                                 once and the legs' compensation catches up)
 *   bench_tick --stack                            the stack the ticks touch: after ctrl_init,
 *                                                 a cold start, a walk with the stabiliser, a
 *                                                 push and a step command (as --worst), with
 *                                                 the stand-in drives, on a thread whose stack
 *                                                 was painted first; prints "stack_touched N"
 *                                                 (bytes from its top to the deepest byte
 *                                                 written, less what an empty thread touches:
 *                                                 libm's frames and the stand-ins' included)
 *                                                 and "stack_thread_base N" (the empty thread's)
 *
 * The drives are the in-process stand-ins of fakedrv.h: each tick's frames are answered and the
 * replies fed to the next tick, as on the bus, without the bus itself (that is the HAL's cost,
 * not the controller's).
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <valgrind/callgrind.h>

#include "../support/fakedrv_answer.h"
#include "ctrl.h"
#include "fakedrv.h"
#include "gait.h"
#include "kin.h"
#include "pd.h"
#include "robot.h"
#include "scenario.h"
#include "servo.h"

static ctrl_t C;
static fakedrv_t D;
static ctrl_frame_t RX[STRIDE_MAX_RX_PER_TICK], TX[STRIDE_MAX_TX_PER_TICK];
static uint32_t NRX, NTX;
static uint64_t K;
static volatile double sink;

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* One tick of the loop: controller, then the stand-in drives answer into RX. */
static void one_tick(void)
{
    if (ctrl_tick(&C, (double)K * C.cfg.period_s, RX, NRX, TX, STRIDE_MAX_TX_PER_TICK, &NTX) != 0) {
        fprintf(stderr, "bench_tick: ctrl_tick failed\n");
        exit(1);
    }
    /* the drives' replies and the stand-in IMU (an upright torso, every 4 ticks) */
    NRX = fakedrv_answer(&D, K, TX, NTX, RX, STRIDE_MAX_RX_PER_TICK);
    K++;
}

/* The measured region for callgrind: n ticks while walking. */
__attribute__((noinline)) void bench_walk_ticks(uint64_t n);
__attribute__((noinline)) void bench_walk_ticks(uint64_t n)
{
    uint64_t i;
    for (i = 0; i < n; i++) one_tick();
}

/* --worst: the cases, each a window of ticks measured one by one */
#define COLD_TICKS 4000u     /* from ctrl_init: 3 s to the walk's start, then 1 s of walking */
#define CASE_LEAD_TICKS 500u /* walking before a push or a command */
#define CASE_TICKS 1500u     /* measured from the push or the command */
#define PUSH_DQ_RAD 0.03     /* the push: every measured joint angle offset by this */
#define PUSH_TICKS 100u
static double PUSH_DQ;       /* offset added to the replies' angles while > 0 */
static uint64_t N_OFFSET;    /* replies offset so far */

/* Add dq to the angle of every drive reply in RX (decoded, offset, encoded again). */
static void offset_replies(double dq)
{
    const robot_t *rb = robot_table();
    uint32_t i;
    for (i = 0; i < NRX; i++) {
        servo_reply_t r;
        const int j = servo_decode_reply(rb, RX[i].bus, &RX[i].f, &r, NULL); /* the joint */
        if (j < 0) continue; /* the IMU's */
        r.p_rad += dq;
        N_OFFSET++;
        if (servo_encode_reply(&rb->joint[j].drive, &r, &RX[i].f, NULL) != 0) {
            fprintf(stderr, "bench_tick: cannot re-encode a reply\n");
            exit(1);
        }
    }
}

/* One tick alone: ctrl_tick's instructions from a zeroed count to a dump labelled with the
 * tick and the mode it ran in (no-ops outside callgrind). */
static void one_tick_dumped(void)
{
    char label[64];
    CALLGRIND_ZERO_STATS;
    CALLGRIND_TOGGLE_COLLECT;
    if (ctrl_tick(&C, (double)K * C.cfg.period_s, RX, NRX, TX, STRIDE_MAX_TX_PER_TICK, &NTX) != 0) {
        fprintf(stderr, "bench_tick: ctrl_tick failed\n");
        exit(1);
    }
    CALLGRIND_TOGGLE_COLLECT;
    snprintf(label, sizeof label, "tick %llu %s", (unsigned long long)K, ctrl_mode_name(C.mode));
    CALLGRIND_DUMP_STATS_AT(label);
    NRX = fakedrv_answer(&D, K, TX, NTX, RX, STRIDE_MAX_RX_PER_TICK);
    if (PUSH_DQ > 0.0) offset_replies(PUSH_DQ);
    K++;
}

static int PLAIN; /* --plain: the 3D-LIPM COM with PD only (no legs' compensation, feed-forward,
                     torso feedback or estimate) */
static int STAB;  /* --stab: the stabiliser on (ctrl_config_t.use_stab) */

static const char *WORST_CASE; /* --worst CASE */
static int KEEP_WALKING; /* --worst replan: steps keep coming (ctrl_push_steps) */

static void setup(const char *scenario)
{
    scenario_t s;
    ctrl_config_t cfg;
    if (scenario_by_name(scenario, &s) != 0) {
        fprintf(stderr, "bench_tick: unknown scenario %s\n", scenario);
        exit(1);
    }
    ctrl_default_config(&cfg);
    if (STAB) cfg.use_stab = 1;
    cfg.keep_walking = KEEP_WALKING;
    if (PLAIN) {
        cfg.zmp_comp = 0;
        cfg.dyn_ff = 0;
        cfg.gravity_ff = 0;
        cfg.torso_k = 0.0;
        cfg.use_est = 0;
    }
    if (ctrl_init(&C, &cfg, robot_table(), &s) != 0) {
        fprintf(stderr, "bench_tick: ctrl_init failed\n");
        exit(1);
    }
    fakedrv_init(&D, robot_table(), NULL);
    NRX = 0;
    K = 0;
    if (WORST_CASE != NULL && strcmp(WORST_CASE, "cold") == 0) return;
    /* into the walk, and one second of it (the pattern is in single and double support) */
    while (C.mode != CTRL_MODE_WALK && K < 100000u) one_tick();
    if (C.mode != CTRL_MODE_WALK) {
        fprintf(stderr, "bench_tick: the controller never reached walk (mode %s, fault %s)\n",
                ctrl_mode_name(C.mode), ctrl_fault_name(C.fault));
        exit(1);
    }
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* ns per iteration of a part: the median of 5 batches of n. */
typedef void (*part_fn)(uint64_t i);

static double time_part(part_fn fn, uint64_t n)
{
    int64_t best[5];
    int r;
    for (r = 0; r < 5; r++) {
        int64_t t0 = now_ns();
        uint64_t i;
        for (i = 0; i < n; i++) fn(i);
        best[r] = now_ns() - t0;
    }
    qsort(best, 5, sizeof best[0], cmp_i64);
    return (double)best[2] / (double)n;
}

/* Inputs for the parts, recorded from the walk. */
#define NREC 1000u
static gait_sample_t REC_P[NREC];
static kin_track_target_t REC_T[NREC];
static kin_track_solution_t REC_S[NREC];
static double REC_T_S[NREC];
static kin_tracker_t TRK;
static hal_can_frame_t REC_REPLY[STRIDE_NUM_JOINTS];

static void target_of(const gait_sample_t *p, kin_track_target_t *t)
{
    unsigned l;
    t->com_m[0] = p->com_m[0];
    t->com_m[1] = p->com_m[1];
    t->pelvis_z_m = robot_table()->stand_pelvis_z_m;
    t->pelvis_rpy_rad[0] = t->pelvis_rpy_rad[1] = 0.0;
    t->pelvis_rpy_rad[2] = p->body_yaw_rad;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        t->sole[l].p_m[0] = p->foot[l].x_m;
        t->sole[l].p_m[1] = p->foot[l].y_m;
        t->sole[l].p_m[2] = p->foot[l].z_m;
        kin_rot_rpy(0.0, 0.0, p->foot[l].yaw_rad, &t->sole[l].R);
    }
}

static void part_full_tick(uint64_t i)
{
    (void)i;
    one_tick();
}

static void part_pattern(uint64_t i)
{
    gait_sample_t p;
    (void)gait_sample(&C.gait, REC_T_S[i % NREC], &p);
    sink = p.com_m[0];
}

static void part_track(uint64_t i)
{
    kin_track_solution_t s;
    (void)kin_track_com(&TRK, robot_table(), &REC_T[i % NREC], &s);
    sink = s.q_rad[3];
}

static void part_ik12(uint64_t i)
{
    const kin_track_solution_t *s = &REC_S[i % NREC];
    const kin_track_target_t *t = &REC_T[i % NREC];
    double q[STRIDE_JOINTS_PER_LEG];
    (void)kin_leg_ik(robot_table(), ROBOT_LEFT, &s->pelvis, &t->sole[0], q, NULL, NULL);
    sink = q[3];
    (void)kin_leg_ik(robot_table(), ROBOT_RIGHT, &s->pelvis, &t->sole[1], q, NULL, NULL);
    sink = q[3];
}

static void part_pd12(uint64_t i)
{
    const robot_t *rb = robot_table();
    unsigned j;
    double acc = 0.0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        pd_gains_t g = { rb->joint[j].kp_Nm_per_rad, rb->joint[j].kd_Nms_per_rad, rb->joint[j].tau_max_Nm };
        double tau = 0.0;
        (void)pd_torque(&g, REC_S[i % NREC].q_rad[j], 0.1, REC_S[(i + 1u) % NREC].q_rad[j], 0.0, 0.0, &tau, NULL);
        acc += tau;
    }
    sink = acc;
}

static void part_codec12(uint64_t i)
{
    const robot_t *rb = robot_table();
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        servo_cmd_t c = { REC_S[i % NREC].q_rad[j], 0.5, 0.0, 0.0, 12.0 };
        servo_reply_t r;
        hal_can_frame_t f;
        (void)servo_encode_cmd(&rb->joint[j].drive, &c, &f, NULL);
        (void)servo_decode_reply(rb, rb->joint[j].drive.bus, &REC_REPLY[j], &r, NULL);
        sink = r.p_rad + (double)f.data[0];
    }
}

/* --worst CASE: its window of ticks, each dumped alone. */
static int run_worst(const char *scenario)
{
    uint64_t i;
    if (strcmp(WORST_CASE, "cold") && strcmp(WORST_CASE, "push") && strcmp(WORST_CASE, "replan") &&
        strcmp(WORST_CASE, "start")) {
        fprintf(stderr, "bench_tick: --worst wants cold, push, replan or start, not %s\n", WORST_CASE);
        return 2;
    }
    KEEP_WALKING = strcmp(WORST_CASE, "replan") == 0 || strcmp(WORST_CASE, "start") == 0;
    if (strcmp(WORST_CASE, "start") == 0) scenario = "stand"; /* standing in WALK, no steps */
    setup(scenario); /* cold: right after ctrl_init; else walking */
    if (strcmp(WORST_CASE, "cold") == 0) {
        for (i = 0; i < COLD_TICKS; i++) one_tick_dumped();
    } else {
        for (i = 0; i < CASE_LEAD_TICKS; i++) one_tick();
        if (strcmp(WORST_CASE, "push") == 0) {
            PUSH_DQ = PUSH_DQ_RAD;
            for (i = 0; i < CASE_TICKS; i++) {
                if (i == PUSH_TICKS) PUSH_DQ = 0.0;
                one_tick_dumped();
            }
        } else {
            const gait_step_cmd_t step = { 0.1, 0.0, 0.1, 0.0, 0.0, 0.0 };
            int err;
            CALLGRIND_ZERO_STATS;
            CALLGRIND_TOGGLE_COLLECT;
            err = ctrl_push_steps(&C, &step, 1u, NULL);
            CALLGRIND_TOGGLE_COLLECT; /* its count goes into the next tick's dump */
            if (err == 0 && strcmp(WORST_CASE, "start") == 0) err = ctrl_walk_stop(&C); /* one step */
            if (err != 0) {
                fprintf(stderr, "bench_tick: the controller refused the step: %s\n", strerror(-err));
                return 1;
            }
            /* the tick right after the command: counted from before ctrl_push_steps */
            {
                char label[64];
                CALLGRIND_TOGGLE_COLLECT;
                if (ctrl_tick(&C, (double)K * C.cfg.period_s, RX, NRX, TX, STRIDE_MAX_TX_PER_TICK, &NTX) != 0) return 1;
                CALLGRIND_TOGGLE_COLLECT;
                snprintf(label, sizeof label, "tick %llu %s", (unsigned long long)K, ctrl_mode_name(C.mode));
                CALLGRIND_DUMP_STATS_AT(label);
                NRX = fakedrv_answer(&D, K, TX, NTX, RX, STRIDE_MAX_RX_PER_TICK);
                K++;
            }
            for (i = 1; i < CASE_TICKS; i++) one_tick_dumped();
        }
    }
    printf("bench_tick: --worst %s%s: ticks to %llu, %llu replies offset, mode %s, fault %s, estimate %s\n",
           WORST_CASE, STAB ? " --stab" : "", (unsigned long long)K, (unsigned long long)N_OFFSET,
           ctrl_mode_name(C.mode), ctrl_fault_name(C.fault), C.est.valid ? "valid" : "not valid");
    return C.fault == CTRL_FAULT_NONE ? 0 : 1;
}

/* --stack: the ticks on a painted stack of its own. */
#define STACK_BYTES (256u * 1024u)
#define STACK_PAINT 0xA5u
static unsigned char STACK[STACK_BYTES] __attribute__((aligned(64)));
static int STACK_RC;

static void *stack_ticks(void *arg)
{
    const gait_step_cmd_t step = { 0.1, 0.0, 0.1, 0.0, 0.0, 0.0 };
    uint64_t i;
    (void)arg;
    while (C.mode != CTRL_MODE_WALK && K < 100000u) one_tick();
    for (i = 0; i < CASE_LEAD_TICKS; i++) one_tick();
    PUSH_DQ = PUSH_DQ_RAD;
    for (i = 0; i < PUSH_TICKS; i++) one_tick_dumped();
    PUSH_DQ = 0.0;
    STACK_RC = ctrl_push_steps(&C, &step, 1u, NULL);
    for (i = 0; i < CASE_TICKS; i++) one_tick();
    if (C.fault != CTRL_FAULT_NONE) STACK_RC = -EIO;
    return NULL;
}

static void *stack_nothing(void *arg)
{
    return arg;
}

/* Bytes of the painted stack a thread running fn touched (glibc keeps the thread's own block
 * and TLS at the top of a stack it is given: the empty thread measures those). */
static int stack_touched(void *(*fn)(void *), size_t *bytes)
{
    pthread_attr_t at;
    pthread_t th;
    size_t used = 0;
    memset(STACK, STACK_PAINT, sizeof STACK);
    if (pthread_attr_init(&at) != 0 || pthread_attr_setstack(&at, STACK, sizeof STACK) != 0 ||
        pthread_create(&th, &at, fn, NULL) != 0 || pthread_join(th, NULL) != 0) {
        fprintf(stderr, "bench_tick: cannot run a thread on a stack of its own\n");
        return -1;
    }
    pthread_attr_destroy(&at);
    while (used < sizeof STACK && STACK[used] == STACK_PAINT) used++;
    *bytes = sizeof STACK - used;
    return 0;
}

static int run_stack(void)
{
    size_t base = 0, ticks = 0;
    KEEP_WALKING = 1;
    STAB = 1;
    WORST_CASE = "cold";
    setup("circle"); /* ctrl_init only (not a tick's: it is start-up) */
    if (stack_touched(stack_nothing, &base) != 0 || stack_touched(stack_ticks, &ticks) != 0) return 1;
    if (STACK_RC != 0) {
        fprintf(stderr, "bench_tick: --stack: the walk failed (%d, fault %s)\n", STACK_RC, ctrl_fault_name(C.fault));
        return 1;
    }
    printf("stack_touched %zu\nstack_thread_base %zu\n", ticks - base, base);
    return 0;
}

int main(int argc, char **argv)
{
    const char *scenario = "circle";
    uint64_t ticks = 1000u, cg = 0;
    int a;
    unsigned j;
    for (a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--ticks") == 0 && a + 1 < argc) ticks = strtoull(argv[++a], NULL, 10);
        else if (strcmp(argv[a], "--scenario") == 0 && a + 1 < argc) scenario = argv[++a];
        else if (strcmp(argv[a], "--callgrind") == 0 && a + 1 < argc) cg = strtoull(argv[++a], NULL, 10);
        else if (strcmp(argv[a], "--plain") == 0) PLAIN = 1;
        else if (strcmp(argv[a], "--stab") == 0) STAB = 1;
        else if (strcmp(argv[a], "--worst") == 0 && a + 1 < argc) WORST_CASE = argv[++a];
        else if (strcmp(argv[a], "--stack") == 0) return run_stack();
        else {
            fprintf(stderr, "usage: bench_tick [--ticks N] [--scenario NAME] [--callgrind N] [--plain] [--stab]\n"
                            "       bench_tick --worst cold|push|replan [--stab] [--scenario NAME]\n"
                            "       bench_tick --stack\n");
            return 2;
        }
    }
    if (WORST_CASE != NULL) return run_worst(scenario);
    setup(scenario);
    if (cg > 0) {
        bench_walk_ticks(cg);
        printf("bench_tick: %llu walking ticks in bench_walk_ticks, mode %s, fault %s\n",
               (unsigned long long)cg, ctrl_mode_name(C.mode), ctrl_fault_name(C.fault));
        return C.mode == CTRL_MODE_WALK ? 0 : 1;
    }

    /* record NREC pattern samples, targets and solutions over 2 s of the walk */
    if (kin_tracker_init(&TRK, robot_table()) != 0) return 1;
    for (j = 0; j < NREC; j++) {
        REC_T_S[j] = C.scn.t_walk_s + 0.5 + 0.002 * (double)j;
        if (gait_sample(&C.gait, REC_T_S[j], &REC_P[j]) != 0) return 1;
        target_of(&REC_P[j], &REC_T[j]);
        if (kin_track_com(&TRK, robot_table(), &REC_T[j], &REC_S[j]) != 0) return 1;
    }
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &robot_table()->joint[j].drive;
        servo_reply_t r = { d->motor_id, 0.3, 0.1, 5.0 };
        if (servo_encode_reply(d, &r, &REC_REPLY[j], NULL) != 0) return 1;
    }

    printf("bench_tick: cost per controller tick (scenario %s, %llu ticks per batch, median of 5)\n",
           scenario, (unsigned long long)ticks);
    printf("  full ctrl_tick (walking)      %8.0f ns%s\n", time_part(part_full_tick, ticks),
           PLAIN ? "   (plain: no compensation, no feed-forward)" : "");
    printf("  pattern (gait_sample)         %8.0f ns\n", time_part(part_pattern, ticks));
    printf("  COM tracking (kin_track_com)  %8.0f ns   (warm: 1 or %u quasi-Newton steps, cold %u; 2 leg IK + COM each)\n",
           time_part(part_track, ticks), (unsigned)KIN_TRACK_ITERS_WARM, (unsigned)KIN_TRACK_ITERS);
    printf("  12-joint IK (2 x kin_leg_ik)  %8.0f ns\n", time_part(part_ik12, ticks));
    printf("  PD, 12 joints                 %8.0f ns\n", time_part(part_pd12, ticks));
    printf("  encode + decode, 12 joints    %8.0f ns\n", time_part(part_codec12, ticks));
    printf("  (mode at the end: %s, fault %s)\n", ctrl_mode_name(C.mode), ctrl_fault_name(C.fault));
    return 0;
}
