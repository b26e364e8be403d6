/* stride — robotgen: reading a URDF (contract in robotgen.h).
 *
 * What is read: <robot name>; every <link name> with <inertial> (<origin xyz rpy>, <mass value>,
 * <inertia ixx ixy ixz iyy iyz izz>) and the first <box size> of its <collision> (or, without
 * one, of its <visual>) with that element's <origin>; every <joint name type> with <origin>,
 * <parent link>, <child link>, <axis xyz> and <limit lower upper effort velocity>. Other elements
 * (materials, meshes, transmissions, gazebo) are not read. Numbers must be numbers: "0.3",
 * "-1e-3"; a word, a missing value or an extra one is refused with the element that holds it.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "robotgen.h"

int rg_error(const char *file, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "robotgen: %s: ", file);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return -EINVAL;
}

/* Reader state: the file's path for messages. */
typedef struct {
    const char *path;
} rd_t;

static int is_elem(const xmlNode *n, const char *name)
{
    return n->type == XML_ELEMENT_NODE && strcmp((const char *)n->name, name) == 0;
}

static const xmlNode *first_child(const xmlNode *n, const char *name)
{
    for (const xmlNode *c = n->children; c; c = c->next) {
        if (is_elem(c, name)) return c;
    }
    return NULL;
}

/* Copy attribute `attr` of n into buf; 1 when present, 0 when absent, -EINVAL when too long. */
static int get_attr(const rd_t *rd, const xmlNode *n, const char *attr, char *buf, size_t cap)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)attr);
    if (!v) return 0;
    size_t len = strlen((const char *)v);
    if (len >= cap) {
        xmlFree(v);
        return rg_error(rd->path, "line %ld: <%s %s=...> is longer than %zu characters",
                        (long)xmlGetLineNo(n), (const char *)n->name, attr, cap - 1u);
    }
    memcpy(buf, v, len + 1u);
    xmlFree(v);
    return 1;
}

/* A name: letters, digits, '_', '-', '.', 1..RG_NAME_MAX-1 characters (it becomes a C string). */
static int get_name(const rd_t *rd, const xmlNode *n, const char *attr, char *buf)
{
    int got = get_attr(rd, n, attr, buf, RG_NAME_MAX);
    if (got < 0) return got;
    if (got == 0 || buf[0] == '\0') {
        return rg_error(rd->path, "line %ld: <%s> has no %s", (long)xmlGetLineNo(n),
                        (const char *)n->name, attr);
    }
    for (const char *c = buf; *c; c++) {
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              *c == '_' || *c == '-' || *c == '.')) {
            return rg_error(rd->path, "line %ld: <%s %s=\"%s\">: a name holds only letters, "
                            "digits, '_', '-' and '.'", (long)xmlGetLineNo(n),
                            (const char *)n->name, attr, buf);
        }
    }
    return 0;
}

/* Exactly n finite numbers separated by blanks from attribute attr. Absent: *present = 0 (when
 * present is not NULL; otherwise absent is an error). */
static int get_nums(const rd_t *rd, const xmlNode *n, const char *attr, double *out, unsigned cnt,
                    int *present)
{
    char buf[256];
    int got = get_attr(rd, n, attr, buf, sizeof buf);
    if (got < 0) return got;
    if (present) *present = got;
    if (got == 0) {
        if (present) return 0;
        return rg_error(rd->path, "line %ld: <%s> has no %s", (long)xmlGetLineNo(n),
                        (const char *)n->name, attr);
    }
    const char *s = buf;
    for (unsigned i = 0; i < cnt; i++) {
        char *end;
        errno = 0;
        double v = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(v)) {
            return rg_error(rd->path, "line %ld: <%s %s=\"%s\">: wants %u number%s",
                            (long)xmlGetLineNo(n), (const char *)n->name, attr, buf, cnt,
                            cnt == 1u ? "" : "s");
        }
        out[i] = v;
        s = end;
    }
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    if (*s != '\0') {
        return rg_error(rd->path, "line %ld: <%s %s=\"%s\">: wants %u number%s", (long)xmlGetLineNo(n),
                        (const char *)n->name, attr, buf, cnt, cnt == 1u ? "" : "s");
    }
    return 0;
}

/* <origin xyz rpy> of n (both default to zero, as URDF says). */
static int get_origin(const rd_t *rd, const xmlNode *n, double xyz[3], double rpy[3])
{
    for (int i = 0; i < 3; i++) xyz[i] = rpy[i] = 0.0;
    const xmlNode *o = first_child(n, "origin");
    if (!o) return 0;
    int present;
    int err = get_nums(rd, o, "xyz", xyz, 3u, &present);
    if (err) return err;
    return get_nums(rd, o, "rpy", rpy, 3u, &present);
}

/* The first <box> of the <collision> or <visual> elements of link node n. */
static int get_box(const rd_t *rd, const xmlNode *n, const char *which, rg_link_t *l)
{
    for (const xmlNode *c = n->children; c; c = c->next) {
        if (!is_elem(c, which)) continue;
        const xmlNode *g = first_child(c, "geometry");
        const xmlNode *b = g ? first_child(g, "box") : NULL;
        if (!b) continue;
        int err = get_nums(rd, b, "size", l->box_m, 3u, NULL);
        if (err) return err;
        err = get_origin(rd, c, l->box_xyz_m, l->box_rpy_rad);
        if (err) return err;
        l->has_box = 1;
        return 0;
    }
    return 0;
}

