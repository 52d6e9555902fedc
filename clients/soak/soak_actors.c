/* soak_actors.c — the well-behaved actors of fieldsim-soak: WebSocket
 * operators, DDS controllers, observers, and the lock-step controller that
 * vanishes. Each runs for a bounded lifetime in its own process. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gwc.h"
#include "joy_transport.h"
#include "soak.h"

#define SEQ_RING   4096
#define LAT_BATCH  200
#define FINAL_WAIT 3.0 /* s a clean end waits for its last command to show applied */

const char *soak_role_name(soak_role r)
{
    static const char *const N[SOAK_N_ROLES] = {
        "ws_operator", "dds_controller", "observer", "storm", "stalled", "malformed", "lockstep"};
    return r < SOAK_N_ROLES ? N[r] : "?";
}

void soak_say(int fd, const char *fmt, ...)
{
    char line[4000];
    int n = snprintf(line, sizeof line, "%d ", (int)getpid());
    va_list ap;
    va_start(ap, fmt);
    int m = vsnprintf(line + n, sizeof line - (size_t)n - 1, fmt, ap);
    va_end(ap);
    if (m < 0)
        return;
    n += m;
    if ((size_t)n > sizeof line - 2)
        n = (int)sizeof line - 2;
    line[n++] = '\n';
    /* One write of < PIPE_BUF bytes: atomic among the children. */
    ssize_t w;
    do
        w = write(fd, line, (size_t)n);
    while (w < 0 && errno == EINTR);
}

