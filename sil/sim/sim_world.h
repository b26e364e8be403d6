/* stride simulator — the ODE world: ground plane and the 12-DOF robot of the robot table.
 *
 * Every number about the robot (masses, inertias, COM offsets, joint positions and axes, joint
 * limits, foot size) is read from robot_table(); this module keeps no copy of any of them.
 *
 * Bodies: index 0 is the body block (pelvis + torso), index 1 + j carries the link moved by
 * global joint j (robot.h order: left leg 0..5, right leg 6..11). Each ODE body has its origin at
 * the link's centre of mass (ODE requires it) and its axes along the link frame. Joint j is an
 * ODE hinge between link j (body 1) and its parent (body 2), so dJointGetHingeAngle is the
 * firmware's joint angle with the firmware's sign, and a positive joint torque accelerates the
 * joint angle positively.
 *
 * Collision: the two feet (boxes foot_length x foot_width x the foot link's box height, their
 * bottom face at the sole), the body block and every other link's box collide with the ground
 * plane z = 0 and the terrain; links never collide with each other (the foot-to-foot clearance
 * is measured separately, sim_footsep.h). The foot link's own box is the foot box.
 *
 * World file (sim_world_params_t.wf, sim_worldfile.h; NULL: none of this):
 *   link: the ODE bodies' mass, inertia and COM, and the thigh / shank lengths (the next joint,
 *     the link's COM and its box move along the link; a COM offset moves the body's mass but
 *     not its box). The controller's table is not touched: this is the robot it does not know.
 *   ground: friction, contact ERP / CFM (both given directly, in place of the spring-damper
 *     below) and restitution (bounce above 0.01 m/s).
 *   slope: a box 100 m long, 200 m wide, 10 m thick whose top face is the slope, its back top
 *     edge on the slope's line. Uphill it rests on the plane z = 0; downhill the flat ground
 *     before the line is a box of the same size (top at z = 0, front face on the line) in place
 *     of the plane, so the ground does go down.
 *   box: fixed boxes on z = 0 (a staircase is one per step and landing, sim_worldfile.h).
 *   ramp: three fixed boxes: the way up (1 m thick, its top face the incline, tilted about the
 *     ramp's foot line), the flat top (standing on z = 0) and the way down (as the way up).
 *   The robot starts with its lowest sole corner on the ground under it (the terrain's height).
 *
 * Contact model (documented choice): friction mu = 1 (friction pyramid scaled by the normal
 * force, dContactApprox1), no bounce, soft contact equivalent to a spring-damper of
 * SIM_CONTACT_K_N_PER_M and SIM_CONTACT_C_NS_PER_M per contact point:
 *     ERP = h k / (h k + c),   CFM = 1 / (h k + c)      (h = the substep)
 * recomputed for whatever substep the world runs, so the ground is equally stiff at any h:
 * h = 1 ms (the simulator's default) ERP 1/3, CFM 3.3e-4 m/(N s); h = 0.5 ms ERP 0.2, CFM 4e-4.
 * Standing on 8 contact points (4 corners per foot) the 56 kg robot sinks m g / (8 k) = 0.07 mm
 * and each point, carrying 7 kg, is a damped spring (damping ratio c / (2 sqrt(k m)) = 0.38,
 * and the implicit step damps it further), so it neither sinks visibly nor jitters
 * (tests/integ/test_sim_contact.c).
 *
 * Physics: dWorldStep (the direct solver: exact for 13 bodies, deterministic) with a fixed
 * substep; the simulator runs sim_config_t.substeps of them per controller tick (default one
 * 1 ms step: the 2 x 0.5 ms used before walk the same scenarios to within 0.5 mm of COM rms at
 * half the cost, and dWorldQuickStep needs about 100 iterations to walk them alike, which costs
 * twice a direct step). The step's cost is ODE's Dantzig LCP: 60 hinge rows factored, then each
 * of the 3 rows per contact point added one at a time.
 *
 * Not RT code: create/destroy allocate (ODE), step does not allocate in our code. Not
 * thread-safe: one world per thread.
 */
#ifndef STRIDE_SIM_WORLD_H
#define STRIDE_SIM_WORLD_H

#include <ode/ode.h>
#include "robot.h"
#include "sim_worldfile.h"
#include "stride_config.h"

