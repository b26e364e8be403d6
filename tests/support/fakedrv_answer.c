/* stride tests — the stand-in drives' answers to one tick, as arrays (fakedrv_answer.h). */
#include "fakedrv_answer.h"

uint32_t fakedrv_answer(fakedrv_t *d, uint64_t tick, const ctrl_frame_t *tx, uint32_t n_tx,
                        ctrl_frame_t *rx, uint32_t max_rx)
{
    hal_can_frame_t imu[2];
    unsigned bus[2], n_imu, i;
    uint32_t n = 0;
    for (i = 0; i < n_tx && n < max_rx; i++) {
        if (fakedrv_handle(d, tx[i].bus, &tx[i].f, &rx[n].f)) {
            rx[n].bus = tx[i].bus;
            n++;
        }
    }
    n_imu = fakedrv_imu(d, tick, imu, bus);
    for (i = 0; i < n_imu && n < max_rx; i++, n++) {
        rx[n].bus = (uint8_t)bus[i];
        rx[n].f = imu[i];
    }
    return n;
}
