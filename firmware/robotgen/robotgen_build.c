/* stride — robotgen: what the controller needs of the robot, checked, and the table filled
 * (contract in robotgen.h; the rules are listed in firmware/DESIGN.md section 2).
 *
 * The URDF is one tree of links and revolute joints. Fixed joints are taken only where they carry
 * a massless frame (a link without <inertial>, or of mass 0, and nothing below it: a sensor's or
 * a tool's frame), which is left out; and a massless root link fixed to the body (a CAD
 * exporter's "base_link") is skipped. Its root link is the body (pelvis frame:
 * x forward, y left, z up, origin midway between the hips). Two chains of six joints hang from
 * it, in the order hip yaw (axis z), hip roll (x), hip pitch (y), knee (y), ankle pitch (y),
 * ankle roll (x); the chain whose hip is at y > 0 is the left leg (table joints 0..5), the other
 * the right (6..11). Joint names are free; the drive map names them. Each joint's origin is its
 * offset from the previous joint with no rotation (rpy 0: every frame is aligned with the pelvis
 * at the zero pose) and its axis a positive unit axis. The hip roll and pitch origins coincide
 * with the hip yaw's (the hip axes meet: the closed-form IK), the ankle roll's with the ankle
 * pitch's, the knee is straight below the hip and the ankle straight below the knee. The foot
 * link's box gives the sole: its bottom face is the sole, its size the foot's length and width.
 * Every link has a mass > 0, principal inertias (no products, no rotated inertial frame) > 0 that
 * obey the triangle inequality, and a box centred on its COM. The right leg mirrors the left in y
 * within RG_TOL_M (origins, COMs, boxes) and RG_TOL_REL (masses, inertias, limits; the yaw and
 * roll ranges mirrored: right lower = -left upper). In the table a leg link is named after the
 * left leg's, without a leading "l_" or "left_".
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "busload.h"
#include "posture.h"
#include "robotgen.h"

#define RG_TOL_M 1e-6    /* lengths: coincident origins, mirror symmetry */
#define RG_TOL_REL 1e-9  /* masses, inertias, limits (relative to the value, or absolute near 0) */

static const char *const kind_name[STRIDE_JOINTS_PER_LEG] = {
    "hip yaw", "hip roll", "hip pitch", "knee", "ankle pitch", "ankle roll"
};
static const int kind_axis[STRIDE_JOINTS_PER_LEG] = { 2, 0, 1, 1, 1, 0 };

