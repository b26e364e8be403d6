/* stride — fuzz target: the command path of walkctl --commands --key (firmware/linux/tlm.c
 * on_command) from raw LCM bytes: the generated stride_command decoder, the MAC check with a
 * fixed key (firmware/linux/tlm_auth.h), then cmd_validate (firmware/core/cmd.h) with walkctl's
 * limits (default gait, 20 commands/s, burst 5).
 *
 * Input: a sequence of records, each: 1 byte clock step, 1 byte flags, 2 bytes length n
 * (little-endian), n bytes of an LCM stride_command message (fingerprint first). The clock step
 * advances controller time by code * 4 ms for code 0..250; 251 steps back 1 s, 252 makes it NaN,
 * 253 +infinity, 254 and 255 jump 100 s. Flags bit 0: sign the decoded message with the key
 * first (what a sender holding the key does; a fuzzer cannot forge a MAC, so without this the
 * validator would see nothing).
 *
 * Checked beyond "no crash":
 *   - a message that does not decode to exactly its length is counted malformed, nothing else;
 *   - a decoded message encodes back to the same bytes (the generated codec round-trips);
 *   - the MAC check: a signed message passes; mac_len 0 is CMD_R_UNSIGNED, a key id not ours
 *     CMD_R_KEY, anything else that fails CMD_R_MAC; a refusal moves only n_seen, n_rejected and
 *     its reason's counter; a message that passes carries exactly the MAC our key makes for it;
 *   - a refused command leaves the validator byte-identical but for n_seen, n_rejected and its
 *     reason's counter (each +1), and *out untouched; the errno is the reason's;
 *   - an accepted command moves n_seen, n_accepted, last_seq = seq, t_last_s = t; tokens stay in
 *     [0, burst]; its steps are inside the envelope; a gap in the sequence is flagged.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "cmd.h"
#include "fuzz_check.h"
#include "gait.h"
#include "stride_command.h"
#include "tlm.h"
#include "tlm_auth.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int expected_err(cmd_reason_t r)
{
    switch (r) {
    case CMD_R_KIND:
    case CMD_R_COUNT:
    case CMD_R_NONFINITE:
    case CMD_R_TIME: return -EINVAL;
    case CMD_R_RANGE:
    case CMD_R_TERRAIN:
    case CMD_R_REACH: return -ERANGE;
    case CMD_R_REPLAY: return -EALREADY;
    case CMD_R_STALE: return -ESTALE;
    case CMD_R_RATE: return -EBUSY;
    case CMD_R_OK:
    case CMD_R_MALFORMED:
    case CMD_R_UNSIGNED: /* the MAC check's, not the validator's */
    case CMD_R_KEY:
    case CMD_R_MAC:
    case CMD_R_NUM: return 1; /* never a refusal's reason */
    }
    return 1;
}

static void check_step(const cmd_limits_t *lim, const gait_step_cmd_t *s)
{
    FUZZ_CHECK(isfinite(s->length_m) && isfinite(s->lateral_m) && isfinite(s->turn_rad));
    FUZZ_CHECK(fabs(s->length_m) <= lim->max_length_m);
    FUZZ_CHECK(fabs(s->lateral_m) <= lim->max_lateral_m);
    FUZZ_CHECK(fabs(s->turn_rad) <= lim->max_turn_rad);
    FUZZ_CHECK(gait_check_step(&lim->gait, s, 0) == 0); /* walkctl's limits: complete params */
}

