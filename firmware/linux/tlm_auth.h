/* stride — authenticated commands: the robot's key and the MAC a command carries
 * (lcmtypes/command.lcm: key_id, mac_len, mac).
 *
 * A sender that holds the robot's key signs every command:
 *   mac = HMAC-SHA256(key, E)
 * where E is the LCM encoding of the command (its type fingerprint first) with mac[] all zero
 * and key_id, mac_len as sent. E holds every field, the sequence number and the sender's clock
 * (utime) included, so a command modified on the way (any byte) fails the MAC, and an old
 * command sent again unmodified passes it but fails the validator's sequence rule (cmd.h:
 * CMD_R_REPLAY, CMD_R_STALE) within a run, and the date rule across runs:
 *
 * Dates. The sequence rule starts afresh when walkctl starts (nothing is accepted yet), so a
 * signed command recorded in an earlier run would pass it. A signed command's utime must
 * therefore lie between walkctl's start and its clock now, each widened by the clock skew
 * allowed between sender and robot (walkctl --max-clock-skew, default TLM_CLOCK_SKEW_DEFAULT_S);
 * anything else is CMD_R_EXPIRED. What is left open: a command recorded within that skew before
 * a restart can be replayed once after it, and sender and robot clocks must agree to within the
 * skew (on one machine they do; across machines, NTP or PTP).
 *
 * The key id is the first 8 bytes (big-endian) of HMAC-SHA256(key, "stride command key id"): it
 * names the key without giving it away, so a command signed with another robot's key is told
 * apart from a modified one (CMD_R_KEY, not CMD_R_MAC). Which of the two a forger who copies our
 * key id gets is CMD_R_MAC: a MAC cannot say whether the key or the bytes were wrong.
 *
 * Cryptography: libsodium (crypto_auth_hmacsha256; its verify compares in constant time).
 *
 * Key file: one line of 64 hex digits (the 32 key bytes), then an optional newline, nothing
 * else; a regular file with no permission for group or others (chmod 600). Make one with
 *   (umask 077; { od -An -tx1 -N32 /dev/urandom | tr -d ' \n'; echo; } > robot.key)
 *
 * Nothing here is RT-safe: walkctl's command thread (tlm.h) and the tools call it.
 */
#ifndef STRIDE_TLM_AUTH_H
#define STRIDE_TLM_AUTH_H

#include <stddef.h>
#include <stdint.h>

#include "cmd.h"
#include "stride_command.h"

#define TLM_KEY_BYTES 32u
#define TLM_MAC_BYTES 32u /* == STRIDE_COMMAND_MAC_BYTES and the size of command.mac */
#define TLM_KEY_HEX 64u   /* hex digits in a key file */
#define TLM_CLOCK_SKEW_DEFAULT_S 2.0 /* sender against robot clock, either way (see Dates) */

typedef struct {
    uint8_t key[TLM_KEY_BYTES];
    int64_t key_id; /* derived from the key (above), never 0 for a loaded key */
} tlm_key_t;

/* A key from the text of a key file: exactly TLM_KEY_HEX hex digits, then nothing or one "\n".
 * Returns 0, -EINVAL for the wrong length or a character that is not a hex digit, -EIO when
 * libsodium cannot start. *out is written only on success. */
int tlm_key_parse(const char *text, size_t len, tlm_key_t *out);

/* Load a key file (see above). Returns 0, -errno of open/read (-ENOENT ...), -EINVAL not a
 * regular file, wrong length, not hex, -EACCES the file gives group or others any permission,
 * -EIO libsodium. On an error *out is untouched and why (why_cap bytes, may be NULL) holds one
 * line saying what is wrong. The file's bytes are wiped from memory after use. */
int tlm_key_load(const char *path, tlm_key_t *out, char *why, size_t why_cap);

/* Overwrite a key in memory (not optimised away). */
void tlm_key_wipe(tlm_key_t *k);

/* Sign m in place: key_id, mac_len = TLM_MAC_BYTES, mac. Returns 0 or -EMSGSIZE (cannot be
 * encoded; m unchanged). */
int tlm_cmd_sign(const tlm_key_t *k, stride_command *m);

/* Check m's MAC against key k. Returns CMD_R_OK, CMD_R_UNSIGNED (mac_len 0), CMD_R_KEY (key_id
 * is not k's), or CMD_R_MAC (mac_len neither 0 nor TLM_MAC_BYTES, or the MAC does not match). */
cmd_reason_t tlm_cmd_verify(const tlm_key_t *k, const stride_command *m);

/* The date rule (see Dates): CMD_R_OK when start_us - skew_us <= utime_us <= now_us + skew_us,
 * else CMD_R_EXPIRED (also when a bound does not fit int64). All in microseconds of the same
 * clock (tlm_utime_now(): the wall clock); a negative skew counts as 0. */
cmd_reason_t tlm_cmd_fresh(int64_t utime_us, int64_t start_us, int64_t now_us, int64_t skew_us);

/* The negative errno a status answer carries for a MAC check refusal: -EACCES unsigned,
 * -ENOKEY another key, -EBADMSG bad MAC, -ETIME dated outside the run; 0 for anything else. */
int tlm_auth_errno(cmd_reason_t r);

/* 1 when nothing published on url can leave this machine: "memq://", or "udpm://" with ttl=0
 * (LCM's default when the URL names none; NULL is TLM_DEFAULT_URL, ttl=0). 0 for anything else:
 * udpm with a ttl above 0 or one that is not a plain number, tcpq, an unknown provider, "". */
int tlm_url_local(const char *url);

/* Whether commands may be taken on url: with a key always (0); without one only when the
 * operator said so (insecure) and url is local (tlm_url_local). Returns 0, -ENOKEY (no key and
 * not insecure), -EPERM (insecure on a URL whose packets can leave the machine). walkctl refuses
 * to start on either refusal; tlm_open() refuses the second. */
int tlm_cmd_policy(const char *url, int have_key, int insecure);

#endif /* STRIDE_TLM_AUTH_H */
