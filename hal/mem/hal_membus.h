/* stride HAL — an in-memory CAN bus: the hal_can.h operations without sockets.
 *
 * For unit tests and walksim's in-process mode. A medium (hal_membus_t, one per bus) links up
 * to HAL_MEMBUS_MAX_ENDPOINTS endpoints (hal_membus_ep_t: the controller, the simulated drives,
 * the IMU, a test's spy...). A frame sent by one endpoint is delivered to every other open
 * endpoint on the medium whose filter (hal_can_config_t.rx_ids, as on SocketCAN) admits it;
 * the sender never receives its own frame. Each endpoint has a fixed receive ring of
 * HAL_MEMBUS_RING_LEN frames; a frame that finds a ring full is dropped and counted in that
 * endpoint's rx_dropped. No allocation anywhere: the caller declares medium and endpoints
 * (static storage or its own structs) and they must outlive their use.
 *
 *   hal_membus_t bus0;            hal_membus_init(&bus0);
 *   hal_membus_ep_t ctl, drv;     hal_membus_ep_init(&ctl, &bus0); hal_membus_ep_init(&drv, &bus0);
 *   hal_can_bus_t h = {&hal_membus_ops, &ctl};   h.ops->open(h.ctx, &cfg); ...
 *
 * Faults for tests: hal_membus_inject_error() puts an error frame (HAL_CAN_ERR_* bits) into one
 * endpoint's ring as its controller would report it; HAL_CAN_ERR_BUSOFF also makes that
 * endpoint's sends fail with -EIO (tx_errors) until HAL_CAN_ERR_RESTARTED is injected.
 * hal_membus_inject_tx_busy() makes the next n sends of an endpoint fail with -EAGAIN (tx_busy).
 *
 * Threads: single-threaded by default. It is also safe across two threads when every endpoint
 * is used (send, recv, stats, inject) by one thread only — e.g. the controller's endpoints in
 * one thread and the drives' in another: each ring then has one producing and one consuming
 * thread and is a lock-free single-producer / single-consumer queue (acquire / release
 * atomics on its indices, a relaxed atomic drop counter). open, close and hal_membus_init must
 * not run while another thread uses the medium. With more than one producing thread per
 * endpoint it is not safe.
 *
 * send, recv (with timeout 0) and stats are RT-safe: O(endpoints + filter ids), no syscalls.
 * recv with a timeout polls the ring with 20 us sleeps until the deadline; a timeout < 0
 * waits until a frame arrives, which only another thread can make happen.
 */
#ifndef STRIDE_HAL_MEMBUS_H
#define STRIDE_HAL_MEMBUS_H

#include <stddef.h>
#include <stdint.h>
#include "hal_can.h"

#define HAL_MEMBUS_MAX_ENDPOINTS 16u /* controller + 3 drives + IMU + spies, with room */
#define HAL_MEMBUS_RING_LEN 64u      /* frames per endpoint ring; a power of two */

#if (HAL_MEMBUS_RING_LEN & (HAL_MEMBUS_RING_LEN - 1u)) != 0u || HAL_MEMBUS_RING_LEN < 2u
#error "HAL_MEMBUS_RING_LEN must be a power of two"
#endif

typedef struct hal_membus_ep hal_membus_ep_t;

/* The medium: which endpoints are open on it. */
typedef struct {
    hal_membus_ep_t *ep[HAL_MEMBUS_MAX_ENDPOINTS];
    uint32_t n_ep;
} hal_membus_t;

/* One endpoint. Fields are the backend's; read them through the ops. */
struct hal_membus_ep {
    hal_membus_t *medium;
    int is_open;
    uint32_t rx_ids[HAL_CAN_MAX_FILTERS];
    size_t n_rx_ids;
    hal_can_frame_t ring[HAL_MEMBUS_RING_LEN];
    uint32_t head;       /* next slot to write (producers), free-running */
    uint32_t tail;       /* next slot to read (the consumer), free-running */
    uint64_t rx_dropped; /* frames that found the ring full (producers, atomic) */
    uint32_t tx_busy_left; /* injected: sends still to refuse with -EAGAIN */
    int bus_off;         /* injected bus-off: sends fail with -EIO */
    hal_can_stats_t stats; /* tx_* by the sender, rx_* and errors by the consumer */
};

/* An empty medium. Not RT-safe only in that it must not race with users. */
void hal_membus_init(hal_membus_t *bus);

/* A closed endpoint on `bus` (zeroes it). Open it through hal_membus_ops.open. */
void hal_membus_ep_init(hal_membus_ep_t *ep, hal_membus_t *bus);

/* The ops; ctx is a hal_membus_ep_t *. open: -EINVAL bad config or endpoint without medium,
 * -EBUSY already open, -ENOSPC medium full. The ifname is ignored. */
extern const hal_can_ops_t hal_membus_ops;

/* Put an error frame with the HAL_CAN_ERR_* bits err_bits (non-zero) into ep's ring (see
 * above). Returns 0, -EINVAL (not open, no bits), or -ENOBUFS when the ring is full (the frame
 * is dropped and counted, the bus-off state is still set). */
int hal_membus_inject_error(hal_membus_ep_t *ep, uint32_t err_bits);

/* Refuse ep's next n sends with -EAGAIN (counted as tx_busy). 0 or -EINVAL. */
int hal_membus_inject_tx_busy(hal_membus_ep_t *ep, uint32_t n);

/* Frames waiting in ep's ring (0 for a closed endpoint). */
uint32_t hal_membus_pending(const hal_membus_ep_t *ep);

#endif /* STRIDE_HAL_MEMBUS_H */
