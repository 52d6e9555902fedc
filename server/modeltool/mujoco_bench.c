/* mujoco_bench.c — load a URDF in MuJoCo from memory, query M and the bias
 * forces, and time mj_step. See mujoco_bench.h. */
#include "mujoco_bench.h"

#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

struct fs_mj {
    mjModel *m;
    mjData *d;
};

fs_mj *fs_mj_load_urdf(const char *urdf, char *err, size_t errlen)
{
    /* mjVFS holds 2000 file slots of 1000-byte names: far too big for a stack. */
    mjVFS *vfs = malloc(sizeof *vfs);
    fs_mj *mj = calloc(1, sizeof *mj);
    if (!vfs || !mj) {
        snprintf(err, errlen, "out of memory");
        free(vfs), free(mj);
        return NULL;
    }
    mj_defaultVFS(vfs);
    const char *name = "fieldsim_model.urdf";
    int len = (int)strlen(urdf);
    if (mj_makeEmptyFileVFS(vfs, name, len) != 0) {
        snprintf(err, errlen, "MuJoCo VFS refused the URDF");
        free(vfs), free(mj);
        return NULL;
    }
    memcpy(vfs->filedata[mj_findFileVFS(vfs, name)], urdf, (size_t)len);
    char merr[1000] = "";
    mj->m = mj_loadXML(name, vfs, merr, sizeof merr);
    mj_deleteVFS(vfs);
    free(vfs);
    if (!mj->m) {
        snprintf(err, errlen, "MuJoCo: %s", merr);
        free(mj);
        return NULL;
    }
    mj->d = mj_makeData(mj->m);
    return mj;
}

void fs_mj_free(fs_mj *mj)
{
    if (!mj)
        return;
    mj_deleteData(mj->d);
    mj_deleteModel(mj->m);
    free(mj);
}

int fs_mj_nv(const fs_mj *mj)
{
    return mj->m->nv;
}

void fs_mj_set_gravity(fs_mj *mj, const double g[3])
{
    for (int i = 0; i < 3; i++)
        mj->m->opt.gravity[i] = g[i];
}

void fs_mj_use_rk4(fs_mj *mj, double timestep)
{
    mj->m->opt.integrator = mjINT_RK4;
    mj->m->opt.timestep = timestep;
}

static void set_state(fs_mj *mj, const double *q, const double *qd)
{
    mj_resetData(mj->m, mj->d);
    for (int i = 0; i < mj->m->nq; i++)
        mj->d->qpos[i] = q[i];
    for (int i = 0; i < mj->m->nv; i++)
        mj->d->qvel[i] = qd ? qd[i] : 0.0;
}

void fs_mj_dynamics(fs_mj *mj, const double *q, const double *qd, double *mass, double *bias)
{
    set_state(mj, q, qd);
    mj_forward(mj->m, mj->d);
    if (mass)
        mj_fullM(mj->m, mass, mj->d->qM);
    if (bias)
        for (int i = 0; i < mj->m->nv; i++)
            bias[i] = mj->d->qfrc_bias[i];
}

void fs_mj_accel(fs_mj *mj, const double *q, const double *qd, const double *tau, double *qdd)
{
    set_state(mj, q, qd);
    for (int i = 0; i < mj->m->nv; i++)
        mj->d->qfrc_applied[i] = tau[i];
    mj_forward(mj->m, mj->d);
    for (int i = 0; i < mj->m->nv; i++)
        qdd[i] = mj->d->qacc[i];
}

static double now_ns(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

double fs_mj_bench(fs_mj *mj, const double *q, const double *qd, const double *tau, long steps,
                   int repeats)
{
    return fs_mj_bench_clock(mj, q, qd, tau, steps, repeats, CLOCK_MONOTONIC);
}

double fs_mj_bench_clock(fs_mj *mj, const double *q, const double *qd, const double *tau,
                         long steps, int repeats, int clock_id)
{
    double best = 1e300;
    for (int r = 0; r < repeats; r++) {
        set_state(mj, q, qd);
        for (int i = 0; i < mj->m->nv; i++)
            mj->d->qfrc_applied[i] = tau ? tau[i] : 0.0;
        double t0 = now_ns((clockid_t)clock_id);
        for (long k = 0; k < steps; k++)
            mj_step(mj->m, mj->d);
        double dt = (now_ns((clockid_t)clock_id) - t0) / (double)steps;
        if (dt < best)
            best = dt;
    }
    return best;
}

void fs_mj_set_joint_spring(fs_mj *mj, int j, double stiffness, double damping, double q_ref)
{
    mj->m->jnt_stiffness[j] = stiffness;
    mj->m->qpos_spring[mj->m->jnt_qposadr[j]] = q_ref;
    mj->m->dof_damping[mj->m->jnt_dofadr[j]] = damping;
}

int fs_mj_joint_range(const fs_mj *mj, int j, double *lo, double *hi)
{
    *lo = mj->m->jnt_range[2 * j];
    *hi = mj->m->jnt_range[2 * j + 1];
    return mj->m->jnt_limited[j];
}

const char *fs_mj_version(void)
{
    static char v[16];
    int n = mj_version();
    snprintf(v, sizeof v, "%d.%d.%d", n / 100, (n / 10) % 10, n % 10);
    return v;
}
