/* stride simulator — the ODE world (see sim_world.h for the model and its choices). */
#define _POSIX_C_SOURCE 200809L
#include "sim_world.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <time.h>

/* Height of the foot collision box: the foot link's box, its bottom face at the sole. */
static double foot_thick(const robot_t *r)
{
    double h = r->leg[ROBOT_ANKLE_ROLL].box_m[2];
    return h > 0.0 ? h : 0.02;
}

/* ---- small 3x3 helpers (row-major) ------------------------------------------------------- */
static void m3_mul(const double a[9], const double b[9], double out[9])
{
    double t[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            t[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
    memcpy(out, t, sizeof t);
}

static void m3_apply(const double a[9], const double v[3], double out[3])
{
    double t[3];
    for (int i = 0; i < 3; ++i) t[i] = a[i * 3] * v[0] + a[i * 3 + 1] * v[1] + a[i * 3 + 2] * v[2];
    memcpy(out, t, sizeof t);
}

/* Rotation by angle about a unit axis (Rodrigues). */
static void m3_axis_angle(const double ax[3], double ang, double out[9])
{
    double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    double x = ax[0] / n, y = ax[1] / n, z = ax[2] / n;
    double c = cos(ang), s = sin(ang), C = 1.0 - c;
    out[0] = c + x * x * C;     out[1] = x * y * C - z * s; out[2] = x * z * C + y * s;
    out[3] = y * x * C + z * s; out[4] = c + y * y * C;     out[5] = y * z * C - x * s;
    out[6] = z * x * C - y * s; out[7] = z * y * C + x * s; out[8] = c + z * z * C;
}

static void from_ode_R(const dReal *R, double out[9])
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out[i * 3 + j] = (double)R[i * 4 + j];
}

static void to_ode_R(const double R[9], dMatrix3 out)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out[i * 4 + j] = (dReal)R[i * 3 + j];
        out[i * 4 + 3] = 0;
    }
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the link chain from the table ------------------------------------------------------- */

/* Position of joint (leg l, kind k) in the frame of the joint before it (the pelvis for k = 0),
 * at the zero pose; seg: thigh and shank lengths, leg after leg (NULL: the table's). */
static void joint_offset(const robot_t *r, const double *seg, unsigned l, unsigned k,
                         double out[3])
{
    out[0] = out[1] = out[2] = 0.0;
    switch ((robot_joint_kind_t)k) {
    case ROBOT_HIP_YAW:
        memcpy(out, r->hip_offset_m[l], sizeof(double) * 3);
        break;
    case ROBOT_KNEE: out[2] = -(seg ? seg[2 * l] : r->thigh_m); break;
    case ROBOT_ANKLE_PITCH: out[2] = -(seg ? seg[2 * l + 1] : r->shank_m); break;
    case ROBOT_HIP_ROLL:
    case ROBOT_HIP_PITCH:
    case ROBOT_ANKLE_ROLL:
        break;
    }
}

/* COM of the link moved by (leg l, kind k) in its own frame (right leg mirrored in y). */
static void link_com(const robot_t *r, unsigned l, unsigned k, double out[3])
{
    memcpy(out, r->leg[k].com_m, sizeof(double) * 3);
    if (l == ROBOT_RIGHT) out[1] = -out[1];
}

/* Centre of the foot collision box in the frame of the ankle roll joint. */
static void foot_box_centre(const robot_t *r, unsigned l, double out[3])
{
    out[0] = r->sole_offset_m[0];
    out[1] = l == ROBOT_RIGHT ? -r->sole_offset_m[1] : r->sole_offset_m[1];
    out[2] = -r->ankle_to_sole_m + 0.5 * foot_thick(r);
}

/* Forward kinematics of all link frames: origin p[b] and rotation R[b] of body b's link frame
 * (b = 0 the pelvis frame, 1 + j the frame of joint j) for joint angles q and a pelvis pose;
 * seg as for joint_offset. */
static void chain_fk(const robot_t *r, const double *seg, const double q[STRIDE_NUM_JOINTS],
                     const double p0[3], const double R0[9], double p[SIM_NUM_BODIES][3],
                     double R[SIM_NUM_BODIES][9])
{
    memcpy(p[0], p0, sizeof(double) * 3);
    memcpy(R[0], R0, sizeof(double) * 9);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        unsigned prev = 0;
        for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; ++k) {
            unsigned j = l * STRIDE_JOINTS_PER_LEG + k, b = 1 + j;
            double off[3], d[3], Rq[9];
            joint_offset(r, seg, l, k, off);
            m3_apply(R[prev], off, d);
            for (int i = 0; i < 3; ++i) p[b][i] = p[prev][i] + d[i];
            m3_axis_angle(r->joint[j].axis, q[j], Rq);
            m3_mul(R[prev], Rq, R[b]);
            prev = b;
        }
    }
}

/* Body b's COM in its link frame. */
static void body_com_local(const robot_t *r, unsigned b, double out[3])
{
    if (b == 0) {
        memcpy(out, r->body.com_m, sizeof(double) * 3);
        return;
    }
    unsigned j = b - 1;
    link_com(r, j / STRIDE_JOINTS_PER_LEG, j % STRIDE_JOINTS_PER_LEG, out);
}

static const robot_link_t *body_link(const robot_t *r, unsigned b)
{
    return b == 0 ? &r->body : &r->leg[(b - 1) % STRIDE_JOINTS_PER_LEG];
}

