/* stride — the controller tick (contract in ctrl.h).
 *
 * Choices made here:
 *  - Stand ramp: smoothstep w(s) = s^2 (3 - 2 s), s = (t - t_enable_s) / t_stand_s clamped to
 *    [0, 1]; q_ref = q_start + w (q_walk - q_start), qd_ref its exact derivative. Zero velocity
 *    at both ends, so the ramp starts from rest and hands over to the pattern at rest.
 *  - Walk references: COM tracking of the pattern at t every tick (kin_track_com: pelvis at the
 *    table's stand_pelvis_z_m moved with the pattern's COM height, upright, yawed with the body;
 *    soles at the pattern's feet, yawed and tilted with them (stairs, slopes)); qd_ref is kin_rates_fd's backward difference over one period, clamped
 *    to the joint speed limits (the half-tick lag is far below what the PD notices at 1 kHz).
 *  - Feed-forward torque in WALK and STOP: the reference motion's inverse dynamics by default
 *    (dyn_ff), or the gravity model alone (gravity_ff), or none; the torso feedback adds to
 *    the supporting hips (see ctrl.h). The COM reference carries the legs' dynamics
 *    compensation (mbzmp.h). These are what make the simulated robot walk (the plain 3D-LIPM
 *    COM with PD alone fell within its first steps).
 *  - Torso feedback gain (torso_k < 0): CTRL_TORSO_K_PER_MGL m g l, m the body link's mass, l
 *    its COM's height above the hip axes (the pelvis frame): the torso's own gravity stiffness
 *    about the hips, m g l Nm/rad, times 100, which gives the paper's robot 4972 Nm/rad (the
 *    5000 it walked with; 20 kg, 0.2535 m) and biped35 5001 Nm/rad (17 kg, 0.30 m). Its
 *    orientation is the estimator's filtered one (est.h, orient_tau_s 0.2 s: the IMU's
 *    orientation noise through a first-order low pass at 1 / (2 pi 0.2 s) = 0.8 Hz, the gyro
 *    carrying everything faster): on the IMU's raw frames (0.5 deg sd each, typical.world)
 *    biped35 fell on the straight and circle walks at any gain from 1000 to 5000 Nm/rad.
 *  - Damping: kp 0, kd the robot table's damping_kd, torque 0, position the last measured one.
 *    Sent as such on the wire in either PD mode, so the drive damps on its own if the loop dies.
 */
#include "ctrl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "imu.h"
#include "pd.h"
#include "servo.h"

void ctrl_default_config(ctrl_config_t *cfg)
{
    cfg->period_s = 1e-3;
    cfg->kp_scale = 1.0;
    cfg->kd_scale = 1.0;
    cfg->drive_pd = 0;
    cfg->gravity_ff = 0;
    cfg->dyn_ff = 1;
    cfg->zmp_comp = 1;
    cfg->torso_k = -1.0; /* from the robot table at ctrl_init */
    cfg->use_imu = 1;
    cfg->imu_stale_ticks = 25u;
    cfg->stale_ticks = 5u;
    cfg->limit_margin_rad = 0.05;
    cfg->t_damp_s = 0.5;
    cfg->t_exit_s = 0.2;
    cfg->keep_walking = 0;
    cfg->use_est = 1;
    cfg->use_stab = 0;
    cfg->stab_t_conv_s = 0.15;
    cfg->stab_hip_max_Nm = 0.0;
    cfg->limp_mask = 0u;
    cfg->use_stepadj = 0;
}

static int fin(double x)
{
    return isfinite(x) ? 1 : 0;
}

static int config_ok(const ctrl_config_t *cfg)
{
    return fin(cfg->period_s) && cfg->period_s > 0.0 && fin(cfg->kp_scale) &&
           cfg->kp_scale >= 0.0 && fin(cfg->kd_scale) && cfg->kd_scale >= 0.0 &&
           cfg->stale_ticks >= 1u && cfg->imu_stale_ticks >= 1u && fin(cfg->limit_margin_rad) &&
           cfg->limit_margin_rad >= 0.0 &&
           fin(cfg->t_damp_s) && cfg->t_damp_s >= 0.0 && fin(cfg->t_exit_s) && cfg->t_exit_s > 0.0 &&
           fin(cfg->torso_k) && fin(cfg->stab_t_conv_s) &&
           cfg->stab_t_conv_s > 0.0 && fin(cfg->stab_hip_max_Nm) && cfg->stab_hip_max_Nm >= 0.0 &&
           (cfg->limp_mask >> STRIDE_NUM_JOINTS) == 0u;
}

static int scenario_ok(const scenario_t *s)
{
    return fin(s->t_enable_s) && s->t_enable_s > 0.0 && fin(s->t_stand_s) && s->t_stand_s >= 0.0 &&
           fin(s->t_walk_s) && s->t_walk_s >= s->t_enable_s + s->t_stand_s - 1e-9 &&
           fin(s->t_rest_s) && s->t_rest_s >= 0.0 && s->n_steps <= STRIDE_MAX_STEPS &&
           fin(s->start_x_m) && fin(s->start_y_m) && fin(s->start_yaw_rad);
}

/* ---- pattern -> joint references ------------------------------------------------------------ */

/* Joint angles for the pattern at one instant, and the pelvis pose they go with (may be NULL).
 * 0 or a negative errno (outputs untouched on error). */
static int posture_from_pattern(ctrl_t *c, const gait_sample_t *p, double q[STRIDE_NUM_JOINTS],
                                kin_pose_t *pelvis)
{
    const robot_t *r = c->robot;
    kin_track_target_t tgt;
    kin_track_solution_t sol;
    int err;
    mbzmp_track_target(r, p, c->mb_off_m, &tgt);
    err = kin_track_com(&c->kin, r, &tgt, &sol);
    if (err) return err;
    if (sol.flags & (KIN_FLAG_REACH | KIN_FLAG_LIMIT)) c->cnt.kin_clamped++;
    memcpy(q, sol.q_rad, sizeof sol.q_rad);
    if (pelvis) *pelvis = sol.pelvis;
    return 0;
}

