/* stride — rotations and rigid poses (body -> world), and the small vector algebra the core
 * shares. Numbers: double. Pure, RT-safe, fixed cost; inputs are not checked. */
#ifndef STRIDE_KIN_VEC_H
#define STRIDE_KIN_VEC_H


/* A rotation matrix (body -> world), m[row][column]. A struct so it passes as const. */
typedef struct {
    double m[3][3];
} kin_rot_t;

/* The small vector algebra the core's modules share: out = R v, out = a x b, a . b. */
static inline void kin_rot_apply(const kin_rot_t *R, const double v[3], double out[3])
{
    /* row by row, written out: the loop's counter cost a third of the product (the tick makes
     * about a hundred of them); the same operations in the same order */
    out[0] = R->m[0][0] * v[0] + R->m[0][1] * v[1] + R->m[0][2] * v[2];
    out[1] = R->m[1][0] * v[0] + R->m[1][1] * v[1] + R->m[1][2] * v[2];
    out[2] = R->m[2][0] * v[0] + R->m[2][1] * v[1] + R->m[2][2] * v[2];
}

static inline void kin_cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double kin_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* A rigid pose in the world: position and rotation (body -> world). */
typedef struct {
    double p_m[3];
    kin_rot_t R;
} kin_pose_t;

/* R = Rz(yaw) Ry(pitch) Rx(roll). Pure; inputs are not checked. */
void kin_rot_rpy(double roll_rad, double pitch_rad, double yaw_rad, kin_rot_t *R);

#endif /* STRIDE_KIN_VEC_H */
