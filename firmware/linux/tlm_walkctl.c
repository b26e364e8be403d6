/* stride — walkctl's telemetry messages and LCM commands (tlm_walkctl.h). */
#include "tlm_walkctl.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "kin.h"
#include "robot.h"

/* Text without the printf family (the loop calls these): append s, keep the NUL. */
static void put_str(char *buf, size_t cap, size_t *n, const char *s)
{
    while (*s != '\0' && *n + 1u < cap)
        buf[(*n)++] = *s++;
    buf[*n] = '\0';
}

static void put_uint(char *buf, size_t cap, size_t *n, unsigned v)
{
    char d[12];
    int k = 0;
    do {
        d[k++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0u && k < 11);
    while (k > 0 && *n + 1u < cap)
        buf[(*n)++] = d[--k];
    buf[*n] = '\0';
}

void tlm_walkctl_init(tlm_walkctl_t *w)
{
    memset(w, 0, sizeof *w);
}

static double fin(double v)
{
    return isfinite(v) ? v : 0.0;
}

/* ---- joints ------------------------------------------------------------------------------ */

static int8_t joint_mode(const ctrl_t *c, unsigned j)
{
    switch (c->mode) {
    case CTRL_MODE_DISABLED:
    case CTRL_MODE_DONE:
        return STRIDE_JOINT_STATE_MODE_OFF;
    case CTRL_MODE_ENABLE:
        return c->joint[j].answered ? STRIDE_JOINT_STATE_MODE_ACTIVE : STRIDE_JOINT_STATE_MODE_ENABLING;
    case CTRL_MODE_STAND:
    case CTRL_MODE_WALK:
    case CTRL_MODE_STOP:
        return STRIDE_JOINT_STATE_MODE_ACTIVE;
    case CTRL_MODE_DAMPING:
        return STRIDE_JOINT_STATE_MODE_DAMPING;
    case CTRL_MODE_EXIT:
        return c->joint[j].answered ? STRIDE_JOINT_STATE_MODE_OFF : STRIDE_JOINT_STATE_MODE_DAMPING;
    }
    return STRIDE_JOINT_STATE_MODE_OFF;
}

static void fill_joints(stride_joint_state *m, const ctrl_t *c, uint64_t k, double t_s)
{
    const robot_t *rb = c->robot;
    m->utime = tlm_utime_now();
    m->tick = (int64_t)k;
    m->t_s = t_s;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const ctrl_joint_t *cj = &c->joint[j];
        const robot_joint_t *rj = &rb->joint[j];
        m->q_rad[j] = fin(cj->q_rad);
        m->qd_rad_s[j] = fin(cj->qd_rad_s);
        m->tau_Nm[j] = fin(cj->tau_Nm);
        m->q_ref_rad[j] = fin(c->q_ref_rad[j]);
        m->qd_ref_rad_s[j] = fin(c->qd_ref_rad_s[j]);
        m->tau_cmd_Nm[j] = fin(c->tau_cmd_Nm[j]);
        m->mode[j] = joint_mode(c, j);
        int32_t f = 0;
        if (cj->seen && cj->age_ticks >= c->cfg.stale_ticks)
            f |= STRIDE_JOINT_STATE_FAULT_STALE;
        if (cj->seen && (cj->q_rad < rj->q_min_rad - c->cfg.limit_margin_rad ||
                         cj->q_rad > rj->q_max_rad + c->cfg.limit_margin_rad))
            f |= STRIDE_JOINT_STATE_FAULT_LIMIT;
        if (fabs(c->tau_cmd_Nm[j]) >= rj->tau_max_Nm * (1.0 - 1e-9))
            f |= STRIDE_JOINT_STATE_FAULT_SATURATED;
        if (rj->drive.bus < STRIDE_MAX_BUSES && c->cnt.bus_off[rj->drive.bus] > 0u)
            f |= STRIDE_JOINT_STATE_FAULT_BUS;
        m->fault[j] = f;
        m->age_ticks[j] = cj->age_ticks > (uint32_t)INT32_MAX ? INT32_MAX : (int32_t)cj->age_ticks;
    }
}

/* ---- the measured pose ------------------------------------------------------------------- */

/* The pelvis pose with the sole of `leg` where the pattern puts it and the measured angles.
 * Returns 0 or the kinematics' error. */