/* ---- frames in ------------------------------------------------------------------------------ */

static int active_mode(ctrl_mode_t m)
{
    return m == CTRL_MODE_STAND || m == CTRL_MODE_WALK || m == CTRL_MODE_STOP;
}

static void latch(ctrl_t *c, ctrl_fault_t f, int joint, int bus, double value);

static void rx_error_frame(ctrl_t *c, const ctrl_frame_t *fr)
{
    c->cnt.rx_err_frames++;
    if (fr->bus < STRIDE_MAX_BUSES) c->cnt.bus_err_frames[fr->bus]++;
    if ((fr->f.id & HAL_CAN_ERR_BUSOFF) != 0u) {
        if (fr->bus < STRIDE_MAX_BUSES) c->cnt.bus_off[fr->bus]++;
        if (c->mode == CTRL_MODE_ENABLE || active_mode(c->mode))
            latch(c, CTRL_FAULT_BUS_OFF, -1, (int)fr->bus, 0.0);
    }
}

/* 1 if the frame was an IMU frame (good or bad), 0 if it is not one. */
static int rx_imu(ctrl_t *c, const ctrl_frame_t *fr)
{
    imu_quat_t q;
    double w[3];
    int k = imu_decode(&c->robot->imu, fr->bus, &fr->f, &q, w, NULL);
    if (k == -ENOENT) return 0;
    if (k == IMU_FRAME_QUAT) {
        if (!fin(q.w) || !fin(q.x) || !fin(q.y) || !fin(q.z)) {
            c->cnt.rx_nonfinite++;
            return 1;
        }
        c->imu_quat[0] = q.w;
        c->imu_quat[1] = q.x;
        c->imu_quat[2] = q.y;
        c->imu_quat[3] = q.z;
        c->tilt_rad = imu_tilt_rad(&q);
        c->imu_seen = 1u;
        c->imu_age_ticks = 0u;
        c->cnt.rx_imu++;
    } else if (k == IMU_FRAME_RATE) {
        if (!fin(w[0]) || !fin(w[1]) || !fin(w[2])) {
            c->cnt.rx_nonfinite++;
            return 1;
        }
        memcpy(c->imu_rate_rad_s, w, sizeof w);
        c->cnt.rx_imu++;
    } else {
        c->cnt.rx_garbage++;
    }
    return 1;
}

static void rx_frame(ctrl_t *c, const ctrl_frame_t *fr)
{
    servo_reply_t rep;
    int j;
    c->cnt.rx_frames++;
    if ((fr->f.flags & HAL_CAN_FLAG_ERR) != 0u) {
        rx_error_frame(c, fr);
        return;
    }
    if (fr->f.id == CTRL_SYNC_ID && (fr->f.flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR)) == 0u &&
        fr->f.len == 1u) {
        c->cnt.rx_sync++;
        return;
    }
    if (c->cfg.use_imu && (fr->f.id == c->robot->imu.quat_id || fr->f.id == c->robot->imu.rate_id) &&
        rx_imu(c, fr))
        return;
    j = servo_decode_reply_checked(c->robot, fr->bus, &fr->f, &rep, NULL); /* ctrl_init checked */
    if (j < 0 || j >= (int)STRIDE_NUM_JOINTS) {
        c->cnt.rx_garbage++;
        return;
    }
    if (!fin(rep.p_rad) || !fin(rep.v_rad_s) || !fin(rep.t_Nm)) {
        c->cnt.rx_nonfinite++;
        return;
    }
    c->cnt.rx_replies++;
    {
        ctrl_joint_t *js = &c->joint[j];
        js->q_rad = rep.p_rad;
        js->qd_rad_s = rep.v_rad_s;
        js->tau_Nm = rep.t_Nm;
        js->age_ticks = 0u;
        js->seen = 1u;
        if (c->mode == CTRL_MODE_ENABLE || c->mode == CTRL_MODE_EXIT) js->answered = 1u;
    }
}

/* ---- mode machine ---------------------------------------------------------------------------- */

static void enter_mode(ctrl_t *c, ctrl_mode_t m)
{
    unsigned j;
    c->mode = m;
    c->t_mode_s = c->t_s;
    /* the IMU's silence counts from the first mode that needs it, unless it has spoken */
    if (m == CTRL_MODE_STAND && !c->imu_seen) c->imu_age_ticks = 0u;
    if (m == CTRL_MODE_ENABLE || m == CTRL_MODE_EXIT)
        for (j = 0; j < STRIDE_NUM_JOINTS; j++) c->joint[j].answered = 0u;
}

static void latch(ctrl_t *c, ctrl_fault_t f, int joint, int bus, double value)
{
    if (c->fault != CTRL_FAULT_NONE) return;
    c->fault = f;
    c->fault_joint = joint;
    c->fault_bus = bus;
    c->fault_value = value;
    c->fault_t_s = c->t_s;
    if (c->mode != CTRL_MODE_DAMPING && c->mode != CTRL_MODE_EXIT && c->mode != CTRL_MODE_DONE)
        enter_mode(c, CTRL_MODE_DAMPING);
}

static int all_answered(const ctrl_t *c, int *first_missing)
{
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!c->joint[j].answered) {
            if (first_missing) *first_missing = (int)j;
            return 0;
        }
    }
    return 1;
}