static void place_bodies(sim_world_t *w, double p[SIM_NUM_BODIES][3],
                         double R[SIM_NUM_BODIES][9])
{
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        double d[3];
        dMatrix3 Ro;
        m3_apply(R[b], w->com_local_m[b], d);
        dBodySetPosition(w->body[b], (dReal)(p[b][0] + d[0]), (dReal)(p[b][1] + d[1]),
                         (dReal)(p[b][2] + d[2]));
        /* cppcheck-suppress uninitvar ; to_ode_R fills Ro (ODE's dMatrix3, a type cppcheck does not see) */
        to_ode_R(R[b], Ro);
        dBodySetRotation(w->body[b], Ro);
        dBodySetLinearVel(w->body[b], 0, 0, 0);
        dBodySetAngularVel(w->body[b], 0, 0, 0);
    }
}

/* ---- the walking posture ------------------------------------------------------------------ */
int sim_world_stand_posture(const robot_t *r, double q[STRIDE_NUM_JOINTS])
{
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        double side = l == ROBOT_LEFT ? 1.0 : -1.0;
        double hip_y = r->hip_offset_m[l][1];
        double ankle_y = side * r->stand_foot_y_m - side * r->sole_offset_m[1];
        double dy = ankle_y - hip_y;
        double hz = r->stand_pelvis_z_m + r->hip_offset_m[l][2] - r->ankle_to_sole_m;
        double a = r->thigh_m, b = r->shank_m;
        double dd = sqrt(dy * dy + hz * hz);
        if (!(hz > 0.0) || !(dd < a + b) || !(dd > fabs(a - b))) return -ERANGE;
        double roll = atan2(dy, hz);
        double ck = (dd * dd - a * a - b * b) / (2.0 * a * b);
        double knee = acos(ck);
        double hip = -atan2(b * sin(knee), a + b * cos(knee));
        /* the hip point's x offset is kept under the ankle: the foot sits right below the hip */
        q[robot_joint_index((robot_leg_t)l, ROBOT_HIP_YAW)] = 0.0;
        q[robot_joint_index((robot_leg_t)l, ROBOT_HIP_ROLL)] = roll;
        q[robot_joint_index((robot_leg_t)l, ROBOT_HIP_PITCH)] = hip;
        q[robot_joint_index((robot_leg_t)l, ROBOT_KNEE)] = knee;
        q[robot_joint_index((robot_leg_t)l, ROBOT_ANKLE_PITCH)] = -(hip + knee);
        q[robot_joint_index((robot_leg_t)l, ROBOT_ANKLE_ROLL)] = -roll;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (!isfinite(q[j])) return -ERANGE;
    return 0;
}

/* Leg inverse kinematics for an upright pelvis at yaw 0 (pelvis frame) and a flat foot at yaw 0:
 * ankle position d relative to the hip point. Roll puts the leg plane through the ankle, the
 * knee comes from the law of cosines, pitch aims the thigh. -ERANGE out of reach. */
static int leg_ik(const robot_t *r, const double d[3], double q[STRIDE_JOINTS_PER_LEG])
{
    double a = r->thigh_m, b = r->shank_m;
    double roll = atan2(d[1], -d[2]);
    double L = sqrt(d[1] * d[1] + d[2] * d[2]);
    double D = sqrt(d[0] * d[0] + L * L);
    if (!(D < a + b) || !(D > fabs(a - b))) return -ERANGE;
    double knee = acos((D * D - a * a - b * b) / (2.0 * a * b));
    double theta = atan2(-d[0], L);
    double hip = theta - atan2(b * sin(knee), a + b * cos(knee));
    q[ROBOT_HIP_YAW] = 0.0;
    q[ROBOT_HIP_ROLL] = roll;
    q[ROBOT_HIP_PITCH] = hip;
    q[ROBOT_KNEE] = knee;
    q[ROBOT_ANKLE_PITCH] = -(hip + knee);
    q[ROBOT_ANKLE_ROLL] = -roll;
    return 0;
}

/* Whole-body COM for joint angles q with the pelvis origin at p0 and rotation R0. */
static void posture_com(const robot_t *r, const double q[STRIDE_NUM_JOINTS], const double p0[3],
                        const double R0[9], double com[3])
{
    double p[SIM_NUM_BODIES][3], R[SIM_NUM_BODIES][9], m = 0.0;
    chain_fk(r, NULL, q, p0, R0, p, R);
    com[0] = com[1] = com[2] = 0.0;
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        double c[3], d[3], mb = body_link(r, b)->mass_kg;
        body_com_local(r, b, c);
        m3_apply(R[b], c, d);
        for (int i = 0; i < 3; ++i) com[i] += mb * (p[b][i] + d[i]);
        m += mb;
    }
    for (int i = 0; i < 3; ++i) com[i] /= m;
}

