/* stride HAL — the in-memory CAN bus (hal_membus.h). */
#define _POSIX_C_SOURCE 200809L
#include "hal_membus.h"

#include <errno.h>
#include <string.h>
#include <time.h>

#include "hal_time.h"

#define MEMBUS_POLL_NS 20000L

/* The ring: one producing thread, one consuming thread (see the header). */
static uint32_t load_acq(const uint32_t *p)
{
    return __atomic_load_n(p, __ATOMIC_ACQUIRE);
}

static void store_rel(uint32_t *p, uint32_t v)
{
    __atomic_store_n(p, v, __ATOMIC_RELEASE);
}

/* Producer side: 0, or -ENOBUFS when full (counted in the receiver's rx_dropped). */
static int ring_push(hal_membus_ep_t *ep, const hal_can_frame_t *f)
{
    const uint32_t head = ep->head; /* only this thread writes head */
    const uint32_t tail = load_acq(&ep->tail);
    if (head - tail >= HAL_MEMBUS_RING_LEN) {
        __atomic_fetch_add(&ep->rx_dropped, 1u, __ATOMIC_RELAXED);
        return -ENOBUFS;
    }
    ep->ring[head & (HAL_MEMBUS_RING_LEN - 1u)] = *f;
    store_rel(&ep->head, head + 1u);
    return 0;
}

/* Consumer side: 1 with *f filled, 0 when empty. */
static int ring_pop(hal_membus_ep_t *ep, hal_can_frame_t *f)
{
    const uint32_t tail = ep->tail; /* only this thread writes tail */
    const uint32_t head = load_acq(&ep->head);
    if (head == tail) {
        return 0;
    }
    *f = ep->ring[tail & (HAL_MEMBUS_RING_LEN - 1u)];
    store_rel(&ep->tail, tail + 1u);
    return 1;
}

void hal_membus_init(hal_membus_t *bus)
{
    if (bus != NULL) {
        memset(bus, 0, sizeof *bus);
    }
}

void hal_membus_ep_init(hal_membus_ep_t *ep, hal_membus_t *bus)
{
    if (ep != NULL) {
        memset(ep, 0, sizeof *ep);
        ep->medium = bus;
    }
}

static int membus_open(void *ctx, const hal_can_config_t *cfg)
{
    hal_membus_ep_t *ep = ctx;
    if (ep == NULL || ep->medium == NULL || hal_can_config_check(cfg) != 0) {
        return -EINVAL;
    }
    if (ep->is_open) {
        return -EBUSY;
    }
    hal_membus_t *m = ep->medium;
    if (m->n_ep >= HAL_MEMBUS_MAX_ENDPOINTS) {
        return -ENOSPC;
    }
    hal_membus_ep_init(ep, m); /* fresh ring and counters */
    for (size_t i = 0; i < cfg->n_rx_ids; i++) {
        ep->rx_ids[i] = cfg->rx_ids[i];
    }
    ep->n_rx_ids = cfg->n_rx_ids;
    ep->is_open = 1;
    m->ep[m->n_ep++] = ep;
    return 0;
}

static int membus_send(void *ctx, const hal_can_frame_t *f)
{
    hal_membus_ep_t *ep = ctx;
    if (ep == NULL) {
        return -EINVAL;
    }
    const int err = hal_can_send_check(ep->is_open, &ep->stats, f);
    if (err != 0) {
        return err;
    }
    if (ep->tx_busy_left > 0u) {
        ep->tx_busy_left--;
        ep->stats.tx_busy++;
        return -EAGAIN;
    }
    if (ep->bus_off) {
        ep->stats.tx_errors++;
        return -EIO;
    }
    hal_can_frame_t out = *f;
    for (unsigned i = out.len; i < HAL_CAN_MAX_DLEN; i++) {
        out.data[i] = 0u; /* nothing beyond len travels */
    }
    const hal_membus_t *m = ep->medium;
    for (uint32_t i = 0; i < m->n_ep; i++) {
        hal_membus_ep_t *dst = m->ep[i];
        if (dst != ep && hal_can_filter_admits(dst->rx_ids, dst->n_rx_ids, &out)) {
            (void)ring_push(dst, &out); /* a full ring is the receiver's drop */
        }
    }
    ep->stats.tx_frames++;
    return 0;
}

static int membus_recv(void *ctx, hal_can_frame_t *f, int64_t timeout_ns)
{
    hal_membus_ep_t *ep = ctx;
    if (ep == NULL || f == NULL) {
        return -EINVAL;
    }
    if (!ep->is_open) {
        return HAL_CAN_ENOTOPEN;
    }
    int64_t deadline = 0;
    if (timeout_ns > 0) {
        deadline = hal_time_posix_now_ns() + timeout_ns;
    }
    for (;;) {
        if (ring_pop(ep, f)) {
            if ((f->flags & HAL_CAN_FLAG_ERR) != 0u) {
                hal_can_stats_count_error(&ep->stats, f->id);
            } else {
                ep->stats.rx_frames++;
            }
            return 1;
        }
        if (timeout_ns == 0 || (timeout_ns > 0 && hal_time_posix_now_ns() >= deadline)) {
            return 0;
        }
        const struct timespec nap = {0, MEMBUS_POLL_NS};
        (void)nanosleep(&nap, NULL);
    }
}

static int membus_stats(void *ctx, hal_can_stats_t *out)
{
    const hal_membus_ep_t *ep = ctx;
    if (ep == NULL || out == NULL) {
        return -EINVAL;
    }
    *out = ep->stats;
    out->rx_dropped = __atomic_load_n(&ep->rx_dropped, __ATOMIC_RELAXED);
    return 0;
}

static void membus_close(void *ctx)
{
    hal_membus_ep_t *ep = ctx;
    if (ep == NULL || !ep->is_open || ep->medium == NULL) {
        return;
    }
    hal_membus_t *m = ep->medium;
    for (uint32_t i = 0; i < m->n_ep; i++) {
        if (m->ep[i] == ep) {
            m->ep[i] = m->ep[m->n_ep - 1u];
            m->ep[m->n_ep - 1u] = NULL;
            m->n_ep--;
            break;
        }
    }
    ep->is_open = 0;
}

const hal_can_ops_t hal_membus_ops = {
    .open = membus_open,
    .send = membus_send,
    .recv = membus_recv,
    .stats = membus_stats,
    .close = membus_close,
};

int hal_membus_inject_error(hal_membus_ep_t *ep, uint32_t err_bits)
{
    if (ep == NULL || !ep->is_open || err_bits == 0u) {
        return -EINVAL;
    }
    if ((err_bits & HAL_CAN_ERR_RESTARTED) != 0u) {
        ep->bus_off = 0;
    }
    if ((err_bits & HAL_CAN_ERR_BUSOFF) != 0u) {
        ep->bus_off = 1;
    }
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = err_bits;
    f.flags = HAL_CAN_FLAG_ERR;
    f.len = HAL_CAN_MAX_DLEN;
    return ring_push(ep, &f);
}

int hal_membus_inject_tx_busy(hal_membus_ep_t *ep, uint32_t n)
{
    if (ep == NULL || !ep->is_open) {
        return -EINVAL;
    }
    ep->tx_busy_left = n;
    return 0;
}

uint32_t hal_membus_pending(const hal_membus_ep_t *ep)
{
    if (ep == NULL || !ep->is_open) {
        return 0u;
    }
    return load_acq(&ep->head) - load_acq(&ep->tail);
}
