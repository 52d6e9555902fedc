/* test_dds_api.c — the DDS API end to end, in one process: an engine with
 * the DDS adapter on a private domain, and clients (separate participants)
 * driving it through the client library. Each request must change what the
 * state and the directory show; the engine's own instance info is the
 * independent witness. */
#include "fs_test.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "dds_qos.h"
#include "dds_server_test.h"
#include "dds_server_int.h" /* the overrides table, counted */
#include "dds_test.h"
#include "engine.h"
#include "catalog.h"
#include "forwarder/forwarder.h"

#define SERVER_ID 7u
#define TIMEOUT   5.0

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

static fs_engine *g_engine;
static fs_dds_server *g_server;
static fs_dds_client *g_a, *g_b; /* two clients: "ctl-a", "ctl-b" */
static int g_domain;

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    if (fs_test_dds_up(g_domain, SERVER_ID, 2, &g_engine, &g_server) != 0)
        return -1;
    char err[256];
    g_a = fs_dds_client_create(g_domain, "ctl-a", true, err, sizeof err);
    g_b = fs_dds_client_create(g_domain, "ctl-b", true, err, sizeof err);
    return g_a && g_b ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    fs_dds_client_destroy(g_a);
    fs_dds_client_destroy(g_b);
    fs_test_dds_down(g_engine, g_server);
    return 0;
}

static const char *first_machine(void)
{
    return fs_catalog_count() ? fs_catalog_at(0)->name : "none";
}

static fs_wire_machine wire_of(const char *machine)
{
    return (fs_wire_machine)(fs_wire_find(machine) - fs_wire_machines);
}

static uint64_t create(fs_dds_client *c, const char *machine, double publish_hz)
{
    uint64_t inst = 0;
    fs_dds_reply r;
    int rc = fs_dds_create(c, SERVER_ID, machine, NULL, 0.001, 1.0, publish_hz, TIMEOUT, &inst, &r);
    if (rc != 0)
        fail_msg("create %s: %s: %s", machine, fs_dds_status_name(r.status), r.reason);
    assert_int_equal(FS_DDS_GID_SERVER(inst), SERVER_ID);
    return inst;
}

static void destroy(uint64_t inst)
{
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_DESTROY, inst, TIMEOUT, &r), 0);
}

static int request(fs_dds_client *c, fieldsim_Request *q, fs_dds_reply *r)
{
    if (fs_dds_request(c, q, TIMEOUT, r) != 0)
        fail_msg("%s: no reply: %s", fs_dds_op_name(q->op), r->reason);
    return r->status == fieldsim_STATUS_OK ? 0 : -1;
}

static fieldsim_StateHeader next_state(fs_dds_client *c, uint64_t inst, const char *machine)
{
    any_state s;
    fs_wire_machine m = wire_of(machine);
    if (fs_dds_wait_state(c, m, inst, TIMEOUT, &s) != 0)
        fail_msg("no state of %" PRIu64 " within %.0f s", inst, TIMEOUT);
    return *fs_wire_state_hdr(&fs_wire_machines[m], &s);
}

static fs_instance_info engine_info(uint64_t inst)
{
    fs_instance_info ii;
    assert_int_equal(fs_engine_instance_info(g_engine, FS_DDS_GID_LOCAL(inst), &ii), FS_OK);
    return ii;
}

/* Wait until the engine reports the instance not advancing (a pause or a
 * lock-step hold has taken effect); returns the step it holds at. */
static uint64_t settled_step(uint64_t inst)
{
    uint64_t prev = engine_info(inst).step;
    for (int i = 0; i < 100; i++) {
        fs_test_sleep(0.03);
        uint64_t now = engine_info(inst).step;
        if (now == prev)
            return now;
        prev = now;
    }
    fail_msg("instance %" PRIu64 " keeps stepping", inst);
    return 0;
}

/* ---- directory ---------------------------------------------------------- */

static void test_late_joiner_sees_directory(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t i1 = create(g_a, m, 50), i2 = create(g_a, m, 50);
    /* a client that joins after the instances exist */
    char err[256];
    fs_dds_client *late = fs_dds_client_create(g_domain, "late-joiner", false, err, sizeof err);
    assert_non_null(late);
    fs_dds_instance_entry e;
    assert_int_equal(fs_dds_wait_instance(late, i1, true, TIMEOUT, &e), 0);
    assert_string_equal(e.info.machine, m);
    assert_int_equal(e.info.server_id, SERVER_ID);
    assert_int_equal(fs_dds_wait_instance(late, i2, true, TIMEOUT, NULL), 0);
    assert_int_equal(fs_dds_wait_servers(late, 1, TIMEOUT), 0);
    fieldsim_ServerInfo si[8];
    int n = fs_dds_list_servers(late, si, 8);
    int found = 0;
    for (int i = 0; i < n && i < 8; i++)
        if (si[i].server_id == SERVER_ID) {
            found = 1;
            assert_true(si[i].instances >= 2);
            assert_int_equal(si[i].pid, (uint32_t)getpid());
        }
    assert_true(found);
    /* destroy is seen as a disposal */
    destroy(i1);
    assert_int_equal(fs_dds_wait_instance(late, i1, false, TIMEOUT, NULL), 0);
    assert_int_equal(fs_dds_wait_instance(late, i2, true, 0.1, NULL), 0);
    fs_dds_client_destroy(late);
    destroy(i2);
}

