/* stride simulator — the time master and the run's measurements (see sim.h). */
#include "sim.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "imu.h"
#include "servo.h"
#include "sim_footsep.h"

#define SIM_PI 3.14159265358979323846
#define ALL_DRIVES ((1u << STRIDE_NUM_JOINTS) - 1u)

void sim_default_config(sim_config_t *c)
{
    memset(c, 0, sizeof *c);
    c->period_s = 0.001;
    c->substeps = 1;
    c->watchdog_ticks = 50;
    c->n_buses = STRIDE_MAX_BUSES;
    c->footsep = 1;
}

static double wrap_pi(double a)
{
    while (a > SIM_PI) a -= 2.0 * SIM_PI;
    while (a < -SIM_PI) a += 2.0 * SIM_PI;
    return a;
}

static int plan_pattern(sim_t *s)
{
    const scenario_t *scn = &s->scn;
    int err = gait_init(&s->gait, &scn->gait, scn->start_x_m, scn->start_y_m, scn->start_yaw_rad,
                        scn->t_walk_s);
    return err ? err : scenario_queue(scn, &s->gait);
}

int sim_init(sim_t *s, const sim_config_t *cfg, const robot_t *r, const scenario_t *scn)
{
    if (!s || !cfg || !r || !scn) return -EINVAL;
    if (!isfinite(cfg->period_s) || !(cfg->period_s > 0.0) || cfg->period_s > 0.02 ||
        cfg->substeps < 1 || cfg->substeps > 100 || cfg->watchdog_ticks < 1 ||
        cfg->n_buses < 1 || cfg->n_buses > STRIDE_MAX_BUSES || cfg->n_snap > SIM_MAX_SNAPSHOTS)
        return -EINVAL;
    memset(s, 0, sizeof *s);
    s->push.bad = -1;
    s->r = r;
    s->cfg = *cfg;
    s->scn = *scn;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        int err = sim_drive_init(&s->drive[j], r, j, cfg->watchdog_ticks);
        if (!err && cfg->wf)
            err = sim_drive_set_err(&s->drive[j], &cfg->wf->drive[j], cfg->period_s / (double)cfg->substeps,
                                    cfg->period_s);
        if (err) return err;
    }
    {
        int err = sim_canfault_init(&s->canf, cfg->wf, r, cfg->period_s);
        if (err) return err;
    }
    sim_world_params_t wp;
    sim_world_default_params(r, &wp);
    wp.substep_s = cfg->period_s / (double)cfg->substeps;
    wp.x_m = scn->start_x_m;
    wp.y_m = scn->start_y_m;
    wp.yaw_rad = scn->start_yaw_rad;
    wp.harness = 1;
    wp.wf = cfg->wf;
    int err = sim_world_create(&s->world, r, &wp);
    if (err) return err;
    s->m.pattern_ok = plan_pattern(s) == 0;

    sim_world_truth(&s->world, &s->truth);
    err = sim_pushes_init(&s->push, cfg->wf, &s->gait, s->m.pattern_ok, scn->t_walk_s, wp.substep_s);
    if (!err) err = sim_sensors_init(&s->sens, cfg->wf, r, cfg->period_s, &s->truth);
    if (err) {
        sim_world_destroy(&s->world);
        return err;
    }
    sim_world_joints(&s->world, s->q_rad, s->qd_rad_s);
    memcpy(s->m.start_pelvis_m, s->truth.pelvis_m, sizeof s->m.start_pelvis_m);
    memcpy(s->m.final_pelvis_m, s->truth.pelvis_m, sizeof s->m.final_pelvis_m);
    s->m.start_yaw_rad = s->m.final_yaw_rad = s->m.last_yaw_rad = s->truth.pelvis_yaw_rad;
    s->m.yaw_unwrapped_rad = s->truth.pelvis_yaw_rad;
    s->m.pelvis_z_min_m = s->truth.pelvis_m[2];
    s->m.foot_sep_min_m = INFINITY;
    s->m.damping_t_s = -1.0;
    s->m.walk_end_t_s = -1.0;
    s->m.release_t_s = -1.0;
    s->m.first_touch_body = -1;
    s->m.first_touch_t_s = -1.0;
    s->m.first_edge_leg = -1;
    s->m.first_edge_t_s = -1.0;
    s->foot_sep_m = NAN;
    {
        double com_xy[2] = {scn->start_x_m, scn->start_y_m};
        gait_sample_t p0;
        if (s->m.pattern_ok && gait_sample(&s->gait, scn->t_walk_s, &p0) == 0) {
            com_xy[0] = p0.com_m[0];
            com_xy[1] = p0.com_m[1];
        }
        s->m.stand_target_ok = sim_world_stand_target(r, s->truth.sole_m, scn->start_yaw_rad, com_xy,
                                                      r->stand_pelvis_z_m, s->m.stand_target_m) == 0;
        if (!s->m.stand_target_ok) {
            s->m.stand_target_m[0] = scn->start_x_m;
            s->m.stand_target_m[1] = scn->start_y_m;
            s->m.stand_target_m[2] = r->stand_pelvis_z_m;
        }
    }
    return 0;
}

void sim_free(sim_t *s)
{
    if (s) sim_world_destroy(&s->world);
}

double sim_time_s(const sim_t *s)
{
    return (double)s->tick * s->cfg.period_s;
}

/* Hand frame f to drive j now (it is the drive's frame for this tick). */
static int deliver(sim_t *s, unsigned j, const hal_can_frame_t *f)
{
    sim_drive_t *d = &s->drive[j];
    int err = sim_drive_rx(d, f, s->q_rad[j]);
    if (err) {
        s->m.frames_bad++;
        return err;
    }
    s->started = 1;
    s->got_mask |= 1u << j;
    if (d->motor_mode) s->entered[j] = 1;
    /* a damping command: kp 0 and kd > 0 (the controller's end of run, or a fault) */
    if (d->last_kind == (int)SERVO_MSG_CMD && d->rx_cmd.kp_Nm_per_rad < 1e-9 && d->rx_cmd.kd_Nms_per_rad > 1e-9 &&
        s->m.damping_t_s < 0.0)
        s->m.damping_t_s = sim_time_s(s);
    return 0;
}

