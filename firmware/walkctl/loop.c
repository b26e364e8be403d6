/* walkctl — the two loops and the tick between them (walkctl_run.h). Everything here is
 * RT-safe: no allocation, no printing, no blocking call but the tick's own wait. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "walkctl_run.h"

/* ---- the tick ----------------------------------------------------------------------------- */

/* A stop signal (SIGINT, SIGTERM) or the end of --duration asks the controller to stop. */
static void take_stop_requests(walkctl_run_t *w, double t_s)
{
    int sig = rt_stop_signal();
    if (sig && !w->stop_signal) {
        w->stop_signal = sig;
        ctrl_request_stop(&w->ctrl);
    }
    if (w->opt.duration_s > 0.0 && t_s >= w->opt.duration_s) ctrl_request_stop(&w->ctrl);
}

/* A mode change: logged for the results file (the first WALKCTL_MODE_LOG_MAX) and published. */
static void record_mode(walkctl_run_t *w, uint64_t k, double t_s)
{
    if (w->ctrl.mode == w->last_mode) return;
    if (w->n_modes < WALKCTL_MODE_LOG_MAX) {
        w->modes[w->n_modes].t_s = t_s;
        w->modes[w->n_modes].mode = w->ctrl.mode;
        w->n_modes++;
    }
    if (w->tlm_on) tlm_walkctl_mode_event(&w->tlm, &w->ctrl, k, t_s, w->last_mode);
    w->last_mode = w->ctrl.mode;
}

/* While walking or stopping, the pattern's COM every WALKCTL_COM_EVERY_S for the results file. */
static void record_com(walkctl_run_t *w, uint64_t k, double t_s)
{
    if (!(w->ctrl.mode == CTRL_MODE_WALK || w->ctrl.mode == CTRL_MODE_STOP) ||
        k % (uint64_t)lround(WALKCTL_COM_EVERY_S * w->opt.rate_hz) != 0u)
        return;
    if (w->n_com < WALKCTL_COM_MAX_SAMPLES) {
        w->com[w->n_com].t_s = t_s;
        memcpy(w->com[w->n_com].com_m, w->ctrl.pattern.com_m, sizeof w->com[0].com_m);
        w->n_com++;
    } else {
        w->com_dropped++;
    }
}

/* The tick's telemetry records: the controller's state and the loop's measurements. */
static void publish_tick(walkctl_run_t *w, uint64_t k, double t_s)
{
    tlm_walkctl_loop_t l;
    l.period_ns = (int64_t)llround(1e9 / w->opt.rate_hz);
    l.latency_ns = w->tlm_lat_ns;
    l.compute_ns = w->tlm_compute_ns;
    l.lat = &w->lat;
    l.compute = &w->compute;
    l.overruns = w->overruns;
    l.missed_sync = w->missed_sync;
    l.n_bus = w->n_bus;
    l.bus = w->bus;
    l.load_worst = w->tlm_load;
    l.tx_failed = w->tx_failed;
    l.rx_failed = w->rx_failed;
    l.bitrate_bps = w->opt.bitrate_bps;
    (void)tlm_walkctl_tick(&w->tlm, &w->tlmw, &w->ctrl, k, t_s, &l);
}

/* One controller tick at tick index k: the frames in w->rx, the frames out sent. */
static void tick(walkctl_run_t *w, uint64_t k)
{
    uint32_t n_tx = 0;
    double t_s = (double)k / w->opt.rate_hz;
    take_stop_requests(w, t_s);
    walkctl_buses_poll_state(w);
    if (w->tlm_on && w->opt.commands) (void)tlm_walkctl_commands(&w->tlm, &w->tlmw, &w->ctrl, k, t_s);
    /* a refused tick sends nothing (n_tx 0), the latching one the damping frames */
    (void)tickguard_tick(&w->guard, w->cfg.stale_ticks, &w->ctrl, t_s, w->rx, w->n_rx, w->tx,
                         STRIDE_MAX_TX_PER_TICK, &n_tx);
    w->n_rx = 0;
    walkctl_buses_send(w, n_tx);
    if (w->opt.loopback) walkctl_buses_serve_loopback(w, k);
    record_mode(w, k, t_s);
    record_com(w, k, t_s);
    if (w->tlm_on) publish_tick(w, k, t_s);
}

/* ---- --clock monotonic -------------------------------------------------------------------- */