/* ---- time control ------------------------------------------------------- */

/* A client inside a server's own process skips that server's states (they
 * are dropped by the reader's filter): it receives none of them while an
 * ordinary client and one skipping another server receive them. */
static void test_client_skipping_its_own_server(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 100.0);
    char err[256];
    fs_dds_client *own =
        fs_dds_client_create_skipping(g_domain, "skip-own", SERVER_ID, err, sizeof err);
    fs_dds_client *other =
        fs_dds_client_create_skipping(g_domain, "skip-other", SERVER_ID + 1, err, sizeof err);
    assert_non_null(own);
    assert_non_null(other);
    any_state s;
    fs_wire_machine w = wire_of(m);
    /* A skipping client matches no writer of its own process (ignore-local):
     * not even those of a server it does not skip, when that server is here
     * (in fieldsimd the one server of the process is the skipped one). */
    assert_int_equal(fs_dds_wait_state(other, w, inst, 0.3, &s), -1);
    /* The window: g_a sees several new states of it meanwhile. */
    uint64_t first = next_state(g_a, inst, m).step, last = first;
    int got_own = 0;
    for (int k = 0; k < 5; k++) {
        got_own |= fs_dds_wait_state(own, w, inst, 0.1, &s) == 0;
        last = next_state(g_a, inst, m).step;
    }
    assert_true(last > first);
    assert_false(got_own);
    fs_dds_client_destroy(own);
    fs_dds_client_destroy(other);
    destroy(inst);
}

static void test_pause_resume(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 200);
    fieldsim_StateHeader h1 = next_state(g_a, inst, m), h2 = next_state(g_a, inst, m);
    assert_true(h2.step > h1.step);
    assert_false(h2.flags & fieldsim_FLAG_PAUSED);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_PAUSE, inst, TIMEOUT, &r), 0);
    uint64_t held = settled_step(inst);
    assert_int_equal(engine_info(inst).status, FS_STATUS_PAUSED);
    fs_dds_instance_entry e;
    for (int i = 0; i < 50; i++) { /* the directory follows */
        fs_dds_wait_instance(g_b, inst, true, TIMEOUT, &e);
        if (e.info.paused)
            break;
        fs_test_sleep(0.05);
    }
    assert_true(e.info.paused);
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_RESUME, inst, TIMEOUT, &r), 0);
    fieldsim_StateHeader h3;
    do
        h3 = next_state(g_a, inst, m);
    while (h3.step <= held);
    assert_false(h3.flags & fieldsim_FLAG_PAUSED);
    destroy(inst);
}

static void test_step_n_while_paused(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 50);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_PAUSE, inst, TIMEOUT, &r), 0);
    uint64_t s0 = settled_step(inst);
    fieldsim_Request q;
    fs_dds_request_init(&q, fieldsim_OP_STEP, inst);
    q.steps = 25;
    assert_int_equal(request(g_a, &q, &r), 0);
    /* the last step of a batch is always published */
    fieldsim_StateHeader h;
    do
        h = next_state(g_a, inst, m);
    while (h.step < s0 + 25);
    assert_int_equal(h.step, s0 + 25);
    assert_close_rel(h.sim_time, (double)(s0 + 25) * 0.001, 1e-9, 1e-9);
    assert_int_equal(settled_step(inst), s0 + 25);
    /* step N while running is refused with a reason */
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_RESUME, inst, TIMEOUT, &r), 0);
    assert_int_equal(request(g_a, &q, &r), -1);
    assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
    assert_true(strlen(r.reason) > 0);
    destroy(inst);
}

static void test_reset(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 200);
    fieldsim_StateHeader h;
    do
        h = next_state(g_a, inst, m);
    while (h.step < 300);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_RESET, inst, TIMEOUT, &r), 0);
    /* a state from before the reset may still be in flight; the reset one
     * (published once) has a step far below 300 */
    for (int i = 0; i < 100; i++) {
        h = next_state(g_a, inst, m);
        if (h.step < 300)
            break;
    }
    assert_true(h.step < 300);
    assert_close_rel(h.sim_time, (double)h.step * 0.001, 1e-9, 1e-9);
    destroy(inst);
}

