/* stride — command validation (cmd.h). */
#include "cmd.h"

#include <errno.h>
#include <math.h>
#include <string.h>

int cmd_limits_from_gait(const gait_params_t *p, double rate_per_s, double burst,
                         cmd_limits_t *out)
{
    if (p == NULL || out == NULL)
        return -EINVAL;
    double period = p->t_single_s + p->t_double_s;
    if (!isfinite(p->max_length_m) || !isfinite(p->max_lateral_m) || !isfinite(p->max_turn_rad) ||
        !isfinite(period) || !isfinite(rate_per_s) || !isfinite(burst))
        return -EINVAL;
    if (p->max_length_m < 0.0 || p->max_lateral_m < 0.0 || p->max_turn_rad < 0.0 ||
        period <= 0.0 || rate_per_s <= 0.0 || burst < 1.0)
        return -EINVAL;
    out->max_length_m = p->max_length_m;
    out->max_lateral_m = p->max_lateral_m;
    out->max_turn_rad = p->max_turn_rad;
    out->gait = *p;
    out->step_period_s = period;
    out->rate_per_s = rate_per_s;
    out->burst = burst;
    return 0;
}

void cmd_validator_init(cmd_validator_t *v, const cmd_limits_t *lim, double t0_s)
{
    memset(v, 0, sizeof *v);
    v->last_seq = 0;
    v->tokens = lim->burst;
    v->t_last_s = isfinite(t0_s) ? t0_s : 0.0;
}

const char *cmd_reason_str(cmd_reason_t r)
{
    switch (r) {
    case CMD_R_OK: return "ok";
    case CMD_R_MALFORMED: return "malformed message";
    case CMD_R_KIND: return "unknown command kind";
    case CMD_R_COUNT: return "step count outside 1..8";
    case CMD_R_NONFINITE: return "a number is NaN or infinite";
    case CMD_R_RANGE: return "outside the gait limits";
    case CMD_R_TIME: return "controller time went backwards";
    case CMD_R_REPLAY: return "replayed sequence number";
    case CMD_R_STALE: return "stale sequence number";
    case CMD_R_RATE: return "rate limit";
    case CMD_R_UNSIGNED: return "unsigned: no MAC";
    case CMD_R_KEY: return "signed with another key";
    case CMD_R_MAC: return "MAC mismatch: forged or modified";
    case CMD_R_TERRAIN: return "step height or sole tilt outside the gait limits";
    case CMD_R_REACH: return "step beyond the legs' reach";
    case CMD_R_NUM: break;
    }
    return "unknown";
}

static int step_inside(const cmd_limits_t *lim, const gait_step_cmd_t *s)
{
    return fabs(s->length_m) <= lim->max_length_m && fabs(s->lateral_m) <= lim->max_lateral_m &&
           fabs(s->turn_rad) <= lim->max_turn_rad;
}

/* The gait's verdict on a step's terrain and reach: CMD_R_OK, CMD_R_TERRAIN or CMD_R_REACH. */
static cmd_reason_t step_terrain(const cmd_limits_t *lim, const gait_step_cmd_t *s)
{
    gait_step_check_t why = GAIT_STEP_OK;
    int flat = !(fabs(s->dz_m) > 0.0) && !(fabs(s->pitch_rad) > 0.0) && !(fabs(s->roll_rad) > 0.0);
    int err = gait_check_step(&lim->gait, s, &why);
    if (err == -EINVAL) /* parameters incomplete: flat steps only */
        return flat ? CMD_R_OK : CMD_R_TERRAIN;
    if (err == 0) return CMD_R_OK;
    switch (why) {
    case GAIT_STEP_REACH: return CMD_R_REACH;
    case GAIT_STEP_UP:
    case GAIT_STEP_DOWN:
    case GAIT_STEP_SLOPE:
    case GAIT_STEP_CLIMB: return CMD_R_TERRAIN;
    case GAIT_STEP_OK:
    case GAIT_STEP_NONFINITE:
    case GAIT_STEP_LENGTH:
    case GAIT_STEP_LATERAL:
    case GAIT_STEP_TURN:
    case GAIT_STEP_NUM: break;
    }
    return CMD_R_RANGE; /* the envelope, which step_inside checks first */
}

int cmd_velocity_steps(const cmd_limits_t *lim, double vx_mps, double vy_mps,
                       double yaw_rate_rad_s, int32_t n, gait_step_cmd_t *out)
{
    if (!isfinite(vx_mps) || !isfinite(vy_mps) || !isfinite(yaw_rate_rad_s) || n < 1 ||
        n > (int32_t)CMD_MAX_STEPS)
        return -EINVAL;
    gait_step_cmd_t s;
    memset(&s, 0, sizeof s); /* flat ground: no height change, no tilt */
    s.length_m = vx_mps * lim->step_period_s;
    s.lateral_m = vy_mps * lim->step_period_s;
    s.turn_rad = yaw_rate_rad_s * lim->step_period_s;
    /* A huge but finite velocity can overflow to infinity here: the range check refuses it. */
    if (!isfinite(s.length_m) || !isfinite(s.lateral_m) || !isfinite(s.turn_rad) ||
        !step_inside(lim, &s))
        return -ERANGE;
    for (int32_t i = 0; i < n; i++)
        out[i] = s;
    return 0;
}

