/* stride — the MIT-mode drive protocol (see servo.h for the wire layout). */
#include "servo.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

#define SERVO_SPECIAL_PREFIX 0xFFu
#define SERVO_SPECIAL_ENTER_BYTE 0xFCu
#define SERVO_SPECIAL_EXIT_BYTE 0xFDu
#define SERVO_SPECIAL_ZERO_BYTE 0xFEu

static int range_ok(double lo, double hi)
{
    return isfinite(lo) && isfinite(hi) && lo < hi;
}

int servo_profile_check(const robot_drive_t *d)
{
    if (d == NULL) {
        return -EINVAL;
    }
    if (!range_ok(d->p_min_rad, d->p_max_rad) || !range_ok(d->v_min_rad_s, d->v_max_rad_s) ||
        !range_ok(d->kp_min, d->kp_max) || !range_ok(d->kd_min, d->kd_max) ||
        !range_ok(d->t_min_Nm, d->t_max_Nm)) {
        return -EINVAL;
    }
    if (d->cmd_id > HAL_CAN_SFF_MASK || d->reply_id > HAL_CAN_SFF_MASK || d->bus >= STRIDE_MAX_BUSES) {
        return -EINVAL;
    }
    if ((d->direction != 1 && d->direction != -1) || !isfinite(d->gear_ratio) ||
        d->gear_ratio < SERVO_GEAR_MIN || d->gear_ratio > SERVO_GEAR_MAX ||
        !isfinite(d->zero_offset_rad) || fabs(d->zero_offset_rad) > SERVO_OFFSET_MAX_RAD) {
        return -EINVAL;
    }
    return 0;
}

/* The calibration without checks (d checked, values finite). sg = direction * gear. */
static void cmd_to_drive(const robot_drive_t *d, const servo_cmd_t *j, servo_cmd_t *o)
{
    const double sg = (double)d->direction * d->gear_ratio;
    const double g2 = d->gear_ratio * d->gear_ratio;
    o->p_rad = sg * (j->p_rad - d->zero_offset_rad);
    o->v_rad_s = sg * j->v_rad_s;
    o->kp_Nm_per_rad = j->kp_Nm_per_rad / g2;
    o->kd_Nms_per_rad = j->kd_Nms_per_rad / g2;
    o->t_Nm = j->t_Nm / sg;
}

static void reply_to_joint(const robot_drive_t *d, const servo_reply_t *r, servo_reply_t *o)
{
    const double sg = (double)d->direction * d->gear_ratio;
    o->motor_id = r->motor_id;
    o->p_rad = d->zero_offset_rad + r->p_rad / sg;
    o->v_rad_s = r->v_rad_s / sg;
    o->t_Nm = sg * r->t_Nm;
}

static int cmd_finite(const servo_cmd_t *c)
{
    return isfinite(c->p_rad) && isfinite(c->v_rad_s) && isfinite(c->kp_Nm_per_rad) &&
           isfinite(c->kd_Nms_per_rad) && isfinite(c->t_Nm);
}

static int reply_finite(const servo_reply_t *r)
{
    return isfinite(r->p_rad) && isfinite(r->v_rad_s) && isfinite(r->t_Nm);
}

int servo_cmd_to_drive(const robot_drive_t *d, const servo_cmd_t *joint, servo_cmd_t *out)
{
    servo_cmd_t o;
    if (joint == NULL || out == NULL || servo_profile_check(d) != 0 || !cmd_finite(joint)) {
        return -EINVAL;
    }
    cmd_to_drive(d, joint, &o);
    *out = o;
    return 0;
}

int servo_cmd_to_joint(const robot_drive_t *d, const servo_cmd_t *drive, servo_cmd_t *out)
{
    servo_cmd_t o;
    if (drive == NULL || out == NULL || servo_profile_check(d) != 0 || !cmd_finite(drive)) {
        return -EINVAL;
    }
    const double sg = (double)d->direction * d->gear_ratio;
    const double g2 = d->gear_ratio * d->gear_ratio;
    o.p_rad = d->zero_offset_rad + drive->p_rad / sg;
    o.v_rad_s = drive->v_rad_s / sg;
    o.kp_Nm_per_rad = drive->kp_Nm_per_rad * g2;
    o.kd_Nms_per_rad = drive->kd_Nms_per_rad * g2;
    o.t_Nm = sg * drive->t_Nm;
    *out = o;
    return 0;
}

