/* Frame builders shared by the CAN-related Check suites (codecs, in-memory bus, SocketCAN). */
#ifndef STRIDE_CAN_TEST_FRAMES_H
#define STRIDE_CAN_TEST_FRAMES_H

#include <string.h>
#include "hal_can.h"

/* An 11-bit data frame carrying the first len bytes of `bytes` (hand-packed goldens). */
static inline hal_can_frame_t test_frame(uint32_t id, uint8_t len, const uint8_t *bytes)
{
    hal_can_frame_t f;
    hal_can_frame_init(&f, id, len);
    memcpy(f.data, bytes, len);
    return f;
}

/* A data frame whose byte i is fill + i. */
static inline hal_can_frame_t test_data_frame(uint32_t id, uint8_t len, uint8_t fill)
{
    hal_can_frame_t f;
    hal_can_frame_init(&f, id, len);
    for (unsigned i = 0; i < len; i++) {
        f.data[i] = (uint8_t)(fill + i);
    }
    return f;
}

#endif /* STRIDE_CAN_TEST_FRAMES_H */