static void test_rate(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 50), paced = create(g_a, m, 50);
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_SET_RATE, inst);
    q.rate = 0.0; /* as fast as possible */
    assert_int_equal(request(g_a, &q, &r), 0);
    assert_close_abs(engine_info(inst).rtf, 0.0, 0.0);
    /* Compared with a twin at rate 1 over the same wall interval (not with
     * the clock: on a loaded machine both slow down), it runs ahead. */
    double a0 = engine_info(inst).sim_time, p0 = engine_info(paced).sim_time;
    fs_test_sleep(0.5);
    double da = engine_info(inst).sim_time - a0, dp = engine_info(paced).sim_time - p0;
    if (!(da > dp))
        fail_msg("as fast as possible advanced %.3f s, the paced twin %.3f s", da, dp);
    q.rate = 0.5;
    assert_int_equal(request(g_a, &q, &r), 0);
    assert_close_abs(engine_info(inst).rtf, 0.5, 0.0);
    fs_dds_instance_entry e;
    for (int i = 0; i < 50; i++) {
        fs_dds_wait_instance(g_b, inst, true, TIMEOUT, &e);
        if (e.info.rate == 0.5)
            break;
        fs_test_sleep(0.05);
    }
    assert_close_abs(e.info.rate, 0.5, 0.0);
    destroy(inst);
    destroy(paced);
}

static void test_lockstep(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 50);
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, inst);
    q.lockstep_on = true;
    q.lockstep_timeout = 30.0;
    q.lockstep_fallback = fieldsim_FALLBACK_PAUSE;
    assert_int_equal(request(g_a, &q, &r), 0);
    uint64_t s0 = settled_step(inst);
    assert_true(engine_info(inst).lockstep);
    for (int k = 1; k <= 3; k++) {
        fieldsim_Request sq;
        fs_dds_request_init(&sq, fieldsim_OP_STEP, inst);
        sq.steps = 7;
        assert_int_equal(request(g_a, &sq, &r), 0);
        fieldsim_StateHeader h;
        do
            h = next_state(g_a, inst, m);
        while (h.step < s0 + 7u * k);
        assert_int_equal(h.step, s0 + 7u * k);
        assert_true(h.flags & fieldsim_FLAG_LOCKSTEP);
    }
    assert_int_equal(settled_step(inst), s0 + 21);
    q.lockstep_on = false;
    assert_int_equal(request(g_a, &q, &r), 0);
    fieldsim_StateHeader h;
    do
        h = next_state(g_a, inst, m);
    while (h.step <= s0 + 21);
    assert_false(h.flags & fieldsim_FLAG_LOCKSTEP);
    destroy(inst);
}

/* ---- commands and the control lease --------------------------------------- */

static void send_neutral(fs_dds_client *c, const char *machine, uint64_t inst, uint64_t seq)
{
    const fs_model *model = fs_catalog_find(machine);
    fs_wire_machine wm = wire_of(machine);
    fs_wire_map map;
    char err[512];
    fs_wire_map_build(&map, model, &fs_wire_machines[wm], err, sizeof err);
    void *params = fs_catalog_params(model, NULL, err, sizeof err);
    void *cmd = calloc(1, model->command_size);
    model->command_neutral(params, cmd);
    union {
        fieldsim_ForwarderCommand f;
        fieldsim_ShovelCommand s;
    } w;
    memset(&w, 0, sizeof w);
    fs_wire_command_to_wire(&map, cmd, &w);
    *fs_wire_command_instance(&fs_wire_machines[wm], &w) = inst;
    fs_wire_command_hdr(&fs_wire_machines[wm], &w)->seq = seq;
    assert_int_equal(fs_dds_send_command(c, wm, &w), 0);
    free(cmd);
    free(params);
}

static fieldsim_StateHeader state_with_seq(fs_dds_client *c, uint64_t inst, const char *m,
                                           uint64_t seq)
{
    fieldsim_StateHeader h;
    for (int i = 0; i < 500; i++) {
        h = next_state(c, inst, m);
        if (h.cmd_seq == seq)
            return h;
    }
    fail_msg("cmd_seq %" PRIu64 " never echoed (last %" PRIu64 ")", seq, h.cmd_seq);
    return h;
}