int servo_reply_to_joint(const robot_drive_t *d, const servo_reply_t *drive, servo_reply_t *out)
{
    servo_reply_t o;
    if (drive == NULL || out == NULL || servo_profile_check(d) != 0 || !reply_finite(drive)) {
        return -EINVAL;
    }
    reply_to_joint(d, drive, &o);
    *out = o;
    return 0;
}

int servo_reply_to_drive(const robot_drive_t *d, const servo_reply_t *joint, servo_reply_t *out)
{
    servo_reply_t o;
    if (joint == NULL || out == NULL || servo_profile_check(d) != 0 || !reply_finite(joint)) {
        return -EINVAL;
    }
    const double sg = (double)d->direction * d->gear_ratio;
    o.motor_id = joint->motor_id;
    o.p_rad = sg * (joint->p_rad - d->zero_offset_rad);
    o.v_rad_s = sg * joint->v_rad_s;
    o.t_Nm = joint->t_Nm / sg;
    *out = o;
    return 0;
}

/* [lo, hi] inside [a, b] to 1e-9 relative of the range's size. */
static int fits(double lo, double hi, double a, double b)
{
    const double tol = 1e-9 * (fabs(a) + fabs(b) + 1.0);
    return lo >= a - tol && hi <= b + tol;
}

int servo_joint_check(const robot_joint_t *j)
{
    if (j == NULL || servo_profile_check(&j->drive) != 0 || !isfinite(j->q_min_rad) ||
        !isfinite(j->q_max_rad) || !(j->q_min_rad <= j->q_max_rad) || !isfinite(j->qd_max_rad_s) ||
        !(j->qd_max_rad_s >= 0.0) || !isfinite(j->tau_max_Nm) || !(j->tau_max_Nm >= 0.0)) {
        return -EINVAL;
    }
    const robot_drive_t *d = &j->drive;
    const double sg = (double)d->direction * d->gear_ratio;
    const double p0 = sg * (j->q_min_rad - d->zero_offset_rad);
    const double p1 = sg * (j->q_max_rad - d->zero_offset_rad);
    const double v = d->gear_ratio * j->qd_max_rad_s;
    const double t = j->tau_max_Nm / d->gear_ratio;
    if (!fits(fmin(p0, p1), fmax(p0, p1), d->p_min_rad, d->p_max_rad) ||
        !fits(-v, v, d->v_min_rad_s, d->v_max_rad_s) || !fits(-t, t, d->t_min_Nm, d->t_max_Nm)) {
        return -ERANGE;
    }
    return 0;
}

static uint32_t raw_max(unsigned bits)
{
    return (1u << bits) - 1u;
}

/* x (finite) -> raw value of `bits` bits, saturating; sets `flag` in *clamped when it did. */
static uint32_t to_raw(double x, double lo, double hi, unsigned bits, unsigned flag, unsigned *clamped)
{
    const uint32_t top = raw_max(bits);
    if (x <= lo) {
        if (x < lo) {
            *clamped |= flag;
        }
        return 0u;
    }
    if (x >= hi) {
        if (x > hi) {
            *clamped |= flag;
        }
        return top;
    }
    const double u = (x - lo) / (hi - lo) * (double)top + 0.5;
    uint32_t r = (uint32_t)u; /* u in [0.5, top + 0.5]: truncation rounds to nearest */
    return r > top ? top : r;
}

static double from_raw(uint32_t r, double lo, double hi, unsigned bits)
{
    return lo + (double)r * (hi - lo) / (double)raw_max(bits);
}

double servo_step(const robot_drive_t *d, servo_field_t field)
{
    if (servo_profile_check(d) != 0) {
        return 0.0;
    }
    switch (field) {
    case SERVO_FIELD_P: return (d->p_max_rad - d->p_min_rad) / (double)raw_max(SERVO_P_BITS);
    case SERVO_FIELD_V: return (d->v_max_rad_s - d->v_min_rad_s) / (double)raw_max(SERVO_V_BITS);
    case SERVO_FIELD_KP: return (d->kp_max - d->kp_min) / (double)raw_max(SERVO_KP_BITS);
    case SERVO_FIELD_KD: return (d->kd_max - d->kd_min) / (double)raw_max(SERVO_KD_BITS);
    case SERVO_FIELD_T: return (d->t_max_Nm - d->t_min_Nm) / (double)raw_max(SERVO_T_BITS);
    default: return 0.0;
    }
}

