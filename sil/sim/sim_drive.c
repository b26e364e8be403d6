/* stride simulator — a simulated MIT-mode drive (see sim_drive.h). */
#include "sim_drive.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define TWO_PI 6.283185307179586

int sim_drive_init(sim_drive_t *d, const robot_t *r, unsigned joint, uint32_t watchdog_ticks)
{
    if (!d || !r || joint >= STRIDE_NUM_JOINTS || watchdog_ticks == 0) return -EINVAL;
    if (servo_profile_check(&r->joint[joint].drive) != 0) return -EINVAL;
    memset(d, 0, sizeof *d);
    d->prof = &r->joint[joint].drive;
    d->joint = joint;
    d->watchdog_ticks = watchdog_ticks;
    d->last_kind = -1;
    d->sg = (double)d->prof->direction * d->prof->gear_ratio;
    d->zero_rad = d->prof->zero_offset_rad;
    d->imp.e.silent_t_s = -1.0;
    d->imp.silent_tick = UINT64_MAX;
    return 0;
}

static int in_range(double v, double lo, double hi)
{
    return isfinite(v) && v >= lo && v <= hi;
}

int sim_drive_set_err(sim_drive_t *d, const sim_drive_err_t *e, double substep_s, double period_s)
{
    if (!d || !isfinite(substep_s) || !(substep_s > 0.0) || !isfinite(period_s) || !(period_s > 0.0))
        return -EINVAL;
    sim_drive_imp_t *m = &d->imp;
    if (!e) {
        memset(m, 0, sizeof *m);
        m->e.silent_t_s = -1.0;
        m->silent_tick = UINT64_MAX;
        return 0;
    }
    /* bandwidth: 0 (off) or 1..5000 Hz */
    int bw_ok = in_range(e->bandwidth_hz, 0.0, 5000.0) && !(e->bandwidth_hz > 0.0 && e->bandwidth_hz < 1.0);
    if (!bw_ok || e->delay_ticks > SIM_DRIVE_MAX_DELAY || e->late_ticks > SIM_DRIVE_MAX_DELAY ||
        !in_range(e->viscous_Nms, 0.0, 10.0) || !in_range(e->coulomb_Nm, 0.0, 20.0) ||
        !in_range(e->backlash_rad, 0.0, 0.05) || !in_range(e->ripple, 0.0, 0.5) || !isfinite(e->silent_t_s) ||
        !in_range(e->zero_rad, -3.2, 3.2) || e->reply_id_on > 1u || e->reply_id > HAL_CAN_SFF_MASK ||
        e->duplicate > 1u)
        return -EINVAL;
    memset(m, 0, sizeof *m);
    m->e = *e;
    m->h_s = substep_s;
    m->lag_a = e->bandwidth_hz > 0.0 ? 1.0 - exp(-TWO_PI * e->bandwidth_hz * substep_s) : 0.0;
    m->silent_tick = UINT64_MAX;
    d->zero_rad = d->prof->zero_offset_rad + e->zero_rad; /* a drive zeroed elsewhere */
    if (!(e->silent_t_s < 0.0)) {
        double k = ceil(e->silent_t_s / period_s - 1e-9);
        m->silent_tick = k > 0.0 ? (uint64_t)k : 0u;
    }
    m->on = e->bandwidth_hz > 0.0 || e->delay_ticks > 0u || e->late_ticks > 0u || e->viscous_Nms > 0.0 ||
            e->coulomb_Nm > 0.0 || e->backlash_rad > 0.0 || e->ripple > 0.0 || !(e->silent_t_s < 0.0);
    return 0;
}

int sim_drive_silent(const sim_drive_t *d)
{
    return d->tick >= d->imp.silent_tick;
}

/* The motor's angle: the joint's, or inside the backlash gap its own. */
static double motor_angle(const sim_drive_imp_t *m, double q_rad)
{
    if (!(m->e.backlash_rad > 0.0) || !m->bl_started) return q_rad;
    if (m->contact != 0) return q_rad + 0.5 * m->e.backlash_rad * (double)m->contact;
    return m->theta_m_rad;
}

static void clear_delay(sim_drive_imp_t *m)
{
    memset(m->dcmd_has, 0, sizeof m->dcmd_has);
}

static void apply_cmd(sim_drive_t *d, const servo_cmd_t *c)
{
    d->cmd = *c;
    d->have_cmd = 1;
    d->ticks_since_cmd = 0;
    d->tripped = 0;
}

