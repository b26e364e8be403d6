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
    /* scenario.c's stairs: footholds at x = 0.25 k, every edge midway between two; treads
     * i = 1 .. 4 over x 0.125 + 0.25 i .. 0.375 + 0.25 i at 0.10 i, the fifth the top landing
     * from x = 1.375 to 2.625 (the turn on the spot is at x = 2.0), 1.2 m wide */
    {"stairs", "stairs x=0.375 n=5 rise=0.10 tread=0.25 top=1.25 width=1.2\n"},
    /* scenario.c's slope: up 10 deg from x = 0.375 to 1.625, flat to 2.625 (the turn at
     * 2.0), down 10 deg on the far side */
    {"slope", "ramp x=0.375 angle=10 up=1.25 top=1.0 down=1.25 width=1.2\n"},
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
