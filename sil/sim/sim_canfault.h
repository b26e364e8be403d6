/* stride simulator — CAN faults between the simulator and the controller (the world file's
 * `can` lines, sim_worldfile.h), per bus and direction, from seeded streams.
 *
 * Two lanes per bus: to the controller (the simulator's replies and IMU frames; stream
 * 200 + bus) and to the simulator (the controller's commands, in the in-process run only;
 * stream 220 + bus). Per tick a lane takes the frames of that tick, in order, and returns the
 * frames to hand over now. Per frame, in this order:
 *   - bus-off: from the first tick k with k period >= T0 until T0 + DURATION every frame on
 *     the bus, both ways, is lost (counted in busoff_lost); the controller's lane gets one
 *     error frame HAL_CAN_ERR_BUSOFF at the start and one HAL_CAN_ERR_RESTARTED at the end;
 *     busoff_ticks counts the ticks of silence.
 *   - drop with probability drop (dropped);
 *   - corrupt with probability corrupt (corrupted): a wrong length (any other of 0..8, drawn),
 *     or, drawn half the time for frames that have one, a field the decoder refuses: a reply's
 *     motor id byte (another id), an IMU orientation frame's quaternion (all zero, norm 0);
 *   - delay by `delay` whole ticks (delayed): held in a FIFO and handed over that many ticks
 *     later, before the frames of that tick.
 * Then the frames handed over on the bus are reordered: each one swapped with the next with
 * probability reorder (reordered counts the swaps). Last, on the controller's lane, an error
 * frame HAL_CAN_ERR_WARNING (error-warning state) with probability error per tick
 * (error_frames counts every error frame, the bus-off ones included).
 * The SIL's SYNC (id 0x080 on bus 0) is the run's clock, not the robot's traffic: never
 * faulted, and kept last.
 * Error frames are sim_frame_t with HAL_CAN_FLAG_ERR and the HAL_CAN_ERR_* bits in the id: the
 * transport writes them its own way (sim_io.h).
 *
 * No allocation; O(frames) per call.
 */
#ifndef STRIDE_SIM_CANFAULT_H
#define STRIDE_SIM_CANFAULT_H

#include <stdint.h>

#include "hal_can.h"
#include "robot.h"
#include "sim_rng.h"
#include "sim_worldfile.h"
#include "stride_config.h"

/* A frame with the bus it goes out on. */
typedef struct {
    uint8_t bus;
    hal_can_frame_t f;
} sim_frame_t;

#define SIM_CF_RING 256u /* frames a lane holds back (21 ticks of a bus's frames, with room) */

typedef enum { SIM_CF_TO_CTRL = 0, SIM_CF_TO_SIM = 1 } sim_cf_dir_t;

typedef struct {
    uint64_t dropped, corrupted, delayed, reordered, busoff_lost, error_frames, busoff_ticks;
    uint64_t ring_full;           /* frames lost because the delay FIFO was full */
} sim_cf_counts_t;

typedef struct {
    sim_rng_t rng;
    sim_frame_t ring[SIM_CF_RING];
    uint64_t due[SIM_CF_RING];
    unsigned head, n;
    sim_cf_counts_t c;
} sim_cf_lane_t;

typedef struct {
    const robot_t *r;
    sim_can_err_t e[STRIDE_MAX_BUSES];
    int bus_on[STRIDE_MAX_BUSES];
    uint64_t busoff_from[STRIDE_MAX_BUSES], busoff_to[STRIDE_MAX_BUSES]; /* ticks, [from, to) */
    sim_cf_lane_t lane[2][STRIDE_MAX_BUSES];
    int on;                       /* any bus has a fault */
} sim_canfault_t;

/* From the world file (NULL: no faults). period_s > 0. -EINVAL for a field beyond the world
 * file's ranges or non-finite (nothing is set then). */
int sim_canfault_init(sim_canfault_t *cf, const sim_worldfile_t *wf, const robot_t *r, double period_s);

/* The frames in[0..n) of tick `tick` in direction dir through the faults; out[0..return) the
 * frames to hand over now (at most max: the rest of the FIFO waits a tick; frames that fit
 * nowhere are counted as ring_full). in and out must not overlap. */
unsigned sim_canfault_pass(sim_canfault_t *cf, sim_cf_dir_t dir, uint64_t tick, const sim_frame_t *in,
                           unsigned n, sim_frame_t *out, unsigned max);

/* Sum of both lanes of bus b. */
void sim_canfault_counts(const sim_canfault_t *cf, unsigned b, sim_cf_counts_t *out);

#endif /* STRIDE_SIM_CANFAULT_H */
