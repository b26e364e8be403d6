/* The controller tick (ctrl.h) in a loop over the in-memory bus (hal_membus.h) with scripted
 * stand-in drives written here, independently of the codec: replies are packed and commands
 * unpacked by hand from the MIT bit layout (firmware/DESIGN.md section 4.2), never with
 * servo.h.
 *
 * What it proves: a full enable -> stand -> walk -> stop -> damping -> exit sequence gives the
 * expected frames (enter to every drive, commands with kp = kd = 0 and torques within the joint
 * limits, exit frames at the end, then nothing); a drive that stops answering latches damping
 * within stale_ticks (5); garbage frames are ignored and counted; a bus-off error frame latches
 * damping; a joint past its limit and a torso tilt past its limit latch damping; an enable
 * that a drive never answers times out; a stop request goes through damping and exit; with
 * --drive-pd the gains go on the wire; nothing the controller produces is ever NaN.
 */
#include <check.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check_main.h"
#include "ctrl.h"
#include "gait.h"
#include "hal_membus.h"
#include "kin.h"
#include "robot.h"
#include "scenario.h"

#define PERIOD_S 1e-3
#define N_J STRIDE_NUM_JOINTS

/* ---- hand packing (MIT layout: big-endian bit fields, linear maps of [min, max]) -------------- */

static uint32_t to_raw(double x, double lo, double hi, unsigned bits)
{
    const double top = (double)((1u << bits) - 1u);
    double u = (x - lo) / (hi - lo) * top;
    if (u < 0.0) u = 0.0;
    if (u > top) u = top;
    return (uint32_t)floor(u + 0.5);
}

static double from_raw(uint32_t r, double lo, double hi, unsigned bits)
{
    return lo + (double)r * (hi - lo) / (double)((1u << bits) - 1u);
}

static void pack_reply(const robot_drive_t *d, double p, double v, double t, hal_can_frame_t *f)
{
    uint32_t P = to_raw(p, d->p_min_rad, d->p_max_rad, 16);
    uint32_t V = to_raw(v, d->v_min_rad_s, d->v_max_rad_s, 12);
    uint32_t T = to_raw(t, d->t_min_Nm, d->t_max_Nm, 12);
    memset(f, 0, sizeof *f);
    f->id = d->reply_id;
    f->len = 6;
    f->data[0] = d->motor_id;
    f->data[1] = (uint8_t)(P >> 8);
    f->data[2] = (uint8_t)(P & 0xFFu);
    f->data[3] = (uint8_t)(V >> 4);
    f->data[4] = (uint8_t)(((V & 0xFu) << 4) | (T >> 8));
    f->data[5] = (uint8_t)(T & 0xFFu);
}

typedef struct {
    uint32_t p, v, kp, kd, t;
} raw_cmd_t;

static void unpack_cmd(const hal_can_frame_t *f, raw_cmd_t *c)
{
    const uint8_t *b = f->data;
    c->p = ((uint32_t)b[0] << 8) | b[1];
    c->v = ((uint32_t)b[2] << 4) | (b[3] >> 4);
    c->kp = ((uint32_t)(b[3] & 0xFu) << 8) | b[4];
    c->kd = ((uint32_t)b[5] << 4) | (b[6] >> 4);
    c->t = ((uint32_t)(b[6] & 0xFu) << 8) | b[7];
}

/* 0 command, 1 enter, 2 exit, 3 zero */
static int frame_kind(const hal_can_frame_t *f)
{
    int i;
    if (f->len != 8) return -1;
    for (i = 0; i < 7; i++)
        if (f->data[i] != 0xFF) return 0;
    if (f->data[7] == 0xFC) return 1;
    if (f->data[7] == 0xFD) return 2;
    if (f->data[7] == 0xFE) return 3;
    return 0;
}

/* ---- the rig: controller, membus, scripted drives --------------------------------------------- */

typedef struct {
    ctrl_t c;
    ctrl_config_t cfg;
    scenario_t scn;
    const robot_t *rb;
    hal_membus_t mb[STRIDE_MAX_BUSES];
    hal_membus_ep_t ep_ctl[STRIDE_MAX_BUSES], ep_drv[STRIDE_MAX_BUSES], ep_inj[STRIDE_MAX_BUSES];
    hal_can_bus_t ctrl_end[STRIDE_MAX_BUSES], drive_end[STRIDE_MAX_BUSES], inj_end[STRIDE_MAX_BUSES];
    uint32_t send_failed;
    ctrl_frame_t rx[STRIDE_MAX_RX_PER_TICK], tx[STRIDE_MAX_TX_PER_TICK];
    uint32_t n_tx;
    uint64_t k;
    /* drives */
    double q[N_J], qd[N_J], tau[N_J];
    int motor_mode[N_J];
    int64_t silent_from[N_J]; /* tick from which the drive answers nothing (-1: never) */
    int64_t imu_silent_from;  /* tick from which the scripted IMU sends nothing (-1: never) */
    int answers_enter[N_J];   /* 0: ignores the enter frame */
    /* what went over the wire */
    uint32_t enter_seen[N_J], exit_seen[N_J], cmd_seen[N_J];
    uint32_t frames_per_tick_bad; /* ticks in ENABLE..EXIT without exactly one frame per drive */
    uint32_t cmd_kp_nonzero, cmd_kd_nonzero, cmd_tau_over, nonfinite;
    ctrl_mode_t max_mode;
    double qd_ref_max;        /* largest |qd_ref| in STAND..STOP */
} rig_t;

static rig_t R;

static int joint_of(unsigned bus, uint32_t cmd_id)
{
    unsigned j;
    for (j = 0; j < N_J; j++)
        if (R.rb->joint[j].drive.bus == bus && R.rb->joint[j].drive.cmd_id == cmd_id) return (int)j;
    return -1;
}

static void test_scenario(scenario_t *s, uint32_t n_steps)
{
    uint32_t i;
    memset(s, 0, sizeof *s);
    strcpy(s->name, "unit");
    gait_default_params(&s->gait);
    for (i = 0; i < n_steps; i++) {
        s->steps[i].length_m = 0.1;
        s->steps[i].lateral_m = 0.0;
        s->steps[i].turn_rad = 0.0;
    }
    s->n_steps = n_steps;
    s->t_enable_s = 0.02;
    s->t_stand_s = 0.2;
    s->t_walk_s = 0.25;
    s->t_rest_s = 0.05;
}

