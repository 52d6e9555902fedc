/* replay.c — re-simulation of a recorded instance (see replay.h). */
#include "replay.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mcap_buf.h"
#include "mcap_reader.h"
#include "rec_json.h"

enum { EV_COMMAND, EV_STATE, EV_RESET, EV_FAULT };

typedef struct rp_event {
    int type;
    uint64_t step;
    fs_fault fault; /* EV_FAULT */
    void *command;  /* EV_COMMAND: command_size bytes */
    char *text;     /* EV_STATE: the recorded message, as written */
    size_t text_len;
} rp_event;

struct fs_replay {
    const fs_model *model;
    uint32_t instance;
    double dt;
    uint64_t begin_step;
    void *params, *state0, *begin_state, *begin_command;
    rp_event *ev;
    size_t n_ev, cap_ev;
    int truncated;
};

enum { CH_UNKNOWN, CH_SETUP, CH_COMMAND, CH_STATE, CH_EVENT };

typedef struct load_ctx {
    fs_replay *rp;
    fs_model_lookup lookup;
    uint32_t want; /* 0: the first instance seen */
    uint8_t kind[65536];
    uint32_t inst[65536];
    char err[200];
    /* instance listing */
    uint32_t *ids;
    size_t cap, n;
} load_ctx;

static int on_channel(void *user, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    (void)schema;
    load_ctx *c = user;
    unsigned inst;
    char what[16];
    if (strcmp(enc, "json") != 0 || sscanf(topic, "/fieldsim/%u/%15s", &inst, what) != 2)
        return 0;
    c->inst[id] = inst;
    c->kind[id] = !strcmp(what, "setup")     ? CH_SETUP
                  : !strcmp(what, "command") ? CH_COMMAND
                  : !strcmp(what, "state")   ? CH_STATE
                  : !strcmp(what, "event")   ? CH_EVENT
                                             : CH_UNKNOWN;
    if (c->ids && c->kind[id] == CH_SETUP) {
        for (size_t i = 0; i < c->n; i++)
            if (c->ids[i] == inst)
                return 0;
        if (c->n < c->cap)
            c->ids[c->n] = inst;
        c->n++;
    }
    return 0;
}

static int fail(load_ctx *c, const char *fmt, const char *detail)
{
    snprintf(c->err, sizeof c->err, fmt, detail);
    return -2;
}

static void *blob(json_t *o, const char *key, size_t len)
{
    const char *t = json_string_value(json_object_get(o, key));
    void *b = malloc(len ? len : 1);
    if (!t || !b || fs_rec_b64_decode(t, b, len) != 0) {
        free(b);
        return NULL;
    }
    return b;
}

static int load_setup(load_ctx *c, json_t *o)
{
    fs_replay *rp = c->rp;
    if (rp->model)
        return fail(c, "%s", "the instance was attached twice in one recording");
    const char *machine = json_string_value(json_object_get(o, "machine"));
    const fs_model *m = machine ? c->lookup(machine) : NULL;
    if (!m)
        return fail(c, "machine \"%s\" is not built into this program", machine ? machine : "?");
    if ((size_t)json_integer_value(json_object_get(o, "params_size")) != m->params_size ||
        (size_t)json_integer_value(json_object_get(o, "state_size")) != m->state_size ||
        (size_t)json_integer_value(json_object_get(o, "command_size")) != m->command_size)
        return fail(c,
                    "the %s model of this build has other params/state/command layouts "
                    "than the recording's (a different version)",
                    machine);
    rp->model = m;
    rp->dt = json_number_value(json_object_get(o, "dt"));
    rp->begin_step = (uint64_t)json_integer_value(json_object_get(o, "begin_step"));
    rp->params = blob(o, "params", m->params_size);
    rp->state0 = blob(o, "initial_state", m->state_size);
    rp->begin_state = blob(o, "begin_state", m->state_size);
    rp->begin_command = blob(o, "begin_command", m->command_size);
    if (!rp->params || !rp->state0 || !rp->begin_state || !rp->begin_command || !(rp->dt > 0))
        return fail(c, "%s", "the setup message is incomplete");
    return 0;
}

