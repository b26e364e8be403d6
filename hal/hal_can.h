/* stride HAL — the CAN contract.
 *
 * A bus is a const table of operations plus a backend context: the firmware core and walkctl
 * see only this header, never <linux/can.h>. Backends: SocketCAN (hal_socketcan.h, vcan and real
 * can0..can3 alike) and an in-memory bus (hal_membus.h, unit tests and in-process simulation).
 * Which one a program uses is chosen when it is linked and wired in main().
 *
 * Every operation returns 0 (or a count) on success, or a negative errno value. All operations
 * but open/close are RT-safe: no allocation, and send never blocks.
 */
#ifndef STRIDE_HAL_CAN_H
#define STRIDE_HAL_CAN_H

#include <errno.h>
#include <stddef.h>
#include <stdint.h>

#define HAL_CAN_MAX_DLEN 8u

/* What send and recv return on a bus that is not open (never opened, or closed), on every
 * backend and before any check of the frame: a caller tells "not open" from a bad frame
 * (-EINVAL) and from a failing bus (-EIO). A NULL context is a programmer error: -EINVAL. */
#define HAL_CAN_ENOTOPEN (-EBADF)

/* hal_can_frame_t.flags */
#define HAL_CAN_FLAG_EXT 0x01u /* 29-bit identifier */
#define HAL_CAN_FLAG_RTR 0x02u /* remote request */
#define HAL_CAN_FLAG_ERR 0x04u /* error frame from the controller; id holds HAL_CAN_ERR_* bits */

/* Error classes carried in the id of an error frame (backend-neutral). */
#define HAL_CAN_ERR_BUSOFF 0x01u
#define HAL_CAN_ERR_PASSIVE 0x02u
#define HAL_CAN_ERR_WARNING 0x04u
#define HAL_CAN_ERR_CTRL 0x08u /* other controller problem (overrun, ...) */
#define HAL_CAN_ERR_TX_TIMEOUT 0x10u
#define HAL_CAN_ERR_RESTARTED 0x20u
#define HAL_CAN_ERR_OTHER 0x40u

#define HAL_CAN_SFF_MASK 0x7FFu
#define HAL_CAN_EFF_MASK 0x1FFFFFFFu

/* One classical CAN frame. */
typedef struct {
    uint32_t id;    /* 11-bit (or 29-bit with HAL_CAN_FLAG_EXT) identifier */
    uint8_t flags;  /* HAL_CAN_FLAG_* */
    uint8_t len;    /* data length, 0..8 */
    uint8_t data[HAL_CAN_MAX_DLEN];
} hal_can_frame_t;

/* Counters a backend keeps per bus. Monotonic; never reset while open. */
typedef struct {
    uint64_t tx_frames;   /* frames handed to the bus */
    uint64_t tx_busy;     /* sends refused because the queue was full (ENOBUFS/EAGAIN) */
    uint64_t tx_errors;   /* other send failures */
    uint64_t rx_frames;   /* data frames received */
    uint64_t rx_dropped;  /* frames the receive queue dropped (SO_RXQ_OVFL or ring full) */
    uint64_t rx_errors;   /* receive failures (short reads, ...) */
    uint64_t err_frames;  /* error frames seen */
    uint64_t bus_off;     /* bus-off events */
    uint64_t err_passive; /* error-passive events */
    uint32_t state;       /* HAL_CAN_ERR_* bits latched since open (BUSOFF cleared on RESTARTED) */
} hal_can_stats_t;

/* What to open. rx_ids: the only standard ids the bus should deliver (kernel filters on
 * SocketCAN); NULL/0 admits everything. Error frames are always delivered. */
#define HAL_CAN_MAX_FILTERS 32u
typedef struct {
    const char *ifname;        /* e.g. "vcan0", "can2"; the in-memory bus ignores it */
    const uint32_t *rx_ids;    /* admitted 11-bit ids */
    size_t n_rx_ids;           /* at most HAL_CAN_MAX_FILTERS */
    uint32_t bitrate_bps;      /* informational: the bus's nominal bitrate */
} hal_can_config_t;