int sim_rx(sim_t *s, unsigned bus, const hal_can_frame_t *f)
{
    s->m.frames_rx++;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        const robot_drive_t *p = s->drive[j].prof;
        if (p->bus != bus || f->id != p->cmd_id || (f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_ERR)) != 0)
            continue;
        if (s->got_mask & (1u << j)) { /* the drive has this tick's frame: keep it for the next */
            servo_drive_msg_t m;
            if (servo_drive_decode(p, f, &m) != 0) {
                s->m.frames_bad++;
                return -EINVAL;
            }
            if (s->n_early[j] >= SIM_MAX_EARLY) {
                s->m.frames_early_dropped++;
                return -ENOSPC;
            }
            s->early[j][s->n_early[j]++] = *f;
            s->m.frames_early++;
            return 0;
        }
        return deliver(s, j, f);
    }
    s->m.frames_foreign++;
    return -ENOENT;
}

int sim_ready(const sim_t *s)
{
    return s->got_mask == ALL_DRIVES;
}

int sim_all_exited(const sim_t *s)
{
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (!s->entered[j] || (s->drive[j].motor_mode && !sim_drive_silent(&s->drive[j]))) return 0;
    return 1;
}

void sim_sync_frame(sim_t *s, sim_frame_t *out)
{
    memset(out, 0, sizeof *out);
    out->bus = 0;
    out->f.id = SIM_SYNC_ID;
    out->f.len = 1;
    out->f.data[0] = s->sync_counter;
    s->m.frames_tx++;
}

static int truth_finite(const sim_t *s)
{
    const sim_truth_t *t = &s->truth;
    for (int i = 0; i < 3; ++i)
        if (!isfinite(t->pelvis_m[i]) || !isfinite(t->com_m[i]) || !isfinite(t->com_vel_mps[i]))
            return 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (!isfinite(s->q_rad[j]) || !isfinite(s->qd_rad_s[j]) || !isfinite(s->drive[j].tau_Nm))
            return 0;
    return isfinite(t->tilt_rad);
}

static void take_snapshot(sim_t *s, double t)
{
    unsigned i = s->n_snap_taken;
    sim_world_boxes(&s->world, s->snap[i]);
    sim_world_foot_boxes(&s->world, &s->snap[i][SIM_NUM_BODIES]);
    s->snap_taken_t_s[i] = t;
    s->n_snap_taken++;
}

/* Judge a stance (sim.h): on its tread or not. */
static void stance_judge(const sim_t *s, sim_touchdown_t *st)
{
    const robot_t *r = s->r;
    uint64_t m = st->terrain_mask;
    const double *p = st->patch_m;
    double hx = 0.5 * r->foot_length_m + SIM_SOLE_TOL_M, hy = 0.5 * r->foot_width_m + SIM_SOLE_TOL_M;
    st->tread = -1;
    if (m && !(m & (m - 1u))) {
        st->tread = 0;
        while (!(m & 1u)) {
            m >>= 1;
            st->tread++;
        }
    }
    st->on_tread = st->loaded && st->tread >= 0 && st->overhang_max_m < SIM_OVERHANG_TOL_M &&
                   st->edge_max == 0 && p[0] >= -hx && p[1] <= hx && p[2] >= -hy && p[3] <= hy;
}

static void stance_close(sim_t *s, unsigned l, double t)
{
    sim_touchdown_t *st = &s->stance[l];
    s->stance_open[l] = 0;
    if (!st->loaded) return; /* a touch, not a landing */
    st->end_t_s = t;
    stance_judge(s, st);
    s->td_count++;
    if (st->on_tread) s->td_on_tread++;
    if (st->overhang_max_m > s->td_overhang_max_m) s->td_overhang_max_m = st->overhang_max_m;
    if (s->n_td < SIM_MAX_TOUCHDOWNS) s->td[s->n_td++] = *st;
}

/* Touchdowns and the feet's terrain collisions of this tick (before damping). */
static void track_feet(sim_t *s, double ts)
{
    const sim_truth_t *t = &s->truth;
    sim_metrics_t *m = &s->m;
    int edge = 0;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        const sim_foot_patch_t *fp = &t->patch[l];
        int contact = t->foot_contact[l] > 0;
        if (fp->n_edge > 0 && !edge) {
            edge = 1;
            m->sole_edge_ticks++;
            if (m->first_edge_leg < 0) {
                m->first_edge_leg = (int)l;
                m->first_edge_t_s = ts;
            }
        }
        if (!s->stance_open[l]) {
            if (contact && s->off_ticks[l] >= SIM_LIFT_TICKS && m->release_t_s >= 0.0) {
                sim_touchdown_t *st = &s->stance[l];
                memset(st, 0, sizeof *st);
                st->leg = l;
                st->t_s = ts;
                st->end_t_s = -1.0;
                st->tread = -1;
                s->stance_open[l] = 1;
            }
        } else if (!contact && s->off_ticks[l] + 1u >= SIM_LIFT_TICKS) {
            stance_close(s, l, ts);
        }
        s->off_ticks[l] = contact ? 0u : s->off_ticks[l] + 1u;
        if (!s->stance_open[l] || !contact) continue;
        sim_touchdown_t *st = &s->stance[l];
        const double *f = t->foot_force_N[l];
        double fn = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        if (fn < SIM_LOADED_SHARE * t->mass_kg * STRIDE_GRAVITY_MPS2) continue;
        st->loaded = 1;
        st->terrain_mask |= fp->terrain_mask;
        if (fp->overhang_m > st->overhang_max_m) st->overhang_max_m = fp->overhang_m;
        if (fp->n_edge > st->edge_max) st->edge_max = fp->n_edge;
        if (fn > st->force_max_N) {
            st->force_max_N = fn;
            memcpy(st->patch_m, fp->patch_m, sizeof st->patch_m);
            memcpy(st->sole_m, t->sole_m[l], sizeof st->sole_m);
        }
    }
}

