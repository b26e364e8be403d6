/* stride HAL — SocketCAN backend (CAN_RAW) of the hal_can.h operations.
 *
 * One socket per bus, the same code on vcan0..3 and on real can0..3:
 *  - kernel receive filters (CAN_RAW_FILTER) admit only the configured 11-bit data-frame ids
 *    (hal_can_config_t.rx_ids: the bus's reply ids, the IMU ids, SYNC when asked); no ids
 *    admits every frame;
 *  - error frames on (CAN_RAW_ERR_FILTER: bus-off, controller problems incl. error passive and
 *    warning, tx timeout, restarted), delivered with HAL_CAN_FLAG_ERR and the HAL_CAN_ERR_* bits
 *    in the id, and counted (err_frames, bus_off, err_passive, state);
 *  - SO_RXQ_OVFL: frames the kernel dropped because the socket's receive queue was full are
 *    counted in rx_dropped (read from each received frame's ancillary data, so drops show up
 *    with the first frame received after them);
 *  - own frames are not received (CAN_RAW_RECV_OWN_MSGS 0); local loopback to other sockets
 *    stays on, so two processes on one vcan see each other;
 *  - the socket is non-blocking: send never blocks; a full queue (ENOBUFS / EAGAIN) is counted
 *    as tx_busy and returned as -EAGAIN; recv waits with ppoll() up to its timeout.
 *
 * The context is declared by the caller; a zeroed hal_socketcan_t is a closed bus (close on it
 * is harmless). Open / close are not RT-safe; send, recv, stats and hal_socketcan_wait are (one
 * syscall each, no allocation). Not thread-safe: one thread per context.
 *
 * recv returns -EINTR when a signal interrupts its wait (so the loop can look at its stop flag);
 * frames the kernel hands over malformed (short reads) are counted in rx_errors and skipped.
 * A kernel without CAN (socket(PF_CAN) fails) makes open return -EAFNOSUPPORT.
 */
#ifndef STRIDE_HAL_SOCKETCAN_H
#define STRIDE_HAL_SOCKETCAN_H

#include <stddef.h>
#include <stdint.h>
#include "hal_can.h"

#define HAL_SOCKETCAN_IFNAME_MAX 16u /* IFNAMSIZ, NUL included */
#define HAL_SOCKETCAN_MAX_WAIT 32u   /* buses hal_socketcan_wait() takes at once */

typedef struct {
    int is_open;
    int fd;
    int ifindex;
    char ifname[HAL_SOCKETCAN_IFNAME_MAX];
    uint32_t ovfl_seen; /* the kernel's cumulative drop count at the last frame */
    hal_can_stats_t stats;
} hal_socketcan_t;

/* The ops; ctx is a hal_socketcan_t *. open: -EINVAL bad config (ifname NULL, empty or too
 * long, see also hal_can_config_check), -EBUSY already open, -EAFNOSUPPORT no CAN in the
 * kernel, -ENODEV no such interface (or not a CAN interface), other -errno from the socket
 * calls. send: -EAGAIN queue full (tx_busy), -EINVAL bad frame, HAL_CAN_ENOTOPEN (-EBADF)
 * on a bus that is not open (as recv, and as the in-memory bus), -EIO any other failure
 * (tx_errors). */
extern const hal_can_ops_t hal_socketcan_ops;

/* The bus's socket, for a caller that polls itself; -1 when closed. */
int hal_socketcan_fd(const hal_socketcan_t *ctx);

/* Wait until at least one of n buses (n <= HAL_SOCKETCAN_MAX_WAIT, all open) has a frame or an
 * error to read, at most timeout_ns (0 polls, < 0 waits for ever). Sets bit i of *ready for
 * each readable bus i. Returns the number of readable buses, 0 on timeout (*ready = 0),
 * -EINTR on a signal, -EINVAL for bad arguments. */
int hal_socketcan_wait(hal_socketcan_t *const *buses, size_t n, int64_t timeout_ns, uint32_t *ready);

/* Map a SocketCAN error frame (can_id with CAN_ERR_FLAG, its 8 data bytes) to HAL_CAN_ERR_*
 * bits: CAN_ERR_BUSOFF -> BUSOFF, CAN_ERR_RESTARTED -> RESTARTED, CAN_ERR_TX_TIMEOUT ->
 * TX_TIMEOUT, CAN_ERR_CRTL with data[1] RX/TX_PASSIVE -> PASSIVE, RX/TX_WARNING -> WARNING,
 * other controller bits (overflows) -> CTRL; any other class -> OTHER. Pure; exposed for tests. */
uint32_t hal_socketcan_map_error(uint32_t can_id, const uint8_t data[8]);

#endif /* STRIDE_HAL_SOCKETCAN_H */