typedef struct hal_can_ops {
    /* Open the bus. Not RT-safe. -EINVAL bad config, -ENODEV no such interface, other -errno. */
    int (*open)(void *ctx, const hal_can_config_t *cfg);
    /* Queue one frame without blocking. -EAGAIN when the queue is full (counted as tx_busy),
     * -EINVAL for a bad frame (len > 8, id out of range), HAL_CAN_ENOTOPEN on a bus that is
     * not open, -EIO other failure. */
    int (*send)(void *ctx, const hal_can_frame_t *f);
    /* Receive one frame, waiting at most timeout_ns (0 polls, < 0 waits for ever).
     * Returns 1 with *f filled, 0 on timeout, HAL_CAN_ENOTOPEN on a bus that is not open, or
     * another -errno (-EINVAL for a NULL frame). Error frames come back with
     * HAL_CAN_FLAG_ERR set and are also counted in the stats. */
    int (*recv)(void *ctx, hal_can_frame_t *f, int64_t timeout_ns);
    /* Copy the counters. RT-safe. */
    int (*stats)(void *ctx, hal_can_stats_t *out);
    /* Close. Not RT-safe. Safe to call on a bus that never opened. */
    void (*close)(void *ctx);
} hal_can_ops_t;

/* A bus handle: the backend's ops and its context. */
typedef struct {
    const hal_can_ops_t *ops;
    void *ctx;
} hal_can_bus_t;

/* Worst-case bits on the wire of one classical frame with an 11-bit id and n data bytes,
 * bit stuffing included (55 + 10 n). */
#define HAL_CAN_FRAME_BITS_WORST(n) (55u + 10u * (unsigned)(n))

/* A data frame with id and len and all eight data bytes zero, no flags. RT-safe; header-only,
 * so the portable core's codecs use it without linking the HAL. */
static inline void hal_can_frame_init(hal_can_frame_t *f, uint32_t id, uint8_t len)
{
    f->id = id;
    f->flags = 0u;
    f->len = len;
    for (unsigned i = 0; i < HAL_CAN_MAX_DLEN; i++) {
        f->data[i] = 0u;
    }
}

/* ---- helpers shared by every backend and its callers (hal/hal_can.c). RT-safe, O(n). ---- */

/* Check a frame before sending: 0, or -EINVAL for NULL, len > 8, an id beyond 11 bits (29 with
 * HAL_CAN_FLAG_EXT), or HAL_CAN_FLAG_ERR set (error frames are received, never sent). */
int hal_can_frame_check(const hal_can_frame_t *f);

/* The start of every backend's send: HAL_CAN_ENOTOPEN when the bus is not open (is_open 0),
 * else hal_can_frame_check's -EINVAL for a bad frame, counted in st->tx_errors; 0 to go on. */
int hal_can_send_check(int is_open, hal_can_stats_t *st, const hal_can_frame_t *f);

/* Whether a receive filter (the config's rx_ids) admits f: error frames always; with no ids
 * (n == 0) every frame; else only 11-bit data frames (no RTR, no EXT) whose id is listed.
 * Returns 1 or 0. */
int hal_can_filter_admits(const uint32_t *ids, size_t n, const hal_can_frame_t *f);

/* Check a config: 0, or -EINVAL (NULL, more than HAL_CAN_MAX_FILTERS ids, ids NULL with
 * n_rx_ids > 0, an id beyond 11 bits). The ifname is the backend's to check. */
int hal_can_config_check(const hal_can_config_t *cfg);

/* Count one error frame's HAL_CAN_ERR_* bits into the stats: err_frames, bus_off, err_passive,
 * and the latched state (RESTARTED clears BUSOFF and PASSIVE). */
void hal_can_stats_count_error(hal_can_stats_t *st, uint32_t err_bits);

#endif /* STRIDE_HAL_CAN_H */
