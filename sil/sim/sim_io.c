/* stride simulator — frames over HAL buses, and the in-process run (see sim_io.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_io.h"

#include <errno.h>
#include <string.h>
#include <time.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

unsigned sim_io_drain(sim_t *s, const hal_can_bus_t *buses, unsigned n, int64_t wait_ns,
                      sim_io_stats_t *st)
{
    unsigned got = 0;
    for (unsigned b = 0; b < n; ++b) {
        for (;;) {
            hal_can_frame_t f;
            int r = buses[b].ops->recv(buses[b].ctx, &f, b == 0 ? wait_ns : 0);
            if (r == 1) {
                got++;
                wait_ns = 0;
                if (f.flags & HAL_CAN_FLAG_ERR) st->err_frames++;
                else (void)sim_rx(s, b, &f);
                continue;
            }
            if (r < 0 && r != -EAGAIN && r != -EINTR) st->rx_failed++;
            break;
        }
    }
    return got;
}

void sim_io_send(const hal_can_bus_t *buses, unsigned n_bus, const sim_frame_t *out, unsigned n,
                 sim_io_stats_t *st)
{
    for (unsigned i = 0; i < n; ++i) {
        int err = -EINVAL;
        if (out[i].bus < n_bus) {
            const hal_can_bus_t *b = &buses[out[i].bus];
            for (int tries = 0; (err = b->ops->send(b->ctx, &out[i].f)) == -EAGAIN && tries < 1000; ++tries) {
                struct timespec ts = {0, 20000};
                nanosleep(&ts, NULL);
            }
        }
        if (err) st->tx_failed++;
    }
}

int sim_inproc_run(sim_inproc_t *ip, sim_t *s, ctrl_t *c, double max_s, sim_io_step_fn on_step,
                   void *user)
{
    hal_can_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.ifname = "mem";
    cfg.bitrate_bps = 1000000u;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        hal_membus_init(&ip->medium[b]);
        hal_membus_ep_init(&ip->sim_ep[b], &ip->medium[b]);
        hal_membus_ep_init(&ip->ctl_ep[b], &ip->medium[b]);
        ip->sim_bus[b].ops = &hal_membus_ops;
        ip->sim_bus[b].ctx = &ip->sim_ep[b];
        ip->ctl_bus[b].ops = &hal_membus_ops;
        ip->ctl_bus[b].ctx = &ip->ctl_ep[b];
        if (ip->sim_bus[b].ops->open(ip->sim_bus[b].ctx, &cfg) != 0 ||
            ip->ctl_bus[b].ops->open(ip->ctl_bus[b].ctx, &cfg) != 0)
            return -EIO;
    }
    sim_frame_t out[SIM_MAX_OUT];
    uint64_t k = 0;
    int rc = 0;
    double t0 = now_s();
    while (!sim_all_exited(s) && sim_time_s(s) < max_s) {
        uint32_t n_rx = 0, n_tx = 0;
        for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
            hal_can_frame_t f;
            while (n_rx < STRIDE_MAX_RX_PER_TICK && ip->ctl_bus[b].ops->recv(ip->ctl_bus[b].ctx, &f, 0) == 1) {
                ip->rx[n_rx].bus = (uint8_t)b;
                ip->rx[n_rx].f = f;
                n_rx++;
            }
        }
        double tc = now_s();
        int err = ctrl_tick(c, (double)k * s->cfg.period_s, ip->rx, n_rx, ip->tx, STRIDE_MAX_TX_PER_TICK, &n_tx);
        ip->ctrl_wall_s += now_s() - tc;
        if (err) {
            rc = err;
            break;
        }
        if (ctrl_done(c) && n_tx == 0) break;
        for (uint32_t i = 0; i < n_tx; ++i) {
            const hal_can_bus_t *b = &ip->ctl_bus[ip->tx[i].bus % STRIDE_MAX_BUSES];
            if (ip->tx[i].bus >= STRIDE_MAX_BUSES || b->ops->send(b->ctx, &ip->tx[i].f) != 0)
                ip->ctl_tx_failed++;
        }
        sim_io_drain(s, ip->sim_bus, STRIDE_MAX_BUSES, 0, &ip->st);
        unsigned n_out = 0;
        sim_step(s, out, &n_out);
        sim_io_send(ip->sim_bus, STRIDE_MAX_BUSES, out, n_out, &ip->st);
        if (on_step) on_step(user, s);
        k++;
    }
    ip->wall_s = now_s() - t0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        ip->sim_bus[b].ops->close(ip->sim_bus[b].ctx);
        ip->ctl_bus[b].ops->close(ip->ctl_bus[b].ctx);
    }
    return rc;
}