static int near_rel(double a, double b)
{
    return fabs(a - b) <= RG_TOL_REL * fmax(1.0, fmax(fabs(a), fabs(b)));
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int is_zero3(const double v[3], double tol)
{
    return fabs(v[0]) <= tol && fabs(v[1]) <= tol && fabs(v[2]) <= tol;
}

/* Mirrored in y: a = (b.x, -b.y, b.z) within tol. */
static int mirrored3(const double a[3], const double b[3], double tol)
{
    return fabs(a[0] - b[0]) <= tol && fabs(a[1] + b[1]) <= tol && fabs(a[2] - b[2]) <= tol;
}

typedef struct {
    const rg_urdf_t *u;
    const char *path;
    int chain[STRIDE_NUM_LEGS][STRIDE_JOINTS_PER_LEG]; /* joint indices, left leg first */
    int foot[STRIDE_NUM_LEGS];                         /* foot link indices */
    int skip[RG_MAX_JOINTS];                           /* fixed joints to massless frames */
} tree_t;

/* The joints whose parent is link li, but skipped ones: their count, the first two in *a, *b. */
static unsigned child_joints(const tree_t *t, int li, int *a, int *b)
{
    const rg_urdf_t *u = t->u;
    unsigned n = 0;
    for (unsigned j = 0; j < u->n_joints; j++) {
        if (u->joint[j].parent != li || t->skip[j]) continue;
        if (n == 0u) *a = (int)j;
        else if (n == 1u) *b = (int)j;
        n++;
    }
    return n;
}

static int massless(const rg_link_t *l)
{
    return !l->has_inertial || fabs(l->mass_kg) <= 0.0;
}

/* The number of joints (skipped ones included) whose parent is link li. */
static unsigned all_child_joints(const rg_urdf_t *u, int li)
{
    unsigned n = 0;
    for (unsigned j = 0; j < u->n_joints; j++) n += u->joint[j].parent == li;
    return n;
}

static int has_parent(const rg_urdf_t *u, int li)
{
    for (unsigned j = 0; j < u->n_joints; j++) {
        if (u->joint[j].child == li) return 1;
    }
    return 0;
}

static int find_tree(tree_t *t, int *root_out)
{
    const rg_urdf_t *u = t->u;
    int base = -1; /* a fixed joint from a massless root to the body */
    for (unsigned j = 0; j < u->n_joints; j++) {
        const rg_joint_t *jt = &u->joint[j];
        if (strcmp(jt->type, "fixed") == 0) {
            const rg_link_t *c = &u->link[jt->child], *p = &u->link[jt->parent];
            if (massless(c) && all_child_joints(u, jt->child) == 0u) {
                t->skip[j] = 1; /* a massless frame: left out */
                continue;
            }
            if (massless(p) && !has_parent(u, jt->parent) && all_child_joints(u, jt->parent) == 1u) {
                base = (int)j;
                continue;
            }
            return rg_error(t->path, "joint %s: fixed, carrying link %s%s: merge it into its "
                            "parent's <inertial> (the table has one rigid body per joint; only "
                            "massless frames may hang from fixed joints)", jt->name, c->name,
                            all_child_joints(u, jt->child) ? " and links below it" : " with a mass");
        }
        if (strcmp(jt->type, "revolute") != 0) {
            return rg_error(t->path, "joint %s: type %s: the table holds the 12 revolute leg joints "
                            "only (lock other joints, or make them fixed)", jt->name, jt->type);
        }
    }
    int root = -1;
    for (unsigned l = 0; l < u->n_links; l++) {
        int parented = 0;
        for (unsigned j = 0; j < u->n_joints; j++) {
            if (u->joint[j].child == (int)l) {
                if (parented) {
                    return rg_error(t->path, "link %s: child of two joints", u->link[l].name);
                }
                parented = 1;
            }
        }
        if (parented) continue;
        if (root >= 0) {
            return rg_error(t->path, "links %s and %s both have no parent joint: the robot must be "
                            "one tree (a joint missing?)", u->link[root].name, u->link[l].name);
        }
        root = (int)l;
    }
    if (root < 0) return rg_error(t->path, "no root link (the joints form a loop)");
    if (base >= 0) root = u->joint[base].child; /* the massless root's only child is the body */
    int hip[2] = { -1, -1 };
    unsigned nh = child_joints(t, root, &hip[0], &hip[1]);
    if (nh != 2u) {
        return rg_error(t->path, "root link %s carries %u joints, wants 2 (the two hip yaw joints)",
                        u->link[root].name, nh);
    }
    /* the left leg's hip is at y > 0 */
    if (u->joint[hip[0]].xyz_m[1] < u->joint[hip[1]].xyz_m[1]) {
        int s = hip[0];
        hip[0] = hip[1];
        hip[1] = s;
    }
    if (!(u->joint[hip[0]].xyz_m[1] > 0.0 && u->joint[hip[1]].xyz_m[1] < 0.0)) {
        return rg_error(t->path, "joints %s and %s: the hips must sit either side of the root "
                        "link's origin (y > 0 left, y < 0 right)", u->joint[hip[0]].name,
                        u->joint[hip[1]].name);
    }
    for (unsigned leg = 0; leg < STRIDE_NUM_LEGS; leg++) {
        int j = hip[leg];
        unsigned k = 0;
        char names[STRIDE_JOINTS_PER_LEG * RG_NAME_MAX + 16] = "";
        for (;;) {
            if (k < STRIDE_JOINTS_PER_LEG) {
                t->chain[leg][k] = j;
                if (k) strcat(names, ", ");
                strcat(names, u->joint[j].name);
            }
            k++;
            int a = -1, b = -1;
            int child = u->joint[j].child;
            unsigned n = child_joints(t, child, &a, &b);
            if (n > 1u) {
                return rg_error(t->path, "link %s carries joints %s and %s: a leg is one chain "
                                "of 6 joints", u->link[child].name, u->joint[a].name,
                                u->joint[b].name);
            }
            if (n == 0u) {
                t->foot[leg] = child;
                break;
            }
            j = a;
        }
        if (k != STRIDE_JOINTS_PER_LEG) {
            return rg_error(t->path, "the %s leg (from joint %s) has %u joints (%s%s), wants 6: "
                            "hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll",
                            leg ? "right" : "left", u->joint[hip[leg]].name, k, names,
                            k > STRIDE_JOINTS_PER_LEG ? ", ..." : "");
        }
    }
    /* every link is the body, a leg link or a frame: none hangs apart (a loop of joints) */
    for (unsigned l = 0; l < u->n_links; l++) {
        int used = (int)l == root || (base >= 0 && u->joint[base].parent == (int)l);
        for (unsigned j = 0; j < u->n_joints && !used; j++) {
            used = u->joint[j].child == (int)l && t->skip[j] && u->joint[j].parent != (int)l;
        }
        for (unsigned leg = 0; leg < STRIDE_NUM_LEGS && !used; leg++) {
            for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG && !used; k++) {
                used = u->joint[t->chain[leg][k]].child == (int)l;
            }
        }
        if (!used) {
            return rg_error(t->path, "link %s: not connected to the root link %s (a loop of joints?)",
                            u->link[l].name, u->link[root].name);
        }
    }
    *root_out = root;
    return 0;
}