static void rig_setup(uint32_t n_steps, int drive_pd)
{
    unsigned b, j;
    memset(&R, 0, sizeof R);
    R.rb = robot_table();
    test_scenario(&R.scn, n_steps);
    ctrl_default_config(&R.cfg);
    R.cfg.period_s = PERIOD_S;
    R.cfg.drive_pd = drive_pd;
    R.cfg.t_damp_s = 0.03;
    R.cfg.t_exit_s = 0.02;
    ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
    for (b = 0; b < STRIDE_MAX_BUSES; b++) {
        /* the controller hears everything; the drives only their command ids (as a SocketCAN
         * filter would); the injector plays a stray node on the bus */
        uint32_t ids[N_J];
        hal_can_config_t all, drv;
        size_t n = 0;
        for (j = 0; j < N_J; j++)
            if (R.rb->joint[j].drive.bus == b) ids[n++] = R.rb->joint[j].drive.cmd_id;
        memset(&all, 0, sizeof all);
        drv = all;
        drv.rx_ids = ids;
        drv.n_rx_ids = n;
        hal_membus_init(&R.mb[b]);
        hal_membus_ep_init(&R.ep_ctl[b], &R.mb[b]);
        hal_membus_ep_init(&R.ep_drv[b], &R.mb[b]);
        hal_membus_ep_init(&R.ep_inj[b], &R.mb[b]);
        R.ctrl_end[b].ops = R.drive_end[b].ops = R.inj_end[b].ops = &hal_membus_ops;
        R.ctrl_end[b].ctx = &R.ep_ctl[b];
        R.drive_end[b].ctx = &R.ep_drv[b];
        R.inj_end[b].ctx = &R.ep_inj[b];
        ck_assert_int_eq(hal_membus_ops.open(&R.ep_ctl[b], &all), 0);
        ck_assert_int_eq(hal_membus_ops.open(&R.ep_drv[b], &drv), 0);
        ck_assert_int_eq(hal_membus_ops.open(&R.ep_inj[b], &all), 0);
    }
    for (j = 0; j < N_J; j++) {
        R.q[j] = 0.0;
        R.silent_from[j] = -1;
    R.imu_silent_from = -1;
        R.answers_enter[j] = 1;
    }
    R.q[3] = R.q[9] = 0.3; /* knees a little bent at power-up */
}

/* Deliver a frame to the controller's side of bus b (injection: garbage, error frames). */
static void pack_quat_x(double a, hal_can_frame_t *f);

static void inject(unsigned b, const hal_can_frame_t *f)
{
    ck_assert_int_eq(R.inj_end[b].ops->send(R.inj_end[b].ctx, f), 0);
}

/* Drain what the injector endpoint heard (it hears everyone): keeps its ring from filling. */
static void drain_injectors(void)
{
    unsigned b;
    hal_can_frame_t f;
    for (b = 0; b < STRIDE_MAX_BUSES; b++)
        while (R.inj_end[b].ops->recv(R.inj_end[b].ctx, &f, 0) == 1) {
        }
}

static int finite_all(const double *x, unsigned n)
{
    unsigned i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* One tick: the controller drains its ends, ticks, sends; then every drive answers. */
static int rig_tick(void)
{
    unsigned b, j;
    uint32_t n_rx = 0, i, per_drive[N_J];
    int err;
    for (b = 0; b < STRIDE_MAX_BUSES; b++) {
        hal_can_frame_t f;
        while (n_rx < STRIDE_MAX_RX_PER_TICK && R.ctrl_end[b].ops->recv(R.ctrl_end[b].ctx, &f, 0) == 1) {
            R.rx[n_rx].bus = (uint8_t)b;
            R.rx[n_rx].f = f;
            n_rx++;
        }
    }
    err = ctrl_tick(&R.c, (double)R.k * PERIOD_S, R.rx, n_rx, R.tx, STRIDE_MAX_TX_PER_TICK, &R.n_tx);
    if (err) return err;
    if (R.c.mode > R.max_mode && R.c.mode <= CTRL_MODE_STOP) R.max_mode = R.c.mode;
    if (R.c.mode >= CTRL_MODE_STAND && R.c.mode <= CTRL_MODE_STOP)
        for (j = 0; j < N_J; j++)
            if (fabs(R.c.qd_ref_rad_s[j]) > R.qd_ref_max) R.qd_ref_max = fabs(R.c.qd_ref_rad_s[j]);
    if (!finite_all(R.c.q_ref_rad, N_J) || !finite_all(R.c.qd_ref_rad_s, N_J) ||
        !finite_all(R.c.tau_cmd_Nm, N_J))
        R.nonfinite++;
    for (i = 0; i < R.n_tx; i++)
        if (R.ctrl_end[R.tx[i].bus].ops->send(R.ctrl_end[R.tx[i].bus].ctx, &R.tx[i].f) != 0)
            R.send_failed++;

    memset(per_drive, 0, sizeof per_drive);
    for (b = 0; b < STRIDE_MAX_BUSES; b++) {
        hal_can_frame_t f;
        while (R.drive_end[b].ops->recv(R.drive_end[b].ctx, &f, 0) == 1) {
            int jj = joint_of(b, f.id);
            int kind = frame_kind(&f);
            const robot_joint_t *rj;
            hal_can_frame_t rep;
            ck_assert_msg(jj >= 0, "frame to id 0x%x on bus %u is for no drive there", f.id, b);
            ck_assert_int_eq(f.len, 8);
            j = (unsigned)jj;
            rj = &R.rb->joint[j];
            per_drive[j]++;
            if (kind == 1) {
                R.enter_seen[j]++;
                if (!R.answers_enter[j]) continue;
                R.motor_mode[j] = 1;
            } else if (kind == 2) {
                R.exit_seen[j]++;
                R.motor_mode[j] = 0;
            } else {
                raw_cmd_t c;
                double tau;
                unpack_cmd(&f, &c);
                R.cmd_seen[j]++;
                tau = from_raw(c.t, rj->drive.t_min_Nm, rj->drive.t_max_Nm, 12);
                if (!R.cfg.drive_pd && R.c.mode != CTRL_MODE_DAMPING) {
                    if (c.kp != 0u) R.cmd_kp_nonzero++;
                    if (c.kd != 0u) R.cmd_kd_nonzero++;
                }
                /* one quantisation step of slack for the encoder's rounding */
                if (fabs(tau) > rj->tau_max_Nm + (rj->drive.t_max_Nm - rj->drive.t_min_Nm) / 4095.0)
                    R.cmd_tau_over++;
                if (R.motor_mode[j]) {
                    /* an ideal servo: it is where it was told to be */
                    R.q[j] = from_raw(c.p, rj->drive.p_min_rad, rj->drive.p_max_rad, 16);
                    R.qd[j] = from_raw(c.v, rj->drive.v_min_rad_s, rj->drive.v_max_rad_s, 12);
                    R.tau[j] = tau;
                }
            }
            if (R.silent_from[j] >= 0 && (int64_t)R.k >= R.silent_from[j]) continue;
            pack_reply(&rj->drive, R.q[j], R.qd[j], R.tau[j], &rep);
            ck_assert_int_eq(R.drive_end[b].ops->send(R.drive_end[b].ctx, &rep), 0);
        }
    }
    if (R.n_tx > 0) {
        for (j = 0; j < N_J; j++)
            if (per_drive[j] != 1u) R.frames_per_tick_bad++;
    }
    /* the scripted IMU: an upright torso every period_ticks ticks, hand-packed */
    if (R.k % R.rb->imu.period_ticks == 0u && (R.imu_silent_from < 0 || (int64_t)R.k < R.imu_silent_from)) {
        hal_can_frame_t up;
        pack_quat_x(0.0, &up);
        inject(R.rb->imu.quat_bus, &up);
    }
    drain_injectors();
    R.k++;
    return 0;
}

/* Tick until the mode is m (or the controller is done, or max ticks). Returns ticks run. */
static uint64_t run_until(ctrl_mode_t m, uint64_t max)
{
    uint64_t n = 0;
    while (R.c.mode != m && !ctrl_done(&R.c) && n < max) {
        ck_assert_int_eq(rig_tick(), 0);
        n++;
    }
    return n;
}

/* ---- tests ------------------------------------------------------------------------------------ */

START_TEST(full_sequence_frames)
{
    unsigned j;
    uint64_t guard = 0;
    rig_setup(4, 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DISABLED);

    /* tick 0: enter motor mode on every drive, nothing else */
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_ENABLE);
    ck_assert_uint_eq(R.n_tx, N_J);
    for (j = 0; j < N_J; j++) {
        ck_assert_uint_eq(R.enter_seen[j], 1);
        ck_assert_uint_eq(R.tx[j].bus, R.rb->joint[j].drive.bus);
        ck_assert_uint_eq(R.tx[j].f.id, R.rb->joint[j].drive.cmd_id);
        ck_assert_uint_eq(R.tx[j].f.data[7], 0xFC);
    }
    /* tick 1: every drive has answered: stand, from the measured posture */
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STAND);
    ck_assert_double_eq_tol(R.c.q_start_rad[3], 0.3, 1e-3);
    ck_assert_double_eq_tol(R.c.q_ref_rad[3], 0.3, 1e-3);

    while (!ctrl_done(&R.c) && guard++ < 20000u) ck_assert_int_eq(rig_tick(), 0);
    ck_assert(ctrl_done(&R.c));
    ck_assert_int_eq(R.max_mode, CTRL_MODE_STOP);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert_uint_eq(R.cmd_kp_nonzero, 0);
    ck_assert_uint_eq(R.cmd_kd_nonzero, 0);
    ck_assert_uint_eq(R.cmd_tau_over, 0);
    ck_assert_uint_eq(R.nonfinite, 0);
    ck_assert_uint_eq(R.frames_per_tick_bad, 0);
    ck_assert_uint_eq(R.send_failed, 0);
    /* smooth references: no jump at the hand-overs (enable -> stand ramp -> pattern); four
     * 0.1 m steps move no joint faster than a few rad/s, and with servos that follow exactly
     * the PD never saturates */
    ck_assert_double_lt(R.qd_ref_max, 5.0);
    ck_assert_uint_eq(R.c.cnt.tau_saturated, 0);
    ck_assert_uint_eq(R.c.cnt.rate_clamped, 0);
    ck_assert_uint_eq(R.c.cnt.rx_garbage, 0);
    ck_assert_uint_eq(R.c.cnt.exit_unconfirmed, 0);
    for (j = 0; j < N_J; j++) {
        ck_assert_uint_eq(R.enter_seen[j], 1);
        ck_assert_uint_ge(R.exit_seen[j], 1);
        ck_assert_int_eq(R.motor_mode[j], 0);
        ck_assert_uint_gt(R.cmd_seen[j], 500);
    }
    /* the walk went somewhere: four 0.1 m steps forward */
    ck_assert(R.c.pattern_valid);
    ck_assert(R.c.walk_moved);
    ck_assert_double_gt(R.c.pattern.com_m[0], 0.2);
    /* done: nothing more goes out */
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_uint_eq(R.n_tx, 0);
}
END_TEST