int sim_world_stand_target(const robot_t *r, double sole_m[STRIDE_NUM_LEGS][3], double yaw_rad,
                           const double com_xy[2], double pelvis_z_m, double pelvis_out[3])
{
    const double zaxis[3] = {0, 0, 1};
    double R0[9], c = cos(yaw_rad), s = sin(yaw_rad);
    m3_axis_angle(zaxis, yaw_rad, R0);
    double p[3] = {0.5 * (sole_m[0][0] + sole_m[1][0]), 0.5 * (sole_m[0][1] + sole_m[1][1]), pelvis_z_m};
    for (int it = 0; it < 40; ++it) {
        double q[STRIDE_NUM_JOINTS], com[3];
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
            /* the ankle above the sole centre, in the heading frame, from the hip point */
            double fc[3];
            foot_box_centre(r, l, fc);
            double ax = sole_m[l][0] - c * fc[0] + s * fc[1], ay = sole_m[l][1] - s * fc[0] - c * fc[1];
            double wx = ax - p[0], wy = ay - p[1];
            double d[3] = {c * wx + s * wy - r->hip_offset_m[l][0], -s * wx + c * wy - r->hip_offset_m[l][1],
                           sole_m[l][2] + r->ankle_to_sole_m - p[2] - r->hip_offset_m[l][2]};
            int err = leg_ik(r, d, &q[l * STRIDE_JOINTS_PER_LEG]);
            if (err) return err;
        }
        posture_com(r, q, p, R0, com);
        double ex = com_xy[0] - com[0], ey = com_xy[1] - com[1];
        if (!isfinite(ex) || !isfinite(ey)) return -ERANGE;
        if (fabs(ex) < 1e-9 && fabs(ey) < 1e-9) break;
        /* the pelvis moves the COM about half as far (the legs lean with it): a damped step */
        p[0] += 1.5 * ex;
        p[1] += 1.5 * ey;
    }
    memcpy(pelvis_out, p, sizeof p);
    return 0;
}

void sim_world_default_params(const robot_t *r, sim_world_params_t *p)
{
    memset(p, 0, sizeof *p);
    p->substep_s = 0.0005;
    if (sim_world_stand_posture(r, p->q0_rad) != 0)
        memset(p->q0_rad, 0, sizeof p->q0_rad);
    p->harness = 0;
}

/* ---- the world file: model error, ground, terrain ---------------------------------------- */
#define SLOPE_LEN_M 100.0  /* the slope's and the flat box's size: far more than any walk */
#define SLOPE_WIDTH_M 200.0
#define SLOPE_THICK_M 10.0
#define BOUNCE_VEL_MPS 0.01

const char *sim_world_body_name(const robot_t *r, unsigned b)
{
    if (b == 0) return "torso";
    return b <= STRIDE_NUM_JOINTS && r->joint[b - 1].name ? r->joint[b - 1].name : "?";
}

/* The link's length scale applies along z: the thigh (hip pitch) and shank (knee) links. */
static int is_segment(unsigned b, unsigned *leg, unsigned *which)
{
    if (b == 0) return 0;
    unsigned k = (b - 1) % STRIDE_JOINTS_PER_LEG;
    *leg = (b - 1) / STRIDE_JOINTS_PER_LEG;
    *which = k == ROBOT_HIP_PITCH ? 0u : 1u;
    return k == ROBOT_HIP_PITCH || k == ROBOT_KNEE;
}

/* Masses, inertias, COMs, box sizes and segment lengths of the simulated body: the table's, with
 * the world file's link errors. box_ctr: each box's centre in its link frame (the table's COM,
 * moved along a scaled segment). */
static void body_model(sim_world_t *w, const sim_worldfile_t *wf, double mass[SIM_NUM_BODIES],
                       double inertia[SIM_NUM_BODIES][3], double box_ctr[SIM_NUM_BODIES][3])
{
    const robot_t *r = w->r;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        w->seg_m[l][0] = r->thigh_m;
        w->seg_m[l][1] = r->shank_m;
    }
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        const robot_link_t *lk = body_link(r, b);
        mass[b] = lk->mass_kg;
        memcpy(inertia[b], lk->inertia_kgm2, sizeof inertia[b]);
        for (int i = 0; i < 3; ++i) w->box_m[b][i] = lk->box_m[i] > 0.0 ? lk->box_m[i] : 0.01;
        body_com_local(r, b, box_ctr[b]);
        memcpy(w->com_local_m[b], box_ctr[b], sizeof box_ctr[b]);
    }
    if (!wf) return;
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        const sim_link_error_t *e = &wf->link[b];
        unsigned l = 0, which = 0;
        mass[b] *= e->mass_scale;
        for (int i = 0; i < 3; ++i) inertia[b][i] *= e->inertia_scale;
        if (is_segment(b, &l, &which)) {
            w->seg_m[l][which] *= e->length_scale;
            box_ctr[b][2] *= e->length_scale;
            w->box_m[b][2] *= e->length_scale;
        }
        for (int i = 0; i < 3; ++i) w->com_local_m[b][i] = box_ctr[b][i] + e->com_offset_m[i];
    }
}

/* A fixed box of size sz, centre c, rotation R; added to the terrain. */
static void add_terrain_box(sim_world_t *w, const double sz[3], const double c[3], const double R[9])
{
    dMatrix3 Ro;
    dGeomID g = dCreateBox(0, (dReal)sz[0], (dReal)sz[1], (dReal)sz[2]);
    dGeomSetPosition(g, (dReal)c[0], (dReal)c[1], (dReal)c[2]);
    /* cppcheck-suppress uninitvar ; to_ode_R fills Ro (ODE's dMatrix3, a type cppcheck does not see) */
    to_ode_R(R, Ro);
    dGeomSetRotation(g, Ro);
    w->terrain[w->n_terrain++] = g;
}

