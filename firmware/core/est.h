/* stride — state estimation: the pelvis pose and the whole-body COM (position and velocity) of
 * the robot as measured, in the pattern's world frame, every tick.
 *
 * Inputs per tick: the twelve measured joint angles and torques (the drives' replies), the
 * IMU's orientation quaternion (or none), and the pattern's sample at the same instant (its
 * support phase, feet and ZMP).
 *
 *  - Pelvis orientation: the IMU's (v_world = R v_pelvis) through a complementary filter: each
 *    tick the filter's quaternion turns by the gyro's body rate, and at each new IMU frame it
 *    moves (time since the last frame) / orient_tau_s of the way to the frame's orientation
 *    (its noise averaged over about orient_tau_s, the gyro's bias turning it by bias x
 *    orient_tau_s at most; between the frames, every 4 ticks, the gyro carries it; pulling
 *    every tick towards the held frame lagged a turning pelvis by 1.3 mrad), turned about z by
 *    a yaw offset taken
 *    once, at the first update, so that the stance sole's yaw is the pattern's (an IMU's heading
 *    has its own zero; in the SIL it is the world's and the offset is ~0). Without an IMU the
 *    stance sole is taken to be flat at the pattern's yaw and the pelvis orientation follows
 *    from that leg's forward kinematics (EST_FLAG_NO_IMU).
 *  - Contact: each leg's vertical load from its measured pitch torques (hip pitch, knee, ankle
 *    pitch share one axis; the differences tau_hip - tau_knee and tau_knee - tau_ankle are the
 *    moments of the ground force about that axis through the thigh and the shank, whatever the
 *    ground moment, once the moments of the leg's own links' weight are added back; two
 *    equations give the force's vertical and horizontal parts in the leg's pitch plane; exact at
 *    rest, the links' accelerations neglected). A leg carrying more than load_min_N is in
 *    contact (contact[]).
 *  - Stance foot (the odometry's anchor): in single support the pattern's support leg, unless
 *    the measurement says the other leg carries the robot (that leg above load_min_N, the
 *    pattern's below it: EST_FLAG_CONTACT_DISAGREE, the measured one is taken); in double
 *    support it passes to the other foot once that foot carries load_hyst_N more than the
 *    stance one (the weight transfer, both feet down), at most once per double-support phase.
 *    Without valid torques: the pattern's.
 *  - Leg odometry: the stance sole stays where it was when it became the stance foot; the pelvis
 *    is that point minus the stance leg's sole in the pelvis (FK with the measured angles,
 *    turned by the pelvis orientation). At a support change the new stance sole's position is
 *    taken from the estimate: the mean of that sole's position over the double support's ticks
 *    in which it carried load_min_N (or all of them without a load reading), or this tick's
 *    when there were none, so the odometry does not jump and one tick's sensor noise is not
 *    carried into every step after. The first update anchors
 *    the stance sole at the pattern's foot (the robot starts where its pattern does), and so
 *    does the update after est_pin(), which also takes the IMU's heading offset afresh.
 *  - COM (odometry): the pelvis plus the whole-body COM of the measured posture (kin_legs_fk
 *    once for both legs, kin_body_com_frames: the table's link masses).
 *  - COM filter, per horizontal axis a steady-state Kalman filter with the LIPM as the process
 *    model: state [c, cdot, b], cddot = (g / z_c) (c - p - b), p the pattern's ZMP and b a
 *    slowly wandering ZMP offset (random walk) that takes up what the point-mass model misses
 *    (the legs' dynamics, the controller's compensation of them, tracking errors); measurement
 *    the odometry COM. Vertical axis: the same with g / z_c = 0 and no offset (a
 *    constant-velocity model). Gains: the Riccati recursion iterated EST_RICCATI_ITERS times at
 *    est_init (converged: the gains change by less than 1e-12 over its last hundred steps) from
 *    the noise levels of est_config_t; the tick costs a predict and an update with fixed gains.
 *    The measured joint rates are not used: the 1 kHz angles are differentiated by the filter.
 *
 * Frames: the pattern's world frame (x forward, y left, z up, floor z = 0). Units SI.
 * Numbers: double (the kinematics are). Pure, fixed size, caller-owned state, no allocation;
 * est_update is RT-safe with fixed cost (one FK of both legs, a few 3x3 products, no loop that
 * depends on the data). On an error nothing of the estimate changes.
 */
#ifndef STRIDE_EST_H
#define STRIDE_EST_H

#include <errno.h>
#include <stdint.h>

#include "gait.h"
#include "kin.h"
#include "robot.h"
#include "stride_config.h"

/* Newlib (the Cortex-M build) keeps ENODATA behind its extensions; same value as Linux. */
#ifndef ENODATA
#define ENODATA 61
#endif

#define EST_RICCATI_ITERS 20000u /* Riccati steps at est_init (20 s of ticks at 1 kHz) */
#define EST_IMU_SAME_TICKS 16u   /* an IMU quaternion repeated this long counts as a new frame */

/* Flags of the last est_update (bit set = happened). */
#define EST_FLAG_NO_INPUT 0x01u   /* joint angles absent or not finite: estimate held */
#define EST_FLAG_BAD_IMU 0x02u    /* IMU quaternion not finite or not of unit norm (+-0.01):
                                     estimate held */
#define EST_FLAG_BAD_PATTERN 0x04u /* the pattern sample is not finite: estimate held */
#define EST_FLAG_NO_IMU 0x08u     /* no IMU: orientation from the stance sole taken flat */
#define EST_FLAG_NO_LOAD 0x10u    /* torques absent, not finite or the leg too straight to read
                                     a load from: stance from the pattern alone */
