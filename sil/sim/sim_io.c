/* stride simulator — frames over HAL buses, and the in-process run (see sim_io.h). */
#define _POSIX_C_SOURCE 200809L
#include "sim_io.h"

#include <errno.h>
#include <stdio.h>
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
    sim_io_send_err(buses, n_bus, out, n, st, NULL, NULL);
}

void sim_io_send_err(const hal_can_bus_t *buses, unsigned n_bus, const sim_frame_t *out, unsigned n,
                     sim_io_stats_t *st, sim_io_err_fn err_fn, void *err_ctx)
{
    for (unsigned i = 0; i < n; ++i) {
        int err = -EINVAL;
        if (out[i].f.flags & HAL_CAN_FLAG_ERR) {
            if (!err_fn || err_fn(err_ctx, out[i].bus, out[i].f.id) != 0) st->err_unsent++;
            continue;
        }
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

/* An error frame into the controller's endpoint of the bus (sim_io_err_fn). */
static int inject_ctl(void *ctx, unsigned bus, uint32_t err_bits)
{
    sim_inproc_t *ip = ctx;
    if (bus >= STRIDE_MAX_BUSES) return -EINVAL;
    return hal_membus_inject_error(&ip->ctl_ep[bus], err_bits);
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
        if (s->canf.on) { /* the simulator's lane of the CAN faults */
            unsigned n_in = 0;
            for (uint32_t i = 0; i < n_tx && n_in < STRIDE_MAX_TX_PER_TICK; ++i) {
                ip->cf_in[n_in].bus = ip->tx[i].bus;
                ip->cf_in[n_in].f = ip->tx[i].f;
                n_in++;
            }
            unsigned n_pass = sim_canfault_pass(&s->canf, SIM_CF_TO_SIM, k, ip->cf_in, n_in, ip->cf_out,
                                                STRIDE_MAX_TX_PER_TICK);
            for (unsigned i = 0; i < n_pass; ++i) {
                ip->tx[i].bus = ip->cf_out[i].bus;
                ip->tx[i].f = ip->cf_out[i].f;
            }
            n_tx = n_pass;
        }
        for (uint32_t i = 0; i < n_tx; ++i) {
            const hal_can_bus_t *b = &ip->ctl_bus[ip->tx[i].bus % STRIDE_MAX_BUSES];
            if (ip->tx[i].bus >= STRIDE_MAX_BUSES || b->ops->send(b->ctx, &ip->tx[i].f) != 0)
                ip->ctl_tx_failed++;
        }
        sim_io_drain(s, ip->sim_bus, STRIDE_MAX_BUSES, 0, &ip->st);
        unsigned n_out = 0;
        sim_step(s, out, &n_out);
        sim_io_send_err(ip->sim_bus, STRIDE_MAX_BUSES, out, n_out, &ip->st, inject_ctl, ip);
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

int sim_inproc_write_results(const sim_inproc_t *ip, const sim_t *s, const ctrl_t *c, FILE *f,
                             double wall_s)
{
    const ctrl_counters_t *n = &c->cnt;
    uint64_t bus_off = 0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) bus_off += n->bus_off[b];
    fprintf(f, "{\n");
    int err = sim_write_results_keys(s, f, "inproc", wall_s);
    fprintf(f, ",\n  \"ctrl_mode\": \"%s\",\n  \"ctrl_fault\": \"%s\",\n  \"ctrl_fault_joint\": %d,\n"
               "  \"ctrl_fault_bus\": %d,\n  \"ctrl_fault_t_s\": %.6f,\n  \"ctrl_fault_value\": %.6f,\n",
            ctrl_mode_name(c->mode), ctrl_fault_name(c->fault), c->fault_joint, c->fault_bus,
            c->fault == CTRL_FAULT_NONE ? -1.0 : c->fault_t_s, c->fault_value);
    fprintf(f, "  \"ctrl_rx_replies\": %llu,\n  \"ctrl_rx_garbage\": %llu,\n  \"ctrl_rx_err_frames\": %llu,\n"
               "  \"ctrl_rx_nonfinite\": %llu,\n  \"ctrl_stale_joint_ticks\": %llu,\n  \"ctrl_bus_off\": %llu,\n"
               "  \"ctrl_tx_failed\": %llu,\n  \"ctrl_kin_clamped\": %llu,\n  \"ctrl_rate_clamped\": %llu,\n"
               "  \"ctrl_tau_saturated\": %llu\n}\n",
            (unsigned long long)n->rx_replies, (unsigned long long)n->rx_garbage,
            (unsigned long long)n->rx_err_frames, (unsigned long long)n->rx_nonfinite,
            (unsigned long long)n->stale_joint_ticks, (unsigned long long)bus_off,
            (unsigned long long)ip->ctl_tx_failed, (unsigned long long)n->kin_clamped,
            (unsigned long long)n->rate_clamped, (unsigned long long)n->tau_saturated);
    return err || ferror(f) ? -EIO : 0;
}