/* Height of ramp r at world x, y (-HUGE_VAL off it). */
static double ramp_z(const sim_ramp_spec_t *r, double x, double y)
{
    double c = cos(r->dir_rad), sn = sin(r->dir_rad);
    double s = x * c + y * sn - r->x_m, l = -x * sn + y * c - r->y_m;
    double ta = tan(r->angle_rad), H = r->up_m * ta;
    if (fabs(l) > 0.5 * r->width_m || s < 0.0) return -HUGE_VAL;
    if (s <= r->up_m) return s * ta;
    if (s <= r->up_m + r->top_m) return H;
    if (s <= r->up_m + r->top_m + r->down_m) return H - (s - r->up_m - r->top_m) * ta;
    return -HUGE_VAL;
}

#define RAMP_THICK_M 1.0

/* A tilted slab of ramp r whose top face runs from s0 to s0 + len (horizontal, along dir) at
 * height z0 at s0, rising at angle a (negative: down). */
static void add_ramp_slab(sim_world_t *w, const sim_ramp_spec_t *r, double s0, double len, double z0,
                          double a)
{
    const double zaxis[3] = {0, 0, 1};
    double Rd[9], Ru[9], Rt[9], nrm[3], c[3];
    double cd = cos(r->dir_rad), sd = sin(r->dir_rad);
    const double u[3] = {-sd, cd, 0.0};
    const double ez[3] = {0, 0, 1};
    double sm = r->x_m + s0 + 0.5 * len, zm = z0 + 0.5 * len * tan(a);
    const double sz[3] = {len / cos(a), r->width_m, RAMP_THICK_M};
    m3_axis_angle(zaxis, r->dir_rad, Rd);
    m3_axis_angle(u, -a, Ru);
    m3_mul(Ru, Rd, Rt);
    m3_apply(Rt, ez, nrm);
    c[0] = sm * cd - r->y_m * sd - 0.5 * RAMP_THICK_M * nrm[0];
    c[1] = sm * sd + r->y_m * cd - 0.5 * RAMP_THICK_M * nrm[1];
    c[2] = zm - 0.5 * RAMP_THICK_M * nrm[2];
    add_terrain_box(w, sz, c, Rt);
}

static void build_ramp(sim_world_t *w, const sim_ramp_spec_t *r)
{
    const double zaxis[3] = {0, 0, 1};
    double H = r->up_m * tan(r->angle_rad);
    add_ramp_slab(w, r, 0.0, r->up_m, 0.0, r->angle_rad);
    if (r->top_m > 0.0) {
        double R[9], sm = r->x_m + r->up_m + 0.5 * r->top_m;
        double cd = cos(r->dir_rad), sd = sin(r->dir_rad);
        const double sz[3] = {r->top_m, r->width_m, H};
        const double c[3] = {sm * cd - r->y_m * sd, sm * sd + r->y_m * cd, 0.5 * H};
        m3_axis_angle(zaxis, r->dir_rad, R);
        add_terrain_box(w, sz, c, R);
    }
    if (r->down_m > 0.0) add_ramp_slab(w, r, r->up_m + r->top_m, r->down_m, H, -r->angle_rad);
}

static void build_terrain(sim_world_t *w, const sim_worldfile_t *wf)
{
    const double zaxis[3] = {0, 0, 1};
    w->plane_on = !(wf && wf->slope.angle_rad < 0.0);
    w->n_terrain = 0;
    if (w->plane_on) w->terrain[w->n_terrain++] = w->ground;
    if (!wf) return;
    const sim_slope_t *sl = &wf->slope;
    if (sl->angle_rad > 0.0 || sl->angle_rad < 0.0) {
        double Rd[9], Rt[9], Ru[9], d[3], c[3];
        double cd = cos(sl->dir_rad), sd = sin(sl->dir_rad);
        const double u[3] = {-sd, cd, 0.0};  /* the slope's line: rotating about it tilts dir up */
        const double p0[3] = {sl->x_m * cd, sl->x_m * sd, 0.0};
        const double sz[3] = {SLOPE_LEN_M, SLOPE_WIDTH_M, SLOPE_THICK_M};
        m3_axis_angle(zaxis, sl->dir_rad, Rd);
        m3_axis_angle(u, -sl->angle_rad, Ru);
        m3_mul(Ru, Rd, Rt);
        const double v[3] = {0.5 * SLOPE_LEN_M, 0.0, -0.5 * SLOPE_THICK_M};
        m3_apply(Rt, v, d);
        for (int i = 0; i < 3; ++i) c[i] = p0[i] + d[i];
        add_terrain_box(w, sz, c, Rt);
        if (!w->plane_on) {
            const double vb[3] = {-0.5 * SLOPE_LEN_M, 0.0, -0.5 * SLOPE_THICK_M};
            m3_apply(Rd, vb, d);
            for (int i = 0; i < 3; ++i) c[i] = p0[i] + d[i];
            add_terrain_box(w, sz, c, Rd);
        }
    }
    for (unsigned i = 0; i < wf->n_box; ++i) {
        const sim_box_spec_t *b = &wf->box[i];
        double R[9];
        const double sz[3] = {b->lx_m, b->ly_m, b->h_m}, c[3] = {b->x_m, b->y_m, 0.5 * b->h_m};
        m3_axis_angle(zaxis, b->yaw_rad, R);
        add_terrain_box(w, sz, c, R);
    }
    for (unsigned i = 0; i < wf->n_ramp; ++i) build_ramp(w, &wf->ramp[i]);
}

