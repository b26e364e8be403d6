/* stride HAL — the frame, filter and counter rules every CAN backend shares (hal_can.h). */
#include "hal_can.h"

#include <errno.h>

int hal_can_frame_check(const hal_can_frame_t *f)
{
    if (f == NULL || f->len > HAL_CAN_MAX_DLEN || (f->flags & HAL_CAN_FLAG_ERR) != 0u) {
        return -EINVAL;
    }
    if ((f->flags & ~(unsigned)(HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR)) != 0u) {
        return -EINVAL;
    }
    const uint32_t mask = (f->flags & HAL_CAN_FLAG_EXT) != 0u ? HAL_CAN_EFF_MASK : HAL_CAN_SFF_MASK;
    if ((f->id & ~mask) != 0u) {
        return -EINVAL;
    }
    return 0;
}

int hal_can_send_check(int is_open, hal_can_stats_t *st, const hal_can_frame_t *f)
{
    if (!is_open) {
        return HAL_CAN_ENOTOPEN;
    }
    if (hal_can_frame_check(f) != 0) {
        st->tx_errors++;
        return -EINVAL;
    }
    return 0;
}

int hal_can_filter_admits(const uint32_t *ids, size_t n, const hal_can_frame_t *f)
{
    if ((f->flags & HAL_CAN_FLAG_ERR) != 0u || n == 0u) {
        return 1;
    }
    if ((f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR)) != 0u) {
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        if (ids[i] == f->id) {
            return 1;
        }
    }
    return 0;
}

int hal_can_config_check(const hal_can_config_t *cfg)
{
    if (cfg == NULL || cfg->n_rx_ids > HAL_CAN_MAX_FILTERS || (cfg->n_rx_ids > 0u && cfg->rx_ids == NULL)) {
        return -EINVAL;
    }
    for (size_t i = 0; i < cfg->n_rx_ids; i++) {
        if (cfg->rx_ids[i] > HAL_CAN_SFF_MASK) {
            return -EINVAL;
        }
    }
    return 0;
}

void hal_can_stats_count_error(hal_can_stats_t *st, uint32_t err_bits)
{
    st->err_frames++;
    if ((err_bits & HAL_CAN_ERR_BUSOFF) != 0u) {
        st->bus_off++;
    }
    if ((err_bits & HAL_CAN_ERR_PASSIVE) != 0u) {
        st->err_passive++;
    }
    if ((err_bits & HAL_CAN_ERR_RESTARTED) != 0u) {
        st->state &= ~(uint32_t)(HAL_CAN_ERR_BUSOFF | HAL_CAN_ERR_PASSIVE);
    }
    st->state |= err_bits; /* restarted and bus-off in one frame: off again */
}