static int is_special(const uint8_t *b)
{
    for (unsigned i = 0; i < 7u; i++) {
        if (b[i] != SERVO_SPECIAL_PREFIX) {
            return 0;
        }
    }
    return b[7] >= SERVO_SPECIAL_ENTER_BYTE;
}

/* servo_encode_cmd without the profile check (d non-NULL and checked by the caller). */
static int encode_cmd(const robot_drive_t *d, const servo_cmd_t *c, hal_can_frame_t *f,
                      unsigned *clamped)
{
    if (!cmd_finite(c)) {
        return -EINVAL;
    }
    servo_cmd_t dc;
    cmd_to_drive(d, c, &dc);
    c = &dc;
    unsigned cl = 0u;
    const uint32_t p = to_raw(c->p_rad, d->p_min_rad, d->p_max_rad, SERVO_P_BITS, SERVO_CLAMP_P, &cl);
    const uint32_t v = to_raw(c->v_rad_s, d->v_min_rad_s, d->v_max_rad_s, SERVO_V_BITS, SERVO_CLAMP_V, &cl);
    const uint32_t kp = to_raw(c->kp_Nm_per_rad, d->kp_min, d->kp_max, SERVO_KP_BITS, SERVO_CLAMP_KP, &cl);
    const uint32_t kd = to_raw(c->kd_Nms_per_rad, d->kd_min, d->kd_max, SERVO_KD_BITS, SERVO_CLAMP_KD, &cl);
    uint32_t t = to_raw(c->t_Nm, d->t_min_Nm, d->t_max_Nm, SERVO_T_BITS, SERVO_CLAMP_T, &cl);

    uint8_t b[SERVO_CMD_LEN];
    b[0] = (uint8_t)(p >> 8);
    b[1] = (uint8_t)(p & 0xFFu);
    b[2] = (uint8_t)(v >> 4);
    b[3] = (uint8_t)(((v & 0xFu) << 4) | (kp >> 8));
    b[4] = (uint8_t)(kp & 0xFFu);
    b[5] = (uint8_t)(kd >> 4);
    b[6] = (uint8_t)(((kd & 0xFu) << 4) | (t >> 8));
    b[7] = (uint8_t)(t & 0xFFu);
    if (is_special(b)) {
        t = (t & ~0xFFu) | 0xFBu; /* largest torque that is not a special frame */
        b[7] = (uint8_t)(t & 0xFFu);
        cl |= SERVO_CLAMP_T;
    }
    hal_can_frame_init(f, d->cmd_id, (uint8_t)SERVO_CMD_LEN);
    for (unsigned i = 0; i < SERVO_CMD_LEN; i++) {
        f->data[i] = b[i];
    }
    if (clamped != NULL) {
        *clamped = cl;
    }
    return 0;
}

int servo_encode_cmd(const robot_drive_t *d, const servo_cmd_t *c, hal_can_frame_t *f,
                     unsigned *clamped)
{
    if (c == NULL || f == NULL || servo_profile_check(d) != 0) {
        return -EINVAL;
    }
    return encode_cmd(d, c, f, clamped);
}

int servo_encode_cmd_checked(const robot_drive_t *d, const servo_cmd_t *c, hal_can_frame_t *f,
                             unsigned *clamped)
{
    if (d == NULL || c == NULL || f == NULL) {
        return -EINVAL;
    }
    return encode_cmd(d, c, f, clamped);
}

int servo_encode_special(const robot_drive_t *d, servo_msg_kind_t kind, hal_can_frame_t *f)
{
    uint8_t last;
    if (f == NULL || servo_profile_check(d) != 0) {
        return -EINVAL;
    }
    switch (kind) {
    case SERVO_MSG_ENTER: last = SERVO_SPECIAL_ENTER_BYTE; break;
    case SERVO_MSG_EXIT: last = SERVO_SPECIAL_EXIT_BYTE; break;
    case SERVO_MSG_ZERO: last = SERVO_SPECIAL_ZERO_BYTE; break;
    case SERVO_MSG_CMD:
    default: return -EINVAL;
    }
    hal_can_frame_init(f, d->cmd_id, (uint8_t)SERVO_CMD_LEN);
    for (unsigned i = 0; i < 7u; i++) {
        f->data[i] = SERVO_SPECIAL_PREFIX;
    }
    f->data[7] = last;
    return 0;
}