/* A recorded fault event, by names, back into the model's fs_fault. */
static int load_fault(const fs_model *m, json_t *o, fs_fault *f)
{
    const char *target = json_string_value(json_object_get(o, "target"));
    const char *action = json_string_value(json_object_get(o, "action"));
    int k = fs_fault_kind_find(m, json_string_value(json_object_get(o, "fault")));
    if (k < 0 || !target || !action)
        return -1;
    memset(f, 0, sizeof *f);
    f->kind = (uint32_t)k;
    f->target = m->fault_kinds[k].n_targets;
    for (unsigned i = 0; i < m->fault_kinds[k].n_targets; i++)
        if (!strcmp(m->fault_kinds[k].targets[i], target))
            f->target = i;
    f->clear = strcmp(action, "clear") == 0;
    f->value = json_number_value(json_object_get(o, "value"));
    const char *why;
    return fs_fault_check(m, f, &why);
}

static rp_event *push(fs_replay *rp)
{
    if (rp->n_ev == rp->cap_ev) {
        size_t cap = rp->cap_ev ? 2 * rp->cap_ev : 1024;
        rp_event *ev = realloc(rp->ev, cap * sizeof *ev);
        if (!ev)
            return NULL;
        rp->ev = ev;
        rp->cap_ev = cap;
    }
    rp_event *e = &rp->ev[rp->n_ev++];
    memset(e, 0, sizeof *e);
    return e;
}

static int on_message(void *user, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *data,
                      size_t len)
{
    (void)seq, (void)t;
    load_ctx *c = user;
    if (c->ids || c->kind[ch] == CH_UNKNOWN)
        return 0;
    if (c->want == 0 && c->kind[ch] == CH_SETUP)
        c->want = c->inst[ch];
    if (c->inst[ch] != c->want)
        return 0;
    fs_replay *rp = c->rp;
    if (!rp->model && c->kind[ch] != CH_SETUP)
        return 0; /* nothing to re-simulate from yet */
    json_error_t je;
    json_t *o = json_loadb((const char *)data, len, 0, &je);
    if (!json_is_object(o)) {
        json_decref(o);
        return fail(c, "a recorded message is not JSON: %s", je.text);
    }
    int rc = 0;
    uint64_t step = (uint64_t)json_integer_value(json_object_get(o, "step"));
    rp_event *e;
    switch (c->kind[ch]) {
    case CH_SETUP:
        rc = load_setup(c, o);
        break;
    case CH_COMMAND:
        if (!(e = push(rp)))
            rc = fail(c, "%s", "out of memory");
        else if (e->type = EV_COMMAND, e->step = step,
                 !(e->command = blob(o, "raw", rp->model->command_size)))
            rc = fail(c, "%s", "a command message without its raw block");
        break;
    case CH_STATE:
        if (!(e = push(rp)) || !(e->text = malloc(len + 1))) {
            rc = fail(c, "%s", "out of memory");
            break;
        }
        e->type = EV_STATE;
        e->step = step;
        memcpy(e->text, data, len);
        e->text[len] = 0;
        e->text_len = len;
        break;
    case CH_EVENT: {
        const char *kind = json_string_value(json_object_get(o, "kind"));
        if (kind && !strcmp(kind, "reset")) {
            if (!(e = push(rp)))
                rc = fail(c, "%s", "out of memory");
            else
                e->type = EV_RESET;
        } else if (kind && !strcmp(kind, "fault")) {
            fs_fault f;
            if (load_fault(rp->model, o, &f) != 0)
                rc = fail(c, "a fault this build's %s model does not know", rp->model->name);
            else if (!(e = push(rp)))
                rc = fail(c, "%s", "out of memory");
            else
                e->type = EV_FAULT, e->step = step, e->fault = f;
        }
        break;
    }
    }
    json_decref(o);
    return rc;
}