/* Stale replies, joint limits, the torso tilt, the IMU's silence. */
static void safety(ctrl_t *c)
{
    const robot_t *r = c->robot;
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS && c->fault == CTRL_FAULT_NONE; j++) {
        const ctrl_joint_t *js = &c->joint[j];
        const robot_joint_t *rj = &r->joint[j];
        if (js->age_ticks > 0u) c->cnt.stale_joint_ticks++;
        if (js->age_ticks >= c->cfg.stale_ticks) {
            latch(c, CTRL_FAULT_STALE_REPLY, (int)j, (int)rj->drive.bus, (double)js->age_ticks);
        } else if (js->q_rad < rj->q_min_rad - c->cfg.limit_margin_rad ||
                   js->q_rad > rj->q_max_rad + c->cfg.limit_margin_rad) {
            latch(c, CTRL_FAULT_JOINT_LIMIT, (int)j, (int)rj->drive.bus, js->q_rad);
        }
    }
    if (c->fault == CTRL_FAULT_NONE && c->cfg.use_imu && c->imu_seen &&
        c->tilt_rad > r->tilt_limit_rad)
        latch(c, CTRL_FAULT_TILT, -1, (int)r->imu.quat_bus, c->tilt_rad);
    if (c->fault == CTRL_FAULT_NONE && c->cfg.use_imu && c->imu_age_ticks >= c->cfg.imu_stale_ticks)
        latch(c, CTRL_FAULT_IMU_STALE, -1, (int)r->imu.quat_bus, (double)c->imu_age_ticks);
}

/* References for STAND: the smoothstep ramp. */
static void stand_refs(ctrl_t *c)
{
    const double ts = c->scn.t_stand_s;
    double s, w, dw;
    unsigned j;
    if (ts > 0.0) {
        s = (c->t_s - c->scn.t_enable_s) / ts;
        if (s < 0.0) s = 0.0;
        if (s > 1.0) s = 1.0;
        w = s * s * (3.0 - 2.0 * s);
        dw = 6.0 * s * (1.0 - s) / ts;
    } else {
        s = c->t_s >= c->scn.t_enable_s ? 1.0 : 0.0;
        w = s;
        dw = 0.0;
    }
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const double d = c->q_walk_rad[j] - c->q_start_rad[j];
        c->q_ref_rad[j] = c->q_start_rad[j] + w * d;
        c->q_plan_rad[j] = c->q_ref_rad[j]; /* the pattern's first qd_ref differences from here */
        c->qd_ref_rad_s[j] = dw * d;
        /* the walking posture's gravity torques come in with the posture, so the walk's
         * feed-forward starts where the stand's ends (no torque step at t_walk) */
        c->tau_ff_Nm[j] = (c->cfg.dyn_ff || c->cfg.gravity_ff) ? w * c->tau_stand_ff_Nm[j] : 0.0;
    }
    c->have_ref = 1u;
}

/* Torso roll and pitch (rad, ZYX angles) for the torso feedback: the estimator's filtered
 * orientation (est.h: the gyro's rate, pulled towards the IMU's orientation with orient_tau_s)
 * when it has one, else the last IMU orientation frame as it came. */
static void torso_roll_pitch(const ctrl_t *c, double *roll, double *pitch)
{
    const double *q = c->cfg.use_est && c->est.valid && c->est.q_ok ? c->est.q_f : c->imu_quat;
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double sp = 2.0 * (w * y - z * x);
    *roll = atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
    *pitch = asin(sp > 1.0 ? 1.0 : (sp < -1.0 ? -1.0 : sp));
}

/* The feed-forward torques of the reference (pelvis, q) at this tick: the inverse dynamics of
 * the reference motion, link accelerations from the reference link COMs CTRL_ID_STEP ticks
 * apart (zero until there are enough of them). 0 or a negative errno. */
static int dynamics_ff(ctrl_t *c, const kin_pose_t *pelvis, const double q[STRIDE_NUM_JOINTS],
                       const gait_sample_t *p, const double zmp[2],
                       double tau[STRIDE_NUM_JOINTS])
{
    invdyn_posture_t ps; /* one set of leg frames serves the link COMs and the joint frames */
    invdyn_links_t acc;
    double h = (double)CTRL_ID_STEP * c->cfg.period_s;
    unsigned i, a;
    /* (pelvis, q) is the tracker's solution of this tick: its frames, no FK */
    int err = kin_tracker_fk(&c->kin, c->robot, pelvis, q, ps.leg);
    if (err) return err;
    err = invdyn_posture_from_frames(c->robot, pelvis, ps.leg, &ps);
    if (err) return err;
    if (c->id_n >= 2u * CTRL_ID_STEP) {
        const uint32_t n1 = (c->id_n - CTRL_ID_STEP) % CTRL_ID_HIST,
                       n2 = (c->id_n - 2u * CTRL_ID_STEP) % CTRL_ID_HIST;
        const invdyn_links_t *p1 = &c->id_pos[n1], *p2 = &c->id_pos[n2];
        double excess[3] = {0.0, 0.0, 0.0};
        for (a = 0; a < 2u; a++) {
            /* the offset's acceleration beyond the limit, taken out of every link's (a shift
             * of the whole body, to first order) */
            double ao = (c->mb_off_m[a] - 2.0 * c->id_off_m[n1][a] + c->id_off_m[n2][a]) / (h * h);
            if (ao > CTRL_ID_OFF_ACC_MPS2) excess[a] = ao - CTRL_ID_OFF_ACC_MPS2;
            if (ao < -CTRL_ID_OFF_ACC_MPS2) excess[a] = ao + CTRL_ID_OFF_ACC_MPS2;
        }
        for (i = 0; i < INVDYN_LINKS; i++)
            for (a = 0; a < 3u; a++)
                acc.v[i][a] = (ps.com_m.v[i][a] - 2.0 * p1->v[i][a] + p2->v[i][a]) / (h * h) -
                              excess[a];
    } else {
        memset(&acc, 0, sizeof acc);
    }
    c->id_pos[c->id_n % CTRL_ID_HIST] = ps.com_m;
    c->id_off_m[c->id_n % CTRL_ID_HIST][0] = c->mb_off_m[0];
    c->id_off_m[c->id_n % CTRL_ID_HIST][1] = c->mb_off_m[1];
    c->id_n++;
    return invdyn_torques_posture(c->robot, &ps, &acc, (unsigned)p->support, zmp, tau);
}

/* The stabiliser's ZMP for the pattern p (the previous tick's estimate against the COM
 * reference, stab.h) into zmp; zmp untouched and the output cleared when it cannot act. */
