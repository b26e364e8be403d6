/* stride simulator — pushes: a force on one body through its centre of mass (the world file's
 * `push` lines, sim_worldfile.h).
 *
 * When: a push at controller time t starts there; a push at a phase of the walk is resolved
 * once, at init, on a copy of the scenario's pattern (the gait the simulator planned exactly as
 * the controller does):
 *   step N ss: the single support in which step N swings (gait_sample: support left or right,
 *              step_index N - 1), from its lift-off to its touchdown;
 *   step N ds: the double support that begins at step N's touchdown (support double,
 *              step_index N, walking), to the next lift-off (or, after the last step, to the
 *              pattern's rest).
 * Both boundaries are found by bisection on the pattern to 1e-10 s; the start is at fraction
 * `at` between them. A phase the pattern does not have (a step beyond the scenario's) is an
 * error of sim_pushes_init.
 *
 * How: the force acts on the physics substeps whose start instant lies in [start, start +
 * duration): the first substep at or after the start, for round(duration / substep) substeps
 * (at least one); the applied start and duration (multiples of the substep) are what is
 * recorded, and the impulse |F| x the applied duration is exact in the physics. The direction is
 * fixed at the push's first substep: dir (and up) from the pelvis heading then (frame=body) or
 * from the world x axis (frame=world); the force stays constant in the world frame for the
 * push's duration.
 *
 * Recorded per push: the pelvis position and heading at the start, the world force vector and
 * the phase of the pattern the start landed in (stand before the walk, ds / ss with the step
 * number and the pattern's phase fraction, rest after the walk; ds of step 0 is the walk's
 * starting shift before the first lift-off).
 *
 * No allocation, no randomness (pushes are exact). Not RT code (the simulator's).
 */
#ifndef STRIDE_SIM_PUSH_H
#define STRIDE_SIM_PUSH_H

#include <stdint.h>
#include <stdio.h>

#include "gait.h"
#include "robot.h"
#include "sim_world.h"
#include "sim_worldfile.h"

typedef enum {
    SIM_PUSH_IN_STAND = 0, /* before the walk */
    SIM_PUSH_IN_DS = 1,
    SIM_PUSH_IN_SS = 2,
    SIM_PUSH_IN_REST = 3   /* the walk has come to rest (or no pattern) */
} sim_push_where_t;

typedef enum { SIM_PUSH_PENDING = 0, SIM_PUSH_ACTIVE = 1, SIM_PUSH_DONE = 2 } sim_push_state_t;

typedef struct {
    sim_push_t spec;
    double t_want_s;          /* resolved start (controller time), before the substep grid */
    uint64_t k0, n_sub;       /* first substep of the run (0 = the first), substeps */
    double start_t_s;         /* k0 x substep */
    double duration_s;        /* n_sub x substep */
    sim_push_state_t state;
    double force_N[3];        /* world frame, set at the start */
    double pelvis_m[3];       /* at the start */
    double heading_rad;       /* pelvis yaw at the start */
    sim_push_where_t where;   /* the pattern's phase at the start */
    uint32_t step;            /* ss: the step swinging; ds: the step that landed (0: the start) */
    double at;                /* the pattern's phase fraction there, 0..1 */
} sim_push_run_t;

typedef struct {
    sim_push_run_t p[SIM_WF_MAX_PUSHES];
    unsigned n;
    double substep_s;
    double tick_force_N[3];   /* mean force of the pushes over the last tick's substeps */
    double tick_impulse_Ns;   /* impulse of the push acting in the last tick (0: none; the
                                 largest when several) */
    int tick_started;         /* a push started in the last tick */
    double acc_N[3], acc_imp_Ns;  /* this tick's so far */
    int acc_started;
    unsigned acc_n;
    int bad;                  /* after sim_pushes_init's error: the push refused, else -1 */
    gait_t scratch;           /* the pattern copy the phases are resolved on */
} sim_pushes_t;

/* Take the pushes of wf (NULL: none) and resolve their start instants on a copy of gait g
 * (planned from t_walk_s on, never sampled; pattern_ok 0: no pattern). substep_s > 0.
 * Returns 0; -EINVAL for a push outside sim_worldfile.h's contract (body, a non-finite value,
 * force outside 0..2000 N, duration outside (0, 10] s, t outside 0..86400 s, at outside 0..1,
 * step 0); -ERANGE for a phase the pattern does not have (no pattern, or the step is not
 * walked). On an error ps->bad is the index of the push refused (-1 for a bad argument) and
 * nothing else of *ps is to be used. */
int sim_pushes_init(sim_pushes_t *ps, const sim_worldfile_t *wf, const gait_t *g, int pattern_ok,
                    double t_walk_s, double substep_s);

/* Before physics substep k (0 = the run's first; controller time k x substep): start the pushes
 * due (direction and record from the world's state now), add every active push's force to its
 * body (dBodyAddForce, consumed by the next dWorldStep), retire finished ones. */
void sim_pushes_substep(sim_pushes_t *ps, sim_world_t *w, uint64_t k);

/* After a tick's substeps: tick_force_N, tick_impulse_Ns and tick_started for that tick. */
void sim_pushes_end_tick(sim_pushes_t *ps);

/* "short" names: "stand", "ds", "ss", "rest". */
const char *sim_push_where_name(sim_push_where_t w);

/* The results' "pushes" key: `  "pushes": [` then one object per push on a line of its own
 * (4 spaces in), then `  ],` (`  "pushes": [],` for none). A push never started has
 * "started": 0 and a zero force. Body names from robot r. */
void sim_pushes_write_json(const sim_pushes_t *ps, const robot_t *r, FILE *f);

#endif /* STRIDE_SIM_PUSH_H */