START_TEST(stand_ramp_reaches_walking_posture)
{
    unsigned j;
    rig_setup(4, 0);
    /* ticks 0..249: enable, then stand; the ramp runs from t = 0.02 to 0.22 s */
    while (R.k < 120u) ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STAND);
    /* mid-ramp (t = 0.119 s, s = 0.495): smoothstep w = s^2 (3 - 2 s), by hand */
    {
        const double sr = (0.119 - 0.02) / 0.2, w = sr * sr * (3.0 - 2.0 * sr);
        for (j = 0; j < N_J; j++)
            ck_assert_double_eq_tol(R.c.q_ref_rad[j],
                                    R.c.q_start_rad[j] + w * (R.c.q_walk_rad[j] - R.c.q_start_rad[j]), 1e-9);
    }
    while (R.k < 250u) ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STAND);
    /* at the end of the ramp the references are the walking posture, at rest */
    for (j = 0; j < N_J; j++) {
        ck_assert_double_eq_tol(R.c.q_ref_rad[j], R.c.q_walk_rad[j], 1e-12);
        ck_assert_double_eq_tol(R.c.qd_ref_rad_s[j], 0.0, 1e-12);
    }
    /* the walking posture is the robot table's: knees at stand_knee_rad (flat, symmetric) */
    ck_assert_double_eq_tol(R.c.q_walk_rad[3], R.rb->stand_knee_rad, 2e-2);
    ck_assert_double_eq_tol(R.c.q_walk_rad[9], R.rb->stand_knee_rad, 2e-2);
    /* the pattern takes over without a jump */
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_WALK);
    for (j = 0; j < N_J; j++) ck_assert_double_eq_tol(R.c.q_ref_rad[j], R.c.q_walk_rad[j], 1e-6);
}
END_TEST

START_TEST(scenario_pauses_are_in_the_pattern)
{
    /* stop-and-go rests between its steps: the controller's pattern must be the scenario's
     * whole queue (scenario_queue: steps, pauses, stop), sample for sample */
    static ctrl_t c;
    static gait_t ref;
    ctrl_config_t cfg;
    scenario_t scn;
    gait_sample_t a, b;
    unsigned k, still = 0;
    ck_assert_int_eq(scenario_by_name("stop-and-go", &scn), 0);
    ck_assert_double_gt(scn.pause_after_s[3], 0.5);
    ctrl_default_config(&cfg);
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &scn), 0);
    ck_assert_int_eq(gait_init(&ref, &scn.gait, scn.start_x_m, scn.start_y_m, scn.start_yaw_rad,
                               scn.t_walk_s), 0);
    ck_assert_int_eq(scenario_queue(&scn, &ref), 0);
    for (k = 0; k < 20000u; k++) {
        double t = scn.t_walk_s + 0.001 * k;
        ck_assert_int_eq(gait_sample(&c.gait, t, &a), 0);
        ck_assert_int_eq(gait_sample(&ref, t, &b), 0);
        ck_assert_double_eq_tol(a.com_m[0], b.com_m[0], 1e-12);
        ck_assert_double_eq_tol(a.com_m[1], b.com_m[1], 1e-12);
        ck_assert_uint_eq(a.step_index, b.step_index);
        /* the pause: a stretch of at least 0.5 s inside the walk with the COM still */
        if (a.step_index > 0u && a.step_index < scn.n_steps && fabs(a.com_vel_mps[0]) < 1e-6) still++;
    }
    ck_assert_uint_gt(still, 500u);
}
END_TEST