static int pelvis_from_support(const ctrl_t *c, unsigned leg, kin_pose_t *pelvis)
{
    const robot_t *rb = c->robot;
    kin_pose_t ident;
    memset(&ident, 0, sizeof ident);
    ident.R.m[0][0] = ident.R.m[1][1] = ident.R.m[2][2] = 1.0;
    double q6[STRIDE_JOINTS_PER_LEG];
    for (unsigned i = 0; i < STRIDE_JOINTS_PER_LEG; i++)
        q6[i] = c->joint[leg * STRIDE_JOINTS_PER_LEG + i].q_rad;
    kin_leg_frames_t fr;
    int err = kin_leg_fk(rb, (robot_leg_t)leg, &ident, q6, &fr);
    if (err)
        return err;
    /* sole in the pelvis frame: (p_s, R_s); in the world: (p_w, R_w) with the foot flat */
    const gait_foot_t *ft = &c->pattern.foot[leg];
    kin_rot_t Rw;
    kin_rot_rpy(0.0, 0.0, ft->yaw_rad, &Rw);
    double pw[3] = {ft->x_m, ft->y_m, ft->z_m};
    /* R_p = R_w R_s^T, p_p = p_w - R_p p_s */
    for (int r = 0; r < 3; r++)
        for (int col = 0; col < 3; col++) {
            double s = 0.0;
            for (int k = 0; k < 3; k++)
                s += Rw.m[r][k] * fr.sole.R.m[col][k];
            pelvis->R.m[r][col] = s;
        }
    for (int r = 0; r < 3; r++) {
        double s = 0.0;
        for (int k = 0; k < 3; k++)
            s += pelvis->R.m[r][k] * fr.sole.p_m[k];
        pelvis->p_m[r] = pw[r] - s;
    }
    return 0;
}

static unsigned support_leg(gait_support_t s)
{
    return s == GAIT_RIGHT ? 1u : 0u;
}

/* Touchdown: single -> double support; the swing leg's sole from the measured kinematics. */
static void note_touchdown(tlm_walkctl_t *w, const ctrl_t *c)
{
    if (!c->pattern_valid)
        return;
    gait_support_t s = c->pattern.support;
    if (w->have_support && s == GAIT_DOUBLE &&
        (w->last_support == GAIT_LEFT || w->last_support == GAIT_RIGHT)) {
        unsigned stance = support_leg(w->last_support), swing = 1u - stance;
        kin_pose_t pelvis;
        if (pelvis_from_support(c, stance, &pelvis) == 0) {
            double q6[STRIDE_JOINTS_PER_LEG];
            for (unsigned i = 0; i < STRIDE_JOINTS_PER_LEG; i++)
                q6[i] = c->joint[swing * STRIDE_JOINTS_PER_LEG + i].q_rad;
            kin_leg_frames_t fr;
            if (kin_leg_fk(c->robot, (robot_leg_t)swing, &pelvis, q6, &fr) == 0) {
                uint32_t i = w->placed_head;
                w->placed[i].x_m = fr.sole.p_m[0];
                w->placed[i].y_m = fr.sole.p_m[1];
                w->placed[i].yaw_rad = atan2(fr.sole.R.m[1][0], fr.sole.R.m[0][0]);
                w->placed[i].leg = (int8_t)swing;
                w->placed_head = (i + 1u) % TLM_WALKCTL_FOOTHOLDS;
                if (w->n_placed < TLM_WALKCTL_FOOTHOLDS)
                    w->n_placed++;
            }
        }
    }
    w->last_support = s;
    w->have_support = 1;
}