unsigned sim_touchdowns(const sim_t *s, unsigned *on_tread, double *overhang_max_m)
{
    uint64_t n = s->td_count, ok = s->td_on_tread;
    double oh = s->td_overhang_max_m;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        if (!s->stance_open[l] || !s->stance[l].loaded) continue;
        sim_touchdown_t st = s->stance[l];
        stance_judge(s, &st);
        n++;
        if (st.on_tread) ok++;
        if (st.overhang_max_m > oh) oh = st.overhang_max_m;
    }
    if (on_tread) *on_tread = (unsigned)ok;
    if (overhang_max_m) *overhang_max_m = oh;
    return (unsigned)n;
}

int sim_touchdown(const sim_t *s, unsigned i, sim_touchdown_t *out)
{
    if (i < s->n_td) {
        *out = s->td[i];
        return 0;
    }
    if (i < s->td_count) return -ENOENT;
    unsigned k = (unsigned)(i - s->td_count);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        if (!s->stance_open[l] || !s->stance[l].loaded) continue;
        if (k-- == 0) {
            *out = s->stance[l];
            stance_judge(s, out);
            return 0;
        }
    }
    return -ENOENT;
}

static void measure(sim_t *s)
{
    sim_metrics_t *m = &s->m;
    const sim_truth_t *t = &s->truth;
    double ts = sim_time_s(s);
    if (!truth_finite(s)) {
        m->nan_ticks++;
        return;
    }
    /* foot clearance */
    if (s->cfg.footsep) {
        sim_box_t fb[STRIDE_NUM_LEGS];
        double sep;
        sim_world_foot_boxes(&s->world, fb);
        int err = s->cfg.footsep == 2 ? sim_footsep_ccd(&fb[0], &fb[1], 1e-5, &sep)
                                      : sim_footsep(&fb[0], &fb[1], 1e-5, &sep);
        if (err == 0) {
            s->foot_sep_m = sep;
            if (m->damping_t_s < 0.0) {
                if (sep < m->foot_sep_min_m) m->foot_sep_min_m = sep;
                if (sep <= 0.0) m->foot_collisions++;
            }
        }
    }
    /* the pattern at the same instant */
    int have_pattern = 0;
    if (m->pattern_ok && ts >= s->scn.t_walk_s) {
        have_pattern = gait_sample(&s->gait, ts, &s->pattern) == 0;
        if (have_pattern) {
            if (s->pattern.walking) m->walk_moved = 1;
            else if ((m->walk_moved || s->scn.n_steps == 0) && m->walk_end_t_s < 0.0)
                m->walk_end_t_s = ts;
        }
    }
    /* snapshots */
    while (s->n_snap_taken < s->cfg.n_snap && ts >= s->cfg.snap_t_s[s->n_snap_taken])
        take_snapshot(s, ts);
    /* a body other than the feet touching the ground (counted through damping: a fall) */
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        if (t->link_contact[b] <= 0) continue;
        m->body_touch_ticks++;
        if (m->first_touch_body < 0) {
            m->first_touch_body = (int)b;
            m->first_touch_t_s = ts;
        }
        break;
    }

    double yaw = t->pelvis_yaw_rad;
    m->yaw_unwrapped_rad += wrap_pi(yaw - m->last_yaw_rad);
    m->last_yaw_rad = yaw;
    if (m->damping_t_s >= 0.0) { /* the run's end (or a fault): stop measuring */
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l)
            if (s->stance_open[l]) stance_close(s, l, ts);
        return;
    }
    track_feet(s, ts);

    memcpy(m->final_pelvis_m, t->pelvis_m, sizeof m->final_pelvis_m);
    m->final_yaw_rad = yaw;
    if (!m->walk_pose_ok && ts >= s->scn.t_walk_s) {
        memcpy(m->walk_pelvis_m, t->pelvis_m, sizeof m->walk_pelvis_m);
        m->walk_yaw_rad = yaw;
        m->walk_pose_ok = 1;
    }
    if (t->pelvis_m[2] < m->pelvis_z_min_m) m->pelvis_z_min_m = t->pelvis_m[2];
    if (t->tilt_rad > m->tilt_max_rad) m->tilt_max_rad = t->tilt_rad;

    double t_ramp_end = s->scn.t_enable_s + s->scn.t_stand_s;
    int stand_window = ts >= t_ramp_end + 0.5 && (s->scn.n_steps == 0 || ts <= s->scn.t_walk_s);
    if (stand_window) {
        double d[3] = {t->pelvis_m[0] - m->stand_target_m[0], t->pelvis_m[1] - m->stand_target_m[1],
                       t->pelvis_m[2] - m->stand_target_m[2]};
        double e = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (e > m->stand_err_max_m) m->stand_err_max_m = e;
        m->stand_n++;
        m->fz_sum_N += t->foot_force_N[0][2] + t->foot_force_N[1][2];
        m->fz_n++;
    }
    int track_window = have_pattern && (m->walk_end_t_s < 0.0 || ts <= m->walk_end_t_s + s->scn.t_rest_s);
    s->track_now = track_window;
    if (track_window) {
        double d[3];
        for (int i = 0; i < 3; ++i) d[i] = t->com_m[i] - s->pattern.com_m[i];
        double e2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        m->com_sq_sum += e2;
        m->com_xy_sq_sum += d[0] * d[0] + d[1] * d[1];
        if (sqrt(e2) > m->com_err_max_m) m->com_err_max_m = sqrt(e2);
        m->com_n++;
        for (int i = 0; i < 2; ++i) {
            m->end_com_m[i] = t->com_m[i];
            m->end_pattern_com_m[i] = s->pattern.com_m[i];
        }
    }
}

