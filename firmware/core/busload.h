/* stride — worst-case CAN bus load of a frame layout, and the 80% rule.
 *
 * A layout lists, per bus, its periodic frames: streams of frames with n data bytes, sent
 * every period_ticks ticks, either once per joint on the bus (a command, a reply) or once
 * (an IMU frame, SYNC). The worst-case length of a classical frame with an 11-bit id and n data
 * bytes, bit stuffing included, is HAL_CAN_FRAME_BITS_WORST(n) = 55 + 10 n bits. A bus's load is
 *
 *   load = rate_hz * sum over streams (count x bits / period_ticks) / bitrate_bps
 *
 * and a layout is accepted when every bus stays at or below BUSLOAD_LIMIT (80%): a bus at the
 * limit still leaves room for retransmissions after an error frame and for jitter.
 *
 * The default robot layout (robot table): 3 joints per bus, a command (8 bytes, 135 bits) and a
 * reply (6 bytes, 115 bits) per joint per tick: 750 bits per 1 ms tick = 75.0% of 1 Mbit/s;
 * plus the IMU orientation frame (8 bytes) every 4th tick on its bus: 78.375%.
 *
 * Pure and RT-safe (O(buses x streams), no allocation, no I/O), though meant for start-up.
 * Double precision; loads within BUSLOAD_EPS of the limit count as at the limit.
 */
#ifndef STRIDE_BUSLOAD_H
#define STRIDE_BUSLOAD_H

#include <stddef.h>
#include <stdint.h>
#include "robot.h"
#include "stride_config.h"

#define BUSLOAD_LIMIT 0.80
#define BUSLOAD_EPS 1e-9
#define BUSLOAD_MAX_STREAMS 8u /* per bus */
#define BUSLOAD_MSG_MAX 160u   /* a buffer this long holds any busload_message() */

/* Joint streams of the MIT protocol. */
#define BUSLOAD_CMD_BYTES 8u
#define BUSLOAD_REPLY_BYTES 6u

typedef struct {
    uint8_t data_bytes;    /* 0..8 */
    uint8_t per_joint;     /* 1: one frame per joint on the bus; 0: one frame */
    uint16_t period_ticks; /* sent every period_ticks ticks, >= 1 */
} busload_stream_t;

typedef struct {
    uint32_t n_joints;  /* joints (drives) on the bus */
    uint32_t n_streams;
    busload_stream_t stream[BUSLOAD_MAX_STREAMS];
} busload_bus_t;

typedef struct {
    uint32_t n_buses;
    busload_bus_t bus[STRIDE_MAX_BUSES];
} busload_layout_t;

/* One bus's figures. */
typedef struct {
    uint32_t n_joints;           /* joints on the bus (from the layout) */
    double load;                 /* fraction of the bitrate, worst case */
    double bits_per_tick;        /* worst-case bits per tick, averaged over the periods */
    double joint_bits_per_tick;  /* of which per joint */
    uint32_t max_joints;         /* most joints that fit at this rate (fixed streams kept) */
    double max_rate_hz;          /* highest tick rate this bus's layout fits at */
    int ok;                      /* load <= BUSLOAD_LIMIT */
} busload_bus_result_t;

typedef struct {
    double rate_hz;
    uint32_t bitrate_bps;
    uint32_t n_buses;
    busload_bus_result_t bus[STRIDE_MAX_BUSES];
    double max_load;   /* the worst bus */
    int worst_bus;     /* its index */
} busload_result_t;

/* An empty layout with n_buses buses (1..STRIDE_MAX_BUSES). -EINVAL otherwise. */
int busload_layout_init(busload_layout_t *l, uint32_t n_buses);

/* Add a stream to bus `bus`. -EINVAL for a bad bus, data_bytes > 8, period 0;
 * -ENOSPC when the bus already holds BUSLOAD_MAX_STREAMS streams. */
int busload_add_stream(busload_layout_t *l, uint32_t bus, uint8_t data_bytes, int per_joint,
                       uint16_t period_ticks);

/* The robot's layout from its table: per bus, the drives on it with one command (8 bytes) and
 * one reply (6 bytes) each per tick, and the IMU's orientation (8 bytes) and rate (6 bytes)
 * frames every imu.period_ticks ticks on their buses. n_buses is one past the highest bus any
 * drive or IMU frame uses. Simulation-only traffic (SYNC) is not part of it; add it with
 * busload_add_stream() on a copy to see its share. -EINVAL for a bus index beyond
 * STRIDE_MAX_BUSES or an IMU period of 0. */
int busload_layout_from_robot(const robot_t *robot, busload_layout_t *out);

/* Compute every bus's load at rate_hz ticks per second and bitrate_bps. Returns 0 when every
 * bus is within BUSLOAD_LIMIT, -ERANGE when some bus is over it (*res filled either way), or
 * -EINVAL for a bad layout, a rate that is not finite and > 0, or a zero bitrate (*res untouched). */
int busload_compute(const busload_layout_t *l, double rate_hz, uint32_t bitrate_bps,
                    busload_result_t *res);

/* One line about bus `bus` of a computed result, without a newline, into buf (cap bytes,
 * always NUL-terminated when cap > 0). Within the limit:
 *   "bus 1: 3 joints at 1000 Hz = 78.4% of 1 Mbit/s (limit 80%)"
 * over it, with what would fit:
 *   "bus 0: 12 joints at 1000 Hz = 300.0% of 1 Mbit/s; at most 3 joints fit at 1000 Hz,
 *    or 12 joints at 266 Hz"   (one line)
 * Returns the length written (truncated to cap - 1), or -EINVAL for a bad bus or NULL. */
int busload_message(const busload_result_t *res, uint32_t bus, char *buf, size_t cap);

#endif /* STRIDE_BUSLOAD_H */
