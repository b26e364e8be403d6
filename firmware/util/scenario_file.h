/* stride — a walk from the command line: a step file or a built-in scenario (walkctl, walksim).
 *
 * Start-up only (stdio; one static 64 KiB buffer, so not for two threads at once).
 */
#ifndef STRIDE_SCENARIO_FILE_H
#define STRIDE_SCENARIO_FILE_H

#include <stddef.h>

#include "scenario.h"

/* The largest step file read, in bytes (one less: a file of this size is refused). */
#define SCENARIO_FILE_MAX_BYTES 65536u

/* Fill *out from steps_file (scenario_parse_steps) when it is not NULL, else from the built-in
 * scenario `name`. Returns 0, or a negative errno with a one-line reason (no program name, no
 * newline) in why[0..cap) (NULL or 0: none), and *out undefined:
 *   -ENOENT  the file cannot be opened (with strerror), or no scenario has that name (the
 *            reason lists the known ones); name NULL with no file is -ENOENT too
 *   -EIO     a read error; -EFBIG a file of SCENARIO_FILE_MAX_BYTES or more
 *   -EINVAL, -ERANGE, -ENOSPC  scenario_parse_steps refused a line (the reason names it) */
int scenario_file_load(const char *steps_file, const char *name, scenario_t *out, char *why, size_t cap);

#endif /* STRIDE_SCENARIO_FILE_H */