static void fill_walk(tlm_walkctl_t *w, stride_walk_state *m, const ctrl_t *c, uint64_t k, double t_s)
{
    memset(m, 0, sizeof *m);
    m->utime = tlm_utime_now();
    m->tick = (int64_t)k;
    m->t_s = t_s;
    m->ctrl_mode = (int8_t)c->mode;
    m->steps_queued = (int32_t)gait_queued(&c->gait);
    if (c->pattern_valid) {
        const gait_sample_t *p = &c->pattern;
        m->walking = (int8_t)(p->walking != 0);
        m->support = (int8_t)p->support;
        m->step_index = (int32_t)p->step_index;
        m->phase = fin(p->phase);
        for (int i = 0; i < 3; i++) {
            m->com_pattern_m[i] = fin(p->com_m[i]);
            m->com_vel_pattern_mps[i] = fin(p->com_vel_mps[i]);
        }
        m->com_offset_m[0] = fin(c->mb_off_m[0]);
        m->com_offset_m[1] = fin(c->mb_off_m[1]);
        m->zmp_m[0] = fin(p->zmp_m[0]);
        m->zmp_m[1] = fin(p->zmp_m[1]);
        for (int l = 0; l < 2; l++) {
            m->foot_m[l][0] = fin(p->foot[l].x_m);
            m->foot_m[l][1] = fin(p->foot[l].y_m);
            m->foot_m[l][2] = fin(p->foot[l].z_m);
            m->foot_m[l][3] = fin(p->foot[l].yaw_rad);
        }
        kin_pose_t pelvis;
        double com[3];
        /* with the controller's estimate, that is filled below (from STAND on) */
        if (!c->cfg.use_est && pelvis_from_support(c, support_leg(p->support), &pelvis) == 0) {
            double q[STRIDE_NUM_JOINTS];
            for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++)
                q[j] = c->joint[j].q_rad;
            if (kin_body_com(c->robot, &pelvis, q, com) == 0) {
                for (int i = 0; i < 3; i++)
                    m->com_est_m[i] = fin(com[i]);
                if (w->have_prev && t_s > w->t_prev_s)
                    for (int i = 0; i < 3; i++)
                        m->com_vel_est_mps[i] = fin((com[i] - w->com_prev_m[i]) / (t_s - w->t_prev_s));
                memcpy(w->com_prev_m, com, sizeof com);
                w->t_prev_s = t_s;
                w->have_prev = 1;
            }
        }
    }
    if (c->cfg.use_est && c->est.valid) {
        for (int i = 0; i < 3; i++) {
            m->com_est_m[i] = fin(c->est.com_m[i]);
            m->com_vel_est_mps[i] = fin(c->est.com_vel_mps[i]);
        }
    }
    uint32_t n = gait_footholds(&c->gait, w->holds, STRIDE_MAX_FOOTHOLDS);
    uint32_t first = n > TLM_WALKCTL_FOOTHOLDS ? n - TLM_WALKCTL_FOOTHOLDS : 0u;
    m->n_planned = (int32_t)(n - first);
    for (uint32_t i = first; i < n; i++) {
        const gait_foothold_t *h = &w->holds[i];
        m->planned_m[i - first][0] = fin(h->foot.x_m);
        m->planned_m[i - first][1] = fin(h->foot.y_m);
        m->planned_m[i - first][2] = fin(h->foot.yaw_rad);
        m->planned_leg[i - first] = (int8_t)h->leg;
        m->planned_t_s[i - first] = fin(h->t_touchdown_s);
    }
    m->n_placed = (int32_t)w->n_placed;
    uint32_t start = (w->placed_head + TLM_WALKCTL_FOOTHOLDS - w->n_placed) % TLM_WALKCTL_FOOTHOLDS;
    for (uint32_t i = 0; i < w->n_placed; i++) {
        uint32_t s = (start + i) % TLM_WALKCTL_FOOTHOLDS;
        m->placed_m[i][0] = fin(w->placed[s].x_m);
        m->placed_m[i][1] = fin(w->placed[s].y_m);
        m->placed_m[i][2] = fin(w->placed[s].yaw_rad);
        m->placed_leg[i] = w->placed[s].leg;
    }
}

/* ---- timing and buses -------------------------------------------------------------------- */

static void fold_hist(const rt_hist_t *h, int64_t out[TLM_WALKCTL_HIST_BINS])
{
    memset(out, 0, sizeof(int64_t) * TLM_WALKCTL_HIST_BINS);
    if (h == NULL)
        return;
    for (unsigned i = 0; i < RT_HIST_BINS; i++) {
        if (h->bin[i] == 0u)
            continue;
        int64_t lo = i < RT_HIST_FINE_BINS
                         ? (int64_t)i * RT_HIST_FINE_NS
                         : (int64_t)RT_HIST_FINE_BINS * RT_HIST_FINE_NS +
                               (int64_t)(i - RT_HIST_FINE_BINS) * RT_HIST_COARSE_NS;
        int64_t b = lo / TLM_WALKCTL_HIST_BIN_NS;
        if (b >= (int64_t)TLM_WALKCTL_HIST_BINS)
            b = TLM_WALKCTL_HIST_BINS - 1;
        out[b] += (int64_t)h->bin[i];
    }
    out[TLM_WALKCTL_HIST_BINS - 1] += (int64_t)h->overflow;
}

