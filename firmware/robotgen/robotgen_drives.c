/* stride — robotgen: reading the drive map (contract in robotgen.h).
 *
 * The drive map is a text file of records, one per line ('\' at the end of a line continues the
 * record on the next; '#' starts a comment). A record is a keyword, for `drive` the URDF name of
 * its joint, then key value pairs in any order; every key is required, none may repeat:
 *
 *   bus      rate_hz HZ  bitrate_bps BPS        the tick and bitrate the 80% load check uses
 *   imu      quat_bus B  quat_id ID  rate_bus B  rate_id ID  period_ticks N
 *   safety   tilt_limit_rad A  damping_kd_Nms_per_rad KD
 *   posture  stand_pelvis_z_m Z  stand_com_z_m Z  stand_foot_y_m Y  stand_knee_rad Q \
 *            max_hip_ankle_m D
 *   drive JOINT  bus B  motor M  cmd ID  reply ID  p MIN MAX  v MIN MAX  kp MIN MAX  kd MIN MAX \
 *            t MIN MAX  direction +-1  gear G  zero Q0  gains KP KD
 *
 * bus, imu and safety once each, posture at most once; one drive per joint. Without a posture
 * record the walking posture is computed from the URDF's geometry (firmware/core/posture.h: the
 * rule both shipped robots use); a posture record replaces it with the numbers given. Ids may be written in hex (0x101).
 * A drive's p, v, kp, kd, t are its MIT-mode field ranges in the drive's own units (rad, rad/s,
 * Nm/rad, Nm s/rad, Nm at the drive's shaft); direction, gear and zero convert them to the joint's
 * (robot.h); gains are the joint's default PD gains (Nm/rad, Nm s/rad at the joint).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "robotgen.h"

#define LINE_MAX_CHARS 1024u
#define MAX_KEYS 14u
#define MAX_TOKENS 48u

typedef struct {
    const char *key;
    unsigned n;          /* values after the key: 1 or 2 */
} key_spec_t;

typedef struct {
    const char *path;
    unsigned line;       /* the record's first line */
} ctx_t;

/* Split s in place into blank-separated tokens. Returns the count, or -1 for too many. */
static int tokenize(char *s, char **tok)
{
    int n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
        if (*s == '\0') return n;
        if (n >= (int)MAX_TOKENS) return -1;
        tok[n++] = s;
        while (*s != '\0' && *s != ' ' && *s != '\t' && *s != '\r' && *s != '\n') s++;
        if (*s != '\0') *s++ = '\0';
    }
}

static int parse_num(const ctx_t *c, const char *what, const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        return rg_error(c->path, "line %u: %s: '%s' is not a number", c->line, what, s);
    }
    *out = v;
    return 0;
}

/* Read the key value pairs tok[0..n) against spec[0..ns); vals[k][0..1] receive key k's values. */
static int parse_keys(const ctx_t *c, const char *rec, char **tok, int n, const key_spec_t *spec,
                      unsigned ns, double vals[][2])
{
    int seen[MAX_KEYS] = { 0 };
    int i = 0;
    while (i < n) {
        unsigned k = 0;
        while (k < ns && strcmp(spec[k].key, tok[i]) != 0) k++;
        if (k == ns) return rg_error(c->path, "line %u: %s: unknown key '%s'", c->line, rec, tok[i]);
        if (seen[k]) return rg_error(c->path, "line %u: %s: %s given twice", c->line, rec, tok[i]);
        seen[k] = 1;
        if (i + (int)spec[k].n >= n) {
            return rg_error(c->path, "line %u: %s: %s wants %u value%s", c->line, rec,
                            spec[k].key, spec[k].n, spec[k].n == 1u ? "" : "s");
        }
        for (unsigned v = 0; v < spec[k].n; v++) {
            char what[96];
            snprintf(what, sizeof what, "%s %s", rec, spec[k].key);
            int err = parse_num(c, what, tok[i + 1 + (int)v], &vals[k][v]);
            if (err) return err;
        }
        i += 1 + (int)spec[k].n;
    }
    for (unsigned k = 0; k < ns; k++) {
        if (!seen[k]) return rg_error(c->path, "line %u: %s: no %s", c->line, rec, spec[k].key);
    }
    return 0;
}

/* An integer value in 0..max. */
static int as_uint(const ctx_t *c, const char *rec, const char *key, double v, uint32_t max,
                   uint32_t *out)
{
    if (!(v >= 0.0 && v <= (double)max) || floor(v) < v) {
        return rg_error(c->path, "line %u: %s: %s %g is not an integer in 0..%u", c->line, rec,
                        key, v, (unsigned)max);
    }
    *out = (uint32_t)v;
    return 0;
}