static void stabilise(ctrl_t *c, const gait_sample_t *p, double zmp[2])
{
    double c_ref[2], v_ref[2];
    unsigned a;
    if (!c->cfg.use_stab || !c->cfg.use_est || !c->est.valid) {
        memset(&c->stab_out, 0, sizeof c->stab_out);
        return;
    }
    for (a = 0; a < 2u; a++) {
        c_ref[a] = p->com_m[a] + c->mb_off_m[a];
        v_ref[a] = p->com_vel_mps[a] + (c->mb_off_m[a] - c->mb_off_prev_m[a]) / c->cfg.period_s;
    }
    if (stab_update(&c->stab, c->est.com_m, c->est.com_vel_mps, c_ref, v_ref, p, &c->stab_out))
        return; /* a non-finite estimate: the pattern's ZMP (the output says so) */
    zmp[0] = c->stab_out.zmp_m[0];
    zmp[1] = c->stab_out.zmp_m[1];
}

/* Step adjustment (stepadj.h) at the tick's pattern sample p: the previous tick's estimate
 * less the compensation's offset is the measured state in the pattern's terms; after a re-plan
 * p is sampled again. 0 or the gait's error. */
static int step_adjust(ctrl_t *c, gait_sample_t *p)
{
    double cm[2], vm[2];
    unsigned a;
    int r;
    if (!c->cfg.use_stepadj || !c->cfg.use_est || !c->est.valid) return 0;
    for (a = 0; a < 2u; a++) {
        cm[a] = c->est.com_m[a] - c->mb_off_m[a];
        vm[a] = c->est.com_vel_mps[a] - (c->mb_off_m[a] - c->mb_off_prev_m[a]) / c->cfg.period_s;
    }
    r = stepadj_update(&c->stepadj, &c->gait, p, cm, vm);
    if (r < 0) return 0; /* a non-finite or absurd estimate: the pattern goes on unchanged */
    if (r == 0) return 0;
    if (c->cfg.zmp_comp && mbzmp_replanned(&c->mb)) c->cnt.zmp_comp_errors++;
    return gait_sample(&c->gait, c->t_s, p);
}

/* The stabiliser's hip strategy: the torso's wanted rate of angular momentum (world x, y) from
 * the supporting hips (shared), turned into the body's heading; a hip's torque turns the torso
 * the other way (the torso feedback's sign). */
static void stab_hips(ctrl_t *c, const gait_sample_t *p)
{
    const double cs = cos(p->body_yaw_rad), sn = sin(p->body_yaw_rad);
    const double lx = cs * c->stab_out.ldot_Nm[0] + sn * c->stab_out.ldot_Nm[1];
    const double ly = -sn * c->stab_out.ldot_Nm[0] + cs * c->stab_out.ldot_Nm[1];
    const double share = p->support == GAIT_DOUBLE ? 0.5 : 1.0;
    unsigned l;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        int swing = (p->support == GAIT_LEFT && l == (unsigned)ROBOT_RIGHT) ||
                    (p->support == GAIT_RIGHT && l == (unsigned)ROBOT_LEFT);
        if (swing) continue;
        c->tau_ff_Nm[robot_joint_index((robot_leg_t)l, ROBOT_HIP_ROLL)] -= share * lx;
        c->tau_ff_Nm[robot_joint_index((robot_leg_t)l, ROBOT_HIP_PITCH)] -= share * ly;
    }
}

/* The legs' compensation at t (mbzmp.h), blended in over the first 0.3 s of the walk (the stand
 * ramp ends on the uncompensated posture); the last tick's offset kept for the stabiliser's
 * reference velocity. */
static void comp_offset(ctrl_t *c)
{
    c->mb_off_prev_m[0] = c->mb_off_m[0];
    c->mb_off_prev_m[1] = c->mb_off_m[1];
    if (c->cfg.zmp_comp) {
        double off[2], u = (c->t_s - c->scn.t_walk_s) / 0.3;
        mbzmp_offset(&c->mb, c->t_s, off);
        u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
        u = u * u * (3.0 - 2.0 * u);
        c->mb_off_m[0] = u * off[0];
        c->mb_off_m[1] = u * off[1];
    }
}

/* COM tracking of the pattern p: the pelvis and the twelve angles q. 0, the kinematics' error,
 * or -EDOM for a non-finite angle. */
static int track(ctrl_t *c, const gait_sample_t *p, double q[STRIDE_NUM_JOINTS],
                 kin_pose_t *pelvis)
{
    unsigned j;
    int err = posture_from_pattern(c, p, q, pelvis);
    if (err) return err;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (!fin(q[j])) return -EDOM;
    return 0;
}

/* The joint rate reference: the backward difference from the last tick's angles to q (zero on
 * the first reference), q kept for the next. 0 or kin_rates_fd's error. */
static int rate_refs(ctrl_t *c, const double q[STRIDE_NUM_JOINTS])
{
    if (c->have_ref) {
        unsigned flags = 0u;
        int err = kin_rates_fd(c->robot, c->q_plan_rad, q, c->cfg.period_s, c->qd_ref_rad_s,
                               &flags, NULL);
        if (err) return err;
        if (flags & KIN_FLAG_RATE) c->cnt.rate_clamped++;
    } else {
        memset(c->qd_ref_rad_s, 0, sizeof c->qd_ref_rad_s);
    }
    memcpy(c->q_plan_rad, q, sizeof c->q_plan_rad);
    return 0;
}

/* The feed-forward of the reference (pelvis, q) with the ground force at zmp: the inverse
 * dynamics (dyn_ff), the gravity model (gravity_ff) or none, into tau_ff_Nm. 0, the model's
 * error, or -EDOM for a non-finite torque. */
