/* stride tests — the stand-in drives of firmware/linux/fakedrv.h for callers that hand a
 * tick's frames over as arrays (the integration tests and the benchmarks), instead of a bus.
 * Test support: not in the shipped libraries. RT-safe: O(n_tx x joints), no allocation.
 */
#ifndef STRIDE_FAKEDRV_ANSWER_H
#define STRIDE_FAKEDRV_ANSWER_H

#include <stdint.h>

#include "ctrl.h"
#include "fakedrv.h"

/* One tick in process: the drives' replies to the controller's n_tx frames of tick `tick`,
 * then the IMU frames due at it, written to rx[0..max_rx). Returns how many were written
 * (extras beyond max_rx are dropped and not counted). */
uint32_t fakedrv_answer(fakedrv_t *d, uint64_t tick, const ctrl_frame_t *tx, uint32_t n_tx,
                        ctrl_frame_t *rx, uint32_t max_rx);

#endif /* STRIDE_FAKEDRV_ANSWER_H */