static int range_ok(const ctx_t *c, const char *rec, const char *key, const double v[2])
{
    if (!(v[0] < v[1])) {
        return rg_error(c->path, "line %u: %s: %s %g %g: the minimum must be below the maximum",
                        c->line, rec, key, v[0], v[1]);
    }
    return 0;
}

static int rec_bus(const ctx_t *c, char **tok, int n, rg_drives_t *d)
{
    static const key_spec_t spec[] = { { "rate_hz", 1 }, { "bitrate_bps", 1 } };
    double v[2][2];
    uint32_t br = 0;
    int err = parse_keys(c, "bus", tok, n, spec, 2u, v);
    if (!err) err = as_uint(c, "bus", "bitrate_bps", v[1][0], 8000000u, &br);
    if (err) return err;
    if (!(v[0][0] > 0.0) || br == 0u) {
        return rg_error(c->path, "line %u: bus: rate_hz and bitrate_bps must be > 0", c->line);
    }
    d->rate_hz = v[0][0];
    d->bitrate_bps = br;
    return 0;
}

static int rec_imu(const ctx_t *c, char **tok, int n, rg_drives_t *d)
{
    static const key_spec_t spec[] = { { "quat_bus", 1 }, { "quat_id", 1 }, { "rate_bus", 1 },
                                       { "rate_id", 1 }, { "period_ticks", 1 } };
    double v[5][2];
    uint32_t u[5] = { 0, 0, 0, 0, 0 };
    static const uint32_t max[5] = { STRIDE_MAX_BUSES - 1u, 0x7FFu, STRIDE_MAX_BUSES - 1u, 0x7FFu,
                                     65535u };
    int err = parse_keys(c, "imu", tok, n, spec, 5u, v);
    for (unsigned k = 0; !err && k < 5u; k++) err = as_uint(c, "imu", spec[k].key, v[k][0], max[k], &u[k]);
    if (err) return err;
    if (u[4] == 0u) return rg_error(c->path, "line %u: imu: period_ticks must be >= 1", c->line);
    if (u[0] == u[2] && u[1] == u[3]) {
        return rg_error(c->path, "line %u: imu: both frames on id 0x%03X of bus %u", c->line,
                        (unsigned)u[1], (unsigned)u[0]);
    }
    d->imu.quat_bus = (uint8_t)u[0];
    d->imu.quat_id = (uint16_t)u[1];
    d->imu.rate_bus = (uint8_t)u[2];
    d->imu.rate_id = (uint16_t)u[3];
    d->imu.period_ticks = u[4];
    return 0;
}

static int rec_safety(const ctx_t *c, char **tok, int n, rg_drives_t *d)
{
    static const key_spec_t spec[] = { { "tilt_limit_rad", 1 }, { "damping_kd_Nms_per_rad", 1 } };
    double v[2][2];
    int err = parse_keys(c, "safety", tok, n, spec, 2u, v);
    if (err) return err;
    if (!(v[0][0] > 0.0 && v[0][0] < 1.5707963267948966)) {
        return rg_error(c->path, "line %u: safety: tilt_limit_rad %g is not in (0, pi/2)", c->line, v[0][0]);
    }
    if (!(v[1][0] >= 0.0)) {
        return rg_error(c->path, "line %u: safety: damping_kd_Nms_per_rad %g is negative", c->line, v[1][0]);
    }
    d->tilt_limit_rad = v[0][0];
    d->damping_kd_Nms_per_rad = v[1][0];
    return 0;
}

static int rec_posture(const ctx_t *c, char **tok, int n, rg_drives_t *d)
{
    static const key_spec_t spec[] = { { "stand_pelvis_z_m", 1 }, { "stand_com_z_m", 1 },
                                       { "stand_foot_y_m", 1 }, { "stand_knee_rad", 1 },
                                       { "max_hip_ankle_m", 1 } };
    double v[5][2];
    int err = parse_keys(c, "posture", tok, n, spec, 5u, v);
    if (err) return err;
    for (unsigned k = 0; k < 5u; k++) {
        if (!(v[k][0] > 0.0)) {
            return rg_error(c->path, "line %u: posture: %s %g must be > 0", c->line, spec[k].key, v[k][0]);
        }
    }
    d->stand_pelvis_z_m = v[0][0];
    d->stand_com_z_m = v[1][0];
    d->stand_foot_y_m = v[2][0];
    d->stand_knee_rad = v[3][0];
    d->max_hip_ankle_m = v[4][0];
    return 0;
}

