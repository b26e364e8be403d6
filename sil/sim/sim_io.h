/* stride simulator — moving the simulator's frames over HAL buses, and the in-process run.
 *
 * sim_io_drain / sim_io_send are the simulator's side of any hal_can.h backend (SocketCAN in
 * walksim, the in-memory bus in --inproc): bus index b of the array is the robot table's bus b.
 *
 * sim_inproc_run: the controller tick (ctrl.h) and the simulator in one thread over four
 * in-memory buses (hal_membus.h), the controller's endpoints on one side and the simulator's on
 * the other, the very frames walkctl and walksim exchange over vcan: per tick the controller
 * drains its endpoints and ticks at t = k period, its frames cross the buses, the simulator
 * takes them, steps and answers (replies, IMU, SYNC). Deterministic. Ends when every drive has
 * left motor mode, the controller is done, or max_s of simulated time has passed.
 * CAN faults (sim_canfault.h, the simulator's cfg.wf): the simulator's frames pass the
 * controller's lane in sim_step, the controller's frames the simulator's lane here, before
 * they are sent; error frames reach the controller's endpoint through hal_membus_inject_error
 * (a bus-off there also refuses the controller's sends on that bus until the restart).
 */
#ifndef STRIDE_SIM_IO_H
#define STRIDE_SIM_IO_H

#include <stdint.h>
#include <stdio.h>

#include "ctrl.h"
#include "hal_can.h"
#include "hal_membus.h"
#include "sim.h"

typedef struct {
    uint64_t tx_failed;   /* sends refused after retries */
    uint64_t rx_failed;   /* receive errors */
    uint64_t err_frames;  /* error frames seen (not passed to the drives) */
    uint64_t err_unsent;  /* error frames to send that nobody could write */
} sim_io_stats_t;

/* Writes one error frame with the HAL_CAN_ERR_* bits err_bits on bus `bus` the transport's
 * own way (hal_can.h's send refuses error frames). Returns 0 or -errno. */
typedef int (*sim_io_err_fn)(void *ctx, unsigned bus, uint32_t err_bits);

/* Take every frame waiting on buses[0..n) into the simulator (sim_rx), waiting at most wait_ns
 * for the first one on bus 0 (0: poll). Returns the number of frames taken. */
unsigned sim_io_drain(sim_t *s, const hal_can_bus_t *buses, unsigned n, int64_t wait_ns,
                      sim_io_stats_t *st);

/* Send out[0..n) on their buses; a full queue is retried briefly (-EAGAIN), then counted.
 * Error frames among them (HAL_CAN_FLAG_ERR) are counted in err_unsent. */
void sim_io_send(const hal_can_bus_t *buses, unsigned n_bus, const sim_frame_t *out, unsigned n,
                 sim_io_stats_t *st);

/* sim_io_send, with the error frames handed to err_fn (NULL: counted in err_unsent, as are
 * its failures). */
void sim_io_send_err(const hal_can_bus_t *buses, unsigned n_bus, const sim_frame_t *out, unsigned n,
                     sim_io_stats_t *st, sim_io_err_fn err_fn, void *err_ctx);

typedef void (*sim_io_step_fn)(void *user, const sim_t *s);

typedef struct {
    hal_membus_t medium[STRIDE_MAX_BUSES];
    hal_membus_ep_t sim_ep[STRIDE_MAX_BUSES], ctl_ep[STRIDE_MAX_BUSES];
    hal_can_bus_t sim_bus[STRIDE_MAX_BUSES], ctl_bus[STRIDE_MAX_BUSES];
    ctrl_frame_t rx[STRIDE_MAX_RX_PER_TICK], tx[STRIDE_MAX_TX_PER_TICK];
    sim_frame_t cf_in[STRIDE_MAX_TX_PER_TICK], cf_out[STRIDE_MAX_TX_PER_TICK]; /* CAN faults */
    sim_io_stats_t st;
    uint64_t ctl_tx_failed;
    double wall_s;        /* wall time of the run */
    double ctrl_wall_s;   /* of it, inside ctrl_tick */
} sim_inproc_t;

/* Run controller c (ctrl_init done, same period as s) against simulator s (sim_init done).
 * on_step (may be NULL) is called after every physics step. Returns 0, -EIO when a bus cannot
 * be opened, or the ctrl_tick error. */
int sim_inproc_run(sim_inproc_t *ip, sim_t *s, ctrl_t *c, double max_s, sim_io_step_fn on_step,
                   void *user);

/* The results JSON of an in-process run: sim_write_results' keys, then the controller's:
 * ctrl_mode, ctrl_fault (ctrl_fault_name), ctrl_fault_joint, ctrl_fault_bus, ctrl_fault_t_s,
 * ctrl_fault_value, ctrl_rx_replies, ctrl_rx_garbage, ctrl_rx_err_frames, ctrl_rx_nonfinite,
 * ctrl_stale_joint_ticks, ctrl_bus_off (reports, every bus), ctrl_tx_failed (sends the buses
 * refused), ctrl_kin_clamped, ctrl_rate_clamped, ctrl_tau_saturated (ticks the IK clamped reach
 * or a joint limit, clamped a joint rate, saturated a joint torque). Returns 0 or -EIO. */
int sim_inproc_write_results(const sim_inproc_t *ip, const sim_t *s, const ctrl_t *c, FILE *f,
                             double wall_s);

#endif /* STRIDE_SIM_IO_H */