#define EST_FLAG_SWITCH 0x20u     /* the stance foot changed this tick */
#define EST_FLAG_CONTACT_DISAGREE 0x40u /* single support: the measured load says the other leg */
#define EST_FLAGS_HELD (EST_FLAG_NO_INPUT | EST_FLAG_BAD_IMU | EST_FLAG_BAD_PATTERN)

typedef struct {
    double period_s;        /* tick, > 0 */
    double omega2_per_s2;   /* LIPM g / z_c, > 0 */
    double sigma_acc_mps2;  /* std of the COM acceleration the model misses, per tick, > 0 */
    double sigma_zmp_m;     /* std of the ZMP offset's wander over one second, >= 0 */
    double sigma_pos_m;     /* std of the odometry COM (the measurement), > 0 */
    double load_min_N;      /* a leg carrying more is in contact, > 0 */
    double load_hyst_N;     /* double support: the other foot takes over above stance + this */
    double orient_tau_s;    /* the orientation filter's time constant, 0 (the IMU's orientation
                               as it comes) or >= period_s */
} est_config_t;

typedef struct {
    uint64_t updates;       /* est_update calls that updated the estimate */
    uint64_t held;          /* calls refused (EST_FLAGS_HELD), estimate unchanged */
    uint64_t switches;      /* stance foot changes */
    uint64_t disagree;      /* ticks with EST_FLAG_CONTACT_DISAGREE */
    uint64_t no_load;       /* ticks with EST_FLAG_NO_LOAD */
} est_counters_t;

typedef struct {
    est_config_t cfg;
    double k_xy[3];         /* steady-state Kalman gains [c, cdot, b] of a horizontal axis */
    double k_z[2];          /* of the vertical axis [c, cdot] */

    uint8_t valid;          /* an estimate exists (the first good update has run) */
    unsigned flags;         /* EST_FLAG_* of the last call */
    double yaw_off_rad;     /* IMU heading -> pattern world (taken at the first update that
                               has the IMU) */
    double yaw_off_cs[2];   /* its cosine and sine */
    double q_f[4];          /* the orientation filter's quaternion (IMU frame); valid if q_ok */
    double q_meas[4];       /* the last IMU quaternion seen */
    uint32_t q_age;         /* ticks since it changed */
    uint8_t q_ok;
    uint8_t yaw_set;        /* yaw_off_rad has been taken */
    unsigned stance;        /* the odometry's anchor leg: 0 left, 1 right */
    uint8_t ds_handed;      /* the stance was handed over in this double support */
    uint8_t pin;            /* est_pin: the next update anchors at the pattern's foot */
    double next_sum_m[3];   /* the other sole's position summed over this double support */
    uint32_t next_n;        /* ticks in it */
    double anchor_m[3];     /* the stance sole centre in the world */
    double load_N[STRIDE_NUM_LEGS];   /* measured vertical load per leg (0 when unknown) */
    uint8_t contact[STRIDE_NUM_LEGS]; /* load above load_min_N (or the pattern's, without load) */

    kin_pose_t pelvis;      /* pelvis pose (world) */
    double com_odo_m[3];    /* COM by leg odometry (the filter's measurement) */
    double com_m[3];        /* filtered COM */
    double com_vel_mps[3];  /* filtered COM velocity */
    double zmp_off_m[2];    /* the filter's ZMP offset b */
    est_counters_t cnt;
} est_t;

/* Defaults for a tick of period_s and a LIPM height z_c_m: the noise levels the SIL walks were
 * tuned on (est.c says why), load_min_N 15% of the table's weight, load_hyst_N 10%. Writes
 * nothing and returns -EINVAL for NULL, a non-finite or non-positive period or height. */
int est_default_config(est_config_t *cfg, const robot_t *rb, double period_s, double z_c_m);

/* Check the configuration, compute the filter's gains, forget any estimate (valid = 0).
 * Not for the loop (EST_RICCATI_ITERS steps), fixed cost. Returns 0, or -EINVAL for NULL or a
 * configuration out of the ranges above (e untouched). */
int est_init(est_t *e, const est_config_t *cfg);

/* The next est_update anchors the stance sole at the pattern's foot, as the first one does
 * (the filter keeps its state): for a robot known to stand where its pattern puts its feet,
 * e.g. while it stands up before the walk (ctrl.h calls it every STAND tick: a robot lowered
 * from its gantry, its legs ramping to the walking posture, has its feet put down there).
 * RT-safe. NULL is ignored. */
void est_pin(est_t *e);

/* One tick. q_rad: the twelve measured angles (global joint order), NULL when a reply is
 * missing; tau_Nm: the twelve measured torques, NULL for none; imu_quat: w, x, y, z (pelvis ->
 * world), NULL for no IMU; imu_rate_rad_s: the gyro's body rate, NULL for none (then the
 * IMU's orientation is taken as it comes); p: the pattern at this tick (support, feet, ZMP).
 * Returns 0 with the estimate advanced (flags in e->flags), or, with the estimate unchanged and
 * the reason in e->flags and e->cnt.held: -ENODATA for q_rad NULL, -EINVAL for a non-finite
 * angle, quaternion, rate or pattern value or a quaternion off unit norm; -EINVAL for NULL e, rb or
 * p (nothing written). RT-safe, fixed cost. */
int est_update(est_t *e, const robot_t *rb, const double *q_rad, const double *tau_Nm,
               const double *imu_quat, const double *imu_rate_rad_s, const gait_sample_t *p);

#endif /* STRIDE_EST_H */
