/* record_session.c — see record_session.h. */
#include "record_session.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "forwarder/forwarder.h"
#include "shovel/shovel.h"

const fs_model *fs_test_model(const char *machine)
{
    if (!strcmp(machine, fs_forwarder_model.name))
        return &fs_forwarder_model;
    if (!strcmp(machine, fs_shovel_model.name))
        return &fs_shovel_model;
    return NULL;
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* A joystick deflection on the command's "axis" field. */
static void joystick(const fs_model *m, void *cmd, double t)
{
    for (unsigned i = 0; i < m->n_command_fields; i++) {
        const fs_field *f = &m->command_fields[i];
        if (strcmp(f->name, "axis") != 0)
            continue;
        for (unsigned k = 0; k < f->count; k++) {
            double v = 0.6 * sin(3.0 * t + 1.3 * k);
            memcpy((char *)cmd + f->offset + k * sizeof v, &v, sizeof v);
        }
    }
}

static void *make_params(const fs_model *m, char *err, size_t errlen)
{
    void *p = calloc(1, m->params_size);
    m->params_default(p);
    if (m == &fs_forwarder_model && m->params_set(p, "control", 0, "joystick", err, errlen) != 0)
        return free(p), NULL;
    if (m->params_finalize(p, err, errlen) != 0)
        return free(p), NULL;
    return p;
}

/* Wait until instance id's step counter passes `target` (bounded). */
static void wait_steps(fs_engine *e, fs_instance_id id, uint64_t target)
{
    for (int i = 0; i < 2000; i++) {
        fs_instance_info info;
        if (fs_engine_instance_info(e, id, &info) != FS_OK || info.step >= target)
            return;
        sleep_ms(1);
    }
}

static void drive(fs_engine *e, const fs_model *const *models, const fs_instance_id *ids,
                  void **cmds, fs_client_id client, double *t, int n_cmds, unsigned *sent)
{
    for (int k = 0; k < n_cmds; k++) {
        *t += 0.02;
        for (int i = 0; i < 2; i++) {
            joystick(models[i], cmds[i], *t);
            (void)fs_engine_command(e, ids[i], client, ++*sent, cmds[i], models[i]->command_size);
        }
        sleep_ms(4);
    }
}

int fs_record_session(const char *path, double state_hz, fs_session_result *out, char *err,
                      size_t errlen)
{
    memset(out, 0, sizeof *out);
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 2;
    fs_engine *e = fs_engine_create(&ec, err, errlen);
    if (!e)
        return -1;
    const fs_model *models[2] = {&fs_forwarder_model, &fs_shovel_model};
    void *cmds[2] = {NULL, NULL};
    int rc = -1;
    fs_recorder *r = NULL;
    for (int i = 0; i < 2; i++) {
        void *p = make_params(models[i], err, errlen);
        if (!p)
            goto out;
        fs_instance_options o;
        fs_instance_options_default(&o);
        /* Faster than real time: a longer recording in less wall time; every
         * step recorded, at most real time so that the writer keeps up even
         * under ThreadSanitizer. */
        o.rtf = state_hz == 0 ? 1.0 : 2.0;
        int c = fs_engine_create_instance(e, models[i], p, &o, &out->ids[i]);
        cmds[i] = calloc(1, models[i]->command_size);
        models[i]->command_neutral(p, cmds[i]);
        free(p);
        if (c != FS_OK) {
            snprintf(err, errlen, "create: %s", fs_engine_strerror(c));
            goto out;
        }
    }
    fs_recorder_config rc_cfg;
    fs_recorder_config_default(&rc_cfg);
    /* Every step at 3x real time is ~12 MB/s of raw forwarder states: a
     * queue of seconds, so a writer thread starved on a loaded test machine
     * does not end the recording (that path has its own test). */
    rc_cfg.queue_bytes = (size_t)64 << 20;
    r = fs_recorder_create(e, &rc_cfg, err, errlen);
    if (!r || fs_engine_start(e) != FS_OK)
        goto out;
    sleep_ms(20); /* some steps before recording begins: it need not start at 0 */
    uint32_t rec;
    if (fs_recorder_start(r, out->ids, 2, path, state_hz, &rec, NULL, 0, err, errlen) != FS_OK)
        goto out;

    fs_client_id alice = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    fs_client_id bob = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 2);
    double t = 0;
    for (int i = 0; i < 2; i++)
        fs_engine_take_control(e, out->ids[i], alice, 0);
    drive(e, models, out->ids, cmds, alice, &t, 30, &out->commands_sent);
    for (int i = 0; i < 2; i++) { /* pause, step while paused, command between steps */
        fs_engine_pause(e, out->ids[i]);
    }
    sleep_ms(10);
    for (int i = 0; i < 2; i++) {
        fs_instance_info info;
        fs_engine_instance_info(e, out->ids[i], &info);
        fs_engine_step(e, out->ids[i], 25);
        wait_steps(e, out->ids[i], info.step + 25);
        joystick(models[i], cmds[i], t += 0.5);
        fs_engine_command(e, out->ids[i], alice, ++out->commands_sent, cmds[i],
                          models[i]->command_size);
        /* An instructor's fault between the batches (its first kind, on
         * the second function or drive, at half strength). */
        fs_engine_fault(e, out->ids[i], &(fs_fault){.kind = 0, .target = 1, .value = 0.5});
        fs_engine_step(e, out->ids[i], 10);
        wait_steps(e, out->ids[i], info.step + 35);
    }
    for (int i = 0; i < 2; i++) { /* lease take-over while paused, then on */
        fs_engine_take_control(e, out->ids[i], bob, 1);
        fs_engine_set_rtf(e, out->ids[i], state_hz == 0 ? 0.5 : 3.0);
        fs_engine_resume(e, out->ids[i]);
    }
    drive(e, models, out->ids, cmds, bob, &t, 10, &out->commands_sent);
    for (int i = 0; i < 2; i++) /* cleared while running */
        fs_engine_fault(e, out->ids[i], &(fs_fault){.kind = 0, .target = 1, .clear = 1});
    drive(e, models, out->ids, cmds, bob, &t, 10, &out->commands_sent);
    for (int i = 0; i < 2; i++)
        fs_engine_reset(e, out->ids[i]);
    for (int i = 0; i < 2; i++) /* and one after the reset, on the first function */
        fs_engine_fault(e, out->ids[i], &(fs_fault){.kind = 0, .target = 0, .value = 0.3});
    drive(e, models, out->ids, cmds, bob, &t, 20, &out->commands_sent);
    for (int i = 0; i < 2; i++)
        fs_engine_release_control(e, out->ids[i], bob);
    drive(e, models, out->ids, cmds, alice, &t, 10, &out->commands_sent);
    if (fs_recorder_stop(r, rec, &out->rec) != FS_OK) {
        snprintf(err, errlen, "stop failed");
        goto out;
    }
    if (out->rec.error[0]) {
        snprintf(err, errlen, "recording: %s", out->rec.error);
        goto out;
    }
    rc = 0;
out:
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    for (int i = 0; i < 2; i++)
        free(cmds[i]);
    return rc;
}