static void fill_timing(tlm_t *t, stride_loop_timing *m, uint64_t k, const tlm_walkctl_loop_t *l)
{
    tlm_stats_t st;
    tlm_get_stats(t, &st);
    memset(m, 0, sizeof *m);
    m->utime = tlm_utime_now();
    m->tick = (int64_t)k;
    m->period_ns = l->period_ns;
    m->latency_ns = l->latency_ns;
    m->latency_max_ns = l->lat != NULL && l->lat->n ? l->lat->max_ns : 0;
    m->compute_ns = l->compute_ns;
    m->compute_max_ns = l->compute != NULL && l->compute->n ? l->compute->max_ns : 0;
    m->overruns = (int64_t)l->overruns;
    m->missed_sync = (int64_t)l->missed_sync;
    m->hist_bin_ns = TLM_WALKCTL_HIST_BIN_NS;
    fold_hist(l->lat, m->latency_hist);
    fold_hist(l->compute, m->compute_hist);
    m->tlm_dropped = (int64_t)st.dropped;
    m->tlm_published = (int64_t)st.published;
}

static void fill_can(tlm_walkctl_t *w, stride_can_stats *m, const ctrl_t *c, uint64_t k, double t_s,
                     const tlm_walkctl_loop_t *l)
{
    memset(m, 0, sizeof *m);
    m->utime = tlm_utime_now();
    m->tick = (int64_t)k;
    unsigned n = l->n_bus < 4u ? l->n_bus : 4u;
    m->n_buses = (int8_t)n;
    double dt = t_s - w->can_prev_t_s;
    /* cppcheck-suppress knownConditionTrueFalse ; n is the loop's bus count (0..4), not known here */
    for (unsigned b = 0; b < n; b++) {
        hal_can_stats_t s;
        memset(&s, 0, sizeof s);
        if (l->bus != NULL && l->bus[b].ops != NULL)
            (void)l->bus[b].ops->stats(l->bus[b].ctx, &s);
        m->tx_frames[b] = (int64_t)s.tx_frames;
        m->tx_busy[b] = (int64_t)s.tx_busy;
        m->tx_errors[b] = (int64_t)s.tx_errors;
        m->rx_frames[b] = (int64_t)s.rx_frames;
        m->rx_dropped[b] = (int64_t)s.rx_dropped;
        m->rx_errors[b] = (int64_t)s.rx_errors;
        m->tx_failed[b] = l->tx_failed != NULL ? (int64_t)l->tx_failed[b] : 0;
        m->rx_failed[b] = l->rx_failed != NULL ? (int64_t)l->rx_failed[b] : 0;
        m->err_frames[b] = (int64_t)s.err_frames;
        m->bus_off[b] = (int64_t)s.bus_off;
        m->state[b] = (int32_t)s.state;
        m->load_worst[b] = l->load_worst != NULL ? fin(l->load_worst[b]) : 0.0;
        uint64_t frames = s.tx_frames + s.rx_frames;
        if (w->have_can_prev && dt > 0.0 && l->bitrate_bps > 0u)
            m->load_measured[b] = fin((double)(frames - w->can_prev_frames[b]) * 135.0 /
                                      (dt * (double)l->bitrate_bps));
        w->can_prev_frames[b] = frames;
    }
    w->can_prev_t_s = t_s;
    w->have_can_prev = 1;
    m->rx_garbage = (int64_t)c->cnt.rx_garbage;
    m->rx_err_frames = (int64_t)c->cnt.rx_err_frames;
}