int sim_step(sim_t *s, sim_frame_t out[SIM_MAX_OUT], unsigned *n)
{
    *n = 0;
    if (s->got_mask != ALL_DRIVES) {
        s->m.lockstep_misses++;
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
            if (!(s->got_mask & (1u << j))) s->m.drive_frames_missing++;
    }
    /* release the harness once every drive runs and has a command (never the world file's) */
    if (s->world.harness_on && !(s->cfg.wf && s->cfg.wf->harness_lift_m > 0.0)) {
        int all = 1;
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
            if (!s->drive[j].motor_mode || !s->drive[j].have_cmd) all = 0;
        if (all) {
            sim_world_release(&s->world);
            s->m.release_t_s = sim_time_s(s);
        }
    }
    double tau[STRIDE_NUM_JOINTS];
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) sim_drive_begin_tick(&s->drive[j]);
    for (unsigned k = 0; k < s->cfg.substeps; ++k) {
        sim_world_joints(&s->world, s->q_rad, s->qd_rad_s);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
            tau[j] = sim_drive_torque(&s->drive[j], s->q_rad[j], s->qd_rad_s[j]);
        sim_pushes_substep(&s->push, &s->world, s->tick * s->cfg.substeps + k);
        sim_world_step(&s->world, tau);
    }
    sim_pushes_end_tick(&s->push);
    s->tick++;
    s->m.ticks = s->tick;
    s->truth_prev = s->truth;
    s->track_prev = s->track_now;
    s->track_now = 0;
    sim_world_joints(&s->world, s->q_rad, s->qd_rad_s);
    sim_world_truth(&s->world, &s->truth);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) sim_drive_end_tick(&s->drive[j]);
    measure(s);

    /* replies */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        sim_frame_t *o = &out[*n];
        memset(o, 0, sizeof *o);
        double q_meas = sim_sensors_encoder(&s->sens, j, s->q_rad[j]);
        if (sim_drive_reply(&s->drive[j], q_meas, s->qd_rad_s[j], &o->f) == 1) {
            o->bus = s->drive[j].prof->bus;
            (*n)++;
            if (s->drive[j].imp.e.duplicate) { /* the second drive set to this id answers too */
                out[*n] = *o;
                (*n)++;
            }
        }
    }
    /* IMU, every period_ticks (counted from the controller's first tick; sim_sensor.h) */
    const robot_imu_t *imu = &s->r->imu;
    sim_imu_sample_t is;
    if (sim_sensors_imu(&s->sens, s->tick, &s->truth, &is)) {
        imu_quat_t q = {is.quat[0], is.quat[1], is.quat[2], is.quat[3]};
        const double *wb = is.rate_rad_s;
        memset(&out[*n], 0, sizeof out[0]);
        if (imu_encode_quat(imu->quat_id, &q, &out[*n].f) == 0) {
            out[*n].bus = imu->quat_bus;
            (*n)++;
        }
        memset(&out[*n], 0, sizeof out[0]);
        if (imu_encode_rate(imu->rate_id, wb, &out[*n].f, NULL) == 0) {
            out[*n].bus = imu->rate_bus;
            (*n)++;
        }
    }
    s->got_mask = 0;
    /* frames the controller sent ahead become the next tick's */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        if (s->n_early[j] == 0) continue;
        hal_can_frame_t f = s->early[j][0];
        memmove(&s->early[j][0], &s->early[j][1], sizeof s->early[j][0] * (s->n_early[j] - 1u));
        s->n_early[j]--;
        (void)deliver(s, j, &f);
    }
    s->m.frames_tx += *n;
    if (s->got_mask == ALL_DRIVES) {
        s->m.sync_skipped++;
    } else {
        s->sync_counter++; /* the counter counts ticks: one more per SYNC after a step */
        sim_sync_frame(s, &out[*n]);
        (*n)++;
    }
    if (s->canf.on) { /* the controller's lane of the CAN faults */
        sim_frame_t made[SIM_MAX_OUT];
        memcpy(made, out, sizeof made[0] * *n);
        *n = sim_canfault_pass(&s->canf, SIM_CF_TO_CTRL, s->tick - 1u, made, *n, out, SIM_MAX_OUT);
    }
    s->m.watchdog_trips = s->m.tau_saturated = s->m.rx_off = 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        s->m.watchdog_trips += s->drive[j].st.watchdog_trips;
        s->m.tau_saturated += s->drive[j].st.tau_saturated;
        s->m.rx_off += s->drive[j].st.rx_off;
    }
    return 0;
}

/* The ground truth at controller time t_s: this tick's or the one before it (NULL: neither,
 * or not tracked then). */
static const sim_truth_t *truth_at(const sim_t *s, double t_s)
{
    const double P = s->cfg.period_s, now = sim_time_s(s);
    if (fabs(t_s - now) < 0.5 * P) return s->track_now ? &s->truth : NULL;
    if (s->tick > 0u && fabs(t_s - (now - P)) < 0.5 * P) return s->track_prev ? &s->truth_prev : NULL;
    return NULL;
}

