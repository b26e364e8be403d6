/* stride — the 3D-LIPM (contract in lipm.h). */
#include "lipm.h"

#include <errno.h>
#include <math.h>

#define LIPM_PI 3.14159265358979323846

static int fin(double v)
{
    return isfinite(v) ? 1 : 0;
}

int lipm_time_constant(double z_c_m, double g_mps2, double *t_c_s)
{
    if (t_c_s == 0 || !fin(z_c_m) || !fin(g_mps2) || z_c_m <= 0.0 || g_mps2 <= 0.0)
        return -EINVAL;
    *t_c_s = sqrt(z_c_m / g_mps2);
    return 0;
}

int lipm_propagate(double t_c_s, double dt_s, const lipm_state_t *s0, lipm_state_t *s1)
{
    double ch, sh;
    lipm_state_t r;
    if (s0 == 0 || s1 == 0 || !fin(t_c_s) || t_c_s <= 0.0 || !fin(dt_s) || !fin(s0->x_m) ||
        !fin(s0->y_m) || !fin(s0->vx_mps) || !fin(s0->vy_mps))
        return -EINVAL;
    ch = cosh(dt_s / t_c_s);
    sh = sinh(dt_s / t_c_s);
    r.x_m = ch * s0->x_m + t_c_s * sh * s0->vx_mps;
    r.vx_mps = sh / t_c_s * s0->x_m + ch * s0->vx_mps;
    r.y_m = ch * s0->y_m + t_c_s * sh * s0->vy_mps;
    r.vy_mps = sh / t_c_s * s0->y_m + ch * s0->vy_mps;
    *s1 = r;
    return 0;
}

int lipm_axis_zmp(double t_c_s, double dt_s, double x0_m, double v0_mps, double p0_m,
                  double pv_mps, double out[3])
{
    double ch, sh, e0, ed0, e, ed;
    if (out == 0 || !fin(t_c_s) || t_c_s <= 0.0 || !fin(dt_s) || !fin(x0_m) || !fin(v0_mps) ||
        !fin(p0_m) || !fin(pv_mps))
        return -EINVAL;
    /* e = x - p obeys e'' = e / T_c^2 because p'' = 0. */
    ch = cosh(dt_s / t_c_s);
    sh = sinh(dt_s / t_c_s);
    e0 = x0_m - p0_m;
    ed0 = v0_mps - pv_mps;
    e = ch * e0 + t_c_s * sh * ed0;
    ed = sh / t_c_s * e0 + ch * ed0;
    out[0] = p0_m + pv_mps * dt_s + e;
    out[1] = pv_mps + ed;
    out[2] = e / (t_c_s * t_c_s);
    return 0;
}

double lipm_orbital_energy(double t_c_s, double x_m, double v_mps)
{
    return -0.5 * x_m * x_m / (t_c_s * t_c_s) + 0.5 * v_mps * v_mps;
}

void lipm_rotated_energies(double t_c_s, const lipm_state_t *s, double theta_rad, double *e_x,
                           double *e_y)
{
    double c = cos(theta_rad), sn = sin(theta_rad);
    double xr = c * s->x_m + sn * s->y_m, yr = -sn * s->x_m + c * s->y_m;
    double vxr = c * s->vx_mps + sn * s->vy_mps, vyr = -sn * s->vx_mps + c * s->vy_mps;
    if (e_x) *e_x = lipm_orbital_energy(t_c_s, xr, vxr);
    if (e_y) *e_y = lipm_orbital_energy(t_c_s, yr, vyr);
}

void lipm_symmetry_coeffs(double t_c_s, const lipm_state_t *s, double *a, double *b)
{
    double w2 = 1.0 / (t_c_s * t_c_s); /* g / z_c */
    if (a) *a = w2 * s->x_m * s->y_m - s->vx_mps * s->vy_mps;
    if (b) *b = w2 * (s->x_m * s->x_m - s->y_m * s->y_m) -
                (s->vx_mps * s->vx_mps - s->vy_mps * s->vy_mps);
}

double lipm_symmetry_angle(double t_c_s, const lipm_state_t *s)
{
    double a, b, th, th2, e1, e2, w2 = 1.0 / (t_c_s * t_c_s);
    double scale = w2 * (s->x_m * s->x_m + s->y_m * s->y_m) + s->vx_mps * s->vx_mps +
                   s->vy_mps * s->vy_mps;
    double tiny = 1e-12 * scale;
    lipm_symmetry_coeffs(t_c_s, s, &a, &b);
    if (fabs(b) > tiny)
        th = 0.5 * atan(2.0 * a / b);        /* (36) */
    else if (fabs(a) > tiny)
        th = 0.25 * LIPM_PI;                 /* (37) */
    else
        return atan2(s->y_m, s->x_m);        /* (38): E'_x does not depend on the angle */
    /* (33) has two roots pi/2 apart: one maximum of E'_x, one minimum. Keep the maximum. */
    th2 = th > 0.0 ? th - 0.5 * LIPM_PI : th + 0.5 * LIPM_PI;
    lipm_rotated_energies(t_c_s, s, th, &e1, 0);
    lipm_rotated_energies(t_c_s, s, th2, &e2, 0);
    if (e2 > e1) th = th2;
    if (th <= -0.5 * LIPM_PI) th += LIPM_PI;
    return th;
}