/* The frame-kind checks shared by every decoder: 0 for an 11-bit data frame. */
static int frame_kind(const hal_can_frame_t *f)
{
    if ((f->flags & HAL_CAN_FLAG_ERR) != 0u) {
        return -EIO;
    }
    if ((f->flags & (HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_EXT)) != 0u || f->id > HAL_CAN_SFF_MASK) {
        return -EPROTO;
    }
    return 0;
}

static void unpack_reply(const robot_drive_t *d, const hal_can_frame_t *f, servo_reply_t *out)
{
    const uint8_t *b = f->data;
    const uint32_t p = ((uint32_t)b[1] << 8) | b[2];
    const uint32_t v = ((uint32_t)b[3] << 4) | ((uint32_t)b[4] >> 4);
    const uint32_t t = (((uint32_t)b[4] & 0xFu) << 8) | b[5];
    servo_reply_t r;
    r.motor_id = b[0];
    r.p_rad = from_raw(p, d->p_min_rad, d->p_max_rad, SERVO_P_BITS);
    r.v_rad_s = from_raw(v, d->v_min_rad_s, d->v_max_rad_s, SERVO_V_BITS);
    r.t_Nm = from_raw(t, d->t_min_Nm, d->t_max_Nm, SERVO_T_BITS);
    reply_to_joint(d, &r, out); /* the controller's side: joint units */
}

int servo_decode_reply_for(const robot_drive_t *d, const hal_can_frame_t *f, servo_reply_t *out)
{
    if (f == NULL || out == NULL || servo_profile_check(d) != 0) {
        return -EINVAL;
    }
    int err = frame_kind(f);
    if (err) {
        return err;
    }
    if (f->id != d->reply_id) {
        return -ENOENT;
    }
    if (f->len != SERVO_REPLY_LEN) {
        return -EINVAL;
    }
    if (f->data[0] != d->motor_id) {
        return -EBADMSG;
    }
    unpack_reply(d, f, out);
    return 0;
}

static int count(servo_rx_stats_t *st, int err)
{
    if (st != NULL) {
        switch (err) {
        case 0: st->ok++; break;
        case -EIO: st->err_frame++; break;
        case -EPROTO: st->not_data++; break;
        case -ENOENT: st->unknown_id++; break;
        case -EINVAL: st->bad_len++; break;
        case -EBADMSG: st->id_mismatch++; break;
        case -EXDEV: st->wrong_bus++; break;
        default: break;
        }
    }
    return err;
}

/* servo_decode_reply; the found drive's profile is checked when check_profile is set. */
static int decode_reply(const robot_t *robot, unsigned bus, const hal_can_frame_t *f,
                        servo_reply_t *out, servo_rx_stats_t *st, int check_profile)
{
    if (robot == NULL || f == NULL || out == NULL) {
        return -EINVAL; /* a programmer error, not a frame: not counted */
    }
    int err = frame_kind(f);
    if (err) {
        return count(st, err);
    }
    int on_id = 0;
    int found = -1;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const robot_drive_t *d = &robot->joint[j].drive;
        if (d->reply_id != f->id) {
            continue;
        }
        on_id = 1;
        if (f->len == SERVO_REPLY_LEN && d->motor_id == f->data[0]) {
            found = (int)j;
            break;
        }
    }
    if (!on_id) {
        return count(st, -ENOENT);
    }
    if (f->len != SERVO_REPLY_LEN) {
        return count(st, -EINVAL);
    }
    if (found < 0) {
        return count(st, -EBADMSG);
    }
    const robot_drive_t *d = &robot->joint[found].drive;
    if (d->bus != bus) {
        return count(st, -EXDEV);
    }
    if (check_profile && servo_profile_check(d) != 0) {
        return -EINVAL; /* a broken table, not a broken frame */
    }
    unpack_reply(d, f, out);
    (void)count(st, 0);
    return found;
}