START_TEST(stand_scenario_holds_then_exits)
{
    rig_setup(0, 0);
    run_until(CTRL_MODE_STOP, 1000);
    /* no steps: the walk is over at its first tick; hold for t_rest_s, damp, exit */
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STOP);
    ck_assert_double_eq_tol(R.c.t_mode_s, R.scn.t_walk_s, 1e-9);
    run_until(CTRL_MODE_DONE, 2000);
    ck_assert(ctrl_done(&R.c));
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert_uint_eq(R.cmd_kp_nonzero + R.cmd_kd_nonzero + R.cmd_tau_over + R.nonfinite, 0);
}
END_TEST

START_TEST(walk_references_reproduce_the_pattern)
{
    unsigned l, n = 0;
    double worst_foot = 0.0, worst_com = 0.0, max_off = 0.0;
    rig_setup(6, 0);
    run_until(CTRL_MODE_WALK, 1000);
    /* every 10th tick of the walk: forward kinematics of the references from their pelvis pose
     * puts the soles at the pattern's feet and the whole-body COM at the pattern's COM (x, y)
     * moved by the legs' dynamics compensation (mbzmp.h); the rig has no IMU, so no torso
     * feedback moves the references */
    while (R.c.mode == CTRL_MODE_WALK) {
        ck_assert_int_eq(rig_tick(), 0);
        if (R.k % 10u != 0u || R.c.mode != CTRL_MODE_WALK) continue;
        for (l = 0; l < STRIDE_NUM_LEGS; l++) {
            kin_leg_frames_t fr;
            double d;
            ck_assert_int_eq(kin_leg_fk(R.rb, (robot_leg_t)l, &R.c.pelvis_ref, &R.c.q_ref_rad[6u * l], &fr), 0);
            d = hypot(hypot(fr.sole.p_m[0] - R.c.pattern.foot[l].x_m, fr.sole.p_m[1] - R.c.pattern.foot[l].y_m),
                      fr.sole.p_m[2] - R.c.pattern.foot[l].z_m);
            if (d > worst_foot) worst_foot = d;
        }
        {
            double com[3], d;
            ck_assert_int_eq(kin_body_com(R.rb, &R.c.pelvis_ref, R.c.q_ref_rad, com), 0);
            d = hypot(com[0] - R.c.pattern.com_m[0] - R.c.mb_off_m[0],
                      com[1] - R.c.pattern.com_m[1] - R.c.mb_off_m[1]);
            if (hypot(R.c.mb_off_m[0], R.c.mb_off_m[1]) > max_off)
                max_off = hypot(R.c.mb_off_m[0], R.c.mb_off_m[1]);
            if (d > worst_com) worst_com = d;
        }
        n++;
    }
    ck_assert_uint_gt(n, 200);
    ck_assert_double_lt(worst_foot, 1e-6);
    ck_assert_double_lt(worst_com, 1e-5);
    ck_assert_uint_eq(R.c.cnt.kin_clamped, 0);
    /* the compensation is on by default and does move the COM reference (centimetres) */
    ck_assert_double_gt(max_off, 1e-3);
    ck_assert_double_lt(max_off, 0.2);
}
END_TEST

START_TEST(silent_drive_latches_damping_within_stale_ticks)
{
    unsigned j;
    uint64_t n;
    hal_can_frame_t *sent;
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_WALK);
    R.silent_from[4] = (int64_t)R.k; /* l_ankle_pitch stops answering from this tick on */
    n = 0;
    while (R.c.mode == CTRL_MODE_WALK && n < 10) {
        ck_assert_int_eq(rig_tick(), 0);
        n++;
    }
    /* the reply to tick k is missed at k+1 .. k+5: damping at the fifth missing one (the
     * default stale_ticks) */
    ck_assert_uint_eq(R.cfg.stale_ticks, 5u);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_uint_le(n, R.cfg.stale_ticks + 1u);
    ck_assert_uint_ge(n, R.cfg.stale_ticks);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_STALE_REPLY);
    ck_assert_int_eq(R.c.fault_joint, 4);
    /* damping frames: kp 0, kd = the table's damping kd, torque 0, on every joint */
    ck_assert_uint_eq(R.n_tx, N_J);
    for (j = 0; j < N_J; j++) {
        const robot_drive_t *d = &R.rb->joint[j].drive;
        raw_cmd_t c;
        sent = &R.tx[j].f;
        ck_assert_int_eq(frame_kind(sent), 0);
        unpack_cmd(sent, &c);
        ck_assert_uint_eq(c.kp, 0);
        ck_assert_uint_eq(c.kd, to_raw(R.rb->damping_kd_Nms_per_rad, d->kd_min, d->kd_max, 12));
        ck_assert_uint_eq(c.t, to_raw(0.0, d->t_min_Nm, d->t_max_Nm, 12));
    }
    /* the latch holds: the drive coming back changes nothing */
    R.silent_from[4] = -1;
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_STALE_REPLY);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    /* and the run still ends with every drive out of motor mode */
    run_until(CTRL_MODE_DONE, 1000);
    for (j = 0; j < N_J; j++) ck_assert_int_eq(R.motor_mode[j], 0);
    ck_assert_uint_eq(R.nonfinite, 0);
}
END_TEST