int sim_note_estimate(sim_t *s, double t_s, const double com_m[3], const double vel_mps[3])
{
    sim_metrics_t *m = &s->m;
    s->est_valid = 0;
    for (int i = 0; i < 3; ++i)
        if (!isfinite(com_m[i]) || !isfinite(vel_mps[i])) {
            m->nan_ticks++;
            return -EINVAL;
        }
    const sim_truth_t *t = truth_at(s, t_s);
    if (!t) return -ERANGE;
    double e = hypot(com_m[0] - t->com_m[0], com_m[1] - t->com_m[1]);
    double ev = hypot(vel_mps[0] - t->com_vel_mps[0], vel_mps[1] - t->com_vel_mps[1]);
    m->est_sq_sum += e * e;
    m->est_vel_sq_sum += ev * ev;
    if (e > m->est_max_m) m->est_max_m = e;
    if (ev > m->est_vel_max_mps) m->est_vel_max_mps = ev;
    m->est_n++;
    s->est_valid = 1;
    s->est_t_s = t_s;
    for (int i = 0; i < 3; ++i) {
        s->est_com_m[i] = com_m[i];
        s->est_vel_mps[i] = vel_mps[i];
    }
    s->est_com_err_m = e;
    s->est_vel_err_mps = ev;
    return 0;
}

int sim_note_command(sim_t *s, double t_s, const double com_m[2])
{
    if (!isfinite(com_m[0]) || !isfinite(com_m[1])) return -EINVAL;
    const sim_truth_t *t = truth_at(s, t_s);
    if (!t) return -ERANGE;
    double dx = com_m[0] - t->com_m[0], dy = com_m[1] - t->com_m[1];
    s->m.cmd_sq_sum += dx * dx + dy * dy;
    s->m.cmd_n++;
    return 0;
}

/* ---- outputs ------------------------------------------------------------------------------ */
static double closure_m(const sim_metrics_t *m)
{
    return hypot(m->final_pelvis_m[0] - m->start_pelvis_m[0], m->final_pelvis_m[1] - m->start_pelvis_m[1]);
}

static double com_rms(const sim_metrics_t *m)
{
    return m->com_n ? sqrt(m->com_sq_sum / (double)m->com_n) : -1.0;
}

static double num(double v)
{
    return isfinite(v) ? v : -1.0;
}

void sim_summary(const sim_t *s, char *buf, size_t n)
{
    const sim_metrics_t *m = &s->m;
    char est[128] = "";
    if (m->est_n)
        snprintf(est, sizeof est, "est COM rms %.4f max %.4f m vel rms %.3f max %.3f m/s  ",
                 sqrt(m->est_sq_sum / (double)m->est_n), m->est_max_m,
                 sqrt(m->est_vel_sq_sum / (double)m->est_n), m->est_vel_max_mps);
    snprintf(buf, n,
             "walksim: scenario %s  %.3f s  pelvis %+.3f %+.3f m yaw %+.1f deg (vs start)  "
             "closure %.3f m %.1f deg  COM rms %.4f m  min foot sep %.4f m  min pelvis z %.3f m  "
             "max tilt %.1f deg  %slockstep misses %llu  NaN %llu",
             s->scn.name, sim_time_s(s), m->final_pelvis_m[0] - m->start_pelvis_m[0],
             m->final_pelvis_m[1] - m->start_pelvis_m[1],
             wrap_pi(m->final_yaw_rad - m->start_yaw_rad) * 180.0 / SIM_PI, closure_m(m),
             fabs(wrap_pi(m->final_yaw_rad - m->start_yaw_rad)) * 180.0 / SIM_PI, num(com_rms(m)),
             num(m->foot_sep_min_m), m->pelvis_z_min_m, m->tilt_max_rad * 180.0 / SIM_PI, est,
             (unsigned long long)m->lockstep_misses, (unsigned long long)m->nan_ticks);
    size_t len = strlen(buf);
    if (m->body_touch_ticks && len < n)
        snprintf(buf + len, n - len, "  body touches %llu ticks (first %s at %.3f s)",
                 (unsigned long long)m->body_touch_ticks,
                 sim_world_body_name(s->r, (unsigned)m->first_touch_body), m->first_touch_t_s);
    len = strlen(buf);
    if (s->cfg.wf && sim_worldfile_has_terrain(s->cfg.wf) && len < n) {
        unsigned ok = 0;
        double oh = 0.0;
        unsigned nt = sim_touchdowns(s, &ok, &oh);
        snprintf(buf + len, n - len, "  touchdowns %u on tread %u max overhang %.3f m  "
                 "body-terrain collisions %llu ticks (sole edges %llu)", nt, ok, oh,
                 (unsigned long long)(m->body_touch_ticks + m->sole_edge_ticks),
                 (unsigned long long)m->sole_edge_ticks);
    }
}