static int feed_forward(ctrl_t *c, const kin_pose_t *pelvis, const double q[STRIDE_NUM_JOINTS],
                        const gait_sample_t *p, const double zmp[2])
{
    double g[STRIDE_NUM_JOINTS];
    unsigned j;
    int err;
    memset(c->tau_ff_Nm, 0, sizeof c->tau_ff_Nm);
    if (!c->cfg.dyn_ff && !c->cfg.gravity_ff) return 0;
    if (c->cfg.dyn_ff)
        err = dynamics_ff(c, pelvis, q, p, zmp, g);
    else
        err = kin_gravity_torques(c->robot, pelvis, q, (unsigned)p->support, zmp,
                                  p->com_acc_mps2, g);
    if (err) return err;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (!fin(g[j])) return -EDOM;
    memcpy(c->tau_ff_Nm, g, sizeof g);
    return 0;
}

/* Torso feedback: the supporting hips stand the torso back up (both of them in double
 * support): a torso rolled or pitched by theta (the filtered orientation, torso_roll_pitch)
 * gets torso_k theta from each supporting hip. */
static void torso_feedback(ctrl_t *c, const gait_sample_t *p)
{
    double roll, pitch;
    unsigned l;
    if (!(c->cfg.torso_k > 0.0 && c->cfg.use_imu && c->imu_seen)) return;
    torso_roll_pitch(c, &roll, &pitch);
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        int swing = (p->support == GAIT_LEFT && l == (unsigned)ROBOT_RIGHT) ||
                    (p->support == GAIT_RIGHT && l == (unsigned)ROBOT_LEFT);
        if (swing) continue;
        c->tau_ff_Nm[robot_joint_index((robot_leg_t)l, ROBOT_HIP_ROLL)] += c->cfg.torso_k * roll;
        c->tau_ff_Nm[robot_joint_index((robot_leg_t)l, ROBOT_HIP_PITCH)] += c->cfg.torso_k * pitch;
    }
}

/* References for WALK and STOP, in the tick's order (DESIGN.md section 5): the pattern at t,
 * the legs' compensation, the stabiliser's ZMP, COM tracking and IK, the rate reference, the
 * feed-forward, the torso feedback and the stabiliser's hips. 0 or the gait's / kinematics'
 * error (the references then stay the last tick's). */
static int walk_refs(ctrl_t *c)
{
    double zmp[2];
    gait_sample_t p;
    double q[STRIDE_NUM_JOINTS];
    kin_pose_t pelvis;
    int err = gait_sample(&c->gait, c->t_s, &p);
    if (err) return err;
    comp_offset(c);
    err = step_adjust(c, &p);
    if (err) return err;
    zmp[0] = p.zmp_m[0];
    zmp[1] = p.zmp_m[1];
    stabilise(c, &p, zmp);
    err = track(c, &p, q, &pelvis);
    if (err) return err;
    err = rate_refs(c, q);
    if (err) return err;
    err = feed_forward(c, &pelvis, q, &p, zmp);
    if (err) return err;
    torso_feedback(c, &p);
    if (c->stab_out.flags & STAB_FLAG_HIP) stab_hips(c, &p);
    memcpy(c->q_ref_rad, q, sizeof q);
    c->pelvis_ref = pelvis;
    c->have_ref = 1u;
    c->pattern = p;
    c->pattern_valid = 1u;
    if (p.walking) c->walk_moved = 1u;
    return 0;
}

static void advance_mode(ctrl_t *c)
{
    int missing = -1;
    if (c->stop_requested) {
        if (c->mode == CTRL_MODE_DISABLED) {
            enter_mode(c, CTRL_MODE_DONE);
            return;
        }
        if (c->mode == CTRL_MODE_ENABLE || active_mode(c->mode)) enter_mode(c, CTRL_MODE_DAMPING);
    }
    switch (c->mode) {
    case CTRL_MODE_DISABLED:
        enter_mode(c, CTRL_MODE_ENABLE);
        break;
    case CTRL_MODE_ENABLE:
        if (all_answered(c, &missing)) {
            unsigned j;
            for (j = 0; j < STRIDE_NUM_JOINTS; j++) c->q_start_rad[j] = c->joint[j].q_rad;
            enter_mode(c, CTRL_MODE_STAND);
            c->have_ref = 0u;
        } else if (c->t_s >= c->scn.t_enable_s - 1e-9) {
            latch(c, CTRL_FAULT_ENABLE_TIMEOUT, missing,
                  (int)c->robot->joint[missing].drive.bus, c->t_s);
        }
        break;
    case CTRL_MODE_STAND:
        if (c->t_s >= c->scn.t_walk_s - 1e-9) enter_mode(c, CTRL_MODE_WALK);
        break;
    case CTRL_MODE_WALK:
        break; /* the end of the walk is seen in walk_refs' sample, after this */
    case CTRL_MODE_STOP:
        if (c->t_s - c->t_mode_s >= c->scn.t_rest_s - 1e-9) enter_mode(c, CTRL_MODE_DAMPING);
        break;
    case CTRL_MODE_DAMPING:
        if (c->t_s - c->t_mode_s >= c->cfg.t_damp_s - 1e-9) enter_mode(c, CTRL_MODE_EXIT);
        break;
    case CTRL_MODE_EXIT:
        if (all_answered(c, NULL)) {
            enter_mode(c, CTRL_MODE_DONE);
        } else if (c->t_s - c->t_mode_s >= c->cfg.t_exit_s - 1e-9) {
            unsigned j;
            for (j = 0; j < STRIDE_NUM_JOINTS; j++)
                if (!c->joint[j].answered) c->cnt.exit_unconfirmed++;
            enter_mode(c, CTRL_MODE_DONE);
        }
        break;
    case CTRL_MODE_DONE:
        break;
    }
}

/* The state estimate from this tick's measurements (STAND, WALK, STOP): a missing reply holds
 * it (est.h), the IMU's orientation when it is used and has spoken. */
static void estimate(ctrl_t *c)
{
    double q[STRIDE_NUM_JOINTS], tau[STRIDE_NUM_JOINTS];
    int fresh = 1;
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        q[j] = c->joint[j].q_rad;
        tau[j] = c->joint[j].tau_Nm;
        if (c->joint[j].age_ticks > 0u) fresh = 0;
    }
    if (c->mode == CTRL_MODE_STAND) est_pin(&c->est); /* the feet where the pattern starts */
    (void)est_update(&c->est, c->robot, fresh ? q : NULL, tau,
                     c->cfg.use_imu && c->imu_seen ? c->imu_quat : NULL,
                     c->cfg.use_imu && c->imu_seen ? c->imu_rate_rad_s : NULL,
                     c->mode == CTRL_MODE_STAND ? &c->pattern_start : &c->pattern);
}