START_TEST(garbage_is_ignored_and_counted)
{
    hal_can_frame_t g;
    unsigned i;
    ctrl_mode_t before;
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    before = R.c.mode;
    /* 1: an unknown id; 2: a reply id with the wrong length; 3: byte 0 names another drive;
     * 4: a 29-bit id; 5: RTR on a reply id; 6: a reply of a bus-1 drive arriving on bus 0;
     * 7: a SYNC with 3 bytes; 8: an IMU orientation frame of length 2 */
    memset(&g, 0, sizeof g);
    g.id = 0x555; g.len = 8; inject(0, &g);
    pack_reply(&R.rb->joint[0].drive, 0.0, 0.0, 0.0, &g); g.len = 5; inject(0, &g);
    pack_reply(&R.rb->joint[0].drive, 0.0, 0.0, 0.0, &g); g.data[0] = 9; inject(0, &g);
    pack_reply(&R.rb->joint[0].drive, 0.0, 0.0, 0.0, &g); g.flags = HAL_CAN_FLAG_EXT; inject(0, &g);
    pack_reply(&R.rb->joint[0].drive, 0.0, 0.0, 0.0, &g); g.flags = HAL_CAN_FLAG_RTR; inject(0, &g);
    pack_reply(&R.rb->joint[3].drive, 2.0, 0.0, 0.0, &g); inject(0, &g);
    memset(&g, 0, sizeof g); g.id = CTRL_SYNC_ID; g.len = 3; inject(0, &g);
    memset(&g, 0, sizeof g); g.id = R.rb->imu.quat_id; g.len = 2; inject(R.rb->imu.quat_bus, &g);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_uint_eq(R.c.cnt.rx_garbage, 8);
    ck_assert_int_eq(R.c.mode, before);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    /* the misrouted knee reply (2.0 rad) did not reach the knee's state */
    ck_assert_double_lt(fabs(R.c.joint[3].q_rad - R.q[3]), 1e-3);
    /* a burst of random bytes on every bus for 50 ticks: counted, the walk goes on */
    for (i = 0; i < 50; i++) {
        unsigned b;
        for (b = 0; b < STRIDE_MAX_BUSES; b++) {
            unsigned n;
            memset(&g, 0, sizeof g);
            g.id = 0x300u + ((i * 7u + b * 13u) & 0xFFu);
            g.len = (uint8_t)((i + b) % 9u);
            for (n = 0; n < 8; n++) g.data[n] = (uint8_t)(i * 31u + n * 17u + b);
            inject(b, &g);
        }
        ck_assert_int_eq(rig_tick(), 0);
    }
    ck_assert_uint_eq(R.c.cnt.rx_garbage, 8u + 200u);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert(R.c.mode == CTRL_MODE_WALK || R.c.mode == CTRL_MODE_STOP);
    ck_assert_uint_eq(R.nonfinite, 0);
}
END_TEST

/* The IMU falling silent in WALK latches damping imu_stale_ticks after its last frame; an IMU
 * that never speaks latches it imu_stale_ticks after STAND begins; without use_imu a silent IMU
 * is no fault. */
START_TEST(silent_imu_latches_damping)
{
    uint64_t k0, n;
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert(R.c.imu_seen);
    /* the frame the rig sends at tick k reaches the controller at tick k + 1 */
    while (R.k % R.rb->imu.period_ticks != 1u) ck_assert_int_eq(rig_tick(), 0);
    R.imu_silent_from = (int64_t)R.k;
    k0 = R.k; /* the controller's tick k0 saw the last frame */
    n = run_until(CTRL_MODE_DAMPING, 1000);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_IMU_STALE);
    ck_assert_int_eq(R.c.fault_bus, (int)R.rb->imu.quat_bus);
    ck_assert_uint_eq(R.k - k0 - 1u, R.cfg.imu_stale_ticks);
    ck_assert_double_eq(R.c.fault_value, (double)R.cfg.imu_stale_ticks);
    ck_assert_uint_eq(n, R.cfg.imu_stale_ticks + 1u); /* ticks k0 .. k0 + imu_stale_ticks */

    /* never a frame: from the start of STAND */
    rig_setup(4, 0);
    R.imu_silent_from = 0;
    run_until(CTRL_MODE_STAND, 1000);
    k0 = R.k - 1u; /* the tick that entered STAND */
    run_until(CTRL_MODE_DAMPING, 1000);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_IMU_STALE);
    ck_assert_uint_eq(R.k - 1u - k0, R.cfg.imu_stale_ticks);
    ck_assert(!R.c.imu_seen);

    /* use_imu off: the silence is no fault, the walk ends normally */
    rig_setup(4, 0);
    R.cfg.use_imu = 0;
    ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
    R.imu_silent_from = 0;
    run_until(CTRL_MODE_DONE, 20000);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert_int_eq(R.max_mode, CTRL_MODE_STOP);
    ck_assert_str_eq(ctrl_fault_name(CTRL_FAULT_IMU_STALE), "imu-stale");
}
END_TEST

START_TEST(bus_off_latches_damping)
{
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    /* the controller's CAN controller on bus 2 reports bus-off (an error frame) */
    ck_assert_int_eq(hal_membus_inject_error(&R.ep_ctl[2], HAL_CAN_ERR_BUSOFF), 0);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_BUS_OFF);
    ck_assert_int_eq(R.c.fault_bus, 2);
    ck_assert_uint_eq(R.c.cnt.bus_off[2], 1);
    ck_assert_uint_eq(R.c.cnt.rx_garbage, 0);
}
END_TEST

START_TEST(other_error_frames_are_counted_only)
{
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    ck_assert_int_eq(hal_membus_inject_error(&R.ep_ctl[1], HAL_CAN_ERR_WARNING), 0);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert_uint_eq(R.c.cnt.bus_err_frames[1], 1);
    ck_assert_int_eq(ctrl_note_bus_off(&R.c, 7), -EINVAL);
    ck_assert_int_eq(ctrl_note_bus_off(&R.c, 3), 0);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_BUS_OFF);
    ck_assert_int_eq(R.c.fault_bus, 3);
}
END_TEST

START_TEST(joint_past_limit_latches_damping)
{
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    /* the right knee's drive reports hyperextension: -0.2 rad, limit 0 (margin 0.05) */
    R.motor_mode[9] = 0; /* stops following commands */
    R.q[9] = -0.2;
    ck_assert_int_eq(rig_tick(), 0); /* its reply with -0.2 goes out now */
    ck_assert_int_eq(rig_tick(), 0); /* and is seen here */
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_JOINT_LIMIT);
    ck_assert_int_eq(R.c.fault_joint, 9);
    ck_assert_double_eq_tol(R.c.fault_value, -0.2, 1e-3);
}
END_TEST

/* orientation frame of a rotation by angle a about x, hand-packed: int16 big-endian, 32767 = 1 */
static void pack_quat_x(double a, hal_can_frame_t *f)
{
    double q[4] = { cos(a / 2.0), sin(a / 2.0), 0.0, 0.0 };
    unsigned i;
    memset(f, 0, sizeof *f);
    f->id = R.rb->imu.quat_id;
    f->len = 8;
    for (i = 0; i < 4; i++) {
        int16_t r = (int16_t)lround(q[i] * 32767.0);
        uint16_t u = (uint16_t)r;
        f->data[2 * i] = (uint8_t)(u >> 8);
        f->data[2 * i + 1] = (uint8_t)(u & 0xFFu);
    }
}

START_TEST(tilt_past_limit_latches_damping)
{
    hal_can_frame_t f;
    uint64_t n_imu;
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    n_imu = R.c.cnt.rx_imu; /* the rig's upright frames so far */
    pack_quat_x(0.2, &f); /* below the 0.35 rad limit */
    inject(R.rb->imu.quat_bus, &f);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    ck_assert_uint_ge(R.c.cnt.rx_imu, n_imu + 1u);
    ck_assert_double_eq_tol(R.c.tilt_rad, 0.2, 1e-3);
    pack_quat_x(-0.5, &f);
    inject(R.rb->imu.quat_bus, &f);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_TILT);
    ck_assert_double_eq_tol(R.c.fault_value, 0.5, 1e-3);
}
END_TEST

