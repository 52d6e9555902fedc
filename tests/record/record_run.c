/* record_run.c — see record_run.h. */
#include "record_run.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "engine.h"
#include "recorder.h"

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Wait until the instance's step counter reaches target (bounded: 120 s). */
static int wait_steps(fs_engine *e, fs_instance_id id, uint64_t target)
{
    for (int i = 0; i < 120000; i++) {
        fs_instance_info info;
        if (fs_engine_instance_info(e, id, &info) != FS_OK)
            return -1;
        if (info.step >= target)
            return 0;
        sleep_ms(1);
    }
    return -1;
}

int fs_record_run(const char *path, const fs_model *model, const void *params, double dt,
                  double state_hz, int blocks, uint32_t steps_per_block,
                  fs_record_run_command command, void *user, char *err, size_t errlen)
{
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, errlen);
    if (!e)
        return -1;
    fs_recorder *r = NULL;
    void *cmd = calloc(1, model->command_size);
    int rc = -1;
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.dt = dt;
    o.start_paused = 1;
    o.rtf = 0;
    fs_instance_id id;
    fs_recorder_config rcfg;
    fs_recorder_config_default(&rcfg);
    rcfg.queue_bytes = (size_t)256 << 20; /* the whole run fits: nothing is dropped */
    uint32_t rec;
    fs_recording_info info;
    const fs_client_id me = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    if (!cmd || fs_engine_create_instance(e, model, params, &o, &id) != FS_OK) {
        snprintf(err, errlen, "instance not created");
        goto out;
    }
    model->command_neutral(params, cmd);
    r = fs_recorder_create(e, &rcfg, err, errlen);
    if (!r || fs_engine_start(e) != FS_OK)
        goto out;
    if (fs_recorder_start(r, &id, 1, path, state_hz, &rec, NULL, 0, err, errlen) != FS_OK)
        goto out;
    fs_engine_take_control(e, id, me, 0);
    uint64_t seq = 0, target = 0;
    for (int k = 0; k < blocks; k++) {
        command(user, k, cmd);
        if (fs_engine_command(e, id, me, ++seq, cmd, model->command_size) != FS_OK ||
            fs_engine_step(e, id, steps_per_block) != FS_OK ||
            wait_steps(e, id, target += steps_per_block)) {
            snprintf(err, errlen, "block %d did not run", k);
            goto out;
        }
    }
    if (fs_recorder_stop(r, rec, &info) != FS_OK || info.error[0] || info.dropped) {
        snprintf(err, errlen, "recording: %s (%llu dropped)", info.error,
                 (unsigned long long)info.dropped);
        goto out;
    }
    rc = 0;
out:
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    free(cmd);
    return rc;
}
