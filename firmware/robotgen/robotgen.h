/* stride — robotgen: the robot table from a URDF and a drive map (host tool, not firmware).
 *
 * robotgen reads the robot's URDF (links, joints; robotgen_urdf.c) and stride's drive map
 * (drives, IMU, gains, safety, posture; robotgen_drives.c), checks everything the controller
 * relies on (robotgen_build.c), fills a robot_t in memory, checks its bus loads with the core's
 * own model (busload.c) and writes it as a const C table (robotgen_emit.c). Any refusal names
 * the file, the joint or link, and the reason; nothing is written then.
 *
 * Host only: libxml2 parses the XML, the tables below are fixed-size (robotgen refuses a file
 * bigger than they are). Units SI, radians.
 */
#ifndef STRIDE_ROBOTGEN_H
#define STRIDE_ROBOTGEN_H

#include <stdint.h>
#include <stdio.h>
#include "robot.h"

#define RG_NAME_MAX 64u   /* a link's or joint's name, NUL included */
#define RG_MAX_LINKS 64u
#define RG_MAX_JOINTS 64u

/* One URDF link, as read (the frame is the link's URDF frame). */
typedef struct {
    char name[RG_NAME_MAX];
    int has_inertial;
    double com_m[3];
    double com_rpy_rad[3];
    double mass_kg;
    double inertia[6];        /* ixx, ixy, ixz, iyy, iyz, izz about the COM */
    int has_box;              /* a box in <collision> (or, without one, in <visual>) */
    double box_m[3];
    double box_xyz_m[3];
    double box_rpy_rad[3];
} rg_link_t;

/* One URDF joint, as read. Missing <limit> attributes stay NaN. */
typedef struct {
    char name[RG_NAME_MAX];
    char type[RG_NAME_MAX];
    int parent, child;        /* link indices */
    double xyz_m[3], rpy_rad[3];
    double axis[3];           /* (1, 0, 0) when absent, as URDF says */
    int has_limit;
    double lower_rad, upper_rad, effort_Nm, velocity_rad_s;
} rg_joint_t;

typedef struct {
    char robot_name[RG_NAME_MAX];
    unsigned n_links, n_joints;
    rg_link_t link[RG_MAX_LINKS];
    rg_joint_t joint[RG_MAX_JOINTS];
} rg_urdf_t;

/* One drive of the drive map, by URDF joint name. */
typedef struct {
    char joint[RG_NAME_MAX];
    unsigned line;            /* where it was, for messages */
    robot_drive_t drive;
    double kp_Nm_per_rad, kd_Nms_per_rad;
} rg_drive_t;

/* The drive map: drives, IMU, bus check rate, safety, posture. */
typedef struct {
    unsigned n_drives;
    rg_drive_t drive[STRIDE_NUM_JOINTS];
    robot_imu_t imu;
    double rate_hz;           /* the control tick the bus load is checked at */
    uint32_t bitrate_bps;     /* every bus's bitrate */
    double tilt_limit_rad, damping_kd_Nms_per_rad;
    double stand_pelvis_z_m, stand_com_z_m, stand_foot_y_m, stand_knee_rad, max_hip_ankle_m;
    int has_posture;          /* 1: the posture record gave them; 0: computed (posture.h) */
} rg_drives_t;

/* The table being built, with the storage of its names. */
typedef struct {
    robot_t robot;
    char joint_name[STRIDE_NUM_JOINTS][RG_NAME_MAX];
    char link_name[STRIDE_JOINTS_PER_LEG + 1u][RG_NAME_MAX]; /* body, then the leg's six */
} rg_table_t;

/* Print "robotgen: FILE: " and the message to stderr (one line). Returns -EINVAL. */
int rg_error(const char *file, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Read the URDF at path into *u. -EINVAL (with a message) for a missing or malformed file, an
 * element without its required attributes, a number that is not one, or more links or joints
 * than the tables hold. */
int rg_urdf_read(const char *path, rg_urdf_t *u);

/* Read the drive map at path into *d (format: robotgen_drives.c, firmware/DESIGN.md section 2).
 * -EINVAL (with a message naming the line) for anything not in the format. */
int rg_drives_read(const char *path, rg_drives_t *d);

/* Check the URDF and the drive map against what the controller needs and fill *t. Names the
 * joint or link and the reason of the first refusal; -EINVAL then (*t is scratch). */
int rg_build(const rg_urdf_t *u, const char *urdf_path, const rg_drives_t *d,
             const char *drives_path, rg_table_t *t);

/* Write the table as C source to the stream f; the two paths go into its header comment.
 * Returns 0, or -EIO when writing failed. */
int rg_emit(const robot_t *r, const char *urdf_path, const char *drives_path, FILE *f);

#endif /* STRIDE_ROBOTGEN_H */