/* A command from the wire (shaft units, from the drive's own zero) as it acts on the joint. */
static void shaft_to_joint(const sim_drive_t *d, servo_cmd_t *c)
{
    const double g2 = d->prof->gear_ratio * d->prof->gear_ratio;
    c->p_rad = d->zero_rad + c->p_rad / d->sg;
    c->v_rad_s = c->v_rad_s / d->sg;
    c->kp_Nm_per_rad = c->kp_Nm_per_rad * g2;
    c->kd_Nms_per_rad = c->kd_Nms_per_rad * g2;
    c->t_Nm = d->sg * c->t_Nm;
}

int sim_drive_rx(sim_drive_t *d, const hal_can_frame_t *f, double q_rad)
{
    servo_drive_msg_t m;
    if (f->id != d->prof->cmd_id || (f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_ERR)) != 0)
        return -ENOENT;
    if (sim_drive_silent(d)) {
        d->st.rx_silent++;
        return 0;
    }
    int err = servo_drive_decode(d->prof, f, &m);
    if (err) {
        d->st.rx_bad++;
        return err;
    }
    switch (m.kind) {
    case SERVO_MSG_ENTER:
        d->motor_mode = 1;
        d->have_cmd = 0;
        clear_delay(&d->imp);
        d->st.rx_special++;
        break;
    case SERVO_MSG_EXIT:
        d->motor_mode = 0;
        d->have_cmd = 0;
        clear_delay(&d->imp);
        d->st.rx_special++;
        break;
    case SERVO_MSG_ZERO:
        if (isfinite(q_rad)) d->zero_rad = q_rad;
        d->st.rx_special++;
        break;
    case SERVO_MSG_CMD:
        if (!isfinite(m.cmd.p_rad) || !isfinite(m.cmd.v_rad_s) || !isfinite(m.cmd.kp_Nm_per_rad) ||
            !isfinite(m.cmd.kd_Nms_per_rad) || !isfinite(m.cmd.t_Nm)) {
            d->st.rx_nonfinite++;
            return -EINVAL;
        }
        shaft_to_joint(d, &m.cmd);
        if (!d->motor_mode) {
            d->st.rx_off++;
            break;
        }
        d->rx_cmd = m.cmd;
        if (d->imp.e.delay_ticks == 0u) {
            apply_cmd(d, &m.cmd);
        } else {
            unsigned slot = (unsigned)(d->tick % SIM_DRIVE_RING);
            d->imp.dcmd[slot] = m.cmd;
            d->imp.dcmd_has[slot] = 1u;
        }
        d->st.rx_cmd++;
        break;
    }
    d->last_kind = (int)m.kind;
    d->rx_this_tick++;
    return 0;
}

void sim_drive_begin_tick(sim_drive_t *d)
{
    sim_drive_imp_t *m = &d->imp;
    if (m->e.delay_ticks == 0u || d->tick < m->e.delay_ticks) return;
    unsigned slot = (unsigned)((d->tick - m->e.delay_ticks) % SIM_DRIVE_RING);
    if (!m->dcmd_has[slot]) return;
    m->dcmd_has[slot] = 0u;
    if (d->motor_mode) {
        apply_cmd(d, &m->dcmd[slot]);
        d->st.cmds_delayed++;
    }
}

/* Backlash: the torque tau the motor produces reaches the joint, or not (see sim_drive.h). */
static double through_gap(sim_drive_t *d, double tau, double q_rad, double qd_rad_s)
{
    sim_drive_imp_t *m = &d->imp;
    const double half = 0.5 * m->e.backlash_rad;
    if (m->contact != 0 && tau * (double)m->contact >= 0.0) return tau; /* pushing its flank */
    if (m->contact != 0) { /* pulled off its flank: into the gap */
        m->theta_m_rad = q_rad + half * (double)m->contact;
        m->w_m_rad_s = qd_rad_s;
        m->contact = 0;
    }
    m->w_m_rad_s += tau / SIM_DRIVE_MOTOR_INERTIA_KGM2 * m->h_s;
    m->theta_m_rad += m->w_m_rad_s * m->h_s;
    d->st.gap_substeps++;
    return 0.0;
}

