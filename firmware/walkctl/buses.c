/* walkctl — the buses: open, drain, poll, send, the loopback's stand-in drives, close
 * (walkctl_run.h). */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "walkctl_run.h"

/* Buses the robot table uses: one past the highest bus of any drive or IMU frame. */
static unsigned buses_needed(const walkctl_run_t *w)
{
    unsigned j, n = 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (w->robot->joint[j].drive.bus + 1u > n) n = w->robot->joint[j].drive.bus + 1u;
    if (!w->opt.no_imu) {
        if (w->robot->imu.quat_bus + 1u > n) n = w->robot->imu.quat_bus + 1u;
        if (w->robot->imu.rate_bus + 1u > n) n = w->robot->imu.rate_bus + 1u;
    }
    return n;
}

/* Kernel receive filter for bus b: the reply ids of its drives, its IMU frames, SYNC on bus 0. */
static size_t rx_filter(const walkctl_run_t *w, unsigned b, uint32_t *ids)
{
    size_t n = 0;
    unsigned j;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (w->robot->joint[j].drive.bus == b) ids[n++] = w->robot->joint[j].drive.reply_id;
    if (!w->opt.no_imu && w->robot->imu.quat_bus == b) ids[n++] = w->robot->imu.quat_id;
    if (!w->opt.no_imu && w->robot->imu.rate_bus == b) ids[n++] = w->robot->imu.rate_id;
    if (b == 0) ids[n++] = CTRL_SYNC_ID;
    return n;
}

/* --loopback: per bus a medium with our endpoint and the stand-in drives'. */
static int open_loopback(walkctl_run_t *w, unsigned need)
{
    unsigned b;
    w->n_bus = need;
    fakedrv_init(&w->drv, w->robot, NULL);
    for (b = 0; b < w->n_bus; b++) {
        hal_can_config_t cfg;
        int err;
        memset(&cfg, 0, sizeof cfg);
        cfg.ifname = "loopback";
        cfg.bitrate_bps = w->opt.bitrate_bps;
        hal_membus_init(&w->mb[b]);
        hal_membus_ep_init(&w->ep_ctl[b], &w->mb[b]);
        hal_membus_ep_init(&w->ep_drv[b], &w->mb[b]);
        w->bus[b].ops = w->drv_bus[b].ops = &hal_membus_ops;
        w->bus[b].ctx = &w->ep_ctl[b];
        w->drv_bus[b].ctx = &w->ep_drv[b];
        if ((err = hal_membus_ops.open(&w->ep_ctl[b], &cfg)) != 0 ||
            (err = hal_membus_ops.open(&w->ep_drv[b], &cfg)) != 0) {
            fprintf(stderr, "walkctl: in-memory bus %u: %s\n", b, strerror(-err));
            return 1;
        }
    }
    return 0;
}

/* --can: one SocketCAN interface per bus, filtered to what the bus carries for us. */
static int open_socketcan(walkctl_run_t *w, unsigned need)
{
    unsigned b;
    if (w->opt.n_can < need) {
        fprintf(stderr, "walkctl: the robot table uses %u buses, --can names %u\n", need, w->opt.n_can);
        return 2;
    }
    w->n_bus = w->opt.n_can;
    for (b = 0; b < w->n_bus; b++) {
        uint32_t ids[HAL_CAN_MAX_FILTERS];
        hal_can_config_t cfg;
        int err;
        memset(&cfg, 0, sizeof cfg);
        cfg.ifname = w->opt.ifname[b];
        cfg.rx_ids = ids;
        /* --probe / --zero see every frame: a reply on a wrong id must reach them */
        cfg.n_rx_ids = (w->opt.probe || w->opt.zero_list) ? 0u : rx_filter(w, b, ids);
        cfg.bitrate_bps = w->opt.bitrate_bps;
        w->bus[b].ops = &hal_socketcan_ops;
        w->bus[b].ctx = &w->sock[b];
        err = w->bus[b].ops->open(w->bus[b].ctx, &cfg);
        if (err) {
            fprintf(stderr, "walkctl: cannot open CAN interface %s (bus %u): %s\n", cfg.ifname, b,
                    strerror(-err));
            while (b-- > 0) w->bus[b].ops->close(w->bus[b].ctx);
            return 1;
        }
    }
    return 0;
}

