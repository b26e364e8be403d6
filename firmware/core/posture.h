/* stride — the walking posture from the robot's geometry.
 *
 * The posture every walk starts from and returns to (robot.h's stand_* fields and
 * max_hip_ankle_m) follows from the legs' lengths, the feet and the masses by one rule, so that
 * a robot of another size gets its own posture rather than the paper's numbers:
 *  - Reach: the inverse kinematics clamps the hip-ankle distance to POSTURE_REACH_RATIO of the
 *    stretched leg (thigh + shank): the paper's 0.595 of 0.600 m, 5 mm short of the stretched-knee
 *    singularity (a knee of at least 0.258 rad for equal segments).
 *  - Feet: the soles' inner edges apart by the swing of turned feet plus POSTURE_FOOT_GAP_M: two
 *    feet turned POSTURE_TURN_RAD against each other move a toe or heel (foot_length / 2)
 *    sin(turn) each toward the other, so
 *      foot_y = (foot_width + foot_length sin(turn) + gap) / 2,
 *    at least the hip's own y (the feet never stand inside the hips). Paper: (0.10 + 0.0649 +
 *    0.015) / 2 = 0.08995, 0.090 m to the millimetre, 3 cm outside the hips.
 *  - Height: the hip point POSTURE_HEIGHT_RATIO of the stretched leg above the ankle (paper: 0.55
 *    of 0.60 m, pelvis 0.66 m over the floor with the 0.11 m ankle): the knee bent so that the
 *    longest step the gait takes, POSTURE_STEP_RATIO of the leg (paper 0.3 m), reaches at
 *    constant pelvis height with the foot half a step ahead and the sole's lateral offset,
 *    sqrt(h^2 + (s/2)^2 + dy^2) = 0.571 m, inside the reach (0.595 m).
 *  - Both rounded to whole millimetres, dimensions to set on the robot with a rule: foot_y up (the
 *    clearance only grows), the pelvis height to the nearest; the angles and the COM follow from
 *    the rounded numbers.
 *  - Angles: each leg rolled at the hip by atan(dy / h) toward its foot and back at the ankle
 *    (dy the ankle's lateral offset from the hip), knee and pitches from the triangle of thigh,
 *    shank and the hip-ankle distance sqrt(h^2 + dy^2) with the ankle straight under the hip in x
 *    and the foot flat: hip pitch -a, knee a + b, ankle pitch -b (a, b the thigh's and the
 *    shank's angles from the hip-ankle line). Paper: knee 0.8154 rad, pitches -0.4077 rad.
 *  - COM height: the whole-body centre of mass of that posture by forward kinematics (paper:
 *    0.54205 m, the paper's z_c 0.542 m).
 *
 * The robot generator runs this once per robot and writes the numbers into the const table.
 * Numbers: double (host and init-time only).
 */
#ifndef STRIDE_POSTURE_H
#define STRIDE_POSTURE_H

#include "robot.h"
#include "stride_config.h"

#define POSTURE_REACH_RATIO (119.0 / 120.0) /* max_hip_ankle / (thigh + shank) */
#define POSTURE_HEIGHT_RATIO (11.0 / 12.0)  /* hip-ankle height / (thigh + shank) */
#define POSTURE_STEP_RATIO 0.5              /* longest step / (thigh + shank) */
#define POSTURE_TURN_RAD 0.314159265358979  /* the feet's turn against each other (pi / 10) */
#define POSTURE_FOOT_GAP_M 0.015            /* inner edges of two feet so turned, apart */

typedef struct {
    double pelvis_z_m;      /* pelvis origin above the floor */
    double com_z_m;         /* whole-body COM above the floor */
    double foot_y_m;        /* |y| of each sole centre from the middle */
    double knee_rad;        /* knee angle */
    double max_hip_ankle_m; /* the inverse kinematics' reach */
    double hip_roll_rad;    /* the left leg's hip roll (ankle roll its negative; right mirrored) */
    double hip_pitch_rad;   /* hip pitch (both legs) */
    double ankle_pitch_rad; /* ankle pitch (both legs) */
    double step_reach_m;    /* hip-ankle distance of the longest step at this height */
} posture_t;

/* The walking posture of robot rb from its geometry (thigh_m, shank_m, ankle_to_sole_m,
 * foot_length_m, foot_width_m, hip_offset_m, sole_offset_m) and its links; rb's own stand_*
 * and max_hip_ankle_m fields are not read. Returns 0, -EINVAL for NULL, a non-finite or
 * non-positive length, or a hip not left (+y) of the middle, -ERANGE when the posture's knee,
 * hip pitch or hip roll is outside the joint's limits or the longest step does not fit in the
 * reach (out untouched on error). Not RT: call at start-up or in the generator (fixed cost,
 * one forward kinematics). */
int posture_from_geometry(const robot_t *rb, posture_t *out);

/* The twelve joint angles (global order) of posture p: hip yaw 0, hip roll +-hip_roll_rad (left
 * +), the pitches and the knee, ankle roll the hip roll's negative. p, q_rad non-NULL. */
void posture_joint_angles(const posture_t *p, double q_rad[STRIDE_NUM_JOINTS]);

/* Gait numbers that follow from the leg's length: the longest step (POSTURE_STEP_RATIO of
 * thigh + shank: the paper's 0.3 m) and the swing foot's apex (1/15 of thigh + shank: the paper's
 * 0.04 m). rb non-NULL. */
double posture_max_step_m(const robot_t *rb);
double posture_lift_m(const robot_t *rb);

#endif /* STRIDE_POSTURE_H */