static int check_joint(const tree_t *t, unsigned leg, unsigned k)
{
    const rg_joint_t *j = &t->u->joint[t->chain[leg][k]];
    const rg_joint_t *prev = k ? &t->u->joint[t->chain[leg][k - 1u]] : NULL;
    double want[3] = { 0.0, 0.0, 0.0 };
    want[kind_axis[k]] = 1.0;
    if (!(fabs(norm3(j->axis) - 1.0) <= RG_TOL_REL && fabs(j->axis[0] - want[0]) <= 1e-6 &&
          fabs(j->axis[1] - want[1]) <= 1e-6 && fabs(j->axis[2] - want[2]) <= 1e-6)) {
        return rg_error(t->path, "joint %s (the %s leg's %s, joint %u from the hip): axis (%g %g %g), "
                        "wants (%g %g %g): a leg's joints are hip yaw (z), hip roll (x), hip pitch "
                        "(y), knee (y), ankle pitch (y), ankle roll (x), each about the positive axis",
                        j->name, leg ? "right" : "left", kind_name[k], k + 1u, j->axis[0],
                        j->axis[1], j->axis[2], want[0], want[1], want[2]);
    }
    if (!is_zero3(j->rpy_rad, 1e-9)) {
        return rg_error(t->path, "joint %s: origin rpy (%g %g %g) is not zero: every link frame "
                        "must be aligned with the pelvis at the zero pose", j->name, j->rpy_rad[0],
                        j->rpy_rad[1], j->rpy_rad[2]);
    }
    const double *o = j->xyz_m;
    if ((k == ROBOT_HIP_ROLL || k == ROBOT_HIP_PITCH) && !is_zero3(o, RG_TOL_M)) {
        return rg_error(t->path, "joint %s: the hip axes do not intersect: its origin is %g m from "
                        "joint %s's (tolerance %g m); the closed-form IK needs the hip yaw, roll and "
                        "pitch axes to meet at one point", j->name, norm3(o), prev->name, RG_TOL_M);
    }
    if (k == ROBOT_ANKLE_ROLL && !is_zero3(o, RG_TOL_M)) {
        return rg_error(t->path, "joint %s: the ankle axes do not intersect: its origin is %g m from "
                        "joint %s's (tolerance %g m); the closed-form IK needs the ankle pitch and "
                        "roll axes to meet at one point", j->name, norm3(o), prev->name, RG_TOL_M);
    }
    if ((k == ROBOT_KNEE || k == ROBOT_ANKLE_PITCH) &&
        !(fabs(o[0]) <= RG_TOL_M && fabs(o[1]) <= RG_TOL_M && o[2] < -RG_TOL_M)) {
        return rg_error(t->path, "joint %s: origin (%g %g %g): the %s must sit straight below joint "
                        "%s at the zero pose (x = y = 0, z < 0)", j->name, o[0], o[1], o[2],
                        kind_name[k], prev->name);
    }
    if (!j->has_limit) return rg_error(t->path, "joint %s: no <limit>", j->name);
    static const char *const lim_name[4] = { "lower", "upper", "effort", "velocity" };
    const double lim[4] = { j->lower_rad, j->upper_rad, j->effort_Nm, j->velocity_rad_s };
    for (unsigned i = 0; i < 4u; i++) {
        if (isnan(lim[i])) return rg_error(t->path, "joint %s: <limit> has no %s", j->name, lim_name[i]);
    }
    if (!(j->lower_rad < j->upper_rad)) {
        return rg_error(t->path, "joint %s: limit lower %g is not below upper %g", j->name,
                        j->lower_rad, j->upper_rad);
    }
    if (!(j->effort_Nm > 0.0) || !(j->velocity_rad_s > 0.0)) {
        return rg_error(t->path, "joint %s: limit effort %g and velocity %g must be > 0", j->name,
                        j->effort_Nm, j->velocity_rad_s);
    }
    return 0;
}

