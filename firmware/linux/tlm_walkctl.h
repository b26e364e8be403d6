/* stride — walkctl's telemetry and LCM commands: fills the LCM messages from the controller
 * state (ctrl.h), applies validated operator commands to the controller.
 *
 * Everything here is called from the real-time loop and is RT-safe: fixed cost (the planned
 * foothold copy is O(STRIDE_MAX_FOOTHOLDS) at the walk-state rate, the histogram folding
 * O(RT_HIST_BINS) at the timing rate), no allocation, no system call but clock reads; messages
 * go through tlm_put_*() into the telemetry ring.
 *
 * What the messages carry (lcmtypes/):
 *  - joint_state every tick (by default): measured q, qd, tau and reply age, references, the
 *    torque sent, a mode per joint (off / enabling / active / damping) and fault bits (stale,
 *    past a limit, bus of the joint off).
 *  - walk_state: the pattern (COM, velocity, ZMP, feet, support, phase, step index), the
 *    controller's compensation of the legs' dynamics in its COM reference (com_offset_m =
 *    ctrl_t.mb_off_m: the commanded COM is the pattern's plus this), the COM estimated from the
 *    measured joints, the last 16 planned footholds and the last 16 placed ones. Estimated COM:
 *    with the controller's state estimate on (use_est, the default) its COM and velocity
 *    (ctrl_t.est, est.h: leg odometry and the IMU through a LIPM Kalman filter), from the first
 *    tick of STAND on. Without it: the support foot (the pattern's; the left one in double
 *    support) is taken to be flat where the pattern put it; the pelvis pose follows from the
 *    forward kinematics of that leg with the measured angles, the COM from kin_body_com() with
 *    all measured angles, its velocity the difference over the walk-state interval. A placed
 *    foothold is the swing foot's sole centre from the same kinematics at the tick the pattern
 *    goes from single to double support (touchdown). The rest only while the pattern runs
 *    (WALK, STOP); zero before.
 *  - loop_timing: last and worst wake-up latency and compute time, overruns, missed SYNCs, and
 *    both histograms folded into 32 bins of 10 us (the last bin holds the rest).
 *  - can_stats: the HAL's counters per bus, the layout's worst-case load, and the load of the
 *    frames counted in the last interval taken at their worst-case size (135 bits).
 *  - event: every mode change, the damping latch with its fault, every operator command applied
 *    or refused by the controller.
 */
#ifndef STRIDE_TLM_WALKCTL_H
#define STRIDE_TLM_WALKCTL_H

#include <stdint.h>

#include "ctrl.h"
#include "hal_can.h"
#include "rt.h"
#include "tlm.h"

#define TLM_WALKCTL_FOOTHOLDS 16u /* the size of walk_state's foothold arrays */
#define TLM_WALKCTL_HIST_BINS 32u
#define TLM_WALKCTL_HIST_BIN_NS 10000

/* What the loop knows that the controller does not. */
typedef struct {
    int64_t period_ns;
    int64_t latency_ns;             /* this tick's wake-up latency (0 on the sync clock) */
    int64_t compute_ns;             /* the last tick's compute time */
    const rt_hist_t *lat, *compute; /* since the start */
    uint64_t overruns, missed_sync;
    unsigned n_bus;
    const hal_can_bus_t *bus;       /* n_bus buses, for their counters */
    const double *load_worst;       /* n_bus worst-case loads of the layout, 0..1 */
    const uint64_t *tx_failed;      /* n_bus */
    const uint64_t *rx_failed;      /* n_bus */
    uint32_t bitrate_bps;
} tlm_walkctl_loop_t;

typedef struct {
    uint8_t pelvis_ok;
    kin_pose_t pelvis;            /* the last pelvis estimate */
    double com_prev_m[3];
    double t_prev_s;
    uint8_t have_prev;
    gait_support_t last_support;
    uint8_t have_support;
    struct {
        double x_m, y_m, yaw_rad;
        int8_t leg;
    } placed[TLM_WALKCTL_FOOTHOLDS];
    uint32_t n_placed, placed_head; /* ring of the last TLM_WALKCTL_FOOTHOLDS */
    uint64_t can_prev_frames[STRIDE_MAX_BUSES];
    double can_prev_t_s;
    uint8_t have_can_prev;
    uint64_t cmd_applied, cmd_refused;
    /* message storage (large: not on the loop's stack) */
    gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS];
    stride_joint_state js;
    stride_walk_state ws;
    stride_loop_timing lt;
    stride_can_stats cs;
} tlm_walkctl_t;

void tlm_walkctl_init(tlm_walkctl_t *w);

/* After ctrl_tick at tick k (time t_s): every channel that is due. Returns the number of
 * records the ring refused (dropped) this tick. */
unsigned tlm_walkctl_tick(tlm_t *t, tlm_walkctl_t *w, const ctrl_t *c, uint64_t k, double t_s,
                          const tlm_walkctl_loop_t *loop);

/* A mode change (from `from` to c->mode), and the fault when damping latched. */
void tlm_walkctl_mode_event(tlm_t *t, const ctrl_t *c, uint64_t k, double t_s, ctrl_mode_t from);

/* Before ctrl_tick: take every validated command from tlm_cmd_poll() and apply it: steps and
 * velocity commands with ctrl_push_steps, stop with ctrl_walk_stop, damping with ctrl_damp.
 * Each is reported as an EV_COMMAND event (value: its sequence number; a refusal by the
 * controller, e.g. -EAGAIN before the walk started, is a warning with the reason). Returns the
 * number of commands taken. */
unsigned tlm_walkctl_commands(tlm_t *t, tlm_walkctl_t *w, ctrl_t *c, uint64_t k, double t_s);

#endif /* STRIDE_TLM_WALKCTL_H */