static void one(cmd_validator_t *v, const cmd_limits_t *lim, const tlm_key_t *key, int sign,
                const uint8_t *msg, int n, double t_s)
{
    stride_command m;
    memset(&m, 0, sizeof m);
    if (stride_command_decode(msg, 0, n, &m) != n) {
        cmd_validator_t want = *v;
        want.n_seen++;
        want.n_rejected++;
        want.n_by_reason[CMD_R_MALFORMED]++;
        cmd_count_malformed(v);
        FUZZ_CHECK(memcmp(v, &want, sizeof want) == 0);
        return;
    }
    uint8_t back[512];
    FUZZ_CHECK(stride_command_encoded_size(&m) == n && n <= (int)sizeof back);
    FUZZ_CHECK(stride_command_encode(back, 0, (int)sizeof back, &m) == n);
    FUZZ_CHECK(memcmp(back, msg, (size_t)n) == 0);

    if (sign) {
        FUZZ_CHECK(tlm_cmd_sign(key, &m) == 0);
        FUZZ_CHECK(tlm_cmd_verify(key, &m) == CMD_R_OK);
    }
    const cmd_reason_t ar = tlm_cmd_verify(key, &m); /* as walkctl's command thread does */
    if (ar != CMD_R_OK) {
        FUZZ_CHECK((ar == CMD_R_UNSIGNED) == (m.mac_len == 0));
        FUZZ_CHECK(ar != CMD_R_KEY || m.key_id != key->key_id);
        FUZZ_CHECK(ar == CMD_R_UNSIGNED || ar == CMD_R_KEY || ar == CMD_R_MAC);
        cmd_validator_t want = *v;
        want.n_seen++;
        want.n_rejected++;
        want.n_by_reason[ar]++;
        FUZZ_CHECK(cmd_count_refused(v, ar) == 0);
        FUZZ_CHECK(memcmp(v, &want, sizeof want) == 0);
        return;
    }
    stride_command again = m;
    FUZZ_CHECK(m.key_id == key->key_id && m.mac_len == (int8_t)TLM_MAC_BYTES);
    FUZZ_CHECK(tlm_cmd_sign(key, &again) == 0 && memcmp(again.mac, m.mac, sizeof m.mac) == 0);

    cmd_t in, out, out0;
    tlm_cmd_from_msg(&m, &in); /* as walkctl's command thread does */
    stride_command_decode_cleanup(&m);

    memset(&out0, 0x5a, sizeof out0);
    out = out0;
    const cmd_validator_t before = *v;
    cmd_verdict_t vd;
    memset(&vd, 0x5a, sizeof vd);
    const int err = cmd_validate(v, lim, &in, t_s, &out, &vd);
    FUZZ_CHECK(err == vd.err);
    if (err != 0) {
        FUZZ_CHECK(vd.reason > CMD_R_MALFORMED && vd.reason < CMD_R_NUM);
        FUZZ_CHECK(err == expected_err(vd.reason));
        cmd_validator_t want = before;
        want.n_seen++;
        want.n_rejected++;
        want.n_by_reason[vd.reason]++;
        FUZZ_CHECK(memcmp(v, &want, sizeof want) == 0);
        FUZZ_CHECK(memcmp(&out, &out0, sizeof out) == 0);
        return;
    }
    FUZZ_CHECK(vd.reason == CMD_R_OK);
    FUZZ_CHECK(v->n_seen == before.n_seen + 1u && v->n_accepted == before.n_accepted + 1u);
    FUZZ_CHECK(v->n_rejected == before.n_rejected);
    FUZZ_CHECK(v->last_seq == in.seq && in.seq > before.last_seq);
    FUZZ_CHECK(memcmp(&v->t_last_s, &t_s, sizeof t_s) == 0 && isfinite(t_s));
    FUZZ_CHECK(t_s >= before.t_last_s);
    FUZZ_CHECK(v->tokens >= 0.0 && v->tokens <= lim->burst);
    FUZZ_CHECK((vd.seq_jump != 0) == (in.seq - 1 > before.last_seq));
    FUZZ_CHECK(v->n_seq_jumps == before.n_seq_jumps + (vd.seq_jump != 0 ? 1u : 0u));
    FUZZ_CHECK(out.kind == in.kind && out.seq == in.seq);
    if (in.kind == CMD_KIND_STEPS || in.kind == CMD_KIND_VELOCITY) {
        FUZZ_CHECK(out.n_steps >= 1 && out.n_steps <= (int32_t)CMD_MAX_STEPS);
        for (int32_t i = 0; i < out.n_steps; i++) {
            check_step(lim, &out.steps[i]);
        }
    } else {
        FUZZ_CHECK(in.kind == CMD_KIND_STOP || in.kind == CMD_KIND_DAMP);
    }
    if (in.kind == CMD_KIND_STEPS) {
        FUZZ_CHECK(memcmp(out.steps, in.steps, (size_t)in.n_steps * sizeof in.steps[0]) == 0);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gait_params_t gp;
    gait_default_params(&gp);
    cmd_limits_t lim;
    FUZZ_CHECK(cmd_limits_from_gait(&gp, 20.0, 5.0, &lim) == 0);
    static tlm_key_t key;
    static int have_key;
    if (!have_key) {
        static const char hex[] = "f00dfeedc0ffee00112233445566778899aabbccddeeff0123456789abcdef01";
        FUZZ_CHECK(tlm_key_parse(hex, sizeof hex - 1u, &key) == 0);
        have_key = 1;
    }
    cmd_validator_t v;
    double t_s = 10.0;
    cmd_validator_init(&v, &lim, t_s);
    size_t i = 0;
    while (i + 4u <= size) {
        const uint8_t code = data[i];
        const int sign = (data[i + 1u] & 1u) != 0u;
        const size_t n = (size_t)data[i + 2u] | (size_t)data[i + 3u] << 8;
        i += 4u;
        if (code <= 250u) {
            t_s += (double)code * 0.004;
        } else if (code == 251u) {
            t_s -= 1.0;
        } else if (code == 252u) {
            t_s = NAN;
        } else if (code == 253u) {
            t_s = INFINITY;
        } else {
            t_s = (isfinite(t_s) ? t_s : 10.0) + 100.0;
        }
        const size_t take = n < size - i ? n : size - i;
        one(&v, &lim, &key, sign, data + i, (int)take, t_s);
        i += take;
    }
    return 0;
}
