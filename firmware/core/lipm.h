/* stride — the three-dimensional linear inverted pendulum mode (Kajita et al. 2002, sections 2-3).
 *
 * A point mass on a massless telescopic leg whose tip (the pivot, or ZMP) is at the origin,
 * constrained to the plane z = k_x x + k_y y + z_c (10). With the virtual inputs u_r, u_p obeying
 * u_r x + u_p y = 0 (19), the horizontal motion is, for any inclination, (16)-(17):
 *     y'' = (g / z_c) y - u_r / (m z_c),     x'' = (g / z_c) x + u_p / (m z_c),
 * and with zero inputs (20)-(21): x'' = x / T_c^2, y'' = y / T_c^2, T_c = sqrt(z_c / g).
 * Both axes are independent; every propagation below is the exact closed form (cosh / sinh),
 * valid for any duration, forward or backward.
 *
 * Units: metres, seconds, radians, kilograms, newtons. Positions are relative to the pivot
 * unless a function says otherwise. Numbers: double (the pattern's 1e-9 m acceptance needs it).
 *
 * Every function is RT-safe: O(1), no allocation, no I/O, no globals, never returns a NaN for
 * finite input. Functions that can fail return 0 or a negative errno and then leave their
 * outputs untouched.
 */
#ifndef STRIDE_LIPM_H
#define STRIDE_LIPM_H

/* A horizontal COM state relative to the pivot (m, m/s). */
typedef struct {
    double x_m, y_m;
    double vx_mps, vy_mps;
} lipm_state_t;

/* The constraint plane (10): z = k_x x + k_y y + z_c (slopes dimensionless, z_c in m). */
typedef struct {
    double k_x, k_y;
    double z_c_m;
} lipm_plane_t;

/* T_c = sqrt(z_c / g) (41). -EINVAL unless z_c and g are finite and > 0. */
int lipm_time_constant(double z_c_m, double g_mps2, double *t_c_s);

/* Propagate both axes by dt_s under zero input (20)-(21), the exact solution (41):
 * x(t) = x0 cosh(t/T_c) + T_c v0 sinh(t/T_c), v(t) = x0/T_c sinh(t/T_c) + v0 cosh(t/T_c).
 * dt_s may be negative (backward). -EINVAL for t_c_s <= 0 or non-finite input. */
int lipm_propagate(double t_c_s, double dt_s, const lipm_state_t *s0, lipm_state_t *s1);

/* One axis with the ZMP moving linearly, p(tau) = p0 + pv tau (absolute coordinates):
 * x'' = (x - p) / T_c^2. Writes x, x', x'' at tau = dt_s into out[0..2]. pv = 0 is the constant
 * ZMP offset; p0 = x0, pv = v0 is the constant-velocity double support (x'' = 0).
 * -EINVAL for t_c_s <= 0 or non-finite input. */
int lipm_axis_zmp(double t_c_s, double dt_s, double x0_m, double v0_mps, double p0_m,
                  double pv_mps, double out[3]);

/* Orbital energy of one axis, (28) / (29): E = -x^2 / (2 T_c^2) + v^2 / 2 (m^2/s^2).
 * The caller passes a valid T_c (> 0). */
double lipm_orbital_energy(double t_c_s, double x_m, double v_mps);

/* The energies in the frame rotated by theta_rad, (30) and (31). */
void lipm_rotated_energies(double t_c_s, const lipm_state_t *s, double theta_rad, double *e_x,
                           double *e_y);

/* The coefficients A (34) and B (35) of the stationarity condition (33). */
void lipm_symmetry_coeffs(double t_c_s, const lipm_state_t *s, double *a, double *b);

/* The angle of the frame X'Y' whose Y' axis is the trajectory's axis of symmetry: where E'_x is
 * largest, (33)-(38). B != 0: theta = atan(2A/B)/2 (36); B = 0, A != 0: pi/4 (37); A = B = 0:
 * atan2(y, x) (38). Of the two stationary angles (they differ by pi/2) the one with the larger
 * E'_x is returned, in (-pi/2, pi/2]. "Zero" means below 1e-12 of the terms' scale. */
double lipm_symmetry_angle(double t_c_s, const lipm_state_t *s);

/* The left side of the hyperbola (40) in a frame aligned with the axis of symmetry:
 * x^2 / (2 T_c^2 E_x) + y^2 / (2 T_c^2 E_y) + 1 (zero on the trajectory).
 * -EDOM when E_x or E_y is zero (no hyperbola), -EINVAL for t_c_s <= 0 or non-finite input. */
int lipm_hyperbola_residual(double t_c_s, double e_x, double e_y, double x_m, double y_m,
                            double *residual);

/* The control law (42) on one axis: the support phase lasts t_single_s; the body enters it at
 * speed v_f1 (the end speed of the previous support, kept through double support). Returns in
 * *x_i the initial COM position relative to the new foothold that minimises
 * N = a (x_d - x_f)^2 + b (v_d - v_f)^2, x_d, v_d the wanted end state relative to that foothold.
 * -EINVAL for non-finite input, t_c_s or t_single_s <= 0, a or b <= 0. */
int lipm_control_law(double t_c_s, double t_single_s, double a, double b, double x_d_m,
                     double v_d_mps, double v_f1_mps, double *x_i_m);

/* The error norm N of the control law for a chosen x_i (the quantity (42) minimises). */
double lipm_control_cost(double t_c_s, double t_single_s, double a, double b, double x_d_m,
                         double v_d_mps, double v_f1_mps, double x_i_m);

/* The COM height on the constraint plane (10) and its derivatives (11) for a horizontal state:
 * z[0] = k_x x + k_y y + z_c, z[1] = k_x x' + k_y y', z[2] = k_x x'' + k_y y''.
 * pos, vel, acc are absolute horizontal values relative to the pivot. -EINVAL non-finite. */
int lipm_plane_height(const lipm_plane_t *pl, const double pos[2], const double vel[2],
                      const double acc[2], double z[3]);

/* The virtual inputs (14)-(15) that produce a horizontal acceleration acc at pos, from (16)-(17):
 * u_r = m (g y - z_c y''), u_p = m (z_c x'' - g x) (N m). Only inputs with u_r x + u_p y = 0 (19)
 * keep the horizontal motion independent of the plane's slope: -EDOM when (19) fails by more
 * than 1e-9 of m g z_c (|x| + |y|) on an inclined plane (k_x or k_y non-zero), the outputs then
 * untouched. -EINVAL for non-finite input, mass or g or z_c <= 0. */
int lipm_plane_inputs(const lipm_plane_t *pl, double mass_kg, double g_mps2, const double pos[2],
                      const double acc[2], double *u_r, double *u_p);

#endif /* STRIDE_LIPM_H */