/* A JSON string (quotes, backslashes and control characters escaped). */
static void json_str(FILE *f, const char *v)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)v; *p; ++p) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p < 0x20u) fprintf(f, "\\u%04x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* "drive_faults" and "can_faults": what the world file's imperfections did, per joint / bus. */
static void write_fault_counts(const sim_t *s, FILE *f)
{
    fprintf(f, "  \"drive_faults\": [");
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        const sim_drive_stats_t *st = &s->drive[j].st;
        fprintf(f, "%s{\"joint\": %u, \"silent\": %d, \"rx_silent\": %llu, \"cmds_delayed\": %llu, "
                "\"replies_late\": %llu, \"replies_lost\": %llu, \"gap_substeps\": %llu}",
                j ? ", " : "", j, sim_drive_silent(&s->drive[j]), (unsigned long long)st->rx_silent,
                (unsigned long long)st->cmds_delayed, (unsigned long long)st->replies_late,
                (unsigned long long)st->replies_lost, (unsigned long long)st->gap_substeps);
    }
    fprintf(f, "],\n  \"can_faults\": [");
    sim_cf_counts_t tot;
    uint64_t tot_corrupted_to_ctrl = 0;
    memset(&tot, 0, sizeof tot);
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        sim_cf_counts_t c;
        sim_canfault_counts(&s->canf, b, &c);
        const sim_cf_counts_t *tc = &s->canf.lane[SIM_CF_TO_CTRL][b].c;
        fprintf(f, "%s{\"bus\": %u, \"dropped\": %llu, \"delayed\": %llu, \"reordered\": %llu, "
                "\"corrupted\": %llu, \"corrupted_to_ctrl\": %llu, \"error_frames\": %llu, "
                "\"busoff_ticks\": %llu, \"busoff_lost\": %llu, \"ring_full\": %llu}",
                b ? ", " : "", b, (unsigned long long)c.dropped, (unsigned long long)c.delayed,
                (unsigned long long)c.reordered, (unsigned long long)c.corrupted,
                (unsigned long long)tc->corrupted, (unsigned long long)c.error_frames,
                (unsigned long long)c.busoff_ticks, (unsigned long long)c.busoff_lost,
                (unsigned long long)c.ring_full);
        tot.dropped += c.dropped;
        tot.delayed += c.delayed;
        tot.reordered += c.reordered;
        tot.corrupted += c.corrupted;
        tot.error_frames += c.error_frames;
        tot.busoff_ticks += c.busoff_ticks;
        tot_corrupted_to_ctrl += tc->corrupted;
    }
    fprintf(f, "],\n");
    fprintf(f, "  \"can_dropped\": %llu,\n  \"can_delayed\": %llu,\n  \"can_reordered\": %llu,\n"
               "  \"can_corrupted\": %llu,\n  \"can_corrupted_to_ctrl\": %llu,\n  \"can_error_frames\": %llu,\n"
               "  \"can_busoff_ticks\": %llu,\n",
            (unsigned long long)tot.dropped, (unsigned long long)tot.delayed, (unsigned long long)tot.reordered,
            (unsigned long long)tot.corrupted, (unsigned long long)tot_corrupted_to_ctrl,
            (unsigned long long)tot.error_frames, (unsigned long long)tot.busoff_ticks);
}

int sim_write_results(const sim_t *s, FILE *f, const char *mode, double wall_s)
{
    fprintf(f, "{\n");
    int err = sim_write_results_keys(s, f, mode, wall_s);
    fprintf(f, "\n}\n");
    return err || ferror(f) ? -EIO : 0;
}

