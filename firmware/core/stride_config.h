/* stride — compile-time capacities and fixed numbers of the portable core.
 *
 * Every capacity the core uses lives here, checked where it is defined. The core never
 * allocates: each buffer is sized by one of these constants and owned by the caller.
 *
 * Numbers: the core computes in double. The 1e-9 m acceptance of the pattern generator and the
 * kinematics needs it, and the Linux robot boards have a double-precision FPU. On a Cortex-M4F
 * (single-precision FPU) the same code builds and runs with software double; `make cross-mcu`
 * shows its size.
 */
#ifndef STRIDE_CONFIG_H
#define STRIDE_CONFIG_H

/* A compile-time assertion for C99 (no _Static_assert before C11). */
#define STRIDE_STATIC_ASSERT(cond, name) typedef char stride_static_assert_##name[(cond) ? 1 : -1]

/* Robot shape: two legs of six joints (hip yaw, hip roll, hip pitch, knee, ankle pitch,
 * ankle roll), left leg first. */
#define STRIDE_NUM_LEGS 2u
#define STRIDE_JOINTS_PER_LEG 6u
#define STRIDE_NUM_JOINTS (STRIDE_NUM_LEGS * STRIDE_JOINTS_PER_LEG)
#if STRIDE_NUM_JOINTS != 12u
#error "stride drives the 12-DOF biped of Kajita et al. 2002"
#endif

/* CAN buses the controller may use, and the most joints one bus may carry. */
#define STRIDE_MAX_BUSES 4u
#define STRIDE_MAX_JOINTS_PER_BUS 12u
#if STRIDE_MAX_BUSES < 1u || STRIDE_MAX_JOINTS_PER_BUS < 1u
#error "STRIDE_MAX_BUSES and STRIDE_MAX_JOINTS_PER_BUS must be at least 1"
#endif

/* Step commands the pattern generator can hold, queued and not yet walked. */
#define STRIDE_MAX_STEPS 64u
#if STRIDE_MAX_STEPS < 4u
#error "STRIDE_MAX_STEPS too small"
#endif

/* Planned footholds kept for look-back (telemetry, plots, closure checks). */
#define STRIDE_MAX_FOOTHOLDS 128u
#if STRIDE_MAX_FOOTHOLDS < STRIDE_MAX_STEPS
#error "STRIDE_MAX_FOOTHOLDS must hold at least STRIDE_MAX_STEPS"
#endif

/* Frames one controller tick may receive and send (12 replies, IMU, SYNC, stray traffic). */
#define STRIDE_MAX_RX_PER_TICK 64u
#define STRIDE_MAX_TX_PER_TICK 32u
#if STRIDE_MAX_TX_PER_TICK < STRIDE_NUM_JOINTS
#error "STRIDE_MAX_TX_PER_TICK must hold a command for every joint"
#endif

/* Standard gravity, m/s^2. */
#define STRIDE_GRAVITY_MPS2 9.80665

#endif /* STRIDE_CONFIG_H */