static void nap(double s)
{
    if (s <= 0)
        return;
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* Latencies waiting to be sent to the parent. */
typedef struct lat_buf {
    int fd;
    unsigned n;
    double us[LAT_BATCH];
} lat_buf;

static void lat_flush(lat_buf *b)
{
    if (b->n == 0)
        return;
    char line[3900];
    size_t k = 0;
    for (unsigned i = 0; i < b->n && k + 16 < sizeof line; i++)
        k += (size_t)snprintf(line + k, sizeof line - k, " %.0f", b->us[i]);
    soak_say(b->fd, "lat%s", line);
    b->n = 0;
}

static void lat_add(lat_buf *b, double s)
{
    b->us[b->n++] = s * 1e6;
    if (b->n == LAT_BATCH)
        lat_flush(b);
}

/* ---- WebSocket operator ---------------------------------------------- */

typedef struct ws_op {
    int fd;
    char instance[64];
    uint64_t seen_seq;
    unsigned long states, replies;
    double sent_at[SEQ_RING];
    uint64_t last_sent;
    lat_buf lat;
} ws_op;

static void ws_op_msg(void *user, const json_t *m)
{
    ws_op *w = user;
    const char *type = json_string_value(json_object_get(m, "type"));
    if (!type)
        return;
    if (strcmp(type, "state") == 0) {
        const char *inst = json_string_value(json_object_get(m, "instance"));
        if (!inst || strcmp(inst, w->instance) != 0)
            return;
        w->states++;
        uint64_t seq = (uint64_t)json_integer_value(json_object_get(m, "seq"));
        if (seq > w->seen_seq && seq <= w->last_sent) {
            if (w->last_sent - seq < SEQ_RING)
                lat_add(&w->lat, fs_wsc_now() - w->sent_at[seq % SEQ_RING]);
            w->seen_seq = seq;
        }
    } else if (strcmp(type, "reply") == 0) {
        const char *op = json_string_value(json_object_get(m, "op"));
        if (op && strcmp(op, "command") == 0)
            w->replies++;
    } else if (strcmp(type, "error") == 0) {
        const char *code = json_string_value(json_object_get(m, "code"));
        soak_say(w->fd, "err ws_%s %.100s", code ? code : "error",
                 json_string_value(json_object_get(m, "message")));
    }
}

static int ws_operator(const soak_opts *o, int fd, unsigned seed, double life)
{
    char err[256], opt[96];
    ws_op w = {.fd = fd, .lat = {.fd = fd}};
    fs_gwc *g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!g) {
        soak_say(fd, "err connect %s", err);
        return 1;
    }
    const char *machine = seed & 1 ? "shovel" : "forwarder";
    snprintf(opt, sizeof opt, "{\"publish_hz\": %g}", o->sub_hz > 50 ? o->sub_hz : 50);
    if (fs_gwc_create(g, machine, NULL, opt, w.instance, sizeof w.instance, 5, err, sizeof err)) {
        soak_say(fd, "err create %s", err);
        fs_gwc_close(g);
        return 1;
    }
    soak_say(fd, "inst %s", w.instance);
    fs_gwc_on_message(g, ws_op_msg, &w);
    if (fs_gwc_simple(g, "take_control", w.instance, 5, err, sizeof err) ||
        fs_gwc_subscribe(g, w.instance, o->sub_hz, "[]", 5, err, sizeof err)) {
        soak_say(fd, "err setup %s", err);
        fs_gwc_close(g);
        return 1;
    }
    /* What to drive: the machine's first continuous command field as the
     * server announces it (list_models) — "axis" on both machines today —
     * with its element count from the same reply. */
    fs_gwc_model model;
    const fs_gwc_field *drive = NULL;
    err[0] = 0;
    if (fs_gwc_model_fields(g, machine, &model, 5, err, sizeof err) == 0)
        for (unsigned i = 0; i < model.n_command && !drive; i++)
            if (!model.command[i].is_u32)
                drive = &model.command[i];
    if (!drive) {
        soak_say(fd, "err list_models %s", err[0] ? err : "no continuous command field");
        fs_gwc_close(g);
        return 1;
    }
    double t0 = fs_wsc_now(), t_sub = t0, next = t0, next_report = t0 + 1;
    double period = 1.0 / o->cmd_hz;
    unsigned long ids = 0;
    unsigned long max_cmds = (unsigned long)(life * o->cmd_hz) + 10;
    int ok = 1;
    for (unsigned long k = 1; k <= max_cmds && fs_wsc_now() - t0 < life; k++) {
        double t = fs_wsc_now() - t0;
        json_t *values = json_array();
        for (unsigned e = 0; e < drive->count; e++) /* slow sines within [-0.5, 0.5] */
            json_array_append_new(values, json_real(0.5 * sin((0.7 - 0.2 * e) * t + seed + e)));
        json_t *cmd = json_pack("{s:s, s:s, s:I, s:{s:o}}", "op", "command", "instance", w.instance,
                                "seq", (json_int_t)k, "fields", drive->name, values);
        if (k % 10 == 0) { /* some commands ask for a reply: replies are never dropped */
            json_object_set_new(cmd, "id", json_integer((json_int_t)k));
            ids++;
        }
        w.sent_at[k % SEQ_RING] = fs_wsc_now();
        w.last_sent = k;
        if (fs_gwc_send(g, cmd) != 0) {
            soak_say(fd, "err ws_send connection lost at command %lu", k);
            ok = 0;
            break;
        }
        next += period;
        while (fs_wsc_now() < next)
            if (fs_gwc_poll(g, next - fs_wsc_now()) < 0) {
                soak_say(fd, "err ws_closed code %d", fs_wsc_close_code(fs_gwc_ws(g)));
                ok = 0;
                break;
            }
        if (!ok)
            break;
        if (fs_wsc_now() >= next_report) {
            double el = fs_wsc_now() - t_sub;
            soak_say(fd, "cnt %llu %llu %lu %lu %lu %.0f", (unsigned long long)w.last_sent,
                     (unsigned long long)w.seen_seq, ids, w.replies, w.states, el * o->sub_hz);
            lat_flush(&w.lat);
            next_report += 1;
        }
    }
    if (ok) {
        /* A clean end: the last command and every asked-for reply must
         * arrive. This is the "none lost on a reliable path" check. */
        double deadline = fs_wsc_now() + FINAL_WAIT;
        while ((w.seen_seq < w.last_sent || w.replies < ids) && fs_wsc_now() < deadline)
            if (fs_gwc_poll(g, deadline - fs_wsc_now()) < 0)
                break;
        if (w.seen_seq < w.last_sent)
            soak_say(fd, "lost 1 last command %llu never shown applied (last seen %llu)",
                     (unsigned long long)w.last_sent, (unsigned long long)w.seen_seq);
        if (w.replies < ids)
            soak_say(fd, "lost %lu command replies missing", ids - w.replies);
    }
    double el = fs_wsc_now() - t_sub;
    soak_say(fd, "cnt %llu %llu %lu %lu %lu %.0f", (unsigned long long)w.last_sent,
             (unsigned long long)w.seen_seq, ids, w.replies, w.states, el * o->sub_hz);
    lat_flush(&w.lat);
    /* Destroying its own instance exercises destroy under load. */
    if (fs_gwc_simple(g, "destroy", w.instance, 5, err, sizeof err) != 0)
        soak_say(fd, "err destroy %s", err);
    fs_gwc_close(g);
    return ok ? 0 : 1;
}

/* ---- DDS controller (through the joystick station's DDS transport) ---- */