static void test_lease_and_commands(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 500);
    /* without a lease nobody's command is applied (every instance requires
     * one): it is counted as rejected and its seq never echoed */
    uint64_t rejected_free = engine_info(inst).commands_rejected;
    send_neutral(g_b, m, inst, 5);
    for (int i = 0; i < 200 && engine_info(inst).commands_rejected == rejected_free; i++)
        fs_test_sleep(0.01);
    assert_true(engine_info(inst).commands_rejected > rejected_free);
    assert_int_not_equal(engine_info(inst).cmd_seq, 5);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    /* the lease holder is the client's name bound to its participant */
    dds_guid_t a_guid;
    assert_int_equal(dds_get_guid(fs_dds_client_participant(g_a), &a_guid), DDS_RETCODE_OK);
    assert_int_equal(engine_info(inst).lease_holder, fs_dds_client_hash("ctl-a", &a_guid));
    /* B cannot take it, and is told who holds it */
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), -1);
    assert_int_equal(r.status, fieldsim_STATUS_NOT_HOLDER);
    assert_non_null(strstr(r.reason, "ctl-a"));
    /* B's commands are counted and ignored; A's are applied */
    uint64_t rejected0 = engine_info(inst).commands_rejected;
    send_neutral(g_b, m, inst, 77);
    for (int i = 0; i < 200 && engine_info(inst).commands_rejected == rejected0; i++)
        fs_test_sleep(0.01);
    assert_true(engine_info(inst).commands_rejected > rejected0);
    send_neutral(g_a, m, inst, 88);
    state_with_seq(g_a, inst, m, 88);
    assert_int_equal(engine_info(inst).cmd_seq, 88);
    /* released, B may take it */
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), -1);
    assert_int_equal(r.status, fieldsim_STATUS_NOT_HOLDER);
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), 0);
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), 0);
    destroy(inst);
}

/* ---- the hold over DDS --------------------------------------------------- */

/* A forwarder command sample from a model command, sent by c. */
static void send_fw(fs_dds_client *c, uint64_t inst, uint64_t seq, const fs_fw_command *cmd)
{
    fs_wire_map map;
    char err[512];
    fs_wire_machine wm = wire_of("forwarder");
    fs_wire_map_build(&map, &fs_forwarder_model, &fs_wire_machines[wm], err, sizeof err);
    fieldsim_ForwarderCommand w;
    memset(&w, 0, sizeof w);
    fs_wire_command_to_wire(&map, cmd, &w);
    w.instance = inst;
    w.hdr.seq = seq;
    assert_int_equal(fs_dds_send_command(c, wm, &w), 0);
}

/* The directory entry once pred holds for it. */
static fs_dds_instance_entry entry_when(uint64_t inst, int held)
{
    fs_dds_instance_entry e;
    for (int i = 0; i < 500; i++) {
        assert_int_equal(fs_dds_wait_instance(g_b, inst, true, TIMEOUT, &e), 0);
        if ((e.info.hold_reason[0] != 0) == held)
            return e;
        fs_test_sleep(0.01);
    }
    fail_msg("InstanceInfo never showed the instance %s", held ? "held" : "driven");
    return e;
}

/* A forwarder whose reset A used and whose arm A sent away, then released:
 * InstanceInfo shows the hold (reason and sim time, as the engine has them);
 * B's lease reply carries the command it starts from: the counter the
 * instance acted on (1, not the 0 of a fresh instance's start command), the
 * tree_mass override, and the set-point where the arm holds (near its pose,
 * far from the default pose a start command from the initial state would
 * send it back to). Sent back unchanged, it fires no reset: time runs on. */
