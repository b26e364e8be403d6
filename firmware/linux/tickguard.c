/* stride — walkctl's handling of a failed controller tick (contract in tickguard.h). */
#include "tickguard.h"

#include <errno.h>
#include <string.h>

#include "servo.h"

void tickguard_init(tickguard_t *g)
{
    memset(g, 0, sizeof *g);
}

/* Every drive's damping frame at its last measured position into tx[0..joints). 0, or the
 * codec's error (a profile ctrl_init would have refused). */
static int damping_frames(const ctrl_t *c, ctrl_frame_t *tx)
{
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &c->robot->joint[j].drive;
        servo_cmd_t cmd;
        int err;
        cmd.p_rad = c->joint[j].q_rad;
        cmd.v_rad_s = 0.0;
        cmd.kp_Nm_per_rad = 0.0;
        cmd.kd_Nms_per_rad = c->robot->damping_kd_Nms_per_rad;
        cmd.t_Nm = 0.0;
        tx[j].bus = d->bus;
        err = servo_encode_cmd(d, &cmd, &tx[j].f, NULL);
        if (err) return err;
    }
    return 0;
}

int tickguard_tick(tickguard_t *g, uint32_t limit, ctrl_t *c, double t_s, const ctrl_frame_t *rx,
                   uint32_t n_rx, ctrl_frame_t *tx, uint32_t max_tx, uint32_t *n_tx)
{
    int err;
    if (g == NULL || n_tx == NULL) return -EINVAL;
    *n_tx = 0;
    if (g->latched) return -ESHUTDOWN;
    err = ctrl_tick(c, t_s, rx, n_rx, tx, max_tx, n_tx);
    if (err == 0) {
        g->run = 0;
        return 0;
    }
    *n_tx = 0; /* ctrl.h says so already; the guard does not rely on it */
    g->failed++;
    if (g->run < UINT32_MAX) g->run++;
    g->last_err = err;
    if (g->run >= (limit > 0u ? limit : 1u)) {
        g->latched = 1;
        if (c != NULL && tx != NULL && max_tx >= STRIDE_NUM_JOINTS && damping_frames(c, tx) == 0)
            *n_tx = STRIDE_NUM_JOINTS;
    }
    return err;
}