double sim_world_ground_z(const sim_world_t *w, double x, double y)
{
    double z = w->plane_on ? 0.0 : -HUGE_VAL;
    const sim_worldfile_t *wf = w->wf;
    if (!wf) return z;
    const sim_slope_t *sl = &wf->slope;
    if (sl->angle_rad > 0.0 || sl->angle_rad < 0.0) {
        double s = x * cos(sl->dir_rad) + y * sin(sl->dir_rad) - sl->x_m;
        double zs = s >= 0.0 ? s * tan(sl->angle_rad) : 0.0;
        if (zs > z) z = zs;
    }
    for (unsigned i = 0; i < wf->n_box; ++i) {
        const sim_box_spec_t *b = &wf->box[i];
        double dx = x - b->x_m, dy = y - b->y_m, c = cos(b->yaw_rad), sn = sin(b->yaw_rad);
        double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;
        if (fabs(lx) <= 0.5 * b->lx_m && fabs(ly) <= 0.5 * b->ly_m && b->h_m > z) z = b->h_m;
    }
    for (unsigned i = 0; i < wf->n_ramp; ++i) {
        double zr = ramp_z(&wf->ramp[i], x, y);
        if (zr > z) z = zr;
    }
    return z;
}

/* ---- build -------------------------------------------------------------------------------- */
static int ode_users;

int sim_world_create(sim_world_t *w, const robot_t *r, const sim_world_params_t *prm)
{
    if (!w || !r || !prm) return -EINVAL;
    if (!isfinite(prm->substep_s) || !(prm->substep_s > 0.0) || prm->substep_s > 0.01 ||
        !isfinite(prm->x_m) || !isfinite(prm->y_m) || !isfinite(prm->yaw_rad))
        return -EINVAL;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        double q = prm->q0_rad[j];
        if (!isfinite(q) || q < r->joint[j].q_min_rad || q > r->joint[j].q_max_rad) return -EINVAL;
    }
    memset(w, 0, sizeof *w);
    w->r = r;
    w->wf = prm->wf;
    w->substep_s = prm->substep_s;
    {
        double h = w->substep_s;
        const sim_ground_t *g = prm->wf ? &prm->wf->ground : NULL;
        w->mu = g && g->mu >= 0.0 ? g->mu : SIM_CONTACT_MU;
        w->erp = g && g->erp >= 0.0 ? g->erp
                                    : h * SIM_CONTACT_K_N_PER_M / (h * SIM_CONTACT_K_N_PER_M + SIM_CONTACT_C_NS_PER_M);
        w->cfm = g && g->cfm >= 0.0 ? g->cfm : 1.0 / (h * SIM_CONTACT_K_N_PER_M + SIM_CONTACT_C_NS_PER_M);
        w->bounce = g && g->bounce > 0.0 ? g->bounce : 0.0;
    }
    double mass[SIM_NUM_BODIES], inertia[SIM_NUM_BODIES][3], box_ctr[SIM_NUM_BODIES][3];
    body_model(w, prm->wf, mass, inertia, box_ctr);
    if (ode_users++ == 0) dInitODE2(0);

    w->world = dWorldCreate();
    dWorldSetGravity(w->world, 0, 0, (dReal)-STRIDE_GRAVITY_MPS2);
    dWorldSetERP(w->world, (dReal)0.2);
    dWorldSetCFM(w->world, (dReal)1e-8);
    dWorldSetContactSurfaceLayer(w->world, (dReal)0.0);
    w->contact_group = dJointGroupCreate(0);
    w->ground = dCreatePlane(0, 0, 0, 1, 0);
    build_terrain(w, prm->wf);

    /* 1. bodies at the zero pose, pelvis origin 1 m up */
    double q0[STRIDE_NUM_JOINTS] = {0};
    double p[SIM_NUM_BODIES][3], R[SIM_NUM_BODIES][9];
    const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double up[3] = {0, 0, 1.0};
    chain_fk(r, &w->seg_m[0][0], q0, up, I3, p, R);
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        dMass m;
        w->body[b] = dBodyCreate(w->world);
        dMassSetZero(&m);
        dMassSetParameters(&m, (dReal)mass[b], 0, 0, 0, (dReal)inertia[b][0], (dReal)inertia[b][1],
                           (dReal)inertia[b][2], 0, 0, 0);
        dBodySetMass(w->body[b], &m);
    }
    place_bodies(w, p, R);

    /* 2. hinges at the zero pose: angle 0 there, body 1 = the link, body 2 = its parent */
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        unsigned prev = 0;
        for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; ++k) {
            unsigned j = l * STRIDE_JOINTS_PER_LEG + k, b = 1 + j;
            const robot_joint_t *jt = &r->joint[j];
            dJointID h = dJointCreateHinge(w->world, 0);
            dJointAttach(h, w->body[b], w->body[prev]);
            dJointSetHingeAnchor(h, (dReal)p[b][0], (dReal)p[b][1], (dReal)p[b][2]);
            dJointSetHingeAxis(h, (dReal)jt->axis[0], (dReal)jt->axis[1], (dReal)jt->axis[2]);
            if (jt->q_max_rad > jt->q_min_rad) {
                dJointSetHingeParam(h, dParamLoStop, (dReal)fmax(jt->q_min_rad, -3.14));
                dJointSetHingeParam(h, dParamHiStop, (dReal)fmin(jt->q_max_rad, 3.14));
                dJointSetHingeParam(h, dParamBounce, 0);
            }
            w->joint[j] = h;
            prev = b;
        }
    }

    /* 3. collision geoms: feet (at the sole), every link's box (the foot links' is the foot) */
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        const double *c = box_ctr[b], *com = w->com_local_m[b];
        w->geom[b] = dCreateBox(0, (dReal)w->box_m[b][0], (dReal)w->box_m[b][1],
                                (dReal)w->box_m[b][2]);
        dGeomSetBody(w->geom[b], w->body[b]);
        if (c[0] - com[0] < 0.0 || c[0] - com[0] > 0.0 || c[1] - com[1] < 0.0 ||
            c[1] - com[1] > 0.0 || c[2] - com[2] < 0.0 || c[2] - com[2] > 0.0)
            dGeomSetOffsetPosition(w->geom[b], (dReal)(c[0] - com[0]), (dReal)(c[1] - com[1]),
                                   (dReal)(c[2] - com[2]));
    }
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        unsigned b = 1 + robot_joint_index((robot_leg_t)l, ROBOT_ANKLE_ROLL);
        double c[3];
        const double *com = w->com_local_m[b];
        foot_box_centre(r, l, c);
        w->foot_geom[l] = dCreateBox(0, (dReal)r->foot_length_m, (dReal)r->foot_width_m,
                                     (dReal)foot_thick(r));
        dGeomSetBody(w->foot_geom[l], w->body[b]);
        dGeomSetOffsetPosition(w->foot_geom[l], (dReal)(c[0] - com[0]), (dReal)(c[1] - com[1]),
                               (dReal)(c[2] - com[2]));
    }

    /* 4. the posture: FK at the heading, then shift the lowest sole corner onto the ground */
    double Rz[9];
    const double zaxis[3] = {0, 0, 1};
    const double org[3] = {0, 0, 0};
    m3_axis_angle(zaxis, prm->yaw_rad, Rz);
    chain_fk(r, &w->seg_m[0][0], prm->q0_rad, org, Rz, p, R);
    double zmin = 1e9;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        unsigned b = 1 + robot_joint_index((robot_leg_t)l, ROBOT_ANKLE_ROLL);
        double c[3];
        foot_box_centre(r, l, c);
        for (int sx = -1; sx <= 1; sx += 2)
            for (int sy = -1; sy <= 1; sy += 2) {
                double v[3] = {c[0] + 0.5 * sx * r->foot_length_m, c[1] + 0.5 * sy * r->foot_width_m,
                               c[2] - 0.5 * foot_thick(r)}, d[3];
                m3_apply(R[b], v, d);
                double gz = w->wf ? sim_world_ground_z(w, p[b][0] + d[0] + prm->x_m,
                                                       p[b][1] + d[1] + prm->y_m) : 0.0;
                if (p[b][2] + d[2] - gz < zmin) zmin = p[b][2] + d[2] - gz;
            }
    }
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        p[b][0] += prm->x_m;
        p[b][1] += prm->y_m;
        p[b][2] -= zmin;
        if (w->wf && w->wf->harness_lift_m > 0.0) p[b][2] += w->wf->harness_lift_m; /* hanging */
    }
    place_bodies(w, p, R);

    if (prm->harness) {
        w->harness = dJointCreateFixed(w->world, 0);
        dJointAttach(w->harness, w->body[0], 0);
        dJointSetFixed(w->harness);
        w->harness_on = 1;
    }
    return 0;
}