static void test_take_control_start_command(void **st)
{
    (void)st;
    uint64_t inst = 0;
    fs_dds_reply r;
    const char *ov = "{\"control\": \"setpoint\", \"tree_mass\": 250}";
    if (fs_dds_create(g_a, SERVER_ID, "forwarder", ov, 0.001, 1.0, 200, TIMEOUT, &inst, &r) != 0)
        fail_msg("create: %s", r.reason);
    const unsigned n_values =
        3 + 3 + 3 + 1 + 1 + 1; /* axis, setpoint, torque, tree, cartesian, reset */
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    assert_int_equal(r.start_count, n_values);
    fs_fw_command start;
    memset(&start, 0, sizeof start);
    assert_int_equal(
        fs_wire_command_unflatten(&fs_forwarder_model, r.start_command, r.start_count, &start), 0);
    assert_int_equal(start.reset, 0);
    assert_close_abs(start.tree_mass, 250.0, 0);
    /* A: a reset, then the arm sent to a pose clear of the ground. */
    fs_fw_command a = start;
    a.reset = 1;
    a.setpoint[0] = 0.6, a.setpoint[1] = 0.9, a.setpoint[2] = -1.6;
    send_fw(g_a, inst, 1, &a);
    const double t_a = state_with_seq(g_a, inst, "forwarder", 1).sim_time;
    fs_test_sleep(1.0);
    entry_when(inst, 0);
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), 0);
    assert_int_equal(r.start_count, 0); /* only a take carries one */
    fs_dds_instance_entry e = entry_when(inst, 1);
    assert_string_equal(e.info.hold_reason, "lease_released");
    fs_instance_info ii = engine_info(inst);
    assert_int_equal(ii.hold_reason, FS_HOLD_LEASE_RELEASED);
    assert_close_abs(e.info.held_since, ii.held_since, 0);
    /* held at or after the step where A's command took effect (a starved
     * worker may not have stepped again within the sleep) */
    assert_true(e.info.held_since >= t_a);
    /* B takes over: the start command. */
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    fs_fw_command b;
    assert_int_equal(
        fs_wire_command_unflatten(&fs_forwarder_model, r.start_command, r.start_count, &b), 0);
    assert_int_equal(b.reset, 1);
    assert_close_abs(b.tree_mass, 250.0, 0);
    fieldsim_ForwarderState fs;
    assert_int_equal(fs_dds_wait_state(g_b, wire_of("forwarder"), inst, TIMEOUT, &fs), 0);
    char err[256];
    fs_fw_params *p = fs_catalog_params_text(&fs_forwarder_model, ov, err, sizeof err);
    assert_non_null(p);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(b.setpoint[i] - fs.q[i]) < 0.05);
    assert_true(fabs(b.setpoint[1] - p->qd[1]) > 0.5); /* the boom raised, not sent back */
    free(p);
    /* Sent back unchanged: no reset (the step counter runs on), and the
     * directory shows the instance driven again. */
    const uint64_t step0 = engine_info(inst).step;
    send_fw(g_b, inst, 1, &b);
    fieldsim_StateHeader h = state_with_seq(g_b, inst, "forwarder", 1);
    assert_true(h.step >= step0);
    entry_when(inst, 0); /* the directory (and the engine) end the hold once it is applied */
    assert_int_equal(engine_info(inst).hold_reason, FS_HOLD_NONE);
    assert_int_equal(fs_dds_simple(g_b, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), 0);
    destroy(inst);
}

/* The flattened form refuses what does not fit the model. */
static void test_start_command_refused(void **st)
{
    (void)st;
    fs_fw_command c, was;
    memset(&c, 0, sizeof c);
    c.tree_mass = 12.5, c.reset = 7, c.setpoint[1] = 0.25;
    double v[fieldsim_START_MAX];
    const int n = fs_wire_command_flatten(&fs_forwarder_model, &c, v, fieldsim_START_MAX);
    assert_int_equal(n, 12);
    assert_int_equal(fs_wire_command_flatten(&fs_forwarder_model, &c, v, 11), -1);
    was = c;
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, v, 11, &c), -1);
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, v, 13, &c), -1);
    double bad[12];
    memcpy(bad, v, sizeof bad);
    bad[11] = 1.5; /* the reset counter: not an integer */
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, bad, 12, &c), -1);
    bad[11] = -1.0;
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, bad, 12, &c), -1);
    memcpy(bad, v, sizeof bad);
    bad[3] = NAN;
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, bad, 12, &c), -1);
    assert_memory_equal(&c, &was, sizeof c);
    memset(&c, 0, sizeof c);
    assert_int_equal(fs_wire_command_unflatten(&fs_forwarder_model, v, 12, &c), 0);
    assert_memory_equal(&c, &was, sizeof c);
}

/* ---- bad input ---------------------------------------------------------- */

static void expect_error(fieldsim_Request *q, fieldsim_Status want)
{
    fs_dds_reply r;
    int rc = request(g_a, q, &r);
    if (rc == 0 || r.status != want)
        fail_msg("%s: got %s (%s), expected %s", fs_dds_op_name(q->op),
                 fs_dds_status_name(r.status), r.reason, fs_dds_status_name(want));
    assert_true(strlen(r.reason) > 0);
}