/* ---- frames out ------------------------------------------------------------------------------ */

static int emit(ctrl_t *c, unsigned j, const servo_cmd_t *cmd, servo_msg_kind_t special,
                ctrl_frame_t *out)
{
    const robot_drive_t *d = &c->robot->joint[j].drive;
    unsigned clamped = 0u;
    int err;
    out->bus = d->bus;
    if (cmd == NULL) {
        err = servo_encode_special(d, special, &out->f);
    } else {
        err = servo_encode_cmd_checked(d, cmd, &out->f, &clamped); /* ctrl_init checked */
        if (clamped) c->cnt.tx_clamped++;
    }
    return err; /* counted in tx_frames by emit_all, once the whole tick's frames are made */
}

/* Command for joint j from the references (the PD in firmware or in the drive). 0, or the PD's
 * error (a gain or a state it refuses: nothing is written). */
static int control_cmd(ctrl_t *c, unsigned j, servo_cmd_t *cmd)
{
    const robot_joint_t *rj = &c->robot->joint[j];
    const ctrl_joint_t *js = &c->joint[j];
    pd_gains_t g;
    double tau;
    if ((c->cfg.limp_mask >> j) & 1u) { /* bring-up: this joint limp, its drive in motor mode */
        cmd->p_rad = js->q_rad;
        cmd->v_rad_s = 0.0;
        cmd->kp_Nm_per_rad = 0.0;
        cmd->kd_Nms_per_rad = 0.0;
        cmd->t_Nm = 0.0;
        c->tau_cmd_Nm[j] = 0.0;
        return 0;
    }
    g.kp_Nm_per_rad = c->kp_Nm_per_rad[j];
    g.kd_Nms_per_rad = c->kd_Nms_per_rad[j];
    g.tau_max_Nm = rj->tau_max_Nm;
    cmd->p_rad = c->q_ref_rad[j];
    cmd->v_rad_s = c->qd_ref_rad_s[j];
    if (c->cfg.drive_pd) {
        tau = c->tau_ff_Nm[j];
        if (tau > rj->tau_max_Nm) tau = rj->tau_max_Nm;
        if (tau < -rj->tau_max_Nm) tau = -rj->tau_max_Nm;
        cmd->kp_Nm_per_rad = g.kp_Nm_per_rad;
        cmd->kd_Nms_per_rad = g.kd_Nms_per_rad;
    } else {
        int sat = PD_OK;
        int err = pd_torque(&g, c->q_ref_rad[j], c->qd_ref_rad_s[j], js->q_rad, js->qd_rad_s,
                            c->tau_ff_Nm[j], &tau, &sat);
        if (err) return err;
        if (sat != PD_OK) c->cnt.tau_saturated++;
        cmd->kp_Nm_per_rad = 0.0;
        cmd->kd_Nms_per_rad = 0.0;
    }
    c->tau_cmd_Nm[j] = tau;
    cmd->t_Nm = tau;
    return 0;
}

/* This tick's frame to every drive, in joint order, into tx. 0, or the error of the first joint
 * whose command could not be computed or encoded: *bad_joint names it and *n_tx is left alone
 * (the caller damps; frames already written to tx are overwritten then). */
static int emit_all(ctrl_t *c, ctrl_frame_t *tx, uint32_t *n_tx, int *bad_joint)
{
    unsigned j;
    uint32_t n = 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        servo_cmd_t cmd;
        int err = 0;
        switch (c->mode) {
        case CTRL_MODE_ENABLE:
            err = emit(c, j, NULL, SERVO_MSG_ENTER, &tx[n]);
            break;
        case CTRL_MODE_EXIT:
            err = emit(c, j, NULL, SERVO_MSG_EXIT, &tx[n]);
            break;
        case CTRL_MODE_STAND:
        case CTRL_MODE_WALK:
        case CTRL_MODE_STOP:
            err = control_cmd(c, j, &cmd);
            if (!err) err = emit(c, j, &cmd, SERVO_MSG_CMD, &tx[n]);
            break;
        case CTRL_MODE_DAMPING:
            cmd.p_rad = c->joint[j].q_rad;
            cmd.v_rad_s = 0.0;
            cmd.kp_Nm_per_rad = 0.0;
            cmd.kd_Nms_per_rad = c->robot->damping_kd_Nms_per_rad;
            cmd.t_Nm = 0.0;
            c->tau_cmd_Nm[j] = 0.0;
            err = emit(c, j, &cmd, SERVO_MSG_CMD, &tx[n]);
            break;
        case CTRL_MODE_DISABLED:
        case CTRL_MODE_DONE:
            *n_tx = 0;
            return 0;
        }
        if (err) {
            *bad_joint = (int)j;
            return err;
        }
        n++;
    }
    *n_tx = n;
    c->cnt.tx_frames += n;
    return 0;
}

/* ---- one tick, in its order (ctrl.h, DESIGN.md section 5) ------------------------------------ */

/* The tick's state from what came in: time, every joint's and the IMU's age one tick older,
 * then each received frame (replies, IMU, SYNC, errors). */
static void receive(ctrl_t *c, double t_s, const ctrl_frame_t *rx, uint32_t n_rx)
{
    uint32_t i;
    unsigned j;
    c->t_s = t_s;
    c->tick++;
    c->cnt.ticks++;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (c->joint[j].age_ticks < UINT32_MAX) c->joint[j].age_ticks++;
    if (c->imu_age_ticks < UINT32_MAX) c->imu_age_ticks++;
    for (i = 0; i < n_rx; i++) rx_frame(c, &rx[i]);
}