void fs_replay_free(fs_replay *rp)
{
    if (!rp)
        return;
    for (size_t i = 0; i < rp->n_ev; i++) {
        free(rp->ev[i].command);
        free(rp->ev[i].text);
    }
    free(rp->ev);
    free(rp->params);
    free(rp->state0);
    free(rp->begin_state);
    free(rp->begin_command);
    free(rp);
}

fs_replay *fs_replay_load(const char *path, uint32_t instance, fs_model_lookup lookup, char *err,
                          size_t errlen)
{
    load_ctx *c = calloc(1, sizeof *c);
    fs_replay *rp = calloc(1, sizeof *rp);
    if (!c || !rp) {
        free(c);
        free(rp);
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    c->rp = rp;
    c->lookup = lookup;
    c->want = instance;
    fs_mcap_visitor v = {NULL, on_channel, on_message};
    fs_mcap_read_info info;
    int rc = fs_mcap_read_file(path, &v, c, &info, err, errlen);
    if (rc == -2)
        snprintf(err, errlen, "%s", c->err);
    if (rc == 0 && !rp->model) {
        if (instance)
            snprintf(err, errlen, "%s: no recording of instance %u", path, instance);
        else
            snprintf(err, errlen, "%s: no recorded instance", path);
        rc = -1;
    }
    rp->instance = c->want;
    rp->truncated = info.truncated;
    free(c);
    if (rc != 0) {
        fs_replay_free(rp);
        return NULL;
    }
    return rp;
}

int fs_replay_instances(const char *path, uint32_t *ids, size_t cap, char *err, size_t errlen)
{
    load_ctx *c = calloc(1, sizeof *c);
    uint32_t dummy;
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    c->ids = ids ? ids : &dummy;
    c->cap = ids ? cap : 0;
    fs_mcap_visitor v = {NULL, on_channel, on_message};
    int rc = fs_mcap_read_file(path, &v, c, NULL, err, errlen);
    int n = rc == 0 ? (int)c->n : -1;
    free(c);
    return n;
}

const fs_model *fs_replay_model(const fs_replay *rp)
{
    return rp->model;
}
const void *fs_replay_params(const fs_replay *rp)
{
    return rp->params;
}
double fs_replay_dt(const fs_replay *rp)
{
    return rp->dt;
}

const void *fs_replay_initial_state(const fs_replay *rp)
{
    return rp->state0;
}
const void *fs_replay_begin_state(const fs_replay *rp)
{
    return rp->begin_state;
}
const void *fs_replay_begin_command(const fs_replay *rp)
{
    return rp->begin_command;
}
uint64_t fs_replay_begin_step(const fs_replay *rp)
{
    return rp->begin_step;
}
uint64_t fs_replay_last_step(const fs_replay *rp)
{
    uint64_t last = rp->begin_step;
    for (size_t i = 0; i < rp->n_ev && rp->ev[i].type != EV_RESET; i++)
        if (rp->ev[i].step > last)
            last = rp->ev[i].step;
    return last;
}

/* Whether two state texts hold the same values: a recording whose numbers
 * another build's formatter wrote (an older one used printf, which may pick
 * the other neighbour in the 17th digit, fmt_double.h) still checks, as
 * every number reads back to the same double. jansson compares reals with
 * ==, so -0 and 0 count as equal here; the state hash covers the bits. */
static int same_values(const fs_buf *a, const char *b, size_t b_len)
{
    json_t *x = json_loadb((const char *)a->p, a->n, 0, NULL);
    json_t *y = json_loadb(b, b_len, 0, NULL);
    int same = x && y && json_equal(x, y);
    json_decref(x);
    json_decref(y);
    return same;
}

/* The state message the recorder would write for this state (same emitter,
 * same order), so comparing texts compares every field bit for bit. */
static void state_text(const fs_replay *rp, uint64_t step, const void *state, void *obs, fs_buf *b)
{
    const fs_model *m = rp->model;
    m->observe(rp->params, state, obs);
    char hash[20];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)fs_rec_hash(state, m->state_size));
    int first = 1;
    b->n = 0;
    fs_buf_u8(b, '{');
    fs_rec_put_u64(b, "step", step, &first);
    fs_rec_put_num(b, "sim_time", (double)step * rp->dt, &first);
    fs_rec_put_str(b, "state_hash", hash, &first);
    fs_rec_put_fields(b, m->obs_fields, m->n_obs_fields, obs, &first);
    fs_buf_u8(b, '}');
}