int sim_write_results_keys(const sim_t *s, FILE *f, const char *mode, double wall_s)
{
    const sim_metrics_t *m = &s->m;
    const robot_t *r = s->r;
    double simt = sim_time_s(s);
    double ode = s->world.ode_wall_s;
    int fell = m->pelvis_z_min_m < 0.8 * r->stand_pelvis_z_m || m->tilt_max_rad > 15.0 * SIM_PI / 180.0;
    fprintf(f, "  \"scenario\": \"%s\",\n", s->scn.name);
    fprintf(f, "  \"mode\": \"%s\",\n", mode);
    fprintf(f, "  \"world\": ");
    if (s->cfg.wf) json_str(f, s->cfg.wf->name);
    else fprintf(f, "null");
    fprintf(f, ",\n  \"seed\": %llu,\n", (unsigned long long)(s->cfg.wf ? s->cfg.wf->seed : 1u));
    fprintf(f, "  \"period_s\": %.6f,\n", s->cfg.period_s);
    fprintf(f, "  \"substeps\": %u,\n", s->cfg.substeps);
    fprintf(f, "  \"ticks\": %llu,\n", (unsigned long long)m->ticks);
    fprintf(f, "  \"duration_s\": %.6f,\n", simt);
    fprintf(f, "  \"all_exited\": %d,\n", sim_all_exited(s));
    fprintf(f, "  \"start_x_m\": %.6f,\n  \"start_y_m\": %.6f,\n  \"start_z_m\": %.6f,\n",
            m->start_pelvis_m[0], m->start_pelvis_m[1], m->start_pelvis_m[2]);
    fprintf(f, "  \"start_yaw_rad\": %.6f,\n", m->start_yaw_rad);
    fprintf(f, "  \"final_x_m\": %.6f,\n  \"final_y_m\": %.6f,\n  \"final_z_m\": %.6f,\n",
            m->final_pelvis_m[0], m->final_pelvis_m[1], m->final_pelvis_m[2]);
    fprintf(f, "  \"final_yaw_rad\": %.6f,\n", m->final_yaw_rad);
    fprintf(f, "  \"yaw_turned_rad\": %.6f,\n", m->yaw_unwrapped_rad - m->start_yaw_rad);
    fprintf(f, "  \"closure_m\": %.6f,\n", closure_m(m));
    fprintf(f, "  \"closure_yaw_rad\": %.6f,\n", fabs(wrap_pi(m->final_yaw_rad - m->start_yaw_rad)));
    fprintf(f, "  \"com_rms_m\": %.6f,\n", num(com_rms(m)));
    fprintf(f, "  \"com_rms_xy_m\": %.6f,\n", m->com_n ? sqrt(m->com_xy_sq_sum / (double)m->com_n) : -1.0);
    fprintf(f, "  \"walk_closure_m\": %.6f,\n",
            m->walk_pose_ok ? hypot(m->final_pelvis_m[0] - m->walk_pelvis_m[0], m->final_pelvis_m[1] - m->walk_pelvis_m[1]) : -1.0);
    fprintf(f, "  \"walk_closure_yaw_rad\": %.6f,\n",
            m->walk_pose_ok ? fabs(wrap_pi(m->final_yaw_rad - m->walk_yaw_rad)) : -1.0);
    fprintf(f, "  \"cmd_com_samples\": %llu,\n", (unsigned long long)m->cmd_n);
    fprintf(f, "  \"cmd_com_rms_xy_m\": %.6f,\n", m->cmd_n ? sqrt(m->cmd_sq_sum / (double)m->cmd_n) : -1.0);
    fprintf(f, "  \"com_err_max_m\": %.6f,\n", m->com_err_max_m);
    fprintf(f, "  \"end_com_x_m\": %.6f,\n  \"end_com_y_m\": %.6f,\n", m->end_com_m[0], m->end_com_m[1]);
    fprintf(f, "  \"end_pattern_com_x_m\": %.6f,\n  \"end_pattern_com_y_m\": %.6f,\n",
            m->end_pattern_com_m[0], m->end_pattern_com_m[1]);
    fprintf(f, "  \"end_com_err_m\": %.6f,\n",
            m->com_n ? hypot(m->end_com_m[0] - m->end_pattern_com_m[0], m->end_com_m[1] - m->end_pattern_com_m[1])
                     : -1.0);
    fprintf(f, "  \"com_samples\": %llu,\n", (unsigned long long)m->com_n);
    fprintf(f, "  \"pattern_ok\": %d,\n", m->pattern_ok);
    fprintf(f, "  \"est_samples\": %llu,\n", (unsigned long long)m->est_n);
    fprintf(f, "  \"est_com_rms_m\": %.6f,\n", m->est_n ? sqrt(m->est_sq_sum / (double)m->est_n) : -1.0);
    fprintf(f, "  \"est_com_max_m\": %.6f,\n", m->est_n ? m->est_max_m : -1.0);
    fprintf(f, "  \"est_vel_rms_mps\": %.6f,\n", m->est_n ? sqrt(m->est_vel_sq_sum / (double)m->est_n) : -1.0);
    fprintf(f, "  \"est_vel_max_mps\": %.6f,\n", m->est_n ? m->est_vel_max_mps : -1.0);
    fprintf(f, "  \"stand_err_max_m\": %.6f,\n", m->stand_n ? m->stand_err_max_m : -1.0);
    fprintf(f, "  \"stand_samples\": %llu,\n", (unsigned long long)m->stand_n);
    fprintf(f, "  \"stand_target_x_m\": %.6f,\n  \"stand_target_y_m\": %.6f,\n  \"stand_target_z_m\": %.6f,\n",
            m->stand_target_m[0], m->stand_target_m[1], m->stand_target_m[2]);
    fprintf(f, "  \"stand_target_ok\": %d,\n", m->stand_target_ok);
    fprintf(f, "  \"stand_fz_mean_N\": %.3f,\n", m->fz_n ? m->fz_sum_N / (double)m->fz_n : -1.0);
    fprintf(f, "  \"pelvis_z_nominal_m\": %.6f,\n", r->stand_pelvis_z_m);
    fprintf(f, "  \"pelvis_z_min_m\": %.6f,\n", m->pelvis_z_min_m);
    fprintf(f, "  \"tilt_max_rad\": %.6f,\n", m->tilt_max_rad);
    fprintf(f, "  \"tilt_limit_rad\": %.6f,\n", r->tilt_limit_rad);
    fprintf(f, "  \"fell\": %d,\n", fell);
    fprintf(f, "  \"foot_sep_min_m\": %.6f,\n", num(m->foot_sep_min_m));
    fprintf(f, "  \"foot_collisions\": %llu,\n", (unsigned long long)m->foot_collisions);
    fprintf(f, "  \"body_touch_ticks\": %llu,\n", (unsigned long long)m->body_touch_ticks);
    fprintf(f, "  \"first_touch_body\": ");
    if (m->first_touch_body >= 0) json_str(f, sim_world_body_name(r, (unsigned)m->first_touch_body));
    else fprintf(f, "null");
    fprintf(f, ",\n  \"first_touch_t_s\": %.6f,\n", m->first_touch_t_s);
    fprintf(f, "  \"sole_edge_ticks\": %llu,\n", (unsigned long long)m->sole_edge_ticks);
    fprintf(f, "  \"first_edge_leg\": %d,\n  \"first_edge_t_s\": %.6f,\n", m->first_edge_leg,
            m->first_edge_t_s);
    {
        unsigned ok = 0;
        double oh = 0.0;
        unsigned nt = sim_touchdowns(s, &ok, &oh);
        fprintf(f, "  \"touchdowns\": %u,\n  \"touchdowns_on_tread\": %u,\n  \"overhang_max_m\": %.6f,\n",
                nt, ok, oh);
        fprintf(f, "  \"touchdown\": [");
        for (unsigned i = 0, k = 0; i < nt; ++i) {
            sim_touchdown_t td;
            if (sim_touchdown(s, i, &td) != 0) continue;
            fprintf(f, "%s\n    {\"leg\": %u, \"t_s\": %.4f, \"end_t_s\": %.4f, \"x_m\": %.4f, \"y_m\": %.4f, "
                       "\"z_m\": %.4f, \"tread\": %d, \"patch_m\": [%.4f, %.4f, %.4f, %.4f], "
                       "\"overhang_m\": %.4f, \"edge_points\": %d, \"loaded\": %d, \"on_tread\": %d}",
                    k++ ? "," : "", td.leg, td.t_s, td.end_t_s, td.sole_m[0], td.sole_m[1], td.sole_m[2],
                    td.tread, td.patch_m[0], td.patch_m[1], td.patch_m[2], td.patch_m[3], td.overhang_max_m,
                    td.edge_max, td.loaded, td.on_tread);
        }
        fprintf(f, "],\n");
    }
    fprintf(f, "  \"lockstep_misses\": %llu,\n", (unsigned long long)m->lockstep_misses);
    fprintf(f, "  \"drive_frames_missing\": %llu,\n", (unsigned long long)m->drive_frames_missing);
    fprintf(f, "  \"frames_early\": %llu,\n", (unsigned long long)m->frames_early);
    fprintf(f, "  \"frames_early_dropped\": %llu,\n", (unsigned long long)m->frames_early_dropped);
    fprintf(f, "  \"sync_skipped\": %llu,\n", (unsigned long long)m->sync_skipped);
    fprintf(f, "  \"nan_count\": %llu,\n", (unsigned long long)m->nan_ticks);
    fprintf(f, "  \"watchdog_trips\": %llu,\n", (unsigned long long)m->watchdog_trips);
    fprintf(f, "  \"tau_saturated\": %llu,\n", (unsigned long long)m->tau_saturated);
    fprintf(f, "  \"frames_rx\": %llu,\n", (unsigned long long)m->frames_rx);
    fprintf(f, "  \"frames_tx\": %llu,\n", (unsigned long long)m->frames_tx);
    fprintf(f, "  \"frames_foreign\": %llu,\n", (unsigned long long)m->frames_foreign);
    fprintf(f, "  \"frames_bad\": %llu,\n", (unsigned long long)m->frames_bad);
    fprintf(f, "  \"cmds_while_off\": %llu,\n", (unsigned long long)m->rx_off);
    fprintf(f, "  \"release_t_s\": %.6f,\n", m->release_t_s);
    fprintf(f, "  \"walk_end_t_s\": %.6f,\n", m->walk_end_t_s);
    fprintf(f, "  \"damping_t_s\": %.6f,\n", m->damping_t_s);
    fprintf(f, "  \"t_walk_s\": %.6f,\n", s->scn.t_walk_s);
    fprintf(f, "  \"t_rest_s\": %.6f,\n", s->scn.t_rest_s);
    fprintf(f, "  \"mass_kg\": %.6f,\n", s->truth.mass_kg);
    sim_pushes_write_json(&s->push, r, f);
    fprintf(f, "  \"wall_s\": %.6f,\n", wall_s);
    fprintf(f, "  \"realtime_factor\": %.3f,\n", wall_s > 0.0 ? simt / wall_s : -1.0);
    fprintf(f, "  \"ode_wall_s\": %.6f,\n", ode);
    write_fault_counts(s, f);
    fprintf(f, "  \"ode_share\": %.4f", wall_s > 0.0 ? ode / wall_s : -1.0);
    return ferror(f) ? -EIO : 0;
}