static int dds_controller(const soak_opts *o, int fd, unsigned seed, double life)
{
    char err[256];
    joy_transport tr = {0};
    if (joy_transport_dds(&tr, o->domain, err, sizeof err) != 0) {
        soak_say(fd, "err dds %s", err);
        return 1;
    }
    const char *machine = seed & 1 ? "shovel" : "forwarder";
    char instance[64] = "";
    joy_mapping m;
    memset(&m, 0, sizeof m);
    snprintf(m.machine, sizeof m.machine, "%s", machine);
    m.n_axes = 3;
    for (unsigned i = 0; i < 3; i++) {
        snprintf(m.axes[i].field, sizeof m.axes[i].field, "axis");
        m.axes[i].index = i;
        m.axes[i].minus = JOY_NONE;
        m.axes[i].scale = 1;
    }
    /* Forwarder in joystick mode so the axes mean rates. */
    const char *params = seed & 1 ? "{}" : "{\"control\":\"joystick\"}";
    if (tr.ops->attach(tr.impl, machine, params, 1, 0, 50, instance, sizeof instance, err,
                       sizeof err) != 0) {
        soak_say(fd, "err dds_attach %s", err);
        joy_transport_destroy(&tr);
        return 1;
    }
    /* The parent cleans up through the gateway, which names instances by
     * their local id: a DDS instance id is (server_id << 32) | local id
     * (idl/fieldsim.idl), and the soak's gateway runs in that same server. */
    unsigned long long dds_id = strtoull(instance, NULL, 10);
    soak_say(fd, "inst %llu", dds_id & 0xffffffffull);
    lat_buf lat = {.fd = fd};
    static double sent_at[SEQ_RING];
    double t0 = fs_wsc_now(), next = t0, next_report = t0 + 1, period = 1.0 / o->cmd_hz;
    uint64_t seq = 0, seen = 0;
    unsigned long states = 0;
    unsigned long max_cmds = (unsigned long)(life * o->cmd_hz) + 10;
    int ok = 1;
    for (unsigned long k = 0; k < max_cmds && fs_wsc_now() - t0 < life; k++) {
        double t = fs_wsc_now() - t0;
        joy_output out;
        memset(&out, 0, sizeof out);
        out.value[0] = 0.5 * sin(0.7 * t);
        out.value[1] = 0.4 * sin(0.5 * t);
        out.value[2] = 0.3 * cos(0.3 * t);
        seq++;
        sent_at[seq % SEQ_RING] = fs_wsc_now();
        if (tr.ops->send(tr.impl, &m, &out, seq) != 0) {
            soak_say(fd, "err dds_send failed");
            ok = 0;
            break;
        }
        next += period;
        joy_seen sn;
        while (fs_wsc_now() < next) {
            if (tr.ops->poll(tr.impl, next - fs_wsc_now(), &sn) != 0) {
                soak_say(fd, "err dds_no_state for 1 s");
                ok = 0;
                break;
            }
            states += sn.states;
            if (sn.seq > seen && sn.seq <= seq) {
                if (seq - sn.seq < SEQ_RING)
                    lat_add(&lat, fs_wsc_now() - sent_at[sn.seq % SEQ_RING]);
                seen = sn.seq;
            }
        }
        if (!ok)
            break;
        if (fs_wsc_now() >= next_report) {
            soak_say(fd, "cnt %llu %llu 0 0 %lu %.0f", (unsigned long long)seq,
                     (unsigned long long)seen, states, (fs_wsc_now() - t0) * 50.0);
            lat_flush(&lat);
            next_report += 1;
        }
    }
    if (ok) {
        double deadline = fs_wsc_now() + FINAL_WAIT;
        joy_seen sn;
        while (seen < seq && fs_wsc_now() < deadline && tr.ops->poll(tr.impl, 0.05, &sn) == 0)
            if (sn.seq > seen)
                seen = sn.seq;
        if (seen < seq)
            soak_say(fd, "lost 1 last DDS command %llu never shown applied (last seen %llu)",
                     (unsigned long long)seq, (unsigned long long)seen);
    }
    soak_say(fd, "cnt %llu %llu 0 0 %lu %.0f", (unsigned long long)seq, (unsigned long long)seen,
             states, (fs_wsc_now() - t0) * 50.0);
    lat_flush(&lat);
    joy_transport_destroy(&tr);
    return ok ? 0 : 1;
}

/* ---- observer --------------------------------------------------------- */

typedef struct obs {
    unsigned long states;
} obs;

