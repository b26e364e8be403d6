/* stride simulator — a simulated MIT-mode drive (see sim_drive.h). */
#include "sim_drive.h"

#include <errno.h>
#include <math.h>
#include <string.h>

int sim_drive_init(sim_drive_t *d, const robot_t *r, unsigned joint, uint32_t watchdog_ticks)
{
    if (!d || !r || joint >= STRIDE_NUM_JOINTS || watchdog_ticks == 0) return -EINVAL;
    if (servo_profile_check(&r->joint[joint].drive) != 0) return -EINVAL;
    memset(d, 0, sizeof *d);
    d->prof = &r->joint[joint].drive;
    d->joint = joint;
    d->watchdog_ticks = watchdog_ticks;
    d->last_kind = -1;
    return 0;
}

int sim_drive_rx(sim_drive_t *d, const hal_can_frame_t *f, double q_rad)
{
    servo_drive_msg_t m;
    if (f->id != d->prof->cmd_id || (f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_ERR)) != 0)
        return -ENOENT;
    int err = servo_drive_decode(d->prof, f, &m);
    if (err) {
        d->st.rx_bad++;
        return err;
    }
    switch (m.kind) {
    case SERVO_MSG_ENTER:
        d->motor_mode = 1;
        d->have_cmd = 0;
        d->st.rx_special++;
        break;
    case SERVO_MSG_EXIT:
        d->motor_mode = 0;
        d->have_cmd = 0;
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
        if (!d->motor_mode) {
            d->st.rx_off++;
            break;
        }
        d->cmd = m.cmd;
        d->have_cmd = 1;
        d->ticks_since_cmd = 0;
        d->tripped = 0;
        d->st.rx_cmd++;
        break;
    }
    d->last_kind = (int)m.kind;
    d->rx_this_tick++;
    return 0;
}

double sim_drive_torque(sim_drive_t *d, double q_rad, double qd_rad_s)
{
    double tau = 0.0;
    if (d->motor_mode && d->have_cmd && !d->tripped) {
        const servo_cmd_t *c = &d->cmd;
        double q = q_rad - d->zero_rad;
        tau = c->kp_Nm_per_rad * (c->p_rad - q) + c->kd_Nms_per_rad * (c->v_rad_s - qd_rad_s) + c->t_Nm;
        if (!isfinite(tau)) tau = 0.0;
        if (tau > d->prof->t_max_Nm) {
            tau = d->prof->t_max_Nm;
            d->st.tau_saturated++;
        } else if (tau < d->prof->t_min_Nm) {
            tau = d->prof->t_min_Nm;
            d->st.tau_saturated++;
        }
    }
    d->tau_Nm = tau;
    return tau;
}

void sim_drive_end_tick(sim_drive_t *d)
{
    if (!d->motor_mode || !d->have_cmd) return;
    if (d->ticks_since_cmd < UINT32_MAX) d->ticks_since_cmd++;
    if (!d->tripped && d->ticks_since_cmd >= d->watchdog_ticks) {
        d->tripped = 1;
        d->st.watchdog_trips++;
    }
}

int sim_drive_reply(sim_drive_t *d, double q_rad, double qd_rad_s, hal_can_frame_t *f)
{
    if (d->rx_this_tick == 0) return 0;
    servo_reply_t r;
    r.motor_id = d->prof->motor_id;
    r.p_rad = q_rad - d->zero_rad;
    r.v_rad_s = qd_rad_s;
    r.t_Nm = d->tau_Nm;
    int err = servo_encode_reply(d->prof, &r, f, NULL);
    if (err) return err;
    d->rx_this_tick = 0;
    d->st.replies++;
    return 1;
}