void sim_traj_header(FILE *f)
{
    fprintf(f, "t_s,pelvis_x,pelvis_y,pelvis_z,pelvis_yaw,tilt,com_x,com_y,com_z,"
               "pat_com_x,pat_com_y,pat_com_z,lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,"
               "lcontact,rcontact,lfz_N,rfz_N,foot_sep_m,lfoot_yaw,rfoot_yaw,"
               "push_fx_N,push_fy_N,push_fz_N,push_Ns\n");
}

void sim_traj_row(const sim_t *s, FILE *f)
{
    const sim_truth_t *t = &s->truth;
    const double *pc = s->pattern.com_m;
    int hp = s->m.pattern_ok && sim_time_s(s) >= s->scn.t_walk_s;
    fprintf(f, "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,", sim_time_s(s), t->pelvis_m[0],
            t->pelvis_m[1], t->pelvis_m[2], t->pelvis_yaw_rad, t->tilt_rad, t->com_m[0], t->com_m[1],
            t->com_m[2]);
    if (hp) fprintf(f, "%.5f,%.5f,%.5f,", pc[0], pc[1], pc[2]);
    else fprintf(f, ",,,");
    fprintf(f, "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%d,%.2f,%.2f,%.5f,%.5f,%.5f,", t->sole_m[0][0],
            t->sole_m[0][1], t->sole_m[0][2], t->sole_m[1][0], t->sole_m[1][1], t->sole_m[1][2],
            t->foot_contact[0] > 0, t->foot_contact[1] > 0, t->foot_force_N[0][2],
            t->foot_force_N[1][2], isfinite(s->foot_sep_m) ? s->foot_sep_m : -1.0,
            t->foot_yaw_rad[0], t->foot_yaw_rad[1]);
    fprintf(f, "%.3f,%.3f,%.3f,%.3f\n", s->push.tick_force_N[0], s->push.tick_force_N[1],
            s->push.tick_force_N[2], s->push.tick_impulse_Ns);
}

static void box_edges(FILE *f, const sim_box_t *b)
{
    double v[8][3];
    for (int k = 0; k < 8; ++k) {
        double l[3] = {(k & 1 ? 0.5 : -0.5) * b->size_m[0], (k & 2 ? 0.5 : -0.5) * b->size_m[1],
                       (k & 4 ? 0.5 : -0.5) * b->size_m[2]};
        for (int i = 0; i < 3; ++i)
            v[k][i] = b->c_m[i] + b->R[i * 3] * l[0] + b->R[i * 3 + 1] * l[1] + b->R[i * 3 + 2] * l[2];
    }
    static const int e[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                 {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    for (int k = 0; k < 12; ++k)
        fprintf(f, "%.5f %.5f %.5f %.5f %.5f %.5f\n", v[e[k][0]][0], v[e[k][0]][1], v[e[k][0]][2],
                v[e[k][1]][0] - v[e[k][0]][0], v[e[k][1]][1] - v[e[k][0]][1], v[e[k][1]][2] - v[e[k][0]][2]);
}

int sim_write_snapshots(const sim_t *s, FILE *f)
{
    fprintf(f, "# stride walksim robot snapshots: one gnuplot index per instant, each box as its\n"
               "# 12 edges, one per line: x y z dx dy dz (world frame, m).\n"
               "# splot 'FILE' index I using 1:2:3:4:5:6 with vectors nohead\n");
    for (unsigned i = 0; i < s->n_snap_taken; ++i) {
        fprintf(f, "# index %u t_s %.4f\n", i, s->snap_taken_t_s[i]);
        /* the drawn link boxes; the leg's foot is drawn as its collision box */
        for (unsigned b = 0; b < SIM_NUM_BODIES + STRIDE_NUM_LEGS; ++b) {
            if (b >= 1 && b < SIM_NUM_BODIES && (b - 1) % STRIDE_JOINTS_PER_LEG == ROBOT_ANKLE_ROLL)
                continue;
            box_edges(f, &s->snap[i][b]);
        }
        fprintf(f, "\n\n");
    }
    return ferror(f) ? -EIO : 0;
}