START_TEST(enable_times_out_when_a_drive_never_answers)
{
    uint64_t n;
    unsigned j;
    rig_setup(4, 0);
    R.answers_enter[7] = 0;
    n = run_until(CTRL_MODE_DAMPING, 1000);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_ENABLE_TIMEOUT);
    ck_assert_int_eq(R.c.fault_joint, 7);
    /* the budget is t_enable_s = 20 ms: the fault comes at tick 20 */
    ck_assert_uint_eq(n, 21);
    ck_assert_int_eq(R.max_mode, CTRL_MODE_ENABLE);
    /* every drive was told to enter every tick until then, exactly once a tick */
    for (j = 0; j < N_J; j++) ck_assert_uint_eq(R.enter_seen[j], 20);
    run_until(CTRL_MODE_DONE, 1000);
    for (j = 0; j < N_J; j++) {
        ck_assert_uint_ge(R.exit_seen[j], 1);
        ck_assert_int_eq(R.motor_mode[j], 0);
    }
}
END_TEST

START_TEST(stop_request_goes_through_damping_and_exit)
{
    unsigned j;
    rig_setup(8, 0);
    run_until(CTRL_MODE_WALK, 1000);
    ck_assert_int_eq(rig_tick(), 0);
    ctrl_request_stop(&R.c);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
    run_until(CTRL_MODE_EXIT, 1000);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_EXIT);
    run_until(CTRL_MODE_DONE, 1000);
    ck_assert(ctrl_done(&R.c));
    ck_assert_int_eq(R.max_mode, CTRL_MODE_WALK);
    for (j = 0; j < N_J; j++) ck_assert_int_eq(R.motor_mode[j], 0);
    ck_assert_uint_eq(R.frames_per_tick_bad, 0);
}
END_TEST

START_TEST(stop_before_start_sends_nothing)
{
    rig_setup(4, 0);
    ctrl_request_stop(&R.c);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert(ctrl_done(&R.c));
    ck_assert_uint_eq(R.n_tx, 0);
}
END_TEST

START_TEST(drive_pd_puts_the_gains_on_the_wire)
{
    unsigned j;
    int ff;
    for (ff = 0; ff < 2; ff++) {
        rig_setup(4, 1);
        R.cfg.dyn_ff = ff; /* 0: no feed-forward at all (gravity_ff is 0 too) */
        ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
        run_until(CTRL_MODE_WALK, 1000);
        ck_assert_int_eq(rig_tick(), 0);
        for (j = 0; j < N_J; j++) {
            const robot_joint_t *rj = &R.rb->joint[j];
            double tff = ff ? R.c.tau_ff_Nm[j] : 0.0;
            raw_cmd_t c;
            unpack_cmd(&R.tx[j].f, &c);
            ck_assert_uint_eq(c.kp, to_raw(rj->kp_Nm_per_rad, rj->drive.kp_min, rj->drive.kp_max, 12));
            ck_assert_uint_eq(c.kd, to_raw(rj->kd_Nms_per_rad, rj->drive.kd_min, rj->drive.kd_max, 12));
            ck_assert_uint_eq(c.p, to_raw(R.c.q_ref_rad[j], rj->drive.p_min_rad, rj->drive.p_max_rad, 16));
            if (tff > rj->tau_max_Nm) tff = rj->tau_max_Nm;
            if (tff < -rj->tau_max_Nm) tff = -rj->tau_max_Nm;
            ck_assert_uint_eq(c.t, to_raw(tff, rj->drive.t_min_Nm, rj->drive.t_max_Nm, 12));
            if (!ff) ck_assert_double_eq_tol(R.c.tau_ff_Nm[j], 0.0, 1e-12);
        }
    }
}
END_TEST

START_TEST(firmware_pd_torque_matches_hand_pd)
{
    unsigned j;
    rig_setup(4, 0);
    run_until(CTRL_MODE_WALK, 1000);
    ck_assert_int_eq(rig_tick(), 0);
    /* the torque on the wire is kp (q_ref - q) + kd (qd_ref - qd) + tau_ff, saturated, from the
     * measured state the controller held at this tick */
    for (j = 0; j < N_J; j++) {
        const robot_joint_t *rj = &R.rb->joint[j];
        raw_cmd_t c;
        double tau = rj->kp_Nm_per_rad * (R.c.q_ref_rad[j] - R.c.joint[j].q_rad) +
                     rj->kd_Nms_per_rad * (R.c.qd_ref_rad_s[j] - R.c.joint[j].qd_rad_s) +
                     R.c.tau_ff_Nm[j];
        if (tau > rj->tau_max_Nm) tau = rj->tau_max_Nm;
        if (tau < -rj->tau_max_Nm) tau = -rj->tau_max_Nm;
        unpack_cmd(&R.tx[j].f, &c);
        ck_assert_uint_eq(c.kp, 0);
        ck_assert_uint_eq(c.kd, 0);
        ck_assert_uint_eq(c.t, to_raw(tau, rj->drive.t_min_Nm, rj->drive.t_max_Nm, 12));
    }
}
END_TEST

/* The stand ramp brings the walking posture's gravity torques in with the posture: about zero
 * when STAND begins, and at the first WALK tick the walk's own feed-forward (the inverse
 * dynamics) continues from where the stand's ended, no torque step (the knees carry ~20 Nm). */
START_TEST(feed_forward_continuous_into_the_walk)
{
    unsigned j;
    double last[N_J], first_stand = 0.0, jump = 0.0, knee = 0.0;
    int seen_stand = 0;
    rig_setup(4, 0);
    while (R.c.mode != CTRL_MODE_WALK && R.k < 2000u) {
        ck_assert_int_eq(rig_tick(), 0);
        if (R.c.mode == CTRL_MODE_STAND) {
            if (!seen_stand)
                for (j = 0; j < N_J; j++)
                    if (fabs(R.c.tau_ff_Nm[j]) > first_stand) first_stand = fabs(R.c.tau_ff_Nm[j]);
            seen_stand = 1;
            memcpy(last, R.c.tau_ff_Nm, sizeof last);
        }
    }
    ck_assert(seen_stand);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_WALK);
    for (j = 0; j < N_J; j++) {
        if (fabs(R.c.tau_ff_Nm[j] - last[j]) > jump) jump = fabs(R.c.tau_ff_Nm[j] - last[j]);
        if (fabs(last[j]) > knee && (j % 6u) == 3u) knee = fabs(last[j]);
    }
    ck_assert_double_lt(first_stand, 0.5);
    ck_assert_double_gt(knee, 10.0);
    ck_assert_double_lt(jump, 0.5);
}
END_TEST

/* Long, fast steps (0.3 m at T_s 0.3 s, T_dbl 0.05 s): the compensation offset kinks at the first
 * support change (a Dp spike entering its filter's window), and the feed-forward, which
 * differentiates the reference twice, took that kink as -676 N m at the hip pitch. Over the
 * walk's first 0.6 s (before the swing knee reaches its limit) the hips and knees stay below
 * 400 N m. */