unsigned tlm_walkctl_tick(tlm_t *t, tlm_walkctl_t *w, const ctrl_t *c, uint64_t k, double t_s,
                          const tlm_walkctl_loop_t *loop)
{
    unsigned dropped = 0;
    tlm_set_time(t, t_s);
    note_touchdown(w, c);
    if (tlm_due(t, TLM_CH_JOINTS, k)) {
        fill_joints(&w->js, c, k, t_s);
        dropped += tlm_put_joint_state(t, &w->js) == -ENOSPC;
    }
    if (tlm_due(t, TLM_CH_WALK, k)) {
        fill_walk(w, &w->ws, c, k, t_s);
        dropped += tlm_put_walk_state(t, &w->ws) == -ENOSPC;
    }
    if (tlm_due(t, TLM_CH_TIMING, k)) {
        fill_timing(t, &w->lt, k, loop);
        dropped += tlm_put_loop_timing(t, TLM_CH_TIMING, &w->lt) == -ENOSPC;
    }
    if (tlm_due(t, TLM_CH_CAN, k)) {
        fill_can(w, &w->cs, c, k, t_s, loop);
        dropped += tlm_put_can_stats(t, &w->cs) == -ENOSPC;
    }
    return dropped;
}

void tlm_walkctl_mode_event(tlm_t *t, const ctrl_t *c, uint64_t k, double t_s, ctrl_mode_t from)
{
    char text[TLM_TEXT_MAX];
    size_t n = 0;
    put_str(text, sizeof text, &n, "mode ");
    put_str(text, sizeof text, &n, ctrl_mode_name(from));
    put_str(text, sizeof text, &n, " -> ");
    put_str(text, sizeof text, &n, ctrl_mode_name(c->mode));
    (void)tlm_put_event(t, TLM_CH_EVENT, (int64_t)k, t_s, STRIDE_EVENT_SEV_INFO,
                        STRIDE_EVENT_EV_MODE, -1, -1, (double)c->mode, text);
    if (c->mode == CTRL_MODE_DAMPING && c->fault != CTRL_FAULT_NONE) {
        n = 0;
        put_str(text, sizeof text, &n, "damping: ");
        put_str(text, sizeof text, &n, ctrl_fault_name(c->fault));
        (void)tlm_put_event(t, TLM_CH_EVENT, (int64_t)k, t_s, STRIDE_EVENT_SEV_FAULT,
                            STRIDE_EVENT_EV_DAMPING, (int8_t)c->fault_joint, (int8_t)c->fault_bus,
                            fin(c->fault_value), text);
    }
}

unsigned tlm_walkctl_commands(tlm_t *t, tlm_walkctl_t *w, ctrl_t *c, uint64_t k, double t_s)
{
    unsigned n = 0;
    cmd_t cmd;
    while (n < TLM_CMD_SLOTS && tlm_cmd_poll(t, &cmd) == 1) {
        int err = 0;
        uint32_t queued = 0;
        const char *what = "?";
        switch (cmd.kind) {
        case CMD_KIND_STEPS:
        case CMD_KIND_VELOCITY:
            what = cmd.kind == CMD_KIND_STEPS ? "steps" : "velocity";
            err = ctrl_push_steps(c, cmd.steps, (uint32_t)cmd.n_steps, &queued);
            break;
        case CMD_KIND_STOP:
            what = "stop";
            err = ctrl_walk_stop(c);
            break;
        case CMD_KIND_DAMP:
            what = "damp";
            ctrl_damp(c);
            break;
        default:
            err = -EINVAL;
            break;
        }
        char text[TLM_TEXT_MAX];
        size_t len = 0;
        put_str(text, sizeof text, &len, what);
        if (err == 0) {
            w->cmd_applied++;
            put_str(text, sizeof text, &len, " applied");
        } else {
            w->cmd_refused++;
            put_str(text, sizeof text, &len, " refused: ");
            put_str(text, sizeof text, &len,
                    err == -EAGAIN ? "walk not started" : err == -EPERM ? "not accepting steps"
                    : err == -ESHUTDOWN ? "shutting down" : err == -ENOSPC ? "step queue full"
                    : err == -EPIPE ? "stopping" : "refused");
            put_str(text, sizeof text, &len, " (");
            put_uint(text, sizeof text, &len, (unsigned)queued);
            put_str(text, sizeof text, &len, " queued)");
        }
        (void)tlm_put_event(t, TLM_CH_EVENT, (int64_t)k, t_s,
                            err == 0 ? STRIDE_EVENT_SEV_INFO : STRIDE_EVENT_SEV_WARN,
                            STRIDE_EVENT_EV_COMMAND, -1, -1, (double)cmd.seq, text);
        n++;
    }
    return n;
}