void walkctl_loop_monotonic(walkctl_run_t *w)
{
    const int64_t period_ns = (int64_t)llround(1e9 / w->opt.rate_hz);
    int64_t t_next = rt_now_ns() + period_ns;
    uint64_t k = 0;
    while (!ctrl_done(&w->ctrl) && !w->guard.latched) {
        int64_t wake, end;
        while (rt_sleep_until_ns(t_next) == -EINTR) {
        }
        wake = rt_now_ns();
        rt_hist_add(&w->lat, wake - t_next);
        w->tlm_lat_ns = wake - t_next;
        walkctl_buses_drain(w);
        tick(w, k);
        end = rt_now_ns();
        rt_hist_add(&w->compute, end - wake);
        w->tlm_compute_ns = end - wake;
        if (end > t_next + period_ns) w->overruns++;
        k++;
        t_next += period_ns;
        if (end > t_next + period_ns) {
            /* Woken or finished so late that whole periods have gone by: skip them rather than
             * send a burst of catch-up ticks onto the buses. Controller time stays wall time. */
            int64_t missed = (end - t_next) / period_ns;
            t_next += missed * period_ns;
            k += (uint64_t)missed;
            w->skipped_ticks += (uint64_t)missed;
        }
    }
}

/* ---- --clock sync ------------------------------------------------------------------------- */

/* The SYNC counter as far as the loop has seen it. */
typedef struct {
    int have_counter;
    uint8_t last_counter;
} sync_seen_t;

static int is_sync(const hal_can_frame_t *f)
{
    return f->id == CTRL_SYNC_ID &&
           (f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_ERR)) == 0u && f->len == 1u;
}

/* Wait on bus 0 for the next tick's SYNC, at most timeout_ns from t_wait; other frames go to
 * w->rx for the tick. Returns 1 when it came, 0 on the timeout. */
static int wait_sync(walkctl_run_t *w, sync_seen_t *s, int64_t t_wait, int64_t timeout_ns)
{
    for (;;) {
        hal_can_frame_t f;
        int64_t left = timeout_ns - (rt_now_ns() - t_wait);
        int r;
        if (left <= 0) return 0;
        r = w->bus[0].ops->recv(w->bus[0].ctx, &f, left);
        if (r == 1) {
            if (is_sync(&f)) {
                if (s->have_counter && f.data[0] == s->last_counter) {
                    /* the same counter again: a start-up SYNC the simulator sent before our
                     * first frames reached it (it repeats counter 0 every 20 ms until
                     * then), not a tick. Ticking on it would put us one tick ahead. */
                    w->early_sync++;
                    continue;
                }
                if (s->have_counter) w->missed_sync += (uint8_t)(f.data[0] - s->last_counter - 1u);
                s->last_counter = f.data[0];
                s->have_counter = 1;
                return 1;
            } else if (w->n_rx < STRIDE_MAX_RX_PER_TICK) {
                w->rx[w->n_rx].bus = 0;
                w->rx[w->n_rx].f = f;
                w->n_rx++;
            } else {
                w->rx_overflow++;
            }
        } else if (r < 0 && r != -EINTR && r != -EAGAIN) {
            w->rx_failed[0]++;
        }
    }
}

/* Before our first frame the simulator sends a SYNC every 20 ms without stepping: several may
 * be queued by the first tick. Start on the newest; the older ones are not missed ticks. */
static void skip_startup_syncs(walkctl_run_t *w, sync_seen_t *s)
{
    hal_can_frame_t f;
    while (w->bus[0].ops->recv(w->bus[0].ctx, &f, 0) == 1) {
        if (is_sync(&f)) {
            s->last_counter = f.data[0];
            w->early_sync++;
        } else if (w->n_rx < STRIDE_MAX_RX_PER_TICK) {
            w->rx[w->n_rx].bus = 0;
            w->rx[w->n_rx].f = f;
            w->n_rx++;
        }
    }
}

/* The time master is gone: leave the drives damped and out of motor mode as far as we can
 * without its ticks (controller time goes on from tick k). */
static void damp_without_master(walkctl_run_t *w, uint64_t k)
{
    uint32_t n_tx = 0;
    ctrl_request_stop(&w->ctrl);
    while (!ctrl_done(&w->ctrl) && w->ctrl.tick < k + 100000u) {
        (void)ctrl_tick(&w->ctrl, (double)k / w->opt.rate_hz, NULL, 0, w->tx, STRIDE_MAX_TX_PER_TICK,
                        &n_tx);
        if (w->ctrl.mode == CTRL_MODE_EXIT) {
            walkctl_buses_send(w, n_tx);
            break;
        }
        k++;
    }
}

void walkctl_loop_sync(walkctl_run_t *w)
{
    const int64_t timeout_ns = (int64_t)w->opt.sync_timeout_ms * 1000000;
    sync_seen_t s = {0, 0};
    uint64_t k = 0;
    while (!ctrl_done(&w->ctrl) && !w->guard.latched) {
        int64_t t_wait = rt_now_ns(), t_start;
        if (!wait_sync(w, &s, t_wait, timeout_ns)) {
            w->sync_lost = 1;
            break;
        }
        if (k == 0) skip_startup_syncs(w, &s);
        t_start = rt_now_ns();
        rt_hist_add(&w->sync_wait, t_start - t_wait);
        walkctl_buses_drain(w);
        tick(w, k);
        w->tlm_compute_ns = rt_now_ns() - t_start;
        rt_hist_add(&w->compute, w->tlm_compute_ns);
        k++;
    }
    if (w->sync_lost) damp_without_master(w, k);
}
