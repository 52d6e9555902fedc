/* urdf.c — chain → URDF text. See urdf.h. */
#include "urdf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void fs_urdf_rpy(const double r[9], double rpy[3])
{
    double cp = sqrt(r[0] * r[0] + r[3] * r[3]);
    rpy[1] = atan2(-r[6], cp);
    if (cp > 1e-12) {
        rpy[0] = atan2(r[7], r[8]);
        rpy[2] = atan2(r[3], r[0]);
    } else { /* gimbal lock: put the whole rotation about x into roll */
        rpy[0] = atan2(-r[5], r[4]);
        rpy[2] = 0.0;
    }
}

/* A float as text without losing a bit, and without "-0". */
static void num(FILE *f, double v)
{
    if (v == 0.0)
        v = 0.0;
    fprintf(f, "%.17g", v);
}

static void triple(FILE *f, const char *attr, const double v[3])
{
    fprintf(f, " %s=\"", attr);
    for (int i = 0; i < 3; i++) {
        if (i)
            fputc(' ', f);
        num(f, v[i]);
    }
    fputc('"', f);
}

static void link_name(FILE *f, const fs_urdf_opts *o, int i)
{
    if (i < 0)
        fputs(o->base_link ? o->base_link : "base", f);
    else if (o->link_names)
        fputs(o->link_names[i], f);
    else
        fprintf(f, "link%d", i + 1);
}