void sim_world_destroy(sim_world_t *w)
{
    if (!w || !w->world) return;
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) dGeomDestroy(w->geom[b]);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) dGeomDestroy(w->foot_geom[l]);
    for (unsigned i = w->plane_on ? 1u : 0u; i < w->n_terrain; ++i) dGeomDestroy(w->terrain[i]);
    dGeomDestroy(w->ground);
    dJointGroupDestroy(w->contact_group);
    dWorldDestroy(w->world);
    w->world = 0;
    if (--ode_users == 0) dCloseODE();
}

void sim_world_release(sim_world_t *w)
{
    if (w->harness_on) {
        dJointDestroy(w->harness);
        w->harness_on = 0;
    }
}

void sim_world_joints(const sim_world_t *w, double q[STRIDE_NUM_JOINTS], double qd[STRIDE_NUM_JOINTS])
{
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        if (q) q[j] = (double)dJointGetHingeAngle(w->joint[j]);
        if (qd) qd[j] = (double)dJointGetHingeAngleRate(w->joint[j]);
    }
}

/* ---- step --------------------------------------------------------------------------------- */
/* g's and the terrain geom t's bounding boxes are apart (the plane's: g is above z = 0), so
 * they cannot touch: dCollide is skipped. */
static int aabb_apart(const sim_world_t *w, dGeomID g, dGeomID t)
{
    dReal x[6], y[6];
    dGeomGetAABB(g, x);
    if (t == w->ground) return x[4] > 0;
    dGeomGetAABB(t, y);
    return x[1] < y[0] || y[1] < x[0] || x[3] < y[2] || y[3] < x[2] || x[5] < y[4] || y[5] < x[4];
}