int walkctl_buses_open(walkctl_run_t *w)
{
    unsigned need = buses_needed(w);
    return w->opt.loopback ? open_loopback(w, need) : open_socketcan(w, need);
}

void walkctl_buses_close(walkctl_run_t *w)
{
    unsigned b;
    for (b = 0; b < w->n_bus; b++) {
        w->bus[b].ops->close(w->bus[b].ctx);
        if (w->opt.loopback) w->drv_bus[b].ops->close(w->drv_bus[b].ctx);
    }
}

void walkctl_buses_drain(walkctl_run_t *w)
{
    unsigned b;
    for (b = 0; b < w->n_bus; b++) {
        for (;;) {
            hal_can_frame_t f;
            int r;
            if (w->n_rx >= STRIDE_MAX_RX_PER_TICK) {
                w->rx_overflow++;
                return;
            }
            r = w->bus[b].ops->recv(w->bus[b].ctx, &f, 0);
            if (r == 1) {
                w->rx[w->n_rx].bus = (uint8_t)b;
                w->rx[w->n_rx].f = f;
                w->n_rx++;
                continue;
            }
            if (r < 0 && r != -EAGAIN && r != -EINTR) w->rx_failed[b]++;
            break;
        }
    }
}

/* Bus-off as the HAL latched it (the backends may report it only in their state). */
void walkctl_buses_poll_state(walkctl_run_t *w)
{
    unsigned b;
    for (b = 0; b < w->n_bus; b++) {
        hal_can_stats_t st;
        uint32_t bit = 1u << b;
        if (w->bus[b].ops->stats(w->bus[b].ctx, &st) != 0) continue;
        if ((st.state & HAL_CAN_ERR_BUSOFF) != 0u) {
            if ((w->busoff_seen & bit) == 0u) {
                w->busoff_seen |= bit;
                (void)ctrl_note_bus_off(&w->ctrl, b);
            }
        } else {
            w->busoff_seen &= ~bit;
        }
    }
}

void walkctl_buses_send(walkctl_run_t *w, uint32_t n_tx)
{
    uint32_t i;
    for (i = 0; i < n_tx; i++) {
        const ctrl_frame_t *t = &w->tx[i];
        if (t->bus >= w->n_bus || w->bus[t->bus].ops->send(w->bus[t->bus].ctx, &t->f) != 0)
            w->tx_failed[t->bus < STRIDE_MAX_BUSES ? t->bus : 0]++;
    }
}

static int loop_drive_recv(walkctl_run_t *w, unsigned b, hal_can_frame_t *f)
{
    return w->drv_bus[b].ops->recv(w->drv_bus[b].ctx, f, 0);
}

static void loop_drive_send(walkctl_run_t *w, unsigned b, const hal_can_frame_t *f)
{
    (void)w->drv_bus[b].ops->send(w->drv_bus[b].ctx, f);
}

void walkctl_buses_serve_loopback(walkctl_run_t *w, uint64_t k)
{
    unsigned b, i, n, bus[2];
    hal_can_frame_t imu[2];
    for (b = 0; b < w->n_bus; b++) {
        hal_can_frame_t in, out;
        while (loop_drive_recv(w, b, &in) == 1)
            if (fakedrv_handle(&w->drv, b, &in, &out)) loop_drive_send(w, b, &out);
    }
    n = w->opt.no_imu ? 0u : fakedrv_imu(&w->drv, k, imu, bus);
    for (i = 0; i < n; i++)
        if (bus[i] < w->n_bus) loop_drive_send(w, bus[i], &imu[i]);
}
