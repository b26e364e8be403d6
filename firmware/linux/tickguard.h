/* stride — walkctl's handling of a failed controller tick.
 *
 * ctrl_tick fails only on its argument checks (ctrl.h: a time that is not finite or goes
 * backwards, a NULL array, too small a tx array), and then nothing changes and nothing is to
 * be sent. The guard counts such a tick and sends nothing for it: one failed tick is survivable
 * (the controller did not move; if the drives missed their frame, its own stale-reply check
 * decides). Failures that persist mean the controller will never move again nor reach DONE:
 * after `limit` failed ticks in a row (walkctl: the controller's stale_ticks, the budget it
 * gives a silent drive) the guard latches. The tick that latches writes every drive its
 * damping frame (kp 0, the robot table's damping kd, torque 0, at its last measured position),
 * so that the drives damp on their own once nothing is sent any more; the caller sends them
 * and ends its loop. Pure and RT-safe: O(joints), no I/O.
 */
#ifndef STRIDE_TICKGUARD_H
#define STRIDE_TICKGUARD_H

#include <stdint.h>
#include "ctrl.h"

typedef struct {
    uint64_t failed;   /* ticks ctrl_tick refused */
    uint32_t run;      /* failed ticks in a row, up to the last one */
    int last_err;      /* the last refusal (a negative errno), 0 if none yet */
    int latched;       /* 1 once `run` reached the limit: the loop must end */
} tickguard_t;

/* No failures yet. */
void tickguard_init(tickguard_t *g);

/* One tick: ctrl_tick(c, t_s, rx, n_rx, tx, max_tx, n_tx) through the guard. Returns what
 * ctrl_tick returned. *n_tx: the frames in tx to send (0 after a refused tick, the damping
 * frames, one per drive, on the tick that latches when max_tx has room for them). limit >= 1
 * (0 is taken as 1). Once latched, every further call refuses with -ESHUTDOWN and *n_tx = 0.
 * -EINVAL (nothing counted) for a NULL g or n_tx. */
int tickguard_tick(tickguard_t *g, uint32_t limit, ctrl_t *c, double t_s, const ctrl_frame_t *rx,
                   uint32_t n_rx, ctrl_frame_t *tx, uint32_t max_tx, uint32_t *n_tx);

#endif /* STRIDE_TICKGUARD_H */
