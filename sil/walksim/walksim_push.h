/* walksim --push: the schedule of operator commands handed to the in-process controller at
 * controller instants (walksim_push.c). Not RT code: read once at start-up.
 *
 * The text, one command a line:
 *     T step LENGTH_M LATERAL_M TURN_RAD      ctrl_push_steps of that step at controller time T
 *     T stop                                  ctrl_walk_stop at T
 * T in seconds, finite, >= 0 and not decreasing; the numbers finite (the gait checks the step's
 * range when it is pushed); blank lines and '#' comments skipped; at most WALKSIM_PUSH_LINE_MAX
 * bytes a line before its newline, no NUL byte; one stop at most, and nothing after it; at
 * most WALKSIM_MAX_PUSH commands. */
#ifndef STRIDE_WALKSIM_PUSH_H
#define STRIDE_WALKSIM_PUSH_H

#include <stddef.h>

#include "gait.h"

#define WALKSIM_MAX_PUSH 256u
#define WALKSIM_PUSH_LINE_MAX 255u
#define WALKSIM_PUSH_FILE_MAX 65536u /* bytes of a file walksim_push_load reads */

typedef struct {
    double t_s;
    int stop;             /* 1: ctrl_walk_stop, 0: ctrl_push_steps of cmd */
    gait_step_cmd_t cmd;  /* zero for a stop */
} walksim_push_t;

/* Parse len bytes of text (need not end in a newline nor be NUL-terminated) into out[0..cap-1]
 * (cap at most WALKSIM_MAX_PUSH; it works in a static scratch copy: not reentrant).
 * Returns 0 with *n_out commands, -EINVAL for a line that breaks the rules above (or a NUL
 * byte) or -ENOSPC for more than cap commands, *line then the line's number (from 1); on an
 * error out and *n_out are untouched. O(len). */
int walksim_push_parse(const char *text, size_t len, walksim_push_t *out, unsigned cap,
                       unsigned *n_out, unsigned *line);

/* Read the file at path (at most WALKSIM_PUSH_FILE_MAX - 1 bytes) and parse it as above. Returns
 * 0, the parser's error, -ENOENT (cannot open), -EIO (read error) or -EFBIG (too long); on an
 * error msg (cap bytes, NUL-terminated) says "PATH line N: ..." or why the file was not read,
 * and out and *n_out are untouched. */
int walksim_push_load(const char *path, walksim_push_t *out, unsigned cap, unsigned *n_out, char *msg,
                      size_t msg_cap);

#endif /* STRIDE_WALKSIM_PUSH_H */