static int read_link(const rd_t *rd, const xmlNode *n, rg_link_t *l)
{
    memset(l, 0, sizeof *l);
    int err = get_name(rd, n, "name", l->name);
    if (err) return err;
    const xmlNode *in = first_child(n, "inertial");
    if (in) {
        l->has_inertial = 1;
        err = get_origin(rd, in, l->com_m, l->com_rpy_rad);
        if (err) return err;
        const xmlNode *m = first_child(in, "mass");
        if (!m) return rg_error(rd->path, "link %s: <inertial> has no <mass>", l->name);
        err = get_nums(rd, m, "value", &l->mass_kg, 1u, NULL);
        if (err) return err;
        const xmlNode *i = first_child(in, "inertia");
        if (!i) return rg_error(rd->path, "link %s: <inertial> has no <inertia>", l->name);
        static const char *const names[6] = { "ixx", "ixy", "ixz", "iyy", "iyz", "izz" };
        for (unsigned k = 0; k < 6u; k++) {
            err = get_nums(rd, i, names[k], &l->inertia[k], 1u, NULL);
            if (err) return err;
        }
    }
    err = get_box(rd, n, "collision", l);
    if (err || l->has_box) return err;
    return get_box(rd, n, "visual", l);
}

static int link_index(const rg_urdf_t *u, const char *name)
{
    for (unsigned i = 0; i < u->n_links; i++) {
        if (strcmp(u->link[i].name, name) == 0) return (int)i;
    }
    return -1;
}

static int read_joint(const rd_t *rd, const rg_urdf_t *u, const xmlNode *n, rg_joint_t *j)
{
    memset(j, 0, sizeof *j);
    int err = get_name(rd, n, "name", j->name);
    if (err) return err;
    err = get_name(rd, n, "type", j->type);
    if (err) return err;
    err = get_origin(rd, n, j->xyz_m, j->rpy_rad);
    if (err) return err;
    static const char *const ends[2] = { "parent", "child" };
    for (unsigned e = 0; e < 2u; e++) {
        const xmlNode *p = first_child(n, ends[e]);
        char ln[RG_NAME_MAX];
        if (!p) return rg_error(rd->path, "joint %s: no <%s>", j->name, ends[e]);
        err = get_name(rd, p, "link", ln);
        if (err) return err;
        int li = link_index(u, ln);
        if (li < 0) return rg_error(rd->path, "joint %s: %s link %s is not defined", j->name, ends[e], ln);
        if (e == 0u) j->parent = li; else j->child = li;
    }
    j->axis[0] = 1.0;
    j->axis[1] = j->axis[2] = 0.0;
    const xmlNode *a = first_child(n, "axis");
    if (a) {
        err = get_nums(rd, a, "xyz", j->axis, 3u, NULL);
        if (err) return err;
    }
    j->lower_rad = j->upper_rad = j->effort_Nm = j->velocity_rad_s = NAN;
    const xmlNode *lim = first_child(n, "limit");
    if (lim) {
        int present;
        j->has_limit = 1;
        err = get_nums(rd, lim, "lower", &j->lower_rad, 1u, &present);
        if (!err) err = get_nums(rd, lim, "upper", &j->upper_rad, 1u, &present);
        if (!err) err = get_nums(rd, lim, "effort", &j->effort_Nm, 1u, &present);
        if (!err) err = get_nums(rd, lim, "velocity", &j->velocity_rad_s, 1u, &present);
        if (err) return err;
    }
    return 0;
}

int rg_urdf_read(const char *path, rg_urdf_t *u)
{
    rd_t rd = { path };
    FILE *f = fopen(path, "rb");
    if (!f) return rg_error(path, "cannot open the URDF: %s", strerror(errno));
    fclose(f);

    xmlDoc *doc = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    if (!doc) {
        const xmlError *e = xmlGetLastError();
        char msg[200] = "no message";
        if (e && e->message) {
            snprintf(msg, sizeof msg, "%s", e->message);
            size_t len = strlen(msg);
            while (len > 0u && (msg[len - 1u] == '\n' || msg[len - 1u] == ' ')) msg[--len] = '\0';
        }
        return rg_error(path, "not well-formed XML: line %d: %s", e ? e->line : 0, msg);
    }
    int err = 0;
    const xmlNode *root = xmlDocGetRootElement(doc);
    memset(u, 0, sizeof *u);
    if (!root || !is_elem(root, "robot")) {
        err = rg_error(path, "the root element is not <robot>");
        goto out;
    }
    err = get_name(&rd, root, "name", u->robot_name);
    if (err) goto out;
    /* links first: joints name them */
    for (const xmlNode *c = root->children; c; c = c->next) {
        if (!is_elem(c, "link")) continue;
        if (u->n_links >= RG_MAX_LINKS) {
            err = rg_error(path, "more than %u links", RG_MAX_LINKS);
            goto out;
        }
        err = read_link(&rd, c, &u->link[u->n_links]);
        if (err) goto out;
        if (link_index(u, u->link[u->n_links].name) >= 0) {
            err = rg_error(path, "link %s: defined twice", u->link[u->n_links].name);
            goto out;
        }
        u->n_links++;
    }
    for (const xmlNode *c = root->children; c; c = c->next) {
        if (!is_elem(c, "joint")) continue;
        if (u->n_joints >= RG_MAX_JOINTS) {
            err = rg_error(path, "more than %u joints", RG_MAX_JOINTS);
            goto out;
        }
        rg_joint_t *j = &u->joint[u->n_joints];
        err = read_joint(&rd, u, c, j);
        if (err) goto out;
        for (unsigned i = 0; i < u->n_joints; i++) {
            if (strcmp(u->joint[i].name, j->name) == 0) {
                err = rg_error(path, "joint %s: defined twice", j->name);
                goto out;
            }
        }
        u->n_joints++;
    }
out:
    xmlFreeDoc(doc);
    return err;
}