static void add_contacts(sim_world_t *w, dGeomID g, dBodyID body, int owner)
{
    for (unsigned t = 0; t < w->n_terrain; ++t) {
        dContactGeom cg[SIM_MAX_CONTACTS_PER_GEOM];
        if (aabb_apart(w, g, w->terrain[t])) continue;
        int n = dCollide(g, w->terrain[t], (int)SIM_MAX_CONTACTS_PER_GEOM, cg, (int)sizeof cg[0]);
        for (int i = 0; i < n && w->n_fb < SIM_MAX_CONTACTS; ++i) {
            dContact c;
            memset(&c, 0, sizeof c);
            c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
            c.surface.mu = (dReal)w->mu;
            c.surface.soft_erp = (dReal)w->erp;
            c.surface.soft_cfm = (dReal)w->cfm;
            if (w->bounce > 0.0) {
                c.surface.mode |= dContactBounce;
                c.surface.bounce = (dReal)w->bounce;
                c.surface.bounce_vel = (dReal)BOUNCE_VEL_MPS;
            }
            c.geom = cg[i];
            dJointID cj = dJointCreateContact(w->world, w->contact_group, &c);
            dJointAttach(cj, body, 0);
            memset(&w->fb[w->n_fb], 0, sizeof w->fb[0]);
            dJointSetFeedback(cj, &w->fb[w->n_fb]);
            w->fb_owner[w->n_fb] = owner;
            w->fb_terrain[w->n_fb] = (int)t;
            for (int k = 0; k < 3; ++k) {
                w->fb_pos_m[w->n_fb][k] = (double)cg[i].pos[k];
                w->fb_normal[w->n_fb][k] = (double)cg[i].normal[k];
            }
            w->n_fb++;
        }
    }
}

void sim_world_step(sim_world_t *w, const double tau[STRIDE_NUM_JOINTS])
{
    dJointGroupEmpty(w->contact_group);
    w->n_fb = 0;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l)
        add_contacts(w, w->foot_geom[l],
                     w->body[1 + robot_joint_index((robot_leg_t)l, ROBOT_ANKLE_ROLL)], (int)l);
    add_contacts(w, w->geom[0], w->body[0], 2);
    for (unsigned b = 1; b < SIM_NUM_BODIES; ++b) /* the foot links' box is the foot box */
        if ((b - 1) % STRIDE_JOINTS_PER_LEG != ROBOT_ANKLE_ROLL)
            add_contacts(w, w->geom[b], w->body[b], (int)(2 + b));
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        dJointAddHingeTorque(w->joint[j], (dReal)tau[j]);
    double t0 = now_s();
    dWorldStep(w->world, (dReal)w->substep_s);
    w->ode_wall_s += now_s() - t0;
    w->t_s += w->substep_s;
    w->steps++;
}

/* ---- truth -------------------------------------------------------------------------------- */
static void R_to_quat(const double R[9], double q[4])
{
    double tr = R[0] + R[4] + R[8];
    if (tr > 0.0) {
        double s = 2.0 * sqrt(tr + 1.0);
        q[0] = 0.25 * s;
        q[1] = (R[7] - R[5]) / s;
        q[2] = (R[2] - R[6]) / s;
        q[3] = (R[3] - R[1]) / s;
    } else if (R[0] > R[4] && R[0] > R[8]) {
        double s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5]) / s;
        q[1] = 0.25 * s;
        q[2] = (R[1] + R[3]) / s;
        q[3] = (R[2] + R[6]) / s;
    } else if (R[4] > R[8]) {
        double s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6]) / s;
        q[1] = (R[1] + R[3]) / s;
        q[2] = 0.25 * s;
        q[3] = (R[5] + R[7]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1]) / s;
        q[1] = (R[2] + R[6]) / s;
        q[2] = (R[5] + R[7]) / s;
        q[3] = 0.25 * s;
    }
    if (q[0] < 0.0)
        for (int i = 0; i < 4; ++i) q[i] = -q[i];
}

/* How far the sole (centre c, rotation Rf, the table's foot size) reaches past the top face of
 * terrain geom t (a box: its +z face; the plane: never). */
static double sole_overhang(const sim_world_t *w, dGeomID t, const double c[3], const double Rf[9])
{
    if (dGeomGetClass(t) != dBoxClass) return 0.0;
    dVector3 len;
    double Rb[9], worst = 0.0;
    const dReal *bp = dGeomGetPosition(t);
    dGeomBoxGetLengths(t, len);
    from_ode_R(dGeomGetRotation(t), Rb);
    for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2) {
            double v[3] = {0.5 * sx * w->r->foot_length_m, 0.5 * sy * w->r->foot_width_m, 0.0}, d[3];
            m3_apply(Rf, v, d);
            for (int i = 0; i < 3; ++i) d[i] += c[i] - (double)bp[i];
            double lx = Rb[0] * d[0] + Rb[3] * d[1] + Rb[6] * d[2];
            double ly = Rb[1] * d[0] + Rb[4] * d[1] + Rb[7] * d[2];
            double out = fmax(fabs(lx) - 0.5 * (double)len[0], fabs(ly) - 0.5 * (double)len[1]);
            if (out > worst) worst = out;
        }
    return worst;
}