static int rec_drive(const ctx_t *c, char **tok, int n, rg_drives_t *d)
{
    static const key_spec_t spec[] = {
        { "bus", 1 }, { "motor", 1 }, { "cmd", 1 }, { "reply", 1 }, { "p", 2 }, { "v", 2 },
        { "kp", 2 }, { "kd", 2 }, { "t", 2 }, { "direction", 1 }, { "gear", 1 }, { "zero", 1 },
        { "gains", 2 },
    };
    enum { K_BUS, K_MOTOR, K_CMD, K_REPLY, K_P, K_V, K_KP, K_KD, K_T, K_DIR, K_GEAR, K_ZERO, K_GAINS, K_N };
    if (n < 1) return rg_error(c->path, "line %u: drive: no joint name", c->line);
    const char *name = tok[0];
    if (strlen(name) >= RG_NAME_MAX) return rg_error(c->path, "line %u: drive: joint name too long", c->line);
    for (unsigned i = 0; i < d->n_drives; i++) {
        if (strcmp(d->drive[i].joint, name) == 0) {
            return rg_error(c->path, "line %u: drive %s: given twice (first on line %u)", c->line,
                            name, d->drive[i].line);
        }
    }
    if (d->n_drives >= STRIDE_NUM_JOINTS) {
        return rg_error(c->path, "line %u: drive %s: more than %u drives", c->line, name,
                        STRIDE_NUM_JOINTS);
    }
    char rec[RG_NAME_MAX + 8];
    snprintf(rec, sizeof rec, "drive %s", name);
    double v[K_N][2];
    uint32_t bus = 0, motor = 0, cmd = 0, reply = 0;
    int err = parse_keys(c, rec, tok + 1, n - 1, spec, (unsigned)K_N, v);
    if (!err) err = as_uint(c, rec, "bus", v[K_BUS][0], STRIDE_MAX_BUSES - 1u, &bus);
    if (!err) err = as_uint(c, rec, "motor", v[K_MOTOR][0], 255u, &motor);
    if (!err) err = as_uint(c, rec, "cmd", v[K_CMD][0], 0x7FFu, &cmd);
    if (!err) err = as_uint(c, rec, "reply", v[K_REPLY][0], 0x7FFu, &reply);
    if (!err) err = range_ok(c, rec, "p", v[K_P]);
    if (!err) err = range_ok(c, rec, "v", v[K_V]);
    if (!err) err = range_ok(c, rec, "kp", v[K_KP]);
    if (!err) err = range_ok(c, rec, "kd", v[K_KD]);
    if (!err) err = range_ok(c, rec, "t", v[K_T]);
    if (err) return err;
    if (motor == 0u) return rg_error(c->path, "line %u: %s: motor id 0 (ids are 1..255)", c->line, rec);
    if (cmd == reply) {
        return rg_error(c->path, "line %u: %s: cmd and reply both on id 0x%03X", c->line, rec, (unsigned)cmd);
    }
    if (v[K_KP][0] < 0.0 || v[K_KD][0] < 0.0) {
        return rg_error(c->path, "line %u: %s: negative kp or kd range", c->line, rec);
    }
    const double dir = v[K_DIR][0], gear = v[K_GEAR][0];
    if (!(fabs(dir - 1.0) < 1e-12 || fabs(dir + 1.0) < 1e-12)) {
        return rg_error(c->path, "line %u: %s: direction %g is neither 1 nor -1", c->line, rec, dir);
    }
    if (!(gear > 0.0)) return rg_error(c->path, "line %u: %s: gear %g must be > 0", c->line, rec, gear);
    if (!(fabs(v[K_ZERO][0]) <= 6.283185307179586)) {
        return rg_error(c->path, "line %u: %s: zero %g is beyond one turn", c->line, rec, v[K_ZERO][0]);
    }
    /* the default gains, seen by the drive: kp / gear^2, kd / gear^2 */
    const double kp = v[K_GAINS][0], kd = v[K_GAINS][1];
    const double kp_drv = kp / (gear * gear), kd_drv = kd / (gear * gear);
    if (!(kp >= 0.0 && kd >= 0.0) || kp_drv > v[K_KP][1] || kd_drv > v[K_KD][1] ||
        kp_drv < v[K_KP][0] || kd_drv < v[K_KD][0]) {
        return rg_error(c->path, "line %u: %s: gains %g %g are %g %g at the drive (gear %g): "
                        "outside its kp %g..%g, kd %g..%g", c->line, rec, kp, kd, kp_drv, kd_drv,
                        gear, v[K_KP][0], v[K_KP][1], v[K_KD][0], v[K_KD][1]);
    }
    rg_drive_t *o = &d->drive[d->n_drives++];
    memset(o, 0, sizeof *o);
    memcpy(o->joint, name, strlen(name) + 1u);
    o->line = c->line;
    robot_drive_t *dr = &o->drive;
    dr->motor_id = (uint8_t)motor;
    dr->bus = (uint8_t)bus;
    dr->cmd_id = (uint16_t)cmd;
    dr->reply_id = (uint16_t)reply;
    dr->p_min_rad = v[K_P][0];
    dr->p_max_rad = v[K_P][1];
    dr->v_min_rad_s = v[K_V][0];
    dr->v_max_rad_s = v[K_V][1];
    dr->kp_min = v[K_KP][0];
    dr->kp_max = v[K_KP][1];
    dr->kd_min = v[K_KD][0];
    dr->kd_max = v[K_KD][1];
    dr->t_min_Nm = v[K_T][0];
    dr->t_max_Nm = v[K_T][1];
    dr->direction = dir > 0.0 ? (int8_t)1 : (int8_t)-1;
    dr->gear_ratio = gear;
    dr->zero_offset_rad = v[K_ZERO][0];
    o->kp_Nm_per_rad = kp;
    o->kd_Nms_per_rad = kd;
    return 0;
}

