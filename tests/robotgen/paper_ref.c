/* stride — the paper's robot table as it was typed by hand before it was generated from
 * firmware/robots/paper (robot.urdf, drives.txt): the golden values tests/robotgen/table_cmp.c
 * holds the generated table to. Kept as it was; the reasons for each number now live in the
 * URDF and the drive map. */
#include "robot.h"

const robot_t *paper_ref_table(void);

/* Principal inertia of a uniform box of mass m and sides a, b about its centre, about the axis
 * normal to sides a and b. */
#define BOX_I(m, a, b) ((m) / 12.0 * ((a) * (a) + (b) * (b)))
#define BOX_INERTIA(m, sx, sy, sz) { BOX_I(m, sy, sz), BOX_I(m, sx, sz), BOX_I(m, sx, sy) }

#define LINK(nm, m, cx, cy, cz, sx, sy, sz) \
    { nm, m, { cx, cy, cz }, BOX_INERTIA(m, sx, sy, sz), { sx, sy, sz } }

/* Drive profile: motor id, bus, torque range. */
#define DRIVE(id, bus, tmax) \
    { (id), (bus), (id), 0x100u + (id), -12.5, 12.5, -30.0, 30.0, 0.0, 4000.0, 0.0, 50.0, \
      -(tmax), (tmax), 1, 1.0, 0.0 }

#define AX_X { 1.0, 0.0, 0.0 }
#define AX_Y { 0.0, 1.0, 0.0 }
#define AX_Z { 0.0, 0.0, 1.0 }

#define QD_MAX 20.0

/* One leg's six joints; side is the name prefix, id0 the first motor id, bus0 the hip bus. */
#define LEG_JOINTS(side, id0, bus0)                                                          \
    { side "_hip_yaw", AX_Z, -0.8, 0.8, QD_MAX, 150.0, 3000.0, 40.0,                         \
      DRIVE((id0) + 0u, (bus0), 187.5) },                                                    \
    { side "_hip_roll", AX_X, -0.5, 0.5, QD_MAX, 180.0, 1600.0, 30.0,                         \
      DRIVE((id0) + 1u, (bus0), 225.0) },                                                    \
    { side "_hip_pitch", AX_Y, -1.6, 0.6, QD_MAX, 200.0, 2000.0, 40.0,                       \
      DRIVE((id0) + 2u, (bus0), 250.0) },                                                    \
    { side "_knee", AX_Y, 0.0, 2.2, QD_MAX, 200.0, 2000.0, 40.0,                             \
      DRIVE((id0) + 3u, (bus0) + 1u, 250.0) },                                               \
    { side "_ankle_pitch", AX_Y, -1.2, 0.9, QD_MAX, 150.0, 1600.0, 20.0,                     \
      DRIVE((id0) + 4u, (bus0) + 1u, 187.5) },                                               \
    { side "_ankle_roll", AX_X, -0.5, 0.5, QD_MAX, 120.0, 1200.0, 16.0,                      \
      DRIVE((id0) + 5u, (bus0) + 1u, 150.0) }

static const robot_t ref = {
    /* Table 1 */
    0.12, /* pelvis_width_m */
    0.30, /* thigh_m */
    0.30, /* shank_m */
    0.11, /* ankle_to_sole_m */
    0.21, /* foot_length_m */
    0.10, /* foot_width_m */
    { { 0.0, 0.06, 0.0 }, { 0.0, -0.06, 0.0 } }, /* hip_offset_m */
    { 0.0, 0.0 },                                /* sole_offset_m */

    /* body: Table 1 mass and inertia (the box 0.15 x 0.25 x 0.52 m reproduces it) */
    LINK("body", 20.0, 0.0, 0.0, 0.2535, 0.15, 0.25, 0.52),
    {
        LINK("crotch_yaw", 1.0, 0.0, 0.0, 0.04, 0.06, 0.06, 0.04),
        LINK("crotch_roll", 2.0, 0.0, 0.0, 0.0, 0.08, 0.08, 0.06),
        LINK("thigh", 5.0, 0.0, 0.0, -0.15, 0.08, 0.08, 0.24),
        LINK("shank", 4.0, 0.0, 0.0, -0.15, 0.07, 0.07, 0.24),
        LINK("ankle_pitch", 3.0, 0.0, 0.0, 0.0, 0.08, 0.08, 0.05),
        LINK("foot", 3.0, 0.0, 0.0, -0.08, 0.21, 0.10, 0.06),
    },

    /* joints: left 0..5 (ids 1..6, buses 0, 1), right 6..11 (ids 7..12, buses 2, 3) */
    {
        LEG_JOINTS("l", 1u, 0u),
        LEG_JOINTS("r", 7u, 2u),
    },

    /* IMU: quat_bus, quat_id, rate_bus, rate_id, period_ticks */
    { 1u, 0x0A1u, 3u, 0x0A2u, 4u },

    /* walking posture */
    0.66,              /* stand_pelvis_z_m */
    0.542,             /* stand_com_z_m (the paper; the posture above gives 0.54205) */
    0.09,              /* stand_foot_y_m: soles 3 cm outside the hips (see above) */
    0.815429797388770, /* stand_knee_rad = 2 acos(|(0, 0.03, -0.55)| / 0.60) */
    0.595,             /* max_hip_ankle_m: 5 mm short of full stretch (knee >= 0.258 rad) */

    /* safety */
    0.35, /* tilt_limit_rad */
    10.0, /* damping_kd_Nms_per_rad */
    56.0, /* total_mass_kg */
};

const robot_t *paper_ref_table(void)
{
    return &ref;
}
