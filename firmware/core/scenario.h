/* stride — named walking scenarios and step files, shared by walkplan, walkctl and walksim.
 *
 * A scenario is a gait parameter set, a list of step commands and a timeline. The timeline is
 * in controller time t (seconds since the controller's first tick; in lockstep simulation
 * t = tick * period, so walkctl and walksim agree on it tick for tick):
 *
 *   0 .. t_enable_s          enable: motor mode on every drive
 *   .. t_enable_s + t_stand_s stand: ramp from the measured posture to the walking posture
 *   t_walk_s                 the pattern generator starts (gait_init at t_walk_s); steps queued
 *   walk ends                when the pattern has come to rest (gait_sample().walking == 0)
 *   + t_rest_s               stop: hold, then damping, exit motor mode
 *
 * t_walk_s >= t_enable_s + t_stand_s. A `stand` scenario has no steps: it holds the posture
 * for t_rest_s after the ramp.
 */
#ifndef STRIDE_SCENARIO_H
#define STRIDE_SCENARIO_H

#include <stdint.h>
#include "gait.h"
#include "stride_config.h"

#define SCENARIO_NAME_MAX 24u

typedef struct {
    char name[SCENARIO_NAME_MAX];
    gait_params_t gait;
    gait_step_cmd_t steps[STRIDE_MAX_STEPS];
    uint32_t n_steps;
    double t_enable_s;   /* budget for enable (every drive must have answered by then) */
    double t_stand_s;    /* stand ramp duration */
    double t_walk_s;     /* pattern start time */
    double t_rest_s;     /* hold after the walk has come to rest */
    double start_x_m, start_y_m, start_yaw_rad; /* where the walk starts (world frame) */
    /* Stop-and-go: pause_after_s[i] > 0 comes to rest after step i and stands that long
     * before the next step (gait_push_pause); 0 for none. scenario_queue() pushes them. */
    double pause_after_s[STRIDE_MAX_STEPS];
} scenario_t;

/* Fill *out with the named scenario ("stand", "straight", "circle", "stop-and-go", "stairs",
 * "slope"; the terrain the last two expect: scenario.c).
 * -ENOENT for an unknown name. RT-safe but meant for start-up. */
int scenario_by_name(const char *name, scenario_t *out);

/* Names of the built-in scenarios, NULL-terminated. */
const char *const *scenario_names(void);

/* Parse a step file held in memory (the caller reads the file): one step per line,
 * "length_m lateral_m turn_rad [dz_m [pitch_rad [roll_rad]]]" separated by spaces (the terrain
 * columns as in gait_step_cmd_t, 0 when left out), '#' starts a comment; optional lines
 * "t_single_s V", "t_double_s V", "z_c_m V" set gait parameters; "pause V" stands V seconds at
 * rest after the step before it (stop-and-go). Starts from the default
 * scenario timeline. On error returns -EINVAL (bad number, non-finite, unknown key), -ERANGE
 * (a value beyond the gait limits or the legs' reach: gait_check_step) or -ENOSPC (more steps, with the pauses between them, than
 * the generator queues: STRIDE_MAX_STEPS), with *err_line set to the
 * 1-based offending line; *out is then unspecified. */
int scenario_parse_steps(const char *text, uint32_t len, scenario_t *out, uint32_t *err_line);

/* Queue the scenario's steps into a freshly initialised generator, each pause of
 * pause_after_s (gait_push_pause) between the step it follows and the next. Returns 0 or the
 * first gait error (-ENOSPC, -ERANGE, ...). Start-up only. */
int scenario_queue_steps(const scenario_t *s, gait_t *g);

/* scenario_queue_steps(), then gait_stop(): the whole scenario. Same errors. */
int scenario_queue(const scenario_t *s, gait_t *g);

#endif /* STRIDE_SCENARIO_H */