int lipm_hyperbola_residual(double t_c_s, double e_x, double e_y, double x_m, double y_m,
                            double *residual)
{
    double w2;
    if (residual == 0 || !fin(t_c_s) || t_c_s <= 0.0 || !fin(e_x) || !fin(e_y) || !fin(x_m) ||
        !fin(y_m))
        return -EINVAL;
    if (fabs(e_x) < 1e-300 || fabs(e_y) < 1e-300) return -EDOM;
    w2 = 1.0 / (t_c_s * t_c_s);
    *residual = w2 / (2.0 * e_x) * x_m * x_m + w2 / (2.0 * e_y) * y_m * y_m + 1.0;
    return 0;
}

int lipm_control_law(double t_c_s, double t_single_s, double a, double b, double x_d_m,
                     double v_d_mps, double v_f1_mps, double *x_i_m)
{
    double ct, st, dt;
    if (x_i_m == 0 || !fin(t_c_s) || !fin(t_single_s) || !fin(a) || !fin(b) || !fin(x_d_m) ||
        !fin(v_d_mps) || !fin(v_f1_mps) || t_c_s <= 0.0 || t_single_s <= 0.0 || a <= 0.0 ||
        b <= 0.0)
        return -EINVAL;
    ct = cosh(t_single_s / t_c_s);
    st = sinh(t_single_s / t_c_s);
    dt = a * ct * ct + b * (st / t_c_s) * (st / t_c_s); /* D_T */
    *x_i_m = (a * ct * (x_d_m - st * t_c_s * v_f1_mps) +
              b * st / t_c_s * (v_d_mps - ct * v_f1_mps)) / dt;
    return 0;
}

double lipm_control_cost(double t_c_s, double t_single_s, double a, double b, double x_d_m,
                         double v_d_mps, double v_f1_mps, double x_i_m)
{
    double ct = cosh(t_single_s / t_c_s), st = sinh(t_single_s / t_c_s);
    double xf = ct * x_i_m + t_c_s * st * v_f1_mps;
    double vf = st / t_c_s * x_i_m + ct * v_f1_mps;
    return a * (x_d_m - xf) * (x_d_m - xf) + b * (v_d_mps - vf) * (v_d_mps - vf);
}

static int plane_ok(const lipm_plane_t *pl)
{
    return pl != 0 && fin(pl->k_x) && fin(pl->k_y) && fin(pl->z_c_m);
}

int lipm_plane_height(const lipm_plane_t *pl, const double pos[2], const double vel[2],
                      const double acc[2], double z[3])
{
    if (!plane_ok(pl) || pos == 0 || vel == 0 || acc == 0 || z == 0 || !fin(pos[0]) ||
        !fin(pos[1]) || !fin(vel[0]) || !fin(vel[1]) || !fin(acc[0]) || !fin(acc[1]))
        return -EINVAL;
    z[0] = pl->k_x * pos[0] + pl->k_y * pos[1] + pl->z_c_m;
    z[1] = pl->k_x * vel[0] + pl->k_y * vel[1];
    z[2] = pl->k_x * acc[0] + pl->k_y * acc[1];
    return 0;
}

int lipm_plane_inputs(const lipm_plane_t *pl, double mass_kg, double g_mps2, const double pos[2],
                      const double acc[2], double *u_r, double *u_p)
{
    double ur, up, tol;
    if (!plane_ok(pl) || pos == 0 || acc == 0 || u_r == 0 || u_p == 0 || !fin(mass_kg) ||
        !fin(g_mps2) || mass_kg <= 0.0 || g_mps2 <= 0.0 || pl->z_c_m <= 0.0 || !fin(pos[0]) ||
        !fin(pos[1]) || !fin(acc[0]) || !fin(acc[1]))
        return -EINVAL;
    ur = mass_kg * (g_mps2 * pos[1] - pl->z_c_m * acc[1]);  /* from (16) */
    up = mass_kg * (pl->z_c_m * acc[0] - g_mps2 * pos[0]);  /* from (17) */
    if (!fin(ur) || !fin(up)) return -EINVAL;
    tol = 1e-9 * mass_kg * g_mps2 * pl->z_c_m * (fabs(pos[0]) + fabs(pos[1]));
    if ((fabs(pl->k_x) > 0.0 || fabs(pl->k_y) > 0.0) && fabs(ur * pos[0] + up * pos[1]) > tol)
        return -EDOM; /* (19) violated: the slope would couple into the horizontal motion */
    *u_r = ur;
    *u_p = up;
    return 0;
}
