/* stride — probing the drives (contract in probe.h). */
#include "probe.h"

#include <errno.h>
#include <stddef.h>
#include <string.h>

#include "servo.h"

int probe_init(probe_t *p, const robot_t *robot)
{
    unsigned j;
    if (p == NULL || robot == NULL) return -EINVAL;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (servo_profile_check(&robot->joint[j].drive) != 0) return -EINVAL;
    memset(p, 0, sizeof *p);
    p->robot = robot;
    return 0;
}

int probe_queries(const probe_t *p, hal_can_frame_t f[STRIDE_NUM_JOINTS], uint8_t bus[STRIDE_NUM_JOINTS])
{
    unsigned j;
    if (p == NULL || p->robot == NULL || f == NULL || bus == NULL) return -EINVAL;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &p->robot->joint[j].drive;
        int err = servo_encode_special(d, SERVO_MSG_EXIT, &f[j]);
        if (err) return err;
        bus[j] = d->bus;
    }
    return (int)STRIDE_NUM_JOINTS;
}

int probe_rx(probe_t *p, unsigned bus, const hal_can_frame_t *f)
{
    unsigned j;
    if (p == NULL || p->robot == NULL || f == NULL) return -EINVAL;
    p->frames++;
    if ((f->flags & HAL_CAN_FLAG_ERR) != 0u) {
        p->err_frames++;
        return -ENOENT;
    }
    if ((f->flags & (HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_EXT)) != 0u || f->len != 6u) {
        p->foreign++;
        return -ENOENT;
    }
    /* its own reply id first: the drive whose reply id and motor id both match */
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &p->robot->joint[j].drive;
        probe_joint_t *pj = &p->joint[j];
        servo_reply_t r;
        if (d->reply_id != f->id || d->motor_id != f->data[0]) continue;
        if (d->bus != bus) {
            pj->wrong_bus++;
            pj->wrong_bus_seen = (uint8_t)bus;
            return (int)j;
        }
        if (servo_decode_reply_for(d, f, &r) != 0) continue;
        if (pj->replies == 0u) {
            pj->q_rad = r.p_rad;
            pj->qd_rad_s = r.v_rad_s;
            pj->tau_Nm = r.t_Nm;
        }
        pj->replies++;
        return (int)j;
    }
    /* a drive's motor id in byte 0 on an id that is not its reply id (nor another drive's
     * with that motor id: handled above), on the drive's bus */
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &p->robot->joint[j].drive;
        if (d->motor_id != f->data[0] || d->bus != bus || d->reply_id == f->id) continue;
        p->joint[j].wrong_id++;
        p->joint[j].wrong_id_seen = (uint16_t)f->id;
        return (int)j;
    }
    p->foreign++;
    return -ENOENT;
}

unsigned probe_finish(probe_t *p)
{
    unsigned j, n = 0;
    if (p == NULL || p->robot == NULL) return 0u;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_joint_t *rj = &p->robot->joint[j];
        probe_joint_t *pj = &p->joint[j];
        unsigned fl = 0u;
        if (pj->replies == 0u) fl |= PROBE_SILENT;
        if (pj->replies > 1u) fl |= PROBE_DUPLICATE;
        if (pj->wrong_id > 0u) fl |= PROBE_WRONG_ID;
        if (pj->wrong_bus > 0u) fl |= PROBE_WRONG_BUS;
        if (pj->replies > 0u && (pj->q_rad < rj->q_min_rad || pj->q_rad > rj->q_max_rad))
            fl |= PROBE_OUT_OF_LIMITS;
        pj->flags = fl;
        if (fl) n++;
    }
    return n;
}

int probe_busy_frame(const robot_t *robot, const hal_can_frame_t *f)
{
    unsigned j;
    if (robot == NULL || f == NULL) return 0;
    if ((f->flags & (HAL_CAN_FLAG_ERR | HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR)) != 0u) return 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &robot->joint[j].drive;
        if (f->id == d->cmd_id || f->id == d->reply_id) return 1;
    }
    return 0;
}

const char *probe_flag_name(unsigned flag)
{
    switch (flag) {
    case PROBE_SILENT: return "silent";
    case PROBE_DUPLICATE: return "duplicate id";
    case PROBE_WRONG_ID: return "wrong reply id";
    case PROBE_WRONG_BUS: return "wrong bus";
    case PROBE_OUT_OF_LIMITS: return "out of limits";
    default: return "?";
    }
}
