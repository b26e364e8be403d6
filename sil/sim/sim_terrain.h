/* stride simulator — the terrain a built-in scenario walks on.
 *
 * The scenarios that leave flat ground (scenario.h: `stairs`, `slope`) need their terrain in
 * the simulator: walksim adds it to the world (on top of a --world file's own directives)
 * unless --no-terrain. The terrain is world-file text (sim_worldfile.h: stairs, ramp), so the
 * same lines in a file give the same world; sim_terrain_text gives it for printing and tests.
 * Its geometry matches the scenario's step list: every foothold of the scenario is the middle
 * of a tread (a step's top face, the landing, a ramp's incline or top).
 */
#ifndef STRIDE_SIM_TERRAIN_H
#define STRIDE_SIM_TERRAIN_H

#include <stddef.h>

#include "robot.h"
#include "sim_worldfile.h"

/* The world-file text of scenario `name`'s terrain, or NULL for a scenario on flat ground. */
const char *sim_terrain_text(const char *name);

/* Add scenario `name`'s terrain to *w (nothing for flat ground). Returns 0, or -ENOSPC when w
 * would hold too many boxes or ramps (message in err[0..n)); *w unchanged on an error. */
int sim_terrain_add(sim_worldfile_t *w, const robot_t *r, const char *name, char *err, size_t n);

#endif /* STRIDE_SIM_TERRAIN_H */