static int check_link(const tree_t *t, int li)
{
    const rg_link_t *l = &t->u->link[li];
    if (!l->has_inertial) return rg_error(t->path, "link %s: no <inertial>", l->name);
    if (!(l->mass_kg > 0.0)) return rg_error(t->path, "link %s: mass %g kg is not > 0", l->name, l->mass_kg);
    if (!is_zero3(l->com_rpy_rad, 1e-9)) {
        return rg_error(t->path, "link %s: the inertial origin is rotated (rpy %g %g %g): give the "
                        "inertia in the link frame", l->name, l->com_rpy_rad[0], l->com_rpy_rad[1],
                        l->com_rpy_rad[2]);
    }
    const double ixx = l->inertia[0], iyy = l->inertia[3], izz = l->inertia[5];
    if (!(ixx > 0.0 && iyy > 0.0 && izz > 0.0)) {
        return rg_error(t->path, "link %s: inertia ixx %g iyy %g izz %g: each must be > 0", l->name,
                        ixx, iyy, izz);
    }
    const double imax = fmax(ixx, fmax(iyy, izz));
    if (fabs(l->inertia[1]) > RG_TOL_REL * imax || fabs(l->inertia[2]) > RG_TOL_REL * imax ||
        fabs(l->inertia[4]) > RG_TOL_REL * imax) {
        return rg_error(t->path, "link %s: products of inertia ixy %g ixz %g iyz %g: the table holds "
                        "principal inertias about the link frame's axes", l->name, l->inertia[1],
                        l->inertia[2], l->inertia[4]);
    }
    const double slack = RG_TOL_REL * imax;
    if (ixx > iyy + izz + slack || iyy > ixx + izz + slack || izz > ixx + iyy + slack) {
        return rg_error(t->path, "link %s: inertia ixx %g iyy %g izz %g breaks the triangle "
                        "inequality (each at most the sum of the other two): no real body has it",
                        l->name, ixx, iyy, izz);
    }
    if (!l->has_box) {
        return rg_error(t->path, "link %s: no <box> in <collision> or <visual> (the simulator's "
                        "body and the foot's sole)", l->name);
    }
    if (!(l->box_m[0] > 0.0 && l->box_m[1] > 0.0 && l->box_m[2] > 0.0)) {
        return rg_error(t->path, "link %s: box size %g %g %g: each must be > 0", l->name,
                        l->box_m[0], l->box_m[1], l->box_m[2]);
    }
    if (!is_zero3(l->box_rpy_rad, 1e-9)) {
        return rg_error(t->path, "link %s: the box is rotated (rpy %g %g %g)", l->name,
                        l->box_rpy_rad[0], l->box_rpy_rad[1], l->box_rpy_rad[2]);
    }
    for (int i = 0; i < 3; i++) {
        if (fabs(l->box_xyz_m[i] - l->com_m[i]) > RG_TOL_M) {
            return rg_error(t->path, "link %s: the box centre (%g %g %g) is not the COM (%g %g %g): "
                            "the table's box is centred on the COM", l->name, l->box_xyz_m[0],
                            l->box_xyz_m[1], l->box_xyz_m[2], l->com_m[0], l->com_m[1], l->com_m[2]);
        }
    }
    return 0;
}