static void test_bad_requests(void **st)
{
    (void)st;
    const char *m = first_machine();
    uint64_t inst = create(g_a, m, 50);
    fieldsim_Request q;

    fs_dds_request_init(&q, fieldsim_OP_CREATE, 0);
    q.server_id = SERVER_ID;
    snprintf(q.machine, sizeof q.machine, "digger");
    expect_error(&q, fieldsim_STATUS_UNKNOWN_MACHINE);
    snprintf(q.machine, sizeof q.machine, "%s", m);
    q.overrides = "{not json";
    expect_error(&q, fieldsim_STATUS_BAD_OVERRIDES);
    q.overrides = "[1, 2]";
    expect_error(&q, fieldsim_STATUS_BAD_OVERRIDES);
    q.overrides = "{\"no_such_parameter\": 1}";
    expect_error(&q, fieldsim_STATUS_BAD_OVERRIDES);
    q.overrides = "";
    q.dt = 5.0;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    q.dt = NAN;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    q.dt = 0.0;
    q.publish_hz = -3;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);

    fs_dds_request_init(&q, fieldsim_OP_PAUSE, FS_DDS_GID(SERVER_ID, 999999u));
    expect_error(&q, fieldsim_STATUS_UNKNOWN_INSTANCE);
    fs_dds_request_init(&q, fieldsim_OP_PAUSE, 12345); /* names no server */
    q.server_id = SERVER_ID;
    expect_error(&q, fieldsim_STATUS_UNKNOWN_INSTANCE);

    fs_dds_request_init(&q, fieldsim_OP_SET_RATE, inst);
    q.rate = -1.0;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    q.rate = INFINITY;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    q.rate = 1e-320; /* positive, but would overflow the pacing clock */
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    fs_dds_request_init(&q, fieldsim_OP_SET_PUBLISH, inst);
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST); /* publish_hz 0 */
    fs_dds_request_init(&q, fieldsim_OP_STEP, inst);
    q.steps = 0;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, inst);
    q.lockstep_on = true;
    q.lockstep_timeout = NAN;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    q.lockstep_timeout = -1.0;
    expect_error(&q, fieldsim_STATUS_BAD_REQUEST);
    /* (enum values outside the IDL enum are refused by Cyclone's serializer
     * on the sending side and by its deserializer on ours; the server
     * checks them anyway.) */

    /* after all that the instance still runs and the server answers */
    fieldsim_StateHeader h1 = next_state(g_a, inst, m), h2 = next_state(g_a, inst, m);
    assert_true(h2.step > h1.step);
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_PING, 0);
    q.server_id = SERVER_ID;
    assert_int_equal(request(g_a, &q, &r), 0);
    destroy(inst);
}

/* ---- no bookkeeping left behind ----------------------------------------- */

/* Take every sample of instance ih from reader; then whether the reader
 * still has that instance. A reader drops an instance only when it has no
 * samples left and no writer has it registered (then taking by its handle
 * is refused), so this sees the writer's registration from outside, per
 * reader (instance handles themselves are shared by the whole process). */
static int still_known(dds_entity_t reader, dds_instance_handle_t ih,
                       const dds_topic_descriptor_t *desc)
{
    void *buf = calloc(1, desc->m_size);
    void *ptrs[1] = {buf};
    dds_sample_info_t si;
    int n = -1;
    while (buf && (n = dds_take_instance_mask(reader, ptrs, &si, 1, 1, ih, DDS_ANY_STATE)) > 0) {
        dds_sample_free(buf, desc, DDS_FREE_CONTENTS);
        memset(buf, 0, desc->m_size); /* the next take must not reuse freed strings */
    }
    free(buf);
    return n >= 0;
}

/* Create/destroy churn must not leave state or directory instances behind
 * in the server's writers (and so in every reader): each destroyed
 * instance's keys are unregistered. Before, every instance ever created
 * stayed registered, and the server's heap grew with the churn. */
static void test_destroyed_instances_leave_no_instances(void **st)
{
    (void)st;
    enum { N = 6 };
    const char *m = first_machine();
    const fs_wire_types *t = &fs_wire_machines[wire_of(m)];
    dds_entity_t pp = dds_create_participant((dds_domainid_t)g_domain, NULL, NULL);
    assert_true(pp > 0);
    dds_qos_t *qs = fs_dds_qos_state(), *qd = fs_dds_qos_directory();
    dds_entity_t rs = dds_create_reader(
        pp, dds_create_topic(pp, t->state_desc, t->state_topic, NULL, NULL), qs, NULL);
    dds_entity_t ri = dds_create_reader(
        pp,
        dds_create_topic(pp, &fieldsim_InstanceInfo_desc, FS_DDS_TOPIC_INSTANCE_INFO, NULL, NULL),
        qd, NULL);
    dds_delete_qos(qs);
    dds_delete_qos(qd);
    assert_true(rs > 0 && ri > 0);
    uint64_t ids[N];
    dds_instance_handle_t hs[N], hi[N];
    for (int i = 0; i < N; i++) {
        ids[i] = create(g_a, m, 200);
        next_state(g_a, ids[i], m); /* it has published: its key is registered */
    }
    /* The observer has every one of them (so it can see them at all). */
    double deadline = fs_test_now() + TIMEOUT;
    int known;
    do {
        known = 0;
        for (int i = 0; i < N; i++) {
            any_state sk;
            memset(&sk, 0, sizeof sk);
            *fs_wire_state_instance(t, &sk) = ids[i];
            fieldsim_InstanceInfo ik;
            memset(&ik, 0, sizeof ik);
            ik.instance = ids[i];
            ik.overrides = "";
            hs[i] = dds_lookup_instance(rs, &sk);
            hi[i] = dds_lookup_instance(ri, &ik);
            known +=
                (hs[i] != DDS_HANDLE_NIL && still_known(rs, hs[i], t->state_desc)) +
                (hi[i] != DDS_HANDLE_NIL && still_known(ri, hi[i], &fieldsim_InstanceInfo_desc));
        }
        if (known < 2 * N)
            fs_test_sleep(0.02);
    } while (known < 2 * N && fs_test_now() < deadline);
    assert_int_equal(known, 2 * N);
    for (int i = 0; i < N; i++)
        destroy(ids[i]);
    deadline = fs_test_now() + TIMEOUT;
    do {
        known = 0;
        for (int i = 0; i < N; i++)
            known += still_known(rs, hs[i], t->state_desc) +
                     still_known(ri, hi[i], &fieldsim_InstanceInfo_desc);
        if (known)
            fs_test_sleep(0.05);
    } while (known && fs_test_now() < deadline);
    assert_int_equal(known, 0);
    dds_delete(pp);
}

