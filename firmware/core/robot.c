/* stride — the robot table (contract in robot.h).
 *
 * Table 1 of Kajita et al. 2002 gives the lengths, the masses and the body inertia. Everything
 * else is chosen here, once, with the reason beside it:
 *
 * Geometry. The hip yaw, roll and pitch axes meet at the hip point, +-0.06 m from the pelvis
 * origin (half the pelvis width); the ankle pitch and roll axes meet at the ankle; the sole
 * centre is straight under the ankle (sole_offset_m = 0: the foot box is centred on it).
 *
 * Links (each in the frame of the joint that moves it, COM offsets and uniform-box inertias):
 *   crotch yaw   1 kg  the yaw stage above the hip point: COM 0.04 m above it, box 6x6x4 cm
 *   crotch roll  2 kg  the roll/pitch cross at the hip point: COM there, box 8x8x6 cm
 *   thigh        5 kg  COM at mid-thigh (0.15 m below the hip), box 8x8x24 cm
 *   shank        4 kg  COM at mid-shank (0.15 m below the knee), box 7x7x24 cm
 *   ankle pitch  3 kg  the ankle cross: COM at the ankle, box 8x8x5 cm
 *   foot         3 kg  a sole plate 0.21 x 0.10 x 0.06 m whose bottom is the sole (0.11 m under
 *                      the ankle), so its COM is 0.08 m under the ankle
 * The body's inertia in Table 1 is exactly that of a uniform 20 kg box 0.15 x 0.25 x 0.52 m
 * (Ixx = m/12 (0.25^2 + 0.52^2) = 0.5548, Iyy = m/12 (0.15^2 + 0.52^2) = 0.4882,
 * Izz = m/12 (0.15^2 + 0.25^2) = 0.1417), so that is the body's box.
 *
 * Walking posture. Pelvis 0.66 m above the floor, feet flat, sole centres at y = +-0.09 m, 3 cm
 * outside the hips. (Under the hips, +-0.06 m, the 0.10 m wide feet would be 2 cm apart, and on
 * the paper's circle two feet turned pi/10 against each other swing a toe or heel
 * 0.105 sin(pi/10) = 3.2 cm toward each other: the simulated feet collided. 8 cm apart they
 * keep 1.6 cm clear.) Each leg is rolled by atan(0.03 / 0.55) = 0.0545 rad at the hip and back
 * at the ankle; knees bent: hip-ankle distance sqrt(0.55^2 + 0.03^2) = 0.5508 m of the 0.60 m
 * reach, knee 2 acos(0.5508 / 0.6) = 0.8154 rad (47 deg), hip pitch = ankle pitch = -0.4077 rad
 * (the heights are those of the unrolled posture: cos(a) cos(roll) = 0.55 / 0.6). The bent knee keeps the leg away
 * from the stretched singularity with room for 0.3 m steps at constant pelvis height
 * (sqrt(0.55^2 + 0.15^2 + 0.04^2) = 0.571 m < 0.595 m). The body COM sits 0.2535 m above the
 * pelvis origin: that puts the whole-body COM of this posture at 0.5420 m above the floor, the
 * paper's 0.542 m (leg COM heights: yaw 0.70, roll 0.66, thigh 0.5225, shank 0.2475, ankle 0.11,
 * foot 0.03; (2 x 6.0425 + 20 x 0.9135) / 56 = 0.54205 m). tests/unit/test_robot.c checks it
 * with an independent forward kinematics.
 *
 * Torque limits. Standing on one bent leg the knee and hip pitch carry 56 kg x g = 549 N at a
 * lever of up to 0.3 sin(0.411) = 0.12 m, i.e. about 66 Nm static, several times that when the
 * COM decelerates at a support exchange: 200 Nm knee and hip pitch (three times static). Hip
 * roll carries the same load at the lateral COM offset (about 0.1 m in single support): 180 Nm.
 * Ankle pitch / roll hold the ZMP inside the 0.21 x 0.10 m foot (549 N x 0.105 m = 58 Nm,
 * 549 N x 0.05 m = 27 Nm): 150 / 120 Nm. Hip yaw: 150 Nm (see the gains).
 *
 * Drive ranges (MIT fields): position +-12.5 rad (the common default), velocity +-30 rad/s
 * (joint speed limit 20 rad/s), kp 0..4000 Nm/rad, kd 0..50 Nm s/rad, torque +-1.25 x the joint
 * limit, so that the limit itself is encoded without clipping and a drive's reply can show an
 * overshoot.
 *
 * Default gains. The controller feeds the reference motion's inverse dynamics forward
 * (invdyn.h), so the PD only corrects errors; it must be stiff enough that those stay at a few
 * milliradians while the legs swing 0.4 m in 0.4 s. Measured in the simulator (walksim
 * --inproc, scaled from a first set of half these values): at half the gains the stride comes
 * out 7-12% short, at 1.5 x these it comes out long; these walk the straight and circle
 * scenarios with the COM within 2 cm RMS of the pattern. kp: hip pitch and knee 2000, hip
 * roll 1600, ankle pitch 1600, ankle roll 1200 Nm/rad; kd 40, 30, 20, 16 Nm s/rad (kd dt / I stays below one for every link the
 * joint moves but the foot about the yaw axis, which the support foot's friction holds). Hip yaw
 * 3000 Nm/rad, kd 40, limit 150 Nm: the heavy swing leg's forward swing pushes the body round
 * the support leg's yaw axis, and a softer yaw let the walk drift by up to 25 deg over 10
 * steps.
 *
 * Joint limits (rad; positive = right-hand rule, see robot.h): hip yaw +-0.8 (the circle walk
 * turns pi/10 = 0.31 per step), hip roll +-0.5, hip pitch -1.6..0.6 (thigh forward is negative),
 * knee 0..2.2 (no hyperextension), ankle pitch -1.2..0.9, ankle roll +-0.5. The same numbers
 * for both legs (the roll ranges are symmetric, so mirroring changes nothing).
 *
 * Drives: motor ids 1..12 in joint order, buses as in firmware/DESIGN.md section 4.1 (left hip
 * 0, left knee + ankle 1, right hip 2, right knee + ankle 3), commands on id = motor id, replies
 * on 0x100 + motor id.
 *
 * IMU: orientation (id 0x0A1) on bus 1, angular rate (id 0x0A2) on bus 3, every 4th tick.
 */
#include "robot.h"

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

static const robot_t robot = {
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

const robot_t *robot_table(void)
{
    return &robot;
}
