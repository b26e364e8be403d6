/* stride — fuzz target: the MIT-mode codec (firmware/core/servo.h) on frames from the bus.
 *
 * Input: byte 0 the bus the frame came on, bytes 1..4 the id (little-endian), byte 5 the flags,
 * byte 6 the length, then up to 8 data bytes (missing bytes read as 0).
 *
 * Checked beyond "no crash":
 *   - servo_decode_reply and servo_decode_reply_checked agree (result, *out, counters);
 *   - a refused reply leaves *out untouched and moves exactly the counter of its errno;
 *   - an accepted reply names a drive that replies on that id and bus, decodes inside the
 *     drive's ranges (its shaft units, through the calibration), and servo_encode_reply gives
 *     back the same 6 bytes, unclamped;
 *   - the drive side (servo_drive_decode, every drive): a refused frame leaves *out untouched; an
 *     accepted command decodes inside the ranges and servo_encode_cmd gives back the same 8 bytes
 *     (but for the special-frame lookalike the encoder never produces: torque lowered).
 */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_check.h"
#include "servo.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int in_range(double x, double lo, double hi)
{
    const double tol = 1e-9 * (hi - lo);
    return x >= lo - tol && x <= hi + tol;
}

static hal_can_frame_t frame_of(const uint8_t *data, size_t size, unsigned *bus)
{
    uint8_t b[15];
    memset(b, 0, sizeof b);
    memcpy(b, data, size < sizeof b ? size : sizeof b);
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    *bus = b[0] % (STRIDE_MAX_BUSES + 1u);
    f.id = (uint32_t)b[1] | (uint32_t)b[2] << 8 | (uint32_t)b[3] << 16 | (uint32_t)b[4] << 24;
    if ((b[5] & 0x80u) == 0u) {
        f.id &= 0x7ffu; /* mostly ids a drive can have */
    }
    f.flags = b[5] & 0x7fu;
    f.len = b[6] % 16u < 9u ? b[6] % 16u : b[6];
    memcpy(f.data, b + 7, HAL_CAN_MAX_DLEN);
    return f;
}

static void check_reply(const robot_t *r, unsigned bus, const hal_can_frame_t *f)
{
    servo_reply_t out, out2, untouched;
    memset(&untouched, 0x5a, sizeof untouched);
    out = untouched;
    out2 = untouched;
    servo_rx_stats_t st, st2, st0;
    memset(&st0, 0, sizeof st0);
    st = st0;
    st2 = st0;
    const int j = servo_decode_reply(r, bus, f, &out, &st);
    const int j2 = servo_decode_reply_checked(r, bus, f, &out2, &st2);
    FUZZ_CHECK(j == j2);
    FUZZ_CHECK(memcmp(&out, &out2, sizeof out) == 0);
    FUZZ_CHECK(memcmp(&st, &st2, sizeof st) == 0);
    const uint32_t total = st.ok + st.err_frame + st.not_data + st.unknown_id + st.bad_len +
                           st.id_mismatch + st.wrong_bus;
    FUZZ_CHECK(total == 1u);
    if (j < 0) {
        FUZZ_CHECK(memcmp(&out, &untouched, sizeof out) == 0);
        switch (j) {
        case -EIO: FUZZ_CHECK(st.err_frame == 1u); break;
        case -EPROTO: FUZZ_CHECK(st.not_data == 1u); break;
        case -ENOENT: FUZZ_CHECK(st.unknown_id == 1u); break;
        case -EINVAL: FUZZ_CHECK(st.bad_len == 1u); break;
        case -EBADMSG: FUZZ_CHECK(st.id_mismatch == 1u); break;
        case -EXDEV: FUZZ_CHECK(st.wrong_bus == 1u); break;
        default: FUZZ_CHECK(j == -EIO); /* an errno the contract does not name */
        }
        return;
    }
    FUZZ_CHECK(st.ok == 1u);
    FUZZ_CHECK(j < (int)STRIDE_NUM_JOINTS);
    const robot_drive_t *d = &r->joint[j].drive;
    FUZZ_CHECK((f->flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_ERR)) == 0u);
    FUZZ_CHECK(f->len == SERVO_REPLY_LEN);
    FUZZ_CHECK(f->id == d->reply_id && d->bus == bus && f->data[0] == d->motor_id);
    FUZZ_CHECK(out.motor_id == d->motor_id);
    FUZZ_CHECK(servo_reply_to_drive(d, &out, &out) == 0); /* joint units -> the shaft's */
    FUZZ_CHECK(in_range(out.p_rad, d->p_min_rad, d->p_max_rad));
    FUZZ_CHECK(in_range(out.v_rad_s, d->v_min_rad_s, d->v_max_rad_s));
    FUZZ_CHECK(in_range(out.t_Nm, d->t_min_Nm, d->t_max_Nm));
    hal_can_frame_t back;
    memset(&back, 0, sizeof back);
    unsigned clamped = 0u;
    FUZZ_CHECK(servo_encode_reply(d, &out, &back, &clamped) == 0);
    FUZZ_CHECK(back.id == f->id && back.flags == 0u && back.len == SERVO_REPLY_LEN);
    FUZZ_CHECK(memcmp(back.data, f->data, SERVO_REPLY_LEN) == 0);
}