/* An instance's overrides text is forgotten however it is destroyed (here
 * by the engine directly, as the gateway or a lock-step fallback would),
 * not only by a DDS destroy request. */
static void test_overrides_forgotten_on_any_destroy(void **st)
{
    (void)st;
    pthread_mutex_lock(&g_server->overrides_lock);
    size_t before = g_server->n_overrides;
    pthread_mutex_unlock(&g_server->overrides_lock);
    uint64_t inst = 0;
    fs_dds_reply r;
    assert_int_equal(fs_dds_create(g_a, SERVER_ID, "forwarder", "{\"tree_mass\": 400.0}", 0.001,
                                   1.0, 50, TIMEOUT, &inst, &r),
                     0);
    pthread_mutex_lock(&g_server->overrides_lock);
    size_t during = g_server->n_overrides;
    pthread_mutex_unlock(&g_server->overrides_lock);
    assert_int_equal(during, before + 1);
    assert_int_equal(fs_engine_destroy_instance(g_engine, FS_DDS_GID_LOCAL(inst)), FS_OK);
    pthread_mutex_lock(&g_server->overrides_lock);
    size_t after = g_server->n_overrides;
    pthread_mutex_unlock(&g_server->overrides_lock);
    assert_int_equal(after, before);
}

/* A client that asked something and went away (no lease) is forgotten with
 * its reply instance within a few liveness periods, seen from an independent
 * participant's Reply reader; before, the reply instance stayed registered
 * until the client's slot was needed again, so the reply writer's history
 * grew with client churn up to the table size. */
static void test_departed_client_forgotten(void **st)
{
    (void)st;
    dds_entity_t pp = dds_create_participant((dds_domainid_t)g_domain, NULL, NULL);
    assert_true(pp > 0);
    dds_qos_t *qr = fs_dds_qos_request();
    dds_entity_t rr = dds_create_reader(
        pp, dds_create_topic(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL), qr, NULL);
    dds_delete_qos(qr);
    assert_true(rr > 0);
    fs_test_sleep(0.3); /* matched before the reply is written (volatile) */
    char err[256];
    fs_dds_client *c = fs_dds_client_create(g_domain, "ctl-departing", true, err, sizeof err);
    assert_non_null(c);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(c, fieldsim_OP_PING, 0, TIMEOUT, &r), 0);
    fieldsim_Reply key;
    memset(&key, 0, sizeof key);
    snprintf(key.client_id, sizeof key.client_id, "%s", "ctl-departing");
    key.reason = "";
    dds_instance_handle_t ih = DDS_HANDLE_NIL;
    double deadline = fs_test_now() + TIMEOUT;
    while ((ih == DDS_HANDLE_NIL || !still_known(rr, ih, &fieldsim_Reply_desc)) &&
           fs_test_now() < deadline) {
        ih = dds_lookup_instance(rr, &key);
        fs_test_sleep(0.02);
    }
    assert_true(ih != DDS_HANDLE_NIL);
    fs_dds_client_destroy(c);
    deadline = fs_test_now() + TIMEOUT;
    while (still_known(rr, ih, &fieldsim_Reply_desc) && fs_test_now() < deadline)
        fs_test_sleep(0.05);
    assert_false(still_known(rr, ih, &fieldsim_Reply_desc));
    dds_delete(pp);
}