int servo_decode_reply(const robot_t *robot, unsigned bus, const hal_can_frame_t *f,
                       servo_reply_t *out, servo_rx_stats_t *st)
{
    return decode_reply(robot, bus, f, out, st, 1);
}

int servo_decode_reply_checked(const robot_t *robot, unsigned bus, const hal_can_frame_t *f,
                               servo_reply_t *out, servo_rx_stats_t *st)
{
    return decode_reply(robot, bus, f, out, st, 0);
}

int servo_drive_decode(const robot_drive_t *d, const hal_can_frame_t *f, servo_drive_msg_t *out)
{
    if (f == NULL || out == NULL || servo_profile_check(d) != 0) {
        return -EINVAL;
    }
    int err = frame_kind(f);
    if (err) {
        return err;
    }
    if (f->id != d->cmd_id) {
        return -ENOENT;
    }
    if (f->len != SERVO_CMD_LEN) {
        return -EINVAL;
    }
    const uint8_t *b = f->data;
    if (is_special(b)) {
        out->kind = b[7] == SERVO_SPECIAL_ENTER_BYTE ? SERVO_MSG_ENTER
                  : b[7] == SERVO_SPECIAL_EXIT_BYTE  ? SERVO_MSG_EXIT
                  : b[7] == SERVO_SPECIAL_ZERO_BYTE  ? SERVO_MSG_ZERO
                                                     : SERVO_MSG_CMD;
        if (out->kind != SERVO_MSG_CMD) {
            return 0;
        }
        /* FF .. FF is no special frame: a command with every field at its maximum. */
    }
    const uint32_t p = ((uint32_t)b[0] << 8) | b[1];
    const uint32_t v = ((uint32_t)b[2] << 4) | ((uint32_t)b[3] >> 4);
    const uint32_t kp = (((uint32_t)b[3] & 0xFu) << 8) | b[4];
    const uint32_t kd = ((uint32_t)b[5] << 4) | ((uint32_t)b[6] >> 4);
    const uint32_t t = (((uint32_t)b[6] & 0xFu) << 8) | b[7];
    out->kind = SERVO_MSG_CMD;
    out->cmd.p_rad = from_raw(p, d->p_min_rad, d->p_max_rad, SERVO_P_BITS);
    out->cmd.v_rad_s = from_raw(v, d->v_min_rad_s, d->v_max_rad_s, SERVO_V_BITS);
    out->cmd.kp_Nm_per_rad = from_raw(kp, d->kp_min, d->kp_max, SERVO_KP_BITS);
    out->cmd.kd_Nms_per_rad = from_raw(kd, d->kd_min, d->kd_max, SERVO_KD_BITS);
    out->cmd.t_Nm = from_raw(t, d->t_min_Nm, d->t_max_Nm, SERVO_T_BITS);
    return 0;
}

int servo_encode_reply(const robot_drive_t *d, const servo_reply_t *r, hal_can_frame_t *f,
                       unsigned *clamped)
{
    if (r == NULL || f == NULL || servo_profile_check(d) != 0) {
        return -EINVAL;
    }
    if (!isfinite(r->p_rad) || !isfinite(r->v_rad_s) || !isfinite(r->t_Nm)) {
        return -EINVAL;
    }
    unsigned cl = 0u;
    const uint32_t p = to_raw(r->p_rad, d->p_min_rad, d->p_max_rad, SERVO_P_BITS, SERVO_CLAMP_P, &cl);
    const uint32_t v = to_raw(r->v_rad_s, d->v_min_rad_s, d->v_max_rad_s, SERVO_V_BITS, SERVO_CLAMP_V, &cl);
    const uint32_t t = to_raw(r->t_Nm, d->t_min_Nm, d->t_max_Nm, SERVO_T_BITS, SERVO_CLAMP_T, &cl);
    hal_can_frame_init(f, d->reply_id, (uint8_t)SERVO_REPLY_LEN);
    f->data[0] = d->motor_id;
    f->data[1] = (uint8_t)(p >> 8);
    f->data[2] = (uint8_t)(p & 0xFFu);
    f->data[3] = (uint8_t)(v >> 4);
    f->data[4] = (uint8_t)(((v & 0xFu) << 4) | (t >> 8));
    f->data[5] = (uint8_t)(t & 0xFFu);
    if (clamped != NULL) {
        *clamped = cl;
    }
    return 0;
}