#define SIM_NUM_BODIES (1u + STRIDE_NUM_JOINTS)
#define SIM_MAX_CONTACTS_PER_GEOM 8u
#define SIM_MAX_CONTACTS 128u        /* contact joints of one substep (all geoms; more are dropped) */
#define SIM_MAX_TERRAIN (3u + SIM_WF_MAX_BOXES + 3u * SIM_WF_MAX_RAMPS) /* plane, slope, flat box,
                                                                      boxes, 3 per ramp */
#define SIM_SOLE_TOL_M 0.003           /* a contact this close to the sole plane is on the sole */
#define SIM_SOLE_NORMAL_COS 0.9063     /* cos 25 deg: a sole contact's normal within 25 deg of the
                                          sole's; beyond, the foot box's edge or side */
#define SIM_CONTACT_K_N_PER_M 1.0e6    /* per contact point */
#define SIM_CONTACT_C_NS_PER_M 2.0e3   /* per contact point */
#define SIM_CONTACT_MU 1.0

typedef struct {
    double substep_s;          /* physics step, > 0 (default 0.5 ms) */
    double q0_rad[STRIDE_NUM_JOINTS]; /* initial joint angles */
    double x_m, y_m, yaw_rad;  /* initial position of the pelvis origin on the ground, heading */
    int harness;               /* 1: start with the pelvis held fixed (released by the caller) */
    const sim_worldfile_t *wf; /* model error, ground, terrain (parsed, so in range); NULL: none */
} sim_world_params_t;

/* A box for drawing: centre, rotation (row-major 3x3, columns are the box axes), size. */
typedef struct {
    double c_m[3];
    double R[9];
    double size_m[3];
} sim_box_t;

/* Where a foot touches the terrain (from the contact points of the last substep). Sole
 * contacts: on the foot box's bottom face (within SIM_SOLE_TOL_M of the sole plane) with the
 * contact normal within 25 deg of the sole's; every other contact of the foot box is on its
 * side or an edge (a toe or heel against a riser, the sole's rim on a nosing). */
typedef struct {
    int n_sole, n_edge;        /* contact points on the sole / on the foot box's sides and edges */
    double patch_m[4];         /* the sole contacts' extent in the sole frame (origin the sole
                                  centre, x forward, y left): x min, x max, y min, y max;
                                  0 when n_sole is 0 */
    uint64_t terrain_mask;     /* bit t: the foot touches terrain geom t (sim_world_t.terrain) */
    int tread;                 /* the one terrain geom it touches, -1 none or several */
    double overhang_m;         /* how far the sole's rectangle reaches past that tread's top face
                                  (its corners' largest distance outside it, horizontally in the
                                  face's frame); 0 inside, or on the plane, or tread -1 */
} sim_foot_patch_t;

/* Ground truth at one instant, world frame. */
typedef struct {
    double pelvis_m[3];        /* pelvis frame origin (midway between the hips) */
    double pelvis_quat[4];     /* w, x, y, z */
    double pelvis_R[9];        /* row-major */
    double pelvis_yaw_rad;
    double tilt_rad;           /* angle between the body's z axis and the world's */
    double pelvis_omega_rad_s[3]; /* angular velocity, world frame */
    double com_m[3];           /* whole-body centre of mass */
    double com_vel_mps[3];
    double mass_kg;            /* sum of the ODE body masses */
    double sole_m[STRIDE_NUM_LEGS][3];   /* sole centre (bottom face centre of the foot box) */
    double foot_yaw_rad[STRIDE_NUM_LEGS];
    double foot_R[STRIDE_NUM_LEGS][9];
    double foot_force_N[STRIDE_NUM_LEGS][3]; /* contact force of the ground on each foot */
    int foot_contact[STRIDE_NUM_LEGS];   /* contact points this substep */
    sim_foot_patch_t patch[STRIDE_NUM_LEGS];
    double body_force_N[3];    /* contact force on the body block (a fall) */
    int body_contact;
    int link_contact[SIM_NUM_BODIES]; /* contact points of every body but the feet: 0 the body
                                         block (= body_contact), 1 + j link j (0 for the foot
                                         links: their contacts are foot_contact) */
} sim_truth_t;