/* Commands a peer may send that must never reach a model. */
static void test_bad_commands_dropped(void **st)
{
    (void)st;
    const char *m = first_machine();
    fs_wire_machine wm = wire_of(m);
    const fs_wire_types *t = &fs_wire_machines[wm];
    uint64_t inst = create(g_a, m, 200);
    fs_dds_server_stats s0, s1;
    fs_dds_server_stats_get(g_server, &s0);
    union {
        fieldsim_ForwarderCommand f;
        fieldsim_ShovelCommand s;
    } w;
    memset(&w, 0, sizeof w);
    for (unsigned i = 0; i < t->n_command_fields; i++)
        if (t->command_fields[i].type == FS_FIELD_F64)
            ((double *)((char *)&w + t->command_fields[i].offset))[0] = NAN;
    *fs_wire_command_instance(t, &w) = inst;
    fs_wire_command_hdr(t, &w)->seq = 999;
    assert_int_equal(fs_dds_send_command(g_b, wm, &w), 0);
    /* and one for an instance that does not exist */
    memset(&w, 0, sizeof w);
    *fs_wire_command_instance(t, &w) = FS_DDS_GID(SERVER_ID, 888888u);
    fs_wire_command_hdr(t, &w)->seq = 1;
    assert_int_equal(fs_dds_send_command(g_b, wm, &w), 0);
    for (int i = 0; i < 300; i++) {
        fs_dds_server_stats_get(g_server, &s1);
        if (s1.commands_dropped >= s0.commands_dropped + 2)
            break;
        fs_test_sleep(0.01);
    }
    assert_true(s1.commands_dropped >= s0.commands_dropped + 2);
    assert_true(engine_info(inst).cmd_seq != 999);
    fieldsim_StateHeader h1 = next_state(g_a, inst, m), h2 = next_state(g_a, inst, m);
    assert_true(h2.step > h1.step);
    destroy(inst);
}

/* Samples a client's reply reader holds now (read, not taken; into our own
 * buffers: Debian's Cyclone 0.10.2 has crashed in reads on loan). */
static int replies_held(fs_dds_client *c)
{
    enum { N = 64 };
    void *ptrs[N];
    dds_sample_info_t si[N];
    for (int i = 0; i < N; i++)
        ptrs[i] = dds_alloc(fieldsim_Reply_desc.m_size);
    int n = dds_read_mask(fs_dds_client_reply_reader(c), ptrs, si, N, N, DDS_ANY_STATE);
    for (int i = 0; i < N; i++)
        dds_sample_free(ptrs[i], &fieldsim_Reply_desc, DDS_FREE_ALL);
    return n < 0 ? 0 : n;
}

/* Every client receives every Reply: an idle client (the gateway's, in
 * fieldsimd) kept the replies to every other client, an instance per client
 * that ever asked, for the life of the process. fs_dds_client_drop_replies
 * (the gateway's backend calls it every sweep) takes them. */
static void test_idle_client_drops_others_replies(void **st)
{
    (void)st;
    fs_dds_client_drop_replies(g_b);
    for (int i = 0; i < 5; i++) {
        fieldsim_Request q;
        fs_dds_reply r;
        fs_dds_request_init(&q, fieldsim_OP_PING, 0);
        q.server_id = SERVER_ID;
        assert_int_equal(request(g_a, &q, &r), 0);
    }
    /* g_b asked nothing; g_a's five replies reach it too (reliable: wait). */
    double until = fs_test_now() + TIMEOUT;
    while (replies_held(g_b) < 5 && fs_test_now() < until)
        fs_test_sleep(0.01);
    int held = replies_held(g_b);
    assert_true(held >= 5);
    int dropped = fs_dds_client_drop_replies(g_b);
    print_message("idle client held %d replies, dropped %d\n", held, dropped);
    assert_true(dropped >= held);
    assert_int_equal(replies_held(g_b), 0);
}

int main(void)
{
    if (!fs_catalog_count()) {
        fprintf(stderr, "no machine built: skipping\n");
        return 0;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_late_joiner_sees_directory),
        cmocka_unit_test(test_client_skipping_its_own_server),
        cmocka_unit_test(test_pause_resume),
        cmocka_unit_test(test_step_n_while_paused),
        cmocka_unit_test(test_reset),
        cmocka_unit_test(test_rate),
        cmocka_unit_test(test_lockstep),
        cmocka_unit_test(test_lease_and_commands),
        cmocka_unit_test(test_take_control_start_command),
        cmocka_unit_test(test_start_command_refused),
        cmocka_unit_test(test_bad_requests),
        cmocka_unit_test(test_bad_commands_dropped),
        cmocka_unit_test(test_destroyed_instances_leave_no_instances),
        cmocka_unit_test(test_overrides_forgotten_on_any_destroy),
        cmocka_unit_test(test_departed_client_forgotten),
        cmocka_unit_test(test_idle_client_drops_others_replies),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