static void obs_msg(void *user, const json_t *m)
{
    const char *type = json_string_value(json_object_get(m, "type"));
    if (type && strcmp(type, "state") == 0)
        ((obs *)user)->states++;
}

/* Observers watch the rig's anchor instances (never destroyed during the
 * run), so "states received against the rate asked" is a fair ratio. */
static int observer(const soak_opts *o, int fd, unsigned seed, double life, const char *anchors)
{
    char err[256];
    fs_gwc *g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!g) {
        soak_say(fd, "err connect %s", err);
        return 1;
    }
    obs ob = {0};
    fs_gwc_on_message(g, obs_msg, &ob);
    char list[256];
    snprintf(list, sizeof list, "%s", anchors);
    unsigned n_subs = 0;
    for (char *save = NULL, *id = strtok_r(list, ",", &save); id; id = strtok_r(NULL, ",", &save))
        /* The first anchor always, the second for half of the observers. */
        if (((seed >> n_subs) & 1) || n_subs == 0) {
            /* Half subscribe to every field (big messages), half to none. */
            if (fs_gwc_subscribe(g, id, o->sub_hz, seed & 2 ? "[]" : NULL, 5, err, sizeof err) == 0)
                n_subs++;
            else
                soak_say(fd, "err subscribe %s", err);
        }
    double t0 = fs_wsc_now(), next_report = t0 + 1;
    int ok = 1;
    while (fs_wsc_now() - t0 < life) {
        if (fs_gwc_poll(g, 0.1) < 0) {
            soak_say(fd, "err ws_closed code %d", fs_wsc_close_code(fs_gwc_ws(g)));
            ok = 0;
            break;
        }
        if (fs_wsc_now() >= next_report) {
            soak_say(fd, "cnt 0 0 0 0 %lu %.0f", ob.states,
                     (fs_wsc_now() - t0) * o->sub_hz * n_subs);
            next_report += 1;
        }
    }
    soak_say(fd, "cnt 0 0 0 0 %lu %.0f", ob.states, (fs_wsc_now() - t0) * o->sub_hz * n_subs);
    fs_gwc_close(g);
    return ok ? 0 : 1;
}

/* ---- lock-step controller that vanishes ------------------------------- */

static int lockstep(const soak_opts *o, int fd, double life)
{
    char err[256], inst[64];
    fs_gwc *g = fs_gwc_open(o->host, o->port, NULL, NULL, 5, err, sizeof err);
    if (!g) {
        soak_say(fd, "err connect %s", err);
        return 1;
    }
    if (fs_gwc_create(g, "shovel", NULL, "{\"lockstep\": true, \"lockstep_timeout_s\": 0.5}", inst,
                      sizeof inst, 5, err, sizeof err) ||
        fs_gwc_simple(g, "take_control", inst, 5, err, sizeof err)) {
        soak_say(fd, "err lockstep_setup %s", err);
        fs_gwc_close(g);
        return 1;
    }
    soak_say(fd, "inst %s", inst);
    /* Step in small batches well inside the timeout, then vanish: the
     * parent kills this process (or it falls off the end of its life
     * without a word, closing nothing). */
    double t0 = fs_wsc_now();
    for (int k = 0; k < 10000 && fs_wsc_now() - t0 < life; k++) {
        json_t *r =
            fs_gwc_call(g, json_pack("{s:s, s:s, s:i}", "op", "step", "instance", inst, "n", 10), 2,
                        err, sizeof err);
        if (!r) {
            soak_say(fd, "err lockstep_step %s", err);
            break;
        }
        json_decref(r);
        nap(0.1);
    }
    fs_gwc_abort(g);
    return 0;
}

int soak_faults_run(const soak_opts *o, soak_role role, int fd, unsigned seed, double life,
                    const char *anchors);

int soak_actor_run(const soak_opts *o, soak_role role, int fd, unsigned seed, double life_s)
{
    const char *anchors = getenv("FS_SOAK_ANCHORS");
    int rc;
    switch (role) {
    case SOAK_WS_OPERATOR:
        rc = ws_operator(o, fd, seed, life_s);
        break;
    case SOAK_DDS_CONTROLLER:
        rc = dds_controller(o, fd, seed, life_s);
        break;
    case SOAK_OBSERVER:
        rc = observer(o, fd, seed, life_s, anchors ? anchors : "");
        break;
    case SOAK_LOCKSTEP:
        rc = lockstep(o, fd, life_s);
        break;
    default:
        rc = soak_faults_run(o, role, fd, seed, life_s, anchors ? anchors : "");
        break;
    }
    soak_say(fd, "done");
    return rc;
}