static int check_mirror(const tree_t *t, unsigned k)
{
    const rg_joint_t *jl = &t->u->joint[t->chain[0][k]], *jr = &t->u->joint[t->chain[1][k]];
    if (!mirrored3(jr->xyz_m, jl->xyz_m, RG_TOL_M)) {
        return rg_error(t->path, "joint %s: not the mirror of %s: origin (%g %g %g) against "
                        "(%g %g %g) (tolerance %g m)", jr->name, jl->name, jr->xyz_m[0],
                        jr->xyz_m[1], jr->xyz_m[2], jl->xyz_m[0], jl->xyz_m[1], jl->xyz_m[2], RG_TOL_M);
    }
    /* yaw and roll turn the other way in the mirror: right [lo, hi] = left [-hi, -lo] */
    const int flip = (k == ROBOT_HIP_YAW || k == ROBOT_HIP_ROLL || k == ROBOT_ANKLE_ROLL);
    const double lo = flip ? -jl->upper_rad : jl->lower_rad, hi = flip ? -jl->lower_rad : jl->upper_rad;
    if (!near_rel(jr->lower_rad, lo) || !near_rel(jr->upper_rad, hi) ||
        !near_rel(jr->effort_Nm, jl->effort_Nm) || !near_rel(jr->velocity_rad_s, jl->velocity_rad_s)) {
        return rg_error(t->path, "joint %s: not the mirror of %s: limits %g..%g rad, %g Nm, %g rad/s "
                        "against %g..%g rad%s, %g Nm, %g rad/s", jr->name, jl->name, jr->lower_rad,
                        jr->upper_rad, jr->effort_Nm, jr->velocity_rad_s, lo, hi,
                        flip ? " (mirrored)" : "", jl->effort_Nm, jl->velocity_rad_s);
    }
    const rg_link_t *ll = &t->u->link[jl->child], *lr = &t->u->link[jr->child];
    int ok = near_rel(lr->mass_kg, ll->mass_kg) && mirrored3(lr->com_m, ll->com_m, RG_TOL_M) &&
             mirrored3(lr->box_xyz_m, ll->box_xyz_m, RG_TOL_M);
    for (int i = 0; i < 6; i++) ok = ok && near_rel(lr->inertia[i], ll->inertia[i]);
    for (int i = 0; i < 3; i++) ok = ok && fabs(lr->box_m[i] - ll->box_m[i]) <= RG_TOL_M;
    if (!ok) {
        return rg_error(t->path, "link %s: not the mirror of %s (mass %g against %g kg, COM "
                        "(%g %g %g) against (%g %g %g), or its inertia or box differ)", lr->name,
                        ll->name, lr->mass_kg, ll->mass_kg, lr->com_m[0], lr->com_m[1],
                        lr->com_m[2], ll->com_m[0], ll->com_m[1], ll->com_m[2]);
    }
    return 0;
}

static void fill_link(robot_link_t *o, const rg_link_t *l, char *name_store)
{
    const char *nm = l->name;
    if (strncmp(nm, "l_", 2) == 0) nm += 2;
    else if (strncmp(nm, "left_", 5) == 0) nm += 5;
    memcpy(name_store, nm, strlen(nm) + 1u);
    o->name = name_store;
    o->mass_kg = l->mass_kg;
    for (int i = 0; i < 3; i++) {
        o->com_m[i] = l->com_m[i];
        o->box_m[i] = l->box_m[i];
    }
    o->inertia_kgm2[0] = l->inertia[0];
    o->inertia_kgm2[1] = l->inertia[3];
    o->inertia_kgm2[2] = l->inertia[5];
}