static int special_lookalike(const hal_can_frame_t *f)
{
    for (unsigned i = 0; i < 7u; i++) {
        if (f->data[i] != 0xffu) {
            return 0;
        }
    }
    return (f->data[7] & 0xfcu) == 0xfcu;
}

static void check_drive_side(const robot_t *r, const hal_can_frame_t *f)
{
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &r->joint[j].drive;
        servo_drive_msg_t m, untouched;
        memset(&untouched, 0x5a, sizeof untouched);
        m = untouched;
        const int err = servo_drive_decode(d, f, &m);
        if (err != 0) {
            FUZZ_CHECK(err == -EIO || err == -EPROTO || err == -ENOENT || err == -EINVAL);
            FUZZ_CHECK(memcmp(&m, &untouched, sizeof m) == 0);
            continue;
        }
        FUZZ_CHECK(f->id == d->cmd_id && f->len == SERVO_CMD_LEN);
        if (m.kind != SERVO_MSG_CMD) {
            FUZZ_CHECK(m.kind == SERVO_MSG_ENTER || m.kind == SERVO_MSG_EXIT ||
                       m.kind == SERVO_MSG_ZERO);
            FUZZ_CHECK(special_lookalike(f));
            hal_can_frame_t s;
            FUZZ_CHECK(servo_encode_special(d, m.kind, &s) == 0);
            FUZZ_CHECK(s.id == f->id && s.len == SERVO_CMD_LEN &&
                       memcmp(s.data, f->data, SERVO_CMD_LEN) == 0);
            continue;
        }
        FUZZ_CHECK(in_range(m.cmd.p_rad, d->p_min_rad, d->p_max_rad));
        FUZZ_CHECK(in_range(m.cmd.v_rad_s, d->v_min_rad_s, d->v_max_rad_s));
        FUZZ_CHECK(in_range(m.cmd.kp_Nm_per_rad, d->kp_min, d->kp_max));
        FUZZ_CHECK(in_range(m.cmd.kd_Nms_per_rad, d->kd_min, d->kd_max));
        FUZZ_CHECK(in_range(m.cmd.t_Nm, d->t_min_Nm, d->t_max_Nm));
        hal_can_frame_t back;
        memset(&back, 0, sizeof back);
        unsigned clamped = 0u;
        FUZZ_CHECK(servo_cmd_to_joint(d, &m.cmd, &m.cmd) == 0); /* what the controller meant */
        FUZZ_CHECK(servo_encode_cmd(d, &m.cmd, &back, &clamped) == 0);
        FUZZ_CHECK(back.id == f->id && back.len == SERVO_CMD_LEN);
        FUZZ_CHECK(memcmp(back.data, f->data, 7u) == 0);
        FUZZ_CHECK(back.data[7] == f->data[7] || special_lookalike(f));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const robot_t *r = robot_table();
    unsigned bus = 0u;
    const hal_can_frame_t f = frame_of(data, size, &bus);
    check_reply(r, bus, &f);
    check_drive_side(r, &f);
    return 0;
}