int fs_replay_drive(fs_replay *rp, const fs_replay_driver *d, char *err, size_t errlen)
{
    int rc = d->begin ? d->begin(d->user, rp->begin_step, rp->begin_state, rp->begin_command) : 0;
    uint64_t step = rp->begin_step;
    for (size_t i = 0; i < rp->n_ev && rc == 0; i++) {
        const rp_event *e = &rp->ev[i];
        if (e->type == EV_RESET) {
            step = 0;
            rc = d->reset ? d->reset(d->user) : 0;
            continue;
        }
        if (e->step < step) {
            snprintf(err, errlen, "recording goes back from step %llu to %llu without a reset",
                     (unsigned long long)step, (unsigned long long)e->step);
            return -1;
        }
        if (e->step > step && d->advance)
            rc = d->advance(d->user, e->step);
        step = e->step;
        if (rc == 0 && e->type == EV_COMMAND && d->command)
            rc = d->command(d->user, e->step, e->command);
        if (rc == 0 && e->type == EV_FAULT && d->fault)
            rc = d->fault(d->user, e->step, &e->fault);
    }
    return rc;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int fs_replay_run(fs_replay *rp, int check, fs_replay_report *rep, char *err, size_t errlen)
{
    const fs_model *m = rp->model;
    memset(rep, 0, sizeof *rep);
    rep->instance = rp->instance;
    snprintf(rep->machine, sizeof rep->machine, "%s", m->name);
    rep->truncated = rp->truncated;
    void *state = malloc(m->state_size), *cmd = malloc(m->command_size),
         *obs = malloc(m->obs_size ? m->obs_size : 1);
    fs_buf text = {0};
    if (!state || !cmd || !obs) {
        free(state), free(cmd), free(obs);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    memcpy(state, rp->begin_state, m->state_size);
    memcpy(cmd, rp->begin_command, m->command_size);
    uint64_t step = rp->begin_step;
    int rc = 0;
    double t0 = now_s();
    for (size_t i = 0; i < rp->n_ev && rc == 0; i++) {
        const rp_event *e = &rp->ev[i];
        if (e->type == EV_RESET) {
            memcpy(state, rp->state0, m->state_size);
            step = 0;
            rep->resets++;
            continue;
        }
        if (e->step < step) {
            snprintf(err, errlen, "recording goes back from step %llu to %llu without a reset",
                     (unsigned long long)step, (unsigned long long)e->step);
            rc = -1;
            break;
        }
        while (step < e->step) {
            m->step(rp->params, state, cmd, rp->dt);
            step++;
            rep->steps++;
            rep->sim_s += rp->dt;
        }
        if (e->type == EV_COMMAND) {
            memcpy(cmd, e->command, m->command_size);
            rep->commands++;
        } else if (e->type == EV_FAULT) {
            m->fault(rp->params, state, &e->fault);
            rep->faults++;
        } else if (e->type == EV_STATE) {
            rep->states++;
            if (!check)
                continue;
            state_text(rp, step, state, obs, &text);
            if (!text.oom && ((text.n == e->text_len && !memcmp(text.p, e->text, text.n)) ||
                              same_values(&text, e->text, e->text_len))) {
                rep->states_matched++;
            } else if (!rep->mismatch) {
                rep->mismatch = 1;
                rep->first_mismatch_step = step;
            }
        }
    }
    rep->wall_s = now_s() - t0;
    fs_buf_free(&text);
    free(state);
    free(cmd);
    free(obs);
    return rc;
}
