/* stride — the robot table: the one source of every number about the robot.
 *
 * Firmware (kinematics, PD, drive protocol, bus layout) and the simulator (ODE bodies, joints,
 * simulated drives) both read this table; neither keeps a second copy of any number in it. The
 * table is generated at build time by robotgen (firmware/robotgen) from the robot's URDF and its
 * drive map (make ROBOT=... DRIVES=...; default the 12-DOF biped of Kajita et al. 2002, Table 1,
 * Figure 8: firmware/robots/paper), which checks everything below (firmware/DESIGN.md section 2).
 *
 * Kinematic model (zero pose: all joint angles 0, legs straight down, feet flat):
 *  - The pelvis frame has its origin midway between the two hip joints, x forward, y left, z up.
 *  - Leg l (0 = left, 1 = right) hangs from the hip point hip_offset_m[l] in the pelvis frame.
 *    Hip yaw (z), hip roll (x) and hip pitch (y) axes intersect at the hip point.
 *  - The knee (y axis) is thigh_m below the hip point; the ankle pitch (y) and ankle roll (x)
 *    axes intersect shank_m below the knee; the sole is ankle_to_sole_m below the ankle, and the
 *    foot box centre (in x, y) is sole_offset_m from the point under the ankle.
 *  - Positive angles follow the right-hand rule about the axis: positive knee bends the knee
 *    (shank swings back), positive hip pitch swings the thigh back, positive roll tilts left.
 *  - Each joint moves the link of the same index: joint k of leg l carries link leg[k].
 *
 * Units: SI, radians. Everything is const: the table is read, never written.
 */
#ifndef STRIDE_ROBOT_H
#define STRIDE_ROBOT_H

#include <stdint.h>
#include "stride_config.h"

/* Joint order within a leg, from the hip. Global joint index = leg * 6 + kind. */
typedef enum {
    ROBOT_HIP_YAW = 0,
    ROBOT_HIP_ROLL = 1,
    ROBOT_HIP_PITCH = 2,
    ROBOT_KNEE = 3,
    ROBOT_ANKLE_PITCH = 4,
    ROBOT_ANKLE_ROLL = 5
} robot_joint_kind_t;

typedef enum { ROBOT_LEFT = 0, ROBOT_RIGHT = 1 } robot_leg_t;

/* A rigid link: mass, centre of mass in the link's own frame (the frame of the joint that moves
 * it, at the joint's origin, axes aligned with the pelvis at the zero pose), principal inertia
 * about that COM, and a box for drawing and collision. */
typedef struct {
    const char *name;
    double mass_kg;
    double com_m[3];
    double inertia_kgm2[3]; /* Ixx, Iyy, Izz about the COM */
    double box_m[3];        /* size of the drawn / collision box, centred on the COM */
} robot_link_t;

/* A drive's MIT-mode wire profile: arbitration ids and the linear range of every field. */
typedef struct {
    uint8_t motor_id;     /* the drive's own id (1..12), also byte 0 of its reply */
    uint8_t bus;          /* bus index 0..STRIDE_MAX_BUSES-1 */
    uint16_t cmd_id;      /* arbitration id of commands to the drive (11-bit) */
    uint16_t reply_id;    /* arbitration id of the drive's replies (11-bit) */
    double p_min_rad, p_max_rad;
    double v_min_rad_s, v_max_rad_s;
    double kp_min, kp_max; /* Nm/rad */
    double kd_min, kd_max; /* Nm s/rad */
    double t_min_Nm, t_max_Nm;
    /* Calibration between the drive's shaft and the joint (the ranges above are the drive's):
     *   q_joint = zero_offset_rad + direction * p_drive / gear_ratio
     *   qd_joint = direction * v_drive / gear_ratio,  tau_joint = direction * gear_ratio * tau_drive
     * direction +1 or -1, gear_ratio > 0 (drive turns per joint turn), zero_offset_rad the joint
     * angle at the drive's zero. The paper's robot: 1, 1, 0 (drive and joint are one). */
    int8_t direction;
    double gear_ratio;
    double zero_offset_rad;
} robot_drive_t;

/* One joint: axis, limits, default gains and its drive. */
typedef struct {
    const char *name;        /* e.g. "l_hip_yaw" */
    double axis[3];          /* unit axis in the parent frame at the zero pose */
    double q_min_rad, q_max_rad;
    double qd_max_rad_s;
    double tau_max_Nm;       /* the joint's torque limit (firmware saturates to it) */
    double kp_Nm_per_rad;    /* default PD gains */
    double kd_Nms_per_rad;
    robot_drive_t drive;
} robot_joint_t;

/* The IMU on the torso: where its frames arrive. The two frames ride on different buses so
 * that no bus goes over 80% load (3 joints x (135 + 115) bits per 1 ms tick = 75%, plus one
 * 8-byte frame (135 bits) every period_ticks = 4 ticks = 3.4%). */
typedef struct {
    uint8_t quat_bus;      /* bus index of the orientation frame */
    uint16_t quat_id;      /* orientation frame id (11-bit) */
    uint8_t rate_bus;      /* bus index of the angular-rate frame */
    uint16_t rate_id;      /* angular-rate frame id (11-bit) */
    uint32_t period_ticks; /* the simulator / IMU sends both frames every period_ticks ticks */
} robot_imu_t;

typedef struct {
    /* Table 1 geometry */
    double pelvis_width_m;    /* between the hip joints */
    double thigh_m;
    double shank_m;
    double ankle_to_sole_m;
    double foot_length_m;
    double foot_width_m;
    double hip_offset_m[STRIDE_NUM_LEGS][3]; /* hip point in the pelvis frame */
    double sole_offset_m[2];                 /* foot box centre from the point under the ankle */

    /* Links: the body (pelvis + torso + arms + head, one block) and six per leg */
    robot_link_t body;                           /* COM and inertia in the pelvis frame */
    robot_link_t leg[STRIDE_JOINTS_PER_LEG];     /* same for both legs (mirrored in y) */

    /* Joints, global order: left leg 0..5, right leg 6..11 */
    robot_joint_t joint[STRIDE_NUM_JOINTS];

    robot_imu_t imu;

    /* The walking posture */
    double stand_pelvis_z_m;     /* pelvis height above the floor when standing / walking */
    double stand_com_z_m;        /* whole-body COM height standing (paper: 0.542 m) */
    double stand_foot_y_m;       /* lateral distance of each sole centre from the middle */
    double stand_knee_rad;       /* knee angle of that posture (hip pitch = ankle pitch = -half) */
    double max_hip_ankle_m;      /* inverse kinematics clamps the hip-ankle distance to this,
                                    just below thigh_m + shank_m (the stretched-knee singularity) */

    /* Safety */
    double tilt_limit_rad;       /* torso tilt that latches damping */
    double damping_kd_Nms_per_rad;
    double total_mass_kg;        /* sum of all links (56 kg) */
} robot_t;

/* The table. Never NULL. */
const robot_t *robot_table(void);

/* Global index of joint kind k of leg l. */
static inline unsigned robot_joint_index(robot_leg_t l, robot_joint_kind_t k)
{
    return (unsigned)l * STRIDE_JOINTS_PER_LEG + (unsigned)k;
}

#endif /* STRIDE_ROBOT_H */