START_TEST(feed_forward_takes_no_spike_of_the_offset)
{
    unsigned j, i;
    double worst = 0.0;
    rig_setup(6, 0);
    R.scn.gait.t_single_s = 0.3;
    R.scn.gait.t_double_s = 0.05;
    for (i = 0; i < 6u; i++) R.scn.steps[i].length_m = 0.3;
    ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
    while (R.c.t_s < R.scn.t_walk_s + 0.6 && R.k < 5000u) {
        ck_assert_int_eq(rig_tick(), 0);
        if (R.c.mode != CTRL_MODE_WALK) continue;
        for (j = 0; j < N_J; j++)
            if ((j % 6u) == 2u || (j % 6u) == 3u) worst = fmax(worst, fabs(R.c.tau_ff_Nm[j]));
    }
    ck_assert_int_eq(R.c.mode, CTRL_MODE_WALK);
    ck_assert_double_lt(worst, 400.0);
}
END_TEST

START_TEST(gravity_feed_forward_goes_on_the_wire)
{
    unsigned j, l;
    double g[N_J];
    rig_setup(0, 1); /* no steps: the pattern is at rest between the feet (no COM acceleration) */
    R.cfg.gravity_ff = 1;
    R.cfg.dyn_ff = 0; /* the gravity model alone */
    ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
    run_until(CTRL_MODE_STOP, 1000);
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STOP);
    /* Standing still, by hand: each foot carries half of 56 kg g at its sole centre, straight
     * under the ankle (feet flat), which is r = 0.3 sin(hip pitch + knee) behind the knee; the
     * shank (4 kg, its COM r / 2 behind) and ankle + foot (6 kg, r behind) hang below it. Knee
     * torque: r (56 g / 2 - 6 g) - 4 g r / 2 (about 0.10 m x 196 N = 20 Nm here). */
    for (l = 0; l < 2; l++) {
        const double gr = 9.80665;
        double r = 0.3 * sin(R.c.q_ref_rad[6u * l + 2u] + R.c.q_ref_rad[6u * l + 3u]);
        double want = fabs(r * (56.0 * gr / 2.0 - 6.0 * gr) - 4.0 * gr * r / 2.0);
        ck_assert_double_gt(want, 10.0);
        ck_assert_double_eq_tol(fabs(R.c.tau_ff_Nm[6u * l + 3u]), want, 0.05);
    }
    /* and the drive gets exactly the gravity model's torque of the reference posture */
    ck_assert_int_eq(kin_gravity_torques(R.rb, &R.c.pelvis_ref, R.c.q_ref_rad, (unsigned)R.c.pattern.support,
                                         R.c.pattern.zmp_m, R.c.pattern.com_acc_mps2, g), 0);
    for (j = 0; j < N_J; j++) {
        const robot_drive_t *d = &R.rb->joint[j].drive;
        raw_cmd_t c;
        unpack_cmd(&R.tx[j].f, &c);
        ck_assert_double_eq_tol(R.c.tau_ff_Nm[j], g[j], 1e-9);
        ck_assert_uint_eq(c.t, to_raw(g[j], d->t_min_Nm, d->t_max_Nm, 12));
    }
}
END_TEST

START_TEST(bad_arguments_change_nothing)
{
    ctrl_frame_t small[4];
    uint32_t n = 99;
    rig_setup(4, 0);
    run_until(CTRL_MODE_STAND, 1000);
    ck_assert_int_eq(ctrl_tick(&R.c, NAN, NULL, 0, R.tx, STRIDE_MAX_TX_PER_TICK, &n), -EINVAL);
    ck_assert_uint_eq(n, 0);
    ck_assert_int_eq(ctrl_tick(&R.c, INFINITY, NULL, 0, R.tx, STRIDE_MAX_TX_PER_TICK, &n), -EINVAL);
    ck_assert_int_eq(ctrl_tick(&R.c, 0.0, NULL, 0, R.tx, STRIDE_MAX_TX_PER_TICK, &n), -EINVAL);
    ck_assert_int_eq(ctrl_tick(&R.c, 10.0, NULL, 3, R.tx, STRIDE_MAX_TX_PER_TICK, &n), -EINVAL);
    ck_assert_int_eq(ctrl_tick(&R.c, 10.0, NULL, 0, small, 4, &n), -ENOSPC);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_STAND);
    ck_assert_uint_eq(R.c.tick, R.k);
    /* the loop carries on as if nothing had happened */
    ck_assert_int_eq(rig_tick(), 0);
    ck_assert_uint_eq(R.n_tx, N_J);
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_NONE);
}
END_TEST

/* A robot table whose knee kp is NaN (joint 3): the drive-PD command for that joint cannot be
 * encoded. ctrl_tick's contract: on an error nothing changes. What the tick must do instead of
 * failing half-way: latch damping (fault "pattern", the joint named) and send every drive its
 * damping frame in that same tick, then go on to exit as after any fault. */
static robot_t nan_kp_robot;

static void rig_nan_kp(int drive_pd)
{
    rig_setup(4, drive_pd);
    nan_kp_robot = *robot_table();
    nan_kp_robot.joint[3].kp_Nm_per_rad = NAN;
    R.rb = &nan_kp_robot;
    ck_assert_int_eq(ctrl_init(&R.c, &R.cfg, R.rb, &R.scn), 0);
}

/* Tick until a fault latches (at most max ticks). A tick that fails must change nothing. */
static void run_until_fault(uint64_t max)
{
    uint64_t n;
    for (n = 0; n < max && R.c.fault == CTRL_FAULT_NONE; n++) {
        uint64_t tick0 = R.c.tick, sat0 = R.c.cnt.tau_saturated;
        ctrl_mode_t m0 = R.c.mode;
        int err = rig_tick();
        if (err) {
            ck_assert_msg(R.c.tick == tick0 && R.c.mode == m0 && R.c.cnt.tau_saturated == sat0,
                          "ctrl_tick returned %d but changed the controller: tick %llu -> %llu, "
                          "mode %s -> %s", err, (unsigned long long)tick0,
                          (unsigned long long)R.c.tick, ctrl_mode_name(m0), ctrl_mode_name(R.c.mode));
            ck_abort_msg("ctrl_tick returned %d in %s", err, ctrl_mode_name(R.c.mode));
        }
    }
}

