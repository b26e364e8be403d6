/* stride simulator — the built-in scenarios' terrain (see sim_terrain.h). */
#include "sim_terrain.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

typedef struct {
    const char *scenario;
    const char *text;
} terrain_t;

static const terrain_t terrains[] = {
    /* five steps of 0.10 m with 0.25 m treads from x = 0.6 m, a landing, and the same five
     * steps down on the far side */
    {"stairs", "stairs x=0.6 n=5 rise=0.10 tread=0.25 top=0.75 down=5 width=1.2\n"},
    /* up 10 deg for 1.2 m, 0.6 m flat, down 10 deg for 1.2 m */
    {"slope", "ramp x=0.6 angle=10 up=1.2 top=0.6 down=1.2 width=1.2\n"},
};

const char *sim_terrain_text(const char *name)
{
    if (!name) return NULL;
    for (size_t i = 0; i < sizeof terrains / sizeof terrains[0]; ++i)
        if (!strcmp(terrains[i].scenario, name)) return terrains[i].text;
    return NULL;
}

int sim_terrain_add(sim_worldfile_t *w, const robot_t *r, const char *name, char *err, size_t n)
{
    static sim_worldfile_t t; /* large; start-up only */
    const char *text = sim_terrain_text(name);
    if (err && n) err[0] = '\0';
    if (!text) return 0;
    int e = sim_worldfile_parse(&t, r, name, text, err, n);
    if (!e) e = sim_worldfile_add_terrain(w, &t);
    if (e == -ENOSPC && err && n)
        snprintf(err, n, "scenario %s's terrain: with the world file's, more than %u boxes or %u ramps",
                 name, SIM_WF_MAX_BOXES, SIM_WF_MAX_RAMPS);
    return e;
}