double sim_drive_torque(sim_drive_t *d, double q_rad, double qd_rad_s)
{
    sim_drive_imp_t *m = &d->imp;
    if (m->e.backlash_rad > 0.0) {
        const double half = 0.5 * m->e.backlash_rad;
        if (!m->bl_started) {
            m->theta_m_rad = q_rad;
            m->w_m_rad_s = qd_rad_s;
            m->contact = 0;
            m->bl_started = 1;
        } else if (m->contact == 0) { /* the gap closed by the joint's motion: a plastic impact */
            double delta = m->theta_m_rad - q_rad;
            if (delta >= half || delta <= -half) {
                m->contact = delta > 0.0 ? 1 : -1;
                m->w_m_rad_s = qd_rad_s;
            }
        }
    }
    double tau = 0.0;
    if (d->motor_mode && d->have_cmd && !d->tripped && !sim_drive_silent(d)) {
        const servo_cmd_t *c = &d->cmd;
        /* the drive's torque range at the joint: sg [t_min, t_max], ends swapped when sg < 0 */
        const double t_hi = d->sg > 0.0 ? d->sg * d->prof->t_max_Nm : d->sg * d->prof->t_min_Nm;
        const double t_lo = d->sg > 0.0 ? d->sg * d->prof->t_min_Nm : d->sg * d->prof->t_max_Nm;
        tau = c->kp_Nm_per_rad * (c->p_rad - q_rad) + c->kd_Nms_per_rad * (c->v_rad_s - qd_rad_s) + c->t_Nm;
        if (!isfinite(tau)) tau = 0.0;
        if (tau > t_hi) {
            tau = t_hi;
            d->st.tau_saturated++;
        } else if (tau < t_lo) {
            tau = t_lo;
            d->st.tau_saturated++;
        }
    }
    if (!m->on) {
        d->tau_Nm = tau;
        d->tau_joint_Nm = tau;
        return tau;
    }
    if (m->lag_a > 0.0) {
        m->tau_m_Nm += m->lag_a * (tau - m->tau_m_Nm);
        tau = m->tau_m_Nm;
    }
    d->tau_Nm = tau;
    if (m->e.ripple > 0.0) tau *= 1.0 + m->e.ripple * sin(SIM_DRIVE_RIPPLE_PER_RAD * motor_angle(m, q_rad));
    if (m->e.backlash_rad > 0.0) tau = through_gap(d, tau, q_rad, qd_rad_s);
    if (m->e.viscous_Nms > 0.0) tau -= m->e.viscous_Nms * qd_rad_s;
    if (m->e.coulomb_Nm > 0.0) tau -= m->e.coulomb_Nm * tanh(qd_rad_s / SIM_DRIVE_COULOMB_V_RAD_S);
    d->tau_joint_Nm = tau;
    return tau;
}

void sim_drive_end_tick(sim_drive_t *d)
{
    d->tick++;
    if (d->imp.e.delay_ticks > 0u) /* this slot is the next tick's: a command never applied */
        d->imp.dcmd_has[d->tick % SIM_DRIVE_RING] = 0u;
    if (!d->motor_mode || !d->have_cmd) return;
    if (d->ticks_since_cmd < UINT32_MAX) d->ticks_since_cmd++;
    if (!d->tripped && d->ticks_since_cmd >= d->watchdog_ticks) {
        d->tripped = 1;
        d->st.watchdog_trips++;
    }
}

int sim_drive_reply(sim_drive_t *d, double q_rad, double qd_rad_s, hal_can_frame_t *f)
{
    sim_drive_imp_t *m = &d->imp;
    if (m->on && d->tick > m->silent_tick) { /* this reply is to a frame of a silent tick */
        d->rx_this_tick = 0;
        d->st.replies_lost += m->late_n;
        m->late_n = 0;
        return 0;
    }
    if (d->rx_this_tick > 0) {
        servo_reply_t r;
        hal_can_frame_t g;
        r.motor_id = d->prof->motor_id;
        r.p_rad = d->sg * (q_rad - d->zero_rad); /* the shaft, from the drive's own zero */
        r.v_rad_s = d->sg * qd_rad_s;
        r.t_Nm = d->tau_Nm / d->sg;
        int err = servo_encode_reply(d->prof, &r, m->e.late_ticks ? &g : f, NULL);
        if (err) return err;
        if (m->e.reply_id_on) (m->e.late_ticks ? &g : f)->id = m->e.reply_id; /* set up wrong */
        d->rx_this_tick = 0;
        if (m->e.late_ticks == 0u) {
            d->st.replies++;
            return 1;
        }
        if (m->late_n == SIM_DRIVE_RING) { /* cannot happen (one a tick, late <= 20): oldest lost */
            m->late_head = (m->late_head + 1u) % SIM_DRIVE_RING;
            m->late_n--;
            d->st.replies_lost++;
        }
        unsigned slot = (m->late_head + m->late_n) % SIM_DRIVE_RING;
        m->late[slot] = g;
        m->late_due[slot] = d->tick + m->e.late_ticks;
        m->late_n++;
    }
    if (m->late_n > 0u && m->late_due[m->late_head] <= d->tick) {
        *f = m->late[m->late_head];
        m->late_head = (m->late_head + 1u) % SIM_DRIVE_RING;
        m->late_n--;
        d->st.replies++;
        d->st.replies_late++;
        return 1;
    }
    return 0;
}