/* Foot l's contact patch from the contact points of the last substep. */
static void foot_patch(const sim_world_t *w, unsigned l, const double c[3], const double Rf[9],
                       sim_foot_patch_t *p)
{
    memset(p, 0, sizeof *p);
    p->tread = -1;
    for (unsigned i = 0; i < w->n_fb; ++i) {
        if (w->fb_owner[i] != (int)l) continue;
        double d[3], q[3];
        for (int k = 0; k < 3; ++k) d[k] = w->fb_pos_m[i][k] - c[k];
        for (int k = 0; k < 3; ++k) q[k] = Rf[k] * d[0] + Rf[3 + k] * d[1] + Rf[6 + k] * d[2];
        double cosn = Rf[2] * w->fb_normal[i][0] + Rf[5] * w->fb_normal[i][1] + Rf[8] * w->fb_normal[i][2];
        p->terrain_mask |= (uint64_t)1u << (unsigned)w->fb_terrain[i];
        if (q[2] < SIM_SOLE_TOL_M && fabs(cosn) >= SIM_SOLE_NORMAL_COS) {
            if (p->n_sole == 0 || q[0] < p->patch_m[0]) p->patch_m[0] = q[0];
            if (p->n_sole == 0 || q[0] > p->patch_m[1]) p->patch_m[1] = q[0];
            if (p->n_sole == 0 || q[1] < p->patch_m[2]) p->patch_m[2] = q[1];
            if (p->n_sole == 0 || q[1] > p->patch_m[3]) p->patch_m[3] = q[1];
            p->n_sole++;
        } else {
            p->n_edge++;
        }
    }
    uint64_t m = p->terrain_mask;
    if (m && !(m & (m - 1u))) {
        int t = 0;
        while (!(m & 1u)) {
            m >>= 1;
            t++;
        }
        p->tread = t;
        p->overhang_m = sole_overhang(w, w->terrain[t], c, Rf);
    }
}

void sim_world_truth(const sim_world_t *w, sim_truth_t *o)
{
    const robot_t *r = w->r;
    memset(o, 0, sizeof *o);
    double R[9], d[3];
    from_ode_R(dBodyGetRotation(w->body[0]), R);
    const dReal *bp = dBodyGetPosition(w->body[0]);
    m3_apply(R, w->com_local_m[0], d);
    for (int i = 0; i < 3; ++i) o->pelvis_m[i] = (double)bp[i] - d[i];
    memcpy(o->pelvis_R, R, sizeof R);
    R_to_quat(R, o->pelvis_quat);
    o->pelvis_yaw_rad = atan2(R[3], R[0]);
    o->tilt_rad = acos(fmax(-1.0, fmin(1.0, R[8])));
    const dReal *om = dBodyGetAngularVel(w->body[0]);
    for (int i = 0; i < 3; ++i) o->pelvis_omega_rad_s[i] = (double)om[i];

    double m = 0.0;
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        dMass dm;
        dBodyGetMass(w->body[b], &dm);
        const dReal *pp = dBodyGetPosition(w->body[b]);
        const dReal *vv = dBodyGetLinearVel(w->body[b]);
        double mb = (double)dm.mass;
        m += mb;
        for (int i = 0; i < 3; ++i) {
            o->com_m[i] += mb * (double)pp[i];
            o->com_vel_mps[i] += mb * (double)vv[i];
        }
    }
    for (int i = 0; i < 3; ++i) {
        o->com_m[i] /= m;
        o->com_vel_mps[i] /= m;
    }
    o->mass_kg = m;

    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        double Rf[9];
        const dReal *gp = dGeomGetPosition(w->foot_geom[l]);
        from_ode_R(dGeomGetRotation(w->foot_geom[l]), Rf);
        for (int i = 0; i < 3; ++i) o->sole_m[l][i] = (double)gp[i] - 0.5 * foot_thick(r) * Rf[i * 3 + 2];
        memcpy(o->foot_R[l], Rf, sizeof Rf);
        o->foot_yaw_rad[l] = atan2(Rf[3], Rf[0]);
        foot_patch(w, l, o->sole_m[l], Rf, &o->patch[l]);
    }
    for (unsigned i = 0; i < w->n_fb; ++i) {
        const dJointFeedback *f = &w->fb[i];
        int own = w->fb_owner[i];
        if (own >= 2) {
            o->link_contact[own - 2]++;
            if (own > 2) continue;
        }
        double *dst = own == 2 ? o->body_force_N : o->foot_force_N[own];
        for (int k = 0; k < 3; ++k) dst[k] += (double)f->f1[k];
        if (own == 2) o->body_contact++;
        else o->foot_contact[own]++;
    }
}

void sim_world_boxes(const sim_world_t *w, sim_box_t out[SIM_NUM_BODIES])
{
    for (unsigned b = 0; b < SIM_NUM_BODIES; ++b) {
        const dReal *pp = dGeomGetPosition(w->geom[b]);
        for (int i = 0; i < 3; ++i) {
            out[b].c_m[i] = (double)pp[i];
            out[b].size_m[i] = w->box_m[b][i];
        }
        from_ode_R(dGeomGetRotation(w->geom[b]), out[b].R);
    }
}

void sim_world_foot_boxes(const sim_world_t *w, sim_box_t out[STRIDE_NUM_LEGS])
{
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        const dReal *gp = dGeomGetPosition(w->foot_geom[l]);
        for (int i = 0; i < 3; ++i) out[l].c_m[i] = (double)gp[i];
        from_ode_R(dGeomGetRotation(w->foot_geom[l]), out[l].R);
        out[l].size_m[0] = w->r->foot_length_m;
        out[l].size_m[1] = w->r->foot_width_m;
        out[l].size_m[2] = foot_thick(w->r);
    }
}
