/* stride — in-process stand-in drives (contract in fakedrv.h). */
#include "fakedrv.h"

#include <string.h>

#include "imu.h"
#include "servo.h"

void fakedrv_init(fakedrv_t *d, const robot_t *robot, const double *q0_rad)
{
    unsigned j;
    memset(d, 0, sizeof *d);
    d->robot = robot;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *dr = &robot->joint[j].drive;
        const double q = q0_rad ? q0_rad[j] : 0.0;
        d->q_rad[j] = (double)dr->direction * dr->gear_ratio * (q - dr->zero_offset_rad);
    }
}

int fakedrv_handle(fakedrv_t *d, unsigned bus, const hal_can_frame_t *in, hal_can_frame_t *reply)
{
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *dr = &d->robot->joint[j].drive;
        servo_drive_msg_t m;
        servo_reply_t r;
        if (dr->bus != bus || servo_drive_decode(dr, in, &m) != 0) continue;
        switch (m.kind) {
        case SERVO_MSG_ENTER:
            d->motor_mode[j] = 1u;
            break;
        case SERVO_MSG_EXIT:
            d->motor_mode[j] = 0u;
            d->qd_rad_s[j] = 0.0;
            d->tau_Nm[j] = 0.0;
            break;
        case SERVO_MSG_ZERO:
            d->q_rad[j] = 0.0;
            break;
        case SERVO_MSG_CMD:
            if (d->motor_mode[j]) {
                d->q_rad[j] = m.cmd.p_rad;
                d->qd_rad_s[j] = m.cmd.v_rad_s;
                d->tau_Nm[j] = m.cmd.t_Nm;
            }
            break;
        }
        r.motor_id = dr->motor_id;
        r.p_rad = d->q_rad[j];
        r.v_rad_s = d->qd_rad_s[j];
        r.t_Nm = d->tau_Nm[j];
        d->frames++;
        if (servo_encode_reply(dr, &r, reply, NULL) != 0) break;
        return 1;
    }
    d->ignored++;
    return 0;
}

unsigned fakedrv_in_motor_mode(const fakedrv_t *d)
{
    unsigned j, n = 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) n += d->motor_mode[j];
    return n;
}

unsigned fakedrv_imu(const fakedrv_t *d, uint64_t tick, hal_can_frame_t out[2], unsigned bus[2])
{
    const robot_imu_t *imu = &d->robot->imu;
    const imu_quat_t up = {1.0, 0.0, 0.0, 0.0};
    const double still[3] = {0.0, 0.0, 0.0};
    if (imu->period_ticks == 0u || tick % imu->period_ticks != 0u) return 0u;
    if (imu_encode_quat(imu->quat_id, &up, &out[0]) != 0 ||
        imu_encode_rate(imu->rate_id, still, &out[1], NULL) != 0)
        return 0u;
    bus[0] = imu->quat_bus;
    bus[1] = imu->rate_bus;
    return 2u;
}