/* The drives against the joints and each other. */
static int check_drives(const tree_t *t, const rg_drives_t *d, const char *dpath, robot_t *r)
{
    for (unsigned i = 0; i < d->n_drives; i++) {
        unsigned j = 0;
        while (j < STRIDE_NUM_JOINTS && strcmp(r->joint[j].name, d->drive[i].joint) != 0) j++;
        if (j == STRIDE_NUM_JOINTS) {
            return rg_error(dpath, "line %u: drive %s: %s has no leg joint of that name",
                            d->drive[i].line, d->drive[i].joint, t->path);
        }
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        robot_joint_t *jt = &r->joint[j];
        unsigned i = 0;
        while (i < d->n_drives && strcmp(d->drive[i].joint, jt->name) != 0) i++;
        if (i == d->n_drives) return rg_error(dpath, "joint %s: no drive in the drive map", jt->name);
        const rg_drive_t *dr = &d->drive[i];
        jt->drive = dr->drive;
        jt->kp_Nm_per_rad = dr->kp_Nm_per_rad;
        jt->kd_Nms_per_rad = dr->kd_Nms_per_rad;
        /* the joint's range, speed and torque must be encodable at the drive */
        const robot_drive_t *p = &dr->drive;
        const double g = p->gear_ratio, s = (double)p->direction;
        const double pa = (jt->q_min_rad - p->zero_offset_rad) * g * s;
        const double pb = (jt->q_max_rad - p->zero_offset_rad) * g * s;
        if (fmin(pa, pb) < p->p_min_rad || fmax(pa, pb) > p->p_max_rad) {
            return rg_error(dpath, "line %u: drive %s: the joint's limits %g..%g rad are %g..%g rad at "
                            "the drive, outside its p range %g..%g", dr->line, jt->name, jt->q_min_rad,
                            jt->q_max_rad, fmin(pa, pb), fmax(pa, pb), p->p_min_rad, p->p_max_rad);
        }
        if (jt->qd_max_rad_s * g > fmin(-p->v_min_rad_s, p->v_max_rad_s)) {
            return rg_error(dpath, "line %u: drive %s: the joint's %g rad/s is %g rad/s at the drive, "
                            "outside its v range %g..%g", dr->line, jt->name, jt->qd_max_rad_s,
                            jt->qd_max_rad_s * g, p->v_min_rad_s, p->v_max_rad_s);
        }
        if (jt->tau_max_Nm / g > fmin(-p->t_min_Nm, p->t_max_Nm)) {
            return rg_error(dpath, "line %u: drive %s: the joint's %g Nm is %g Nm at the drive, "
                            "outside its t range %g..%g", dr->line, jt->name, jt->tau_max_Nm,
                            jt->tau_max_Nm / g, p->t_min_Nm, p->t_max_Nm);
        }
    }
    /* no motor id twice on a bus, no arbitration id twice on a bus */
    for (unsigned a = 0; a < STRIDE_NUM_JOINTS; a++) {
        const robot_drive_t *da = &r->joint[a].drive;
        for (unsigned b = a + 1u; b < STRIDE_NUM_JOINTS; b++) {
            const robot_drive_t *db = &r->joint[b].drive;
            if (da->bus != db->bus) continue;
            if (da->motor_id == db->motor_id) {
                return rg_error(dpath, "drives %s and %s: both motor id %u on bus %u", r->joint[a].name,
                                r->joint[b].name, da->motor_id, da->bus);
            }
            const unsigned ia[2] = { da->cmd_id, da->reply_id }, ib[2] = { db->cmd_id, db->reply_id };
            for (int x = 0; x < 2; x++) {
                for (int y = 0; y < 2; y++) {
                    if (ia[x] == ib[y]) {
                        return rg_error(dpath, "drives %s and %s: both use id 0x%03X on bus %u",
                                        r->joint[a].name, r->joint[b].name, ia[x], da->bus);
                    }
                }
            }
        }
        const unsigned imu_bus[2] = { r->imu.quat_bus, r->imu.rate_bus };
        const unsigned imu_id[2] = { r->imu.quat_id, r->imu.rate_id };
        for (int x = 0; x < 2; x++) {
            if (imu_bus[x] == da->bus && (imu_id[x] == da->cmd_id || imu_id[x] == da->reply_id)) {
                return rg_error(dpath, "drive %s and the IMU: both use id 0x%03X on bus %u",
                                r->joint[a].name, imu_id[x], da->bus);
            }
        }
    }
    return 0;
}