/* The compensation's look-ahead sample (mbzmp_update), from MBZMP_AHEAD_S before the walk. */
static void look_ahead(ctrl_t *c)
{
    if (c->cfg.zmp_comp && c->t_s >= c->scn.t_walk_s - MBZMP_AHEAD_S) {
        int err = mbzmp_update(&c->mb, c->t_s);
        if (err) c->cnt.zmp_comp_errors++;
    }
}

/* The mode's references: the stand ramp, or the walk's (a failure latches the pattern fault;
 * the pattern come to rest after the walk moves to STOP). */
static void references(ctrl_t *c)
{
    int err;
    if (c->mode == CTRL_MODE_STAND) stand_refs(c);
    if (c->mode != CTRL_MODE_WALK && c->mode != CTRL_MODE_STOP) return;
    err = walk_refs(c);
    if (err) {
        latch(c, CTRL_FAULT_PATTERN, -1, -1, (double)err);
    } else if (c->mode == CTRL_MODE_WALK && !c->pattern.walking &&
               (c->walk_moved || (c->scn.n_steps == 0u && !c->cfg.keep_walking)) &&
               c->walk_stopped) {
        enter_mode(c, CTRL_MODE_STOP);
    }
}

/* The tick's frames into tx. A joint's command that cannot be computed or encoded (a gain of
 * the robot table the PD or the codec refuses) latches the pattern fault, and every drive gets
 * its damping frame now: the tick has already advanced, so it is not an error of ctrl_tick's.
 * Damping frames always encode (ctrl_init checked the profiles and the damping gain; the
 * measured positions are finite), so the second pass cannot fail. */
static int frames_out(ctrl_t *c, ctrl_frame_t *tx, uint32_t *n_tx)
{
    int bad_joint = -1;
    int err = emit_all(c, tx, n_tx, &bad_joint);
    if (err) {
        latch(c, CTRL_FAULT_PATTERN, bad_joint, (int)c->robot->joint[bad_joint].drive.bus,
              (double)err);
        err = emit_all(c, tx, n_tx, &bad_joint);
    }
    return err;
}

/* ---- API ------------------------------------------------------------------------------------- */

/* The pattern of the scenario: the generator started at t_walk_s, every step and pause queued,
 * the stop after them (unless keep_walking). 0 or the generator's error. */
static int init_pattern(ctrl_t *c, const ctrl_config_t *cfg, const scenario_t *scn)
{
    int err = gait_init(&c->gait, &scn->gait, scn->start_x_m, scn->start_y_m, scn->start_yaw_rad,
                        scn->t_walk_s);
    if (err) return err;
    err = scenario_queue_steps(scn, &c->gait);
    if (err) return err;
    if (!cfg->keep_walking) {
        err = gait_stop(&c->gait);
        if (err) return err;
        c->walk_stopped = 1u;
    }
    return 0;
}

/* The estimator (when used) and the stabiliser with their defaults and the configured
 * stabiliser gains. 0 or their error. */
static int init_est_stab(ctrl_t *c, const ctrl_config_t *cfg, const robot_t *robot,
                         const scenario_t *scn)
{
    stab_config_t sc;
    stepadj_config_t ac;
    int err;
    err = stepadj_default_config(&ac, &scn->gait);
    if (!err) err = stepadj_init(&c->stepadj, &ac, &scn->gait);
    if (err) return err;
    if (cfg->use_est) {
        est_config_t ec;
        err = est_default_config(&ec, robot, cfg->period_s, scn->gait.z_c_m);
        if (!err) err = est_init(&c->est, &ec);
        if (err) return err;
    }
    err = stab_default_config(&sc, &scn->gait, robot->total_mass_kg);
    if (err) return err;
    sc.t_conv_s = cfg->stab_t_conv_s;
    sc.hip_max_Nm = cfg->stab_hip_max_Nm;
    return stab_init(&c->stab, &sc);
}

/* The walking posture of the pattern's start p (the stand ramp's goal and the first
 * reference), its gravity torques at rest, and the gains. 0, the kinematics' error, or -EDOM
 * for a non-finite angle. */
static int init_posture(ctrl_t *c, const ctrl_config_t *cfg, const robot_t *robot,
                        const gait_sample_t *p)
{
    /* at rest at t_walk: both feet down, the ground force at the pattern's ZMP */
    const double still[3] = {0.0, 0.0, 0.0};
    unsigned j;
    int err = posture_from_pattern(c, p, c->q_walk_rad, &c->pelvis_ref);
    if (err) return err;
    err = kin_gravity_torques(robot, &c->pelvis_ref, c->q_walk_rad, (unsigned)p->support, p->zmp_m,
                              still, c->tau_stand_ff_Nm);
    if (err) return err;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!fin(c->q_walk_rad[j])) return -EDOM;
        c->kp_Nm_per_rad[j] = robot->joint[j].kp_Nm_per_rad * cfg->kp_scale;
        c->kd_Nms_per_rad[j] = robot->joint[j].kd_Nms_per_rad * cfg->kd_scale;
        c->q_ref_rad[j] = c->q_walk_rad[j];
        c->q_plan_rad[j] = c->q_walk_rad[j];
    }
    return 0;
}

double ctrl_torso_k_default(const robot_t *robot)
{
    double l_m;
    if (robot == NULL) return -1.0;
    l_m = robot->body.com_m[2] - robot->hip_offset_m[0][2];
    if (!fin(robot->body.mass_kg) || !fin(l_m) || robot->body.mass_kg <= 0.0 || l_m <= 0.0)
        return -1.0;
    return CTRL_TORSO_K_PER_MGL * robot->body.mass_kg * STRIDE_GRAVITY_MPS2 * l_m;
}