static void check_damped_by_joint_3(void)
{
    unsigned j;
    ck_assert_int_eq(R.c.fault, CTRL_FAULT_PATTERN);
    ck_assert_int_eq(R.c.fault_joint, 3);
    ck_assert_int_eq(R.c.mode, CTRL_MODE_DAMPING);
    ck_assert_uint_eq(R.n_tx, N_J); /* the lockstep holds in the fault's own tick */
    for (j = 0; j < N_J; j++) {
        const robot_drive_t *d = &R.rb->joint[j].drive; /* frames go out in joint order */
        raw_cmd_t c;
        unpack_cmd(&R.tx[j].f, &c);
        ck_assert_int_eq(frame_kind(&R.tx[j].f), 0);
        ck_assert_uint_eq(c.kp, 0u);
        ck_assert_uint_eq(c.kd, to_raw(R.rb->damping_kd_Nms_per_rad, d->kd_min, d->kd_max, 12));
    }
    /* and the orderly end follows */
    run_until(CTRL_MODE_DONE, 1000);
    ck_assert(ctrl_done(&R.c));
    for (j = 0; j < N_J; j++) ck_assert_uint_gt(R.exit_seen[j], 0u);
}

START_TEST(unencodable_command_damps_in_the_same_tick)
{
    rig_nan_kp(1);
    run_until_fault(1000);
    check_damped_by_joint_3();
}
END_TEST

/* The same table with the firmware PD: pd_torque refuses the NaN gain. That is an error, not a
 * saturation: counted nowhere as one, and the joint is not left limp (tau 0) while the others
 * stand; the controller damps as above. */
START_TEST(pd_error_is_not_a_saturation)
{
    rig_nan_kp(0);
    run_until_fault(1000);
    ck_assert_uint_eq(R.c.cnt.tau_saturated, 0u);
    check_damped_by_joint_3();
}
END_TEST

START_TEST(bad_config_is_refused)
{
    ctrl_t c;
    ctrl_config_t cfg;
    scenario_t s;
    test_scenario(&s, 2);
    ctrl_default_config(&cfg);
    cfg.period_s = 0.0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    ctrl_default_config(&cfg);
    cfg.kp_scale = NAN;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    ctrl_default_config(&cfg);
    cfg.stale_ticks = 0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    ctrl_default_config(&cfg);
    cfg.imu_stale_ticks = 0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    ctrl_default_config(&cfg);
    s.t_walk_s = 0.1; /* before the end of the stand ramp */
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    /* a damping gain that could not go on the wire (every fault ends in damping frames) */
    test_scenario(&s, 4);
    nan_kp_robot = *robot_table();
    nan_kp_robot.damping_kd_Nms_per_rad = NAN;
    ck_assert_int_eq(ctrl_init(&c, &cfg, &nan_kp_robot, &s), -EINVAL);
    nan_kp_robot.damping_kd_Nms_per_rad = -1.0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, &nan_kp_robot, &s), -EINVAL);
    nan_kp_robot.damping_kd_Nms_per_rad = robot_table()->damping_kd_Nms_per_rad;
    ck_assert_int_eq(ctrl_init(&c, &cfg, &nan_kp_robot, &s), 0);
}
END_TEST

/* The torso feedback's default gain comes from the table: 100 x the body's m g l about the hip
 * axes, by hand: paper 20 kg x 9.80665 x 0.2535 m = 49.7197 Nm/rad -> 4971.97; a 17 kg body
 * with its COM 0.30 m up (biped35's) 50.0139 -> 5001.39. A given gain is kept; a table with the
 * body's COM not above the hips has no default, but a given gain works with it. */
static robot_t torso_robot;

START_TEST(torso_gain_from_the_table)
{
    ctrl_t c;
    ctrl_config_t cfg;
    scenario_t s;
    test_scenario(&s, 2);
    ctrl_default_config(&cfg);
    ck_assert(cfg.torso_k < 0.0);
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), 0);
    ck_assert_double_eq_tol(c.cfg.torso_k, 4971.97, 0.01);
    ck_assert_double_eq_tol(ctrl_torso_k_default(robot_table()), 4971.97, 0.01);
    torso_robot = *robot_table();
    torso_robot.body.mass_kg = 17.0;
    torso_robot.body.com_m[2] = 0.30;
    ck_assert_double_eq_tol(ctrl_torso_k_default(&torso_robot), 5001.39, 0.01);
    cfg.torso_k = 1234.0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), 0);
    ck_assert_double_eq_tol(c.cfg.torso_k, 1234.0, 1e-12);
    cfg.torso_k = 0.0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), 0);
    ck_assert_double_eq_tol(c.cfg.torso_k, 0.0, 1e-12);
    cfg.torso_k = NAN;
    ck_assert_int_eq(ctrl_init(&c, &cfg, robot_table(), &s), -EINVAL);
    ck_assert(ctrl_torso_k_default(NULL) < 0.0);
    torso_robot = *robot_table();
    torso_robot.body.com_m[2] = -0.05;
    ck_assert(ctrl_torso_k_default(&torso_robot) < 0.0);
    ctrl_default_config(&cfg);
    ck_assert_int_eq(ctrl_init(&c, &cfg, &torso_robot, &s), -EINVAL);
    cfg.torso_k = 3000.0;
    ck_assert_int_eq(ctrl_init(&c, &cfg, &torso_robot, &s), 0);
    torso_robot.body.com_m[2] = robot_table()->body.com_m[2];
    torso_robot.body.mass_kg = NAN;
    ck_assert(ctrl_torso_k_default(&torso_robot) < 0.0);
}
END_TEST

static Suite *ctrl_suite(void)
{
    Suite *s = suite_create("ctrl");
    TCase *tc = tcase_create("loop");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, full_sequence_frames);
    tcase_add_test(tc, stand_ramp_reaches_walking_posture);
    tcase_add_test(tc, stand_scenario_holds_then_exits);
    tcase_add_test(tc, scenario_pauses_are_in_the_pattern);
    tcase_add_test(tc, walk_references_reproduce_the_pattern);
    tcase_add_test(tc, silent_drive_latches_damping_within_stale_ticks);
    tcase_add_test(tc, garbage_is_ignored_and_counted);
    tcase_add_test(tc, bus_off_latches_damping);
    tcase_add_test(tc, other_error_frames_are_counted_only);
    tcase_add_test(tc, joint_past_limit_latches_damping);
    tcase_add_test(tc, tilt_past_limit_latches_damping);
    tcase_add_test(tc, silent_imu_latches_damping);
    tcase_add_test(tc, enable_times_out_when_a_drive_never_answers);
    tcase_add_test(tc, stop_request_goes_through_damping_and_exit);
    tcase_add_test(tc, stop_before_start_sends_nothing);
    tcase_add_test(tc, drive_pd_puts_the_gains_on_the_wire);
    tcase_add_test(tc, firmware_pd_torque_matches_hand_pd);
    tcase_add_test(tc, unencodable_command_damps_in_the_same_tick);
    tcase_add_test(tc, pd_error_is_not_a_saturation);
    tcase_add_test(tc, gravity_feed_forward_goes_on_the_wire);
    tcase_add_test(tc, feed_forward_continuous_into_the_walk);
    tcase_add_test(tc, feed_forward_takes_no_spike_of_the_offset);
    tcase_add_test(tc, bad_arguments_change_nothing);
    tcase_add_test(tc, bad_config_is_refused);
    tcase_add_test(tc, torso_gain_from_the_table);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(ctrl_suite)