int rg_drives_read(const char *path, rg_drives_t *d)
{
    FILE *f = fopen(path, "r");
    if (!f) return rg_error(path, "cannot open the drive map: %s", strerror(errno));
    memset(d, 0, sizeof *d);
    static const char *const once[4] = { "bus", "imu", "safety", "posture" };
    unsigned once_line[4] = { 0, 0, 0, 0 };
    char rec[LINE_MAX_CHARS * 4u];
    char line[LINE_MAX_CHARS];
    unsigned lineno = 0, rec_line = 0;
    size_t rec_len = 0;
    int err = 0, more = 1;
    while (!err && more) {
        more = fgets(line, sizeof line, f) != NULL;
        size_t len = 0;
        int cont = 0;
        if (more) {
            lineno++;
            len = strlen(line);
            if (len == sizeof line - 1u && line[len - 1u] != '\n') {
                err = rg_error(path, "line %u: longer than %u characters", lineno, LINE_MAX_CHARS - 2u);
                break;
            }
            char *hash = strchr(line, '#');
            if (hash) *hash = '\0';
            len = strlen(line);
            while (len > 0u && (line[len - 1u] == '\n' || line[len - 1u] == '\r' ||
                                line[len - 1u] == ' ' || line[len - 1u] == '\t')) line[--len] = '\0';
            if (len > 0u && line[len - 1u] == '\\') {
                line[--len] = '\0';
                cont = 1;
            }
            if (rec_len == 0u) rec_line = lineno;
            if (rec_len + len + 2u > sizeof rec) {
                err = rg_error(path, "line %u: record too long", rec_line);
                break;
            }
            memcpy(rec + rec_len, line, len);
            rec_len += len;
            rec[rec_len++] = ' ';
            rec[rec_len] = '\0';
            if (cont) continue;
        } else if (rec_len == 0u) {
            break;
        }
        char *tok[MAX_TOKENS];
        int n = tokenize(rec, tok);
        rec_len = 0;
        ctx_t c = { path, rec_line };
        if (n < 0) {
            err = rg_error(path, "line %u: more than %u words", rec_line, MAX_TOKENS);
            break;
        }
        if (n == 0) continue;
        int k = -1;
        for (int i = 0; i < 4; i++) {
            if (strcmp(tok[0], once[i]) == 0) k = i;
        }
        if (k >= 0) {
            if (once_line[k]) {
                err = rg_error(path, "line %u: %s given twice (first on line %u)", rec_line, tok[0],
                               once_line[k]);
                break;
            }
            once_line[k] = rec_line;
        }
        switch (k) {
        case 0: err = rec_bus(&c, tok + 1, n - 1, d); break;
        case 1: err = rec_imu(&c, tok + 1, n - 1, d); break;
        case 2: err = rec_safety(&c, tok + 1, n - 1, d); break;
        case 3: err = rec_posture(&c, tok + 1, n - 1, d); break;
        default:
            if (strcmp(tok[0], "drive") == 0) {
                err = rec_drive(&c, tok + 1, n - 1, d);
            } else {
                err = rg_error(path, "line %u: unknown record '%s' (bus, imu, safety, posture, drive)",
                               rec_line, tok[0]);
            }
            break;
        }
    }
    if (!err && ferror(f)) err = rg_error(path, "read error");
    fclose(f);
    for (int i = 0; !err && i < 3; i++) { /* posture (once_line[3]) is optional */
        if (!once_line[i]) err = rg_error(path, "no %s record", once[i]);
    }
    d->has_posture = once_line[3] != 0u;
    return err;
}