static int check_busload(const rg_drives_t *d, const char *dpath, const robot_t *r)
{
    busload_layout_t l;
    busload_result_t res;
    int err = busload_layout_from_robot(r, &l);
    if (err) return rg_error(dpath, "the bus layout is not valid (%d)", err);
    err = busload_compute(&l, d->rate_hz, d->bitrate_bps, &res);
    if (err == -EINVAL) return rg_error(dpath, "the bus load cannot be computed (rate, bitrate)");
    if (err == 0) return 0;
    for (uint32_t b = 0; b < res.n_buses; b++) {
        if (res.bus[b].ok) continue;
        char msg[BUSLOAD_MSG_MAX], joints[STRIDE_NUM_JOINTS * (RG_NAME_MAX + 2u)] = "";
        busload_message(&res, b, msg, sizeof msg);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
            if (r->joint[j].drive.bus != b) continue;
            if (joints[0]) strcat(joints, ", ");
            strcat(joints, r->joint[j].name);
        }
        return rg_error(dpath, "bus %u over %.0f%% (joints %s): %s", (unsigned)b,
                        100.0 * BUSLOAD_LIMIT, joints[0] ? joints : "none", msg);
    }
    return rg_error(dpath, "a bus is over its load limit");
}

int rg_build(const rg_urdf_t *u, const char *urdf_path, const rg_drives_t *d,
             const char *drives_path, rg_table_t *t)
{
    tree_t tr;
    memset(&tr, 0, sizeof tr);
    tr.u = u;
    tr.path = urdf_path;
    int root = -1;
    int err = find_tree(&tr, &root);
    if (err) return err;
    for (unsigned leg = 0; leg < STRIDE_NUM_LEGS; leg++) {
        for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
            err = check_joint(&tr, leg, k);
            if (!err) err = check_link(&tr, u->joint[tr.chain[leg][k]].child);
            if (err) return err;
        }
    }
    err = check_link(&tr, root);
    if (err) return err;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        err = check_mirror(&tr, k);
        if (err) return err;
    }

    memset(t, 0, sizeof *t);
    robot_t *r = &t->robot;
    const rg_joint_t *hl = &u->joint[tr.chain[0][ROBOT_HIP_YAW]], *hr = &u->joint[tr.chain[1][ROBOT_HIP_YAW]];
    const rg_link_t *foot = &u->link[tr.foot[0]];
    r->pelvis_width_m = hl->xyz_m[1] - hr->xyz_m[1];
    r->thigh_m = -u->joint[tr.chain[0][ROBOT_KNEE]].xyz_m[2];
    r->shank_m = -u->joint[tr.chain[0][ROBOT_ANKLE_PITCH]].xyz_m[2];
    r->ankle_to_sole_m = -(foot->box_xyz_m[2] - 0.5 * foot->box_m[2]);
    if (!(r->ankle_to_sole_m > RG_TOL_M)) {
        return rg_error(urdf_path, "link %s: the bottom of its box (the sole) is %g m above the ankle: "
                        "the sole must be below it", foot->name, -r->ankle_to_sole_m);
    }
    r->foot_length_m = foot->box_m[0];
    r->foot_width_m = foot->box_m[1];
    for (int i = 0; i < 3; i++) {
        r->hip_offset_m[0][i] = hl->xyz_m[i];
        r->hip_offset_m[1][i] = hr->xyz_m[i];
    }
    r->sole_offset_m[0] = foot->box_xyz_m[0];
    r->sole_offset_m[1] = foot->box_xyz_m[1];

    fill_link(&r->body, &u->link[root], t->link_name[0]);
    double mass = r->body.mass_kg;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        fill_link(&r->leg[k], &u->link[u->joint[tr.chain[0][k]].child], t->link_name[k + 1u]);
        mass += 2.0 * r->leg[k].mass_kg;
    }
    for (unsigned leg = 0; leg < STRIDE_NUM_LEGS; leg++) {
        for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
            const unsigned gi = leg * STRIDE_JOINTS_PER_LEG + k;
            const rg_joint_t *j = &u->joint[tr.chain[leg][k]];
            robot_joint_t *o = &r->joint[gi];
            memcpy(t->joint_name[gi], j->name, strlen(j->name) + 1u);
            o->name = t->joint_name[gi];
            o->axis[kind_axis[k]] = 1.0;
            o->q_min_rad = j->lower_rad;
            o->q_max_rad = j->upper_rad;
            o->qd_max_rad_s = j->velocity_rad_s;
            o->tau_max_Nm = j->effort_Nm;
        }
    }
    r->imu = d->imu;
    err = check_drives(&tr, d, drives_path, r);
    if (!err) err = check_busload(d, drives_path, r);
    if (err) return err;
    if (d->has_posture) {
        r->stand_pelvis_z_m = d->stand_pelvis_z_m;
        r->stand_com_z_m = d->stand_com_z_m;
        r->stand_foot_y_m = d->stand_foot_y_m;
        r->stand_knee_rad = d->stand_knee_rad;
        r->max_hip_ankle_m = d->max_hip_ankle_m;
    } else {
        posture_t p;
        err = posture_from_geometry(r, &p);
        if (err == -ERANGE) {
            /* the same posture without the joint limits, to name what is out of them */
            robot_t wide = *r;
            for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
                wide.joint[j].q_min_rad = -10.0;
                wide.joint[j].q_max_rad = 10.0;
            }
            if (posture_from_geometry(&wide, &p) != 0) {
                return rg_error(urdf_path, "posture: the longest step (%g m, posture.h) does not fit "
                                "in the leg's reach (%g m) at the walking height",
                                posture_max_step_m(r), POSTURE_REACH_RATIO * (r->thigh_m + r->shank_m));
            }
            double q[STRIDE_NUM_JOINTS];
            posture_joint_angles(&p, q);
            unsigned j = 0;
            while (j + 1u < STRIDE_NUM_JOINTS && q[j] >= r->joint[j].q_min_rad &&
                   q[j] <= r->joint[j].q_max_rad)
                j++;
            return rg_error(urdf_path, "joint %s: the walking posture of this geometry (posture.h) "
                            "needs %g rad, outside its limits %g..%g", r->joint[j].name, q[j],
                            r->joint[j].q_min_rad, r->joint[j].q_max_rad);
        }
        if (err) {
            return rg_error(urdf_path, "posture: the geometry gives no walking posture (lengths not "
                            "positive, or the left hip not at +y)");
        }
        r->stand_pelvis_z_m = p.pelvis_z_m;
        r->stand_com_z_m = p.com_z_m;
        r->stand_foot_y_m = p.foot_y_m;
        r->stand_knee_rad = p.knee_rad;
        r->max_hip_ankle_m = p.max_hip_ankle_m;
    }
    if (!(r->max_hip_ankle_m < r->thigh_m + r->shank_m)) {
        return rg_error(drives_path, "posture: max_hip_ankle_m %g must be below thigh + shank = %g m "
                        "(the stretched knee is singular)", r->max_hip_ankle_m, r->thigh_m + r->shank_m);
    }
    r->tilt_limit_rad = d->tilt_limit_rad;
    r->damping_kd_Nms_per_rad = d->damping_kd_Nms_per_rad;
    r->total_mass_kg = mass;
    return 0;
}
