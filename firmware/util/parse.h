/* stride — checked parsers for numbers from outside (command lines), shared by the programs
 * (walkplan, walkctl, walksim, lcmpub). C99 and its library only (strtod, strtol, strtoul).
 *
 * Each parses the whole string, as strtod / strtol / strtoul read it (leading white space is
 * skipped, nothing may follow the number), and writes *out only on success. Not RT-safe only in
 * that errno is touched; O(length of s). Errors:
 *   -EINVAL  s NULL or empty, not a number, characters after it, beyond the type's range
 *            (strtod's ERANGE, which includes underflow), inf or nan (parse_double)
 *   -ERANGE  a good number outside [lo, hi]
 */
#ifndef STRIDE_PARSE_H
#define STRIDE_PARSE_H

/* A finite double in [lo, hi]. */
int parse_double(const char *s, double lo, double hi, double *out);

/* A decimal long in [lo, hi]. */
int parse_long(const char *s, long lo, long hi, long *out);

/* A decimal unsigned in [lo, hi]; a leading '-' is refused (-EINVAL), not wrapped round. */
int parse_uint(const char *s, unsigned lo, unsigned hi, unsigned *out);

#endif /* STRIDE_PARSE_H */