int ctrl_init(ctrl_t *c, const ctrl_config_t *cfg, const robot_t *robot, const scenario_t *scn)
{
    gait_sample_t p;
    double torso_k;
    unsigned j;
    int err;
    if (c == NULL || cfg == NULL || robot == NULL || scn == NULL) return -EINVAL;
    if (!config_ok(cfg) || !scenario_ok(scn)) return -EINVAL;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (servo_profile_check(&robot->joint[j].drive) != 0 || servo_joint_check(&robot->joint[j]) != 0)
            return -EINVAL;
    if (!fin(robot->damping_kd_Nms_per_rad) || robot->damping_kd_Nms_per_rad < 0.0) return -EINVAL;
    torso_k = cfg->torso_k < 0.0 ? ctrl_torso_k_default(robot) : cfg->torso_k;
    if (!fin(torso_k) || torso_k < 0.0) return -EINVAL;

    memset(c, 0, sizeof *c);
    c->cfg = *cfg;
    c->cfg.torso_k = torso_k;
    c->robot = robot;
    c->scn = *scn;
    c->mode = CTRL_MODE_DISABLED;
    c->fault = CTRL_FAULT_NONE;
    c->fault_joint = -1;
    c->fault_bus = -1;
    c->imu_quat[0] = 1.0;

    err = kin_tracker_init(&c->kin, robot);
    if (err) return err;
    err = init_pattern(c, cfg, scn);
    if (err) return err;
    err = mbzmp_init(&c->mb, robot, &c->gait, scn->t_walk_s);
    if (err) return err;
    err = gait_sample(&c->gait, scn->t_walk_s, &p);
    if (err) return err;
    c->pattern_start = p;
    err = init_est_stab(c, cfg, robot, scn);
    if (err) return err;
    return init_posture(c, cfg, robot, &p);
}

int ctrl_tick(ctrl_t *c, double t_s, const ctrl_frame_t *rx, uint32_t n_rx, ctrl_frame_t *tx,
              uint32_t max_tx, uint32_t *n_tx)
{
    if (n_tx != NULL) *n_tx = 0;
    if (c == NULL || n_tx == NULL || tx == NULL || (rx == NULL && n_rx > 0u)) return -EINVAL;
    if (!fin(t_s) || (c->tick > 0u && t_s < c->t_s)) return -EINVAL;
    if (max_tx < STRIDE_NUM_JOINTS) return -ENOSPC;

    receive(c, t_s, rx, n_rx);
    advance_mode(c);
    look_ahead(c);
    if (active_mode(c->mode)) safety(c);
    references(c);
    if (c->cfg.use_est && active_mode(c->mode)) estimate(c);
    return frames_out(c, tx, n_tx);
}

int ctrl_push_steps(ctrl_t *c, const gait_step_cmd_t *steps, uint32_t n, uint32_t *n_queued)
{
    uint32_t i;
    if (n_queued) *n_queued = 0;
    if (!c->cfg.keep_walking || c->walk_stopped) return -EPERM;
    if (c->mode == CTRL_MODE_DAMPING || c->mode == CTRL_MODE_EXIT || c->mode == CTRL_MODE_DONE)
        return -ESHUTDOWN;
    if (c->mode != CTRL_MODE_WALK) return -EAGAIN;
    for (i = 0; i < n; i++) {
        int err = gait_push(&c->gait, &steps[i]);
        if (err) return err;
        if (n_queued) *n_queued = i + 1u;
    }
    /* At rest the walk starts now, not where the compensation's look-ahead has sampled the rest
     * up to (MBZMP_AHEAD_S ahead): the look-ahead gives up those samples and catches up. */
    if (c->cfg.zmp_comp && n > 0u) {
        double t_r;
        if (gait_restart_at(&c->gait, c->t_s, &t_r) == 0 && mbzmp_rewind(&c->mb, t_r) != 0)
            c->cnt.zmp_comp_errors++;
    }
    return 0;
}

int ctrl_walk_stop(ctrl_t *c)
{
    int err;
    if (c->mode == CTRL_MODE_DAMPING || c->mode == CTRL_MODE_EXIT || c->mode == CTRL_MODE_DONE)
        return -ESHUTDOWN;
    if (c->walk_stopped) return 0;
    err = gait_stop(&c->gait);
    if (err) return err;
    c->walk_stopped = 1u;
    return 0;
}

void ctrl_request_stop(ctrl_t *c)
{
    c->stop_requested = 1;
}

void ctrl_damp(ctrl_t *c)
{
    if (c->mode == CTRL_MODE_ENABLE || active_mode(c->mode))
        latch(c, CTRL_FAULT_REQUESTED, -1, -1, 0.0);
}

int ctrl_note_bus_off(ctrl_t *c, unsigned bus)
{
    if (bus >= STRIDE_MAX_BUSES) return -EINVAL;
    c->cnt.bus_off[bus]++;
    if (c->mode == CTRL_MODE_ENABLE || active_mode(c->mode))
        latch(c, CTRL_FAULT_BUS_OFF, -1, (int)bus, 0.0);
    return 0;
}

const char *ctrl_mode_name(ctrl_mode_t m)
{
    switch (m) {
    case CTRL_MODE_DISABLED: return "disabled";
    case CTRL_MODE_ENABLE: return "enable";
    case CTRL_MODE_STAND: return "stand";
    case CTRL_MODE_WALK: return "walk";
    case CTRL_MODE_STOP: return "stop";
    case CTRL_MODE_DAMPING: return "damping";
    case CTRL_MODE_EXIT: return "exit";
    case CTRL_MODE_DONE: return "done";
    }
    return "unknown";
}

const char *ctrl_fault_name(ctrl_fault_t f)
{
    switch (f) {
    case CTRL_FAULT_NONE: return "none";
    case CTRL_FAULT_STALE_REPLY: return "stale-reply";
    case CTRL_FAULT_BUS_OFF: return "bus-off";
    case CTRL_FAULT_JOINT_LIMIT: return "joint-limit";
    case CTRL_FAULT_TILT: return "tilt";
    case CTRL_FAULT_ENABLE_TIMEOUT: return "enable-timeout";
    case CTRL_FAULT_PATTERN: return "pattern";
    case CTRL_FAULT_REQUESTED: return "requested";
    case CTRL_FAULT_IMU_STALE: return "imu-stale";
    }
    return "unknown";
}

int ctrl_done(const ctrl_t *c)
{
    return c->mode == CTRL_MODE_DONE;
}