typedef struct {
    const robot_t *r;
    const sim_worldfile_t *wf;      /* the params' (NULL: none) */
    dWorldID world;
    dJointGroupID contact_group;
    dGeomID ground;
    dGeomID geom[SIM_NUM_BODIES];   /* boxes; all but the foot links' collide with the ground */
    dGeomID foot_geom[STRIDE_NUM_LEGS];
    dGeomID terrain[SIM_MAX_TERRAIN]; /* what the robot stands on: the plane (unless a downhill
                                         slope), then the slope, the boxes */
    unsigned n_terrain;
    int plane_on;
    double mu, erp, cfm, bounce;      /* contact surface */
    double com_local_m[SIM_NUM_BODIES][3]; /* each body's COM in its link frame (with errors) */
    double seg_m[STRIDE_NUM_LEGS][2];      /* thigh and shank lengths (with errors) */
    dBodyID body[SIM_NUM_BODIES];
    dJointID joint[STRIDE_NUM_JOINTS];
    dJointID harness;
    int harness_on;
    double substep_s;
    double box_m[SIM_NUM_BODIES][3];  /* drawn box sizes */
    dJointFeedback fb[SIM_MAX_CONTACTS];
    int fb_owner[SIM_MAX_CONTACTS];   /* 0 left foot, 1 right foot, 2 + b body b's own box */
    int fb_terrain[SIM_MAX_CONTACTS]; /* the terrain geom of each contact */
    double fb_pos_m[SIM_MAX_CONTACTS][3], fb_normal[SIM_MAX_CONTACTS][3];
    unsigned n_fb;
    double t_s;                /* simulated time since creation */
    double ode_wall_s;         /* wall time spent inside dWorldStep (CLOCK_MONOTONIC) */
    unsigned long steps;
} sim_world_t;

/* The standing target of the pelvis: upright at heading yaw and height pelvis_z_m, feet flat with
 * their sole centres at sole_m, and the whole-body centre of mass over com_xy. Solved with the
 * simulator's own leg inverse kinematics and link forward kinematics (independent of the
 * firmware's kinematics, kin.h) by fixed-point iteration. -ERANGE when a foot is out of reach. */
int sim_world_stand_target(const robot_t *r, double sole_m[STRIDE_NUM_LEGS][3], double yaw_rad,
                           const double com_xy[2], double pelvis_z_m, double pelvis_out[3]);

/* Defaults: 0.5 ms substep, the table's walking posture (sim_world_stand_posture), origin. */
void sim_world_default_params(const robot_t *r, sim_world_params_t *p);

/* Joint angles of the walking posture (pelvis at stand_pelvis_z_m, soles stand_foot_y_m from
 * the middle, feet flat under the hips, torso upright), by planar inverse kinematics on the
 * table's geometry. -ERANGE when the table's posture cannot be reached. */
int sim_world_stand_posture(const robot_t *r, double q_rad[STRIDE_NUM_JOINTS]);

/* Build the world. The robot is put in the posture q0 with the lower sole on the ground (z = 0
 * without terrain). -EINVAL bad parameters (non-finite, substep <= 0, a posture outside the
 * joint limits). */
int sim_world_create(sim_world_t *w, const robot_t *r, const sim_world_params_t *p);
void sim_world_destroy(sim_world_t *w);

/* Release the harness (no-op when there is none). */
void sim_world_release(sim_world_t *w);

/* Joint angles and rates, as the firmware defines them. */
void sim_world_joints(const sim_world_t *w, double q_rad[STRIDE_NUM_JOINTS],
                      double qd_rad_s[STRIDE_NUM_JOINTS]);

/* One physics substep with these joint torques (Nm, applied for the whole substep). */
void sim_world_step(sim_world_t *w, const double tau_Nm[STRIDE_NUM_JOINTS]);

/* Ground truth now (contact forces from the last substep). */
void sim_world_truth(const sim_world_t *w, sim_truth_t *out);

/* Height of the ground (plane, slope, boxes, ramps) at world x, y. */
double sim_world_ground_z(const sim_world_t *w, double x_m, double y_m);

/* The name of body b: "torso" for 0, the joint's name for 1 + j (the world file's link names). */
const char *sim_world_body_name(const robot_t *r, unsigned b);

/* The drawn boxes of all bodies (SIM_NUM_BODIES of them). */
void sim_world_boxes(const sim_world_t *w, sim_box_t out[SIM_NUM_BODIES]);

/* The two foot collision boxes (centre, rotation, size), for the clearance check. */
void sim_world_foot_boxes(const sim_world_t *w, sim_box_t out[STRIDE_NUM_LEGS]);

#endif /* STRIDE_SIM_WORLD_H */