static int reject(cmd_validator_t *v, cmd_verdict_t *verdict, cmd_reason_t r, int err)
{
    v->n_rejected++;
    v->n_by_reason[r]++;
    verdict->reason = r;
    verdict->err = err;
    verdict->seq_jump = 0;
    return err;
}

void cmd_count_malformed(cmd_validator_t *v)
{
    (void)cmd_count_refused(v, CMD_R_MALFORMED);
}

int cmd_count_refused(cmd_validator_t *v, cmd_reason_t r)
{
    if ((unsigned)r == (unsigned)CMD_R_OK || (unsigned)r >= (unsigned)CMD_R_NUM)
        return -EINVAL;
    v->n_seen++;
    v->n_rejected++;
    v->n_by_reason[r]++;
    return 0;
}

int cmd_validate(cmd_validator_t *v, const cmd_limits_t *lim, const cmd_t *in, double t_s,
                 cmd_t *out, cmd_verdict_t *verdict)
{
    cmd_t ok;
    v->n_seen++;

    /* 1. structure */
    switch (in->kind) {
    case CMD_KIND_STEPS:
    case CMD_KIND_VELOCITY:
        if (in->n_steps < 1 || in->n_steps > (int32_t)CMD_MAX_STEPS)
            return reject(v, verdict, CMD_R_COUNT, -EINVAL);
        break;
    case CMD_KIND_STOP:
    case CMD_KIND_DAMP:
        break;
    default:
        return reject(v, verdict, CMD_R_KIND, -EINVAL);
    }

    memset(&ok, 0, sizeof ok);
    ok.seq = in->seq;
    ok.kind = in->kind;

    /* 2. finite, 3. envelope */
    if (in->kind == CMD_KIND_STEPS) {
        for (int32_t i = 0; i < in->n_steps; i++) {
            const gait_step_cmd_t *s = &in->steps[i];
            if (!isfinite(s->length_m) || !isfinite(s->lateral_m) || !isfinite(s->turn_rad) ||
                !isfinite(s->dz_m) || !isfinite(s->pitch_rad) || !isfinite(s->roll_rad))
                return reject(v, verdict, CMD_R_NONFINITE, -EINVAL);
        }
        for (int32_t i = 0; i < in->n_steps; i++)
            if (!step_inside(lim, &in->steps[i]))
                return reject(v, verdict, CMD_R_RANGE, -ERANGE);
        for (int32_t i = 0; i < in->n_steps; i++) {
            cmd_reason_t r = step_terrain(lim, &in->steps[i]);
            if (r != CMD_R_OK)
                return reject(v, verdict, r, -ERANGE);
        }
        ok.n_steps = in->n_steps;
        memcpy(ok.steps, in->steps, (size_t)in->n_steps * sizeof ok.steps[0]);
    } else if (in->kind == CMD_KIND_VELOCITY) {
        if (!isfinite(in->vx_mps) || !isfinite(in->vy_mps) || !isfinite(in->yaw_rate_rad_s))
            return reject(v, verdict, CMD_R_NONFINITE, -EINVAL);
        if (cmd_velocity_steps(lim, in->vx_mps, in->vy_mps, in->yaw_rate_rad_s, in->n_steps,
                               ok.steps) != 0)
            return reject(v, verdict, CMD_R_RANGE, -ERANGE);
        if (step_terrain(lim, &ok.steps[0]) != CMD_R_OK) /* all alike: the reach */
            return reject(v, verdict, CMD_R_REACH, -ERANGE);
        ok.n_steps = in->n_steps;
        ok.vx_mps = in->vx_mps;
        ok.vy_mps = in->vy_mps;
        ok.yaw_rate_rad_s = in->yaw_rate_rad_s;
    }

    /* 4. time */
    if (!isfinite(t_s) || t_s < v->t_last_s)
        return reject(v, verdict, CMD_R_TIME, -EINVAL);

    /* 5. sequence */
    if (in->seq == v->last_seq)
        return reject(v, verdict, CMD_R_REPLAY, -EALREADY);
    if (in->seq < v->last_seq)
        return reject(v, verdict, CMD_R_STALE, -ESTALE);
    int jump = in->seq - v->last_seq > 1;

    /* 6. rate: the refill is computed, not stored, so a refusal changes nothing */
    double tokens = v->tokens + (t_s - v->t_last_s) * lim->rate_per_s;
    if (!(tokens <= lim->burst))
        tokens = lim->burst;
    if (in->kind != CMD_KIND_DAMP) {
        if (tokens < 1.0)
            return reject(v, verdict, CMD_R_RATE, -EBUSY);
        tokens -= 1.0;
    }

    /* accepted */
    v->tokens = tokens;
    v->t_last_s = t_s;
    v->last_seq = in->seq;
    v->n_accepted++;
    if (jump)
        v->n_seq_jumps++;
    verdict->reason = CMD_R_OK;
    verdict->err = 0;
    verdict->seq_jump = jump;
    *out = ok;
    return 0;
}