static void inertial(FILE *f, double mass, const double com[3], const double I[9])
{
    const double zero[3] = {0, 0, 0};
    fprintf(f, "    <inertial>\n      <origin");
    triple(f, "xyz", com);
    triple(f, "rpy", zero);
    fprintf(f, "/>\n      <mass value=\"");
    num(f, mass);
    fprintf(f, "\"/>\n      <inertia");
    /* URDF takes the tensor's elements; chain.h stores the tensor, whose
     * off-diagonals are already −∫xy dm (Craig's convention). */
    const char *nm[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    const int at[6] = {0, 1, 2, 4, 5, 8};
    for (int k = 0; k < 6; k++) {
        fprintf(f, " %s=\"", nm[k]);
        num(f, I[at[k]]);
        fputc('"', f);
    }
    fprintf(f, "/>\n    </inertial>\n");
}

/* One joint of the moving-base prefix: parent → child about/along axis. */
static void base_joint(FILE *f, const char *base, const char *name, const char *type,
                       const char *parent, const char *child, const char *axis)
{
    fprintf(f, "  <link name=\"%s_%s\"/>\n", base, child);
    fprintf(f, "  <joint name=\"%s_%s\" type=\"%s\">\n", base, name, type);
    if (!strcmp(parent, "world"))
        fprintf(f, "    <parent link=\"world\"/>\n");
    else
        fprintf(f, "    <parent link=\"%s_%s\"/>\n", base, parent);
    fprintf(f,
            "    <child link=\"%s_%s\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n"
            "    <axis xyz=\"%s\"/>\n"
            "    <limit lower=\"-1e3\" upper=\"1e3\" effort=\"1e9\" velocity=\"1e3\"/>\n"
            "  </joint>\n",
            base, child, axis);
}

int fs_urdf_write(FILE *f, const fs_chain *chain, const fs_urdf_opts *o)
{
    fs_chain c = *chain;
    if (fs_chain_finalize(&c) < 0 || !o->robot)
        return -1;
    fprintf(f, "<?xml version=\"1.0\"?>\n");
    if (o->comment)
        fprintf(f, "<!--\n%s\n-->\n", o->comment);
    fprintf(f, "<robot name=\"%s\">\n", o->robot);
    if (o->min_inertia > 0) {
        fprintf(f, "  <mujoco>\n    <compiler boundmass=\"");
        num(f, o->min_inertia);
        fprintf(f, "\" boundinertia=\"");
        num(f, o->min_inertia);
        fprintf(f, "\" fusestatic=\"true\" discardvisual=\"true\"/>\n  </mujoco>\n");
    }
    int tilted = 0;
    for (int i = 0; i < 3; i++)
        tilted |= o->base_xyz[i] != 0.0 || o->base_rpy[i] != 0.0;
    const char *bname = o->base_link ? o->base_link : "base";
    if (o->base_joints) {
        /* world → z → pitch → roll; the last link of the prefix is frame 0. */
        fprintf(f, "  <link name=\"world\"/>\n");
        base_joint(f, bname, "z", "prismatic", "world", "zlink", "0 0 1");
        base_joint(f, bname, "pitch", "revolute", "zlink", "pitchlink", "0 1 0");
        fprintf(f,
                "  <joint name=\"%s_roll\" type=\"revolute\">\n"
                "    <parent link=\"%s_pitchlink\"/>\n    <child link=\"%s\"/>\n"
                "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"1 0 0\"/>\n"
                "    <limit lower=\"-1e3\" upper=\"1e3\" effort=\"1e9\" velocity=\"1e3\"/>\n"
                "  </joint>\n",
                bname, bname, bname);
    } else if (tilted) {
        fprintf(f, "  <link name=\"world\"/>\n  <joint name=\"world_to_");
        link_name(f, o, -1);
        fprintf(f, "\" type=\"fixed\">\n    <parent link=\"world\"/>\n    <child link=\"");
        link_name(f, o, -1);
        fprintf(f, "\"/>\n    <origin");
        triple(f, "xyz", o->base_xyz);
        triple(f, "rpy", o->base_rpy);
        fprintf(f, "/>\n  </joint>\n");
    }
    fprintf(f, "  <link name=\"");
    link_name(f, o, -1);
    if (o->base_mass > 0) {
        const double zero[3] = {0, 0, 0};
        fprintf(f, "\">\n");
        inertial(f, o->base_mass, zero, o->base_inertia);
        fprintf(f, "  </link>\n");
    } else {
        fprintf(f, "\"/>\n");
    }
    int dof = 0;
    for (int i = 0; i < c.n_links; i++) {
        const fs_link *l = &c.link[i];
        fprintf(f, "  <link name=\"");
        link_name(f, o, i);
        fprintf(f, "\">\n");
        if (l->mass > 0)
            inertial(f, l->mass, l->com, l->inertia);
        fprintf(f, "  </link>\n");

        double r[9], p[3], rpy[3];
        fs_chain_link_transform(l, 0.0, r, p);
        fs_urdf_rpy(r, rpy);
        const char *type = l->type == FS_JOINT_FIXED       ? "fixed"
                           : l->type == FS_JOINT_PRISMATIC ? "prismatic"
                           : (o->lower && o->upper)        ? "revolute"
                                                           : "continuous";
        fprintf(f, "  <joint name=\"");
        if (o->joint_names)
            fputs(o->joint_names[i], f);
        else
            fprintf(f, "joint%d", i + 1);
        fprintf(f, "\" type=\"%s\">\n    <parent link=\"", type);
        link_name(f, o, i - 1);
        fprintf(f, "\"/>\n    <child link=\"");
        link_name(f, o, i);
        fprintf(f, "\"/>\n    <origin");
        triple(f, "xyz", p);
        triple(f, "rpy", rpy);
        fprintf(f, "/>\n");
        if (l->type != FS_JOINT_FIXED) {
            fprintf(f, "    <axis xyz=\"0 0 1\"/>\n");
            if (o->lower && o->upper) {
                fprintf(f, "    <limit lower=\"");
                num(f, o->lower[dof]);
                fprintf(f, "\" upper=\"");
                num(f, o->upper[dof]);
                fprintf(f, "\" effort=\"1e9\" velocity=\"1e3\"/>\n");
            } else if (l->type == FS_JOINT_PRISMATIC) {
                fprintf(f, "    <limit lower=\"-1e3\" upper=\"1e3\" effort=\"1e9\" "
                           "velocity=\"1e3\"/>\n");
            }
            dof++;
        }
        fprintf(f, "  </joint>\n");
    }
    fprintf(f, "</robot>\n");
    return ferror(f) ? -1 : 0;
}

char *fs_urdf_string(const fs_chain *chain, const fs_urdf_opts *opts)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return NULL;
    int rc = fs_urdf_write(f, chain, opts);
    if (fclose(f) != 0 || rc != 0) {
        free(buf);
        return NULL;
    }
    return buf;
}
