/* test_dds_secure.c — fieldsim on a DDS domain with DDS Security on
 * (Cyclone's authentication, access-control and cryptography plugins), on
 * loopback. The PKI is made by scripts/make-pki.sh into a temporary
 * directory: one CA with identities of every role, and a second, foreign CA.
 *
 * Cyclone takes one security configuration per process and domain, so every
 * identity runs as its own process: fieldsimd as "server", this test as
 * "gateway" (admin, the observer of what happened), and this test binary
 * again in peer mode (argv[1] == "peer") for each identity under test. A peer
 * tries to see the server, create, take the lease of a boot instance,
 * command it, and make raw command and request writers, and prints what
 * worked. Expected:
 *   admin ("controller")   everything; its command is applied
 *   operator               no create ("not permitted" from the server), the
 *                          lease and commands yes
 *   observer               sees the server; no request or command writer at
 *                          all (refused locally by access control), nothing
 *                          applied
 *   foreign CA, and no security config at all
 *                          see no server, get no answer, nothing applied
 * and the shipped controller example works end to end as an admin, and a
 * gateway-only fieldsimd sees the server's instances as the "gateway"
 * identity (and none without security). The server survives all of it. */
#include "fs_test.h"

#include <arpa/inet.h>
#include <inttypes.h>
#include <netinet/in.h>
#include <stdint.h>
#include <string.h>
#include <sys/socket.h>

#include "dds_client.h"
#include "dds_peers.h"
#include "dds_test.h"

#define SERVER_ID 4545u

static int g_domain;
static char g_dir[64], g_pki[96], g_rogue[96], g_config[128];
static char g_uri_plain[512], g_uri_secure[1024];
static pid_t g_server = -1;
static fs_dds_client *g_admin;
static uint64_t g_boot; /* the boot forwarder instance */

/* ---- peer mode: one identity's attempts, printed on one line ---------------- */

static const char *result(int rc, const fs_dds_reply *r)
{
    static char buf[64];
    if (rc == 0)
        return "ok";
    if (r->status == fieldsim_STATUS_OK)
        return "no_answer";
    snprintf(buf, sizeof buf, "%s", fs_dds_status_name(r->status));
    for (char *p = buf; *p; p++)
        if (*p == ' ')
            *p = '_';
    return buf;
}

static int raw_writer_allowed(dds_entity_t pp, const dds_topic_descriptor_t *desc,
                              const char *topic, const char *partition)
{
    dds_entity_t t = dds_create_topic(pp, desc, topic, NULL, NULL);
    if (t < 0)
        return 0;
    dds_qos_t *q = dds_create_qos();
    if (partition)
        dds_qset_partition(q, 1, &partition);
    dds_entity_t w = dds_create_writer(pp, t, q, NULL);
    dds_delete_qos(q);
    return w > 0;
}

static int peer_main(int argc, char **argv)
{
    if (argc != 6)
        return 2;
    int domain = atoi(argv[2]);
    uint32_t server = (uint32_t)strtoul(argv[3], NULL, 0);
    uint64_t inst = strtoull(argv[4], NULL, 0), seq = strtoull(argv[5], NULL, 0);
    char err[256];
    fs_dds_client *c = fs_dds_client_create(domain, NULL, false, err, sizeof err);
    if (!c) {
        printf("participant=0 (%s)\n", err);
        return 0;
    }
    int servers = fs_dds_wait_servers(c, 1, 3.0) == 0;
    fs_dds_reply r;
    uint64_t mine = 0;
    char create[64], take[64];
    int rc = fs_dds_create(c, server, "shovel", NULL, 0.01, 1.0, 10.0, 3.0, &mine, &r);
    snprintf(create, sizeof create, "%s", result(rc, &r));
    rc = fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, inst, 3.0, &r);
    snprintf(take, sizeof take, "%s", result(rc, &r));
    fieldsim_ForwarderCommand cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.instance = inst;
    cmd.hdr.seq = seq;
    int sent = fs_dds_send_command(c, FS_WIRE_FORWARDER, &cmd) == 0;
    /* repeat it for a while: reliable, but give discovery its time */
    for (int i = 0; i < 20 && sent; i++) {
        fs_dds_send_command(c, FS_WIRE_FORWARDER, &cmd);
        fs_test_sleep(0.05);
    }
    dds_entity_t pp = fs_dds_client_participant(c);
    int raw_command = raw_writer_allowed(pp, &fieldsim_ForwarderCommand_desc,
                                         fs_wire_machines[FS_WIRE_FORWARDER].command_topic, NULL);
    int raw_admin = raw_writer_allowed(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST,
                                       FS_DDS_PARTITION_ADMIN);
    int raw_operator = raw_writer_allowed(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST,
                                          FS_DDS_PARTITION_OPERATOR);
    if (mine)
        fs_dds_simple(c, fieldsim_OP_DESTROY, mine, 3.0, &r);
    printf("participant=1 servers=%d create=%s take=%s command=%d raw_command=%d "
           "raw_request_admin=%d raw_request_operator=%d\n",
           servers, create, take, sent, raw_command, raw_admin, raw_operator);
    fflush(stdout);
    fs_dds_client_destroy(c);
    return 0;
}

/* A trainee with a real observer certificate who signed himself admin
 * permissions with a CA of his own: the participant's security comes from
 * QoS properties (argv[6] = the good PKI for the identity, argv[7] = his
 * own for the permissions), raw entities only. It takes the lease and
 * commands in the admin partition; prints how many replies it got. */
static int forged_main(int argc, char **argv)
{
    if (argc != 8)
        return 2;
    int domain = atoi(argv[2]);
    uint32_t server = (uint32_t)strtoul(argv[3], NULL, 0);
    uint64_t inst = strtoull(argv[4], NULL, 0), seq = strtoull(argv[5], NULL, 0);
    const char *good = argv[6], *own = argv[7];
    char v[6][256];
    snprintf(v[0], sizeof v[0], "file:%s/ca.pem", good);
    snprintf(v[1], sizeof v[1], "file:%s/observer.pem", good);
    snprintf(v[2], sizeof v[2], "file:%s/observer.key", good);
    snprintf(v[3], sizeof v[3], "file:%s/ca.pem", own);
    snprintf(v[4], sizeof v[4], "file:%s/governance.p7s", own);
    snprintf(v[5], sizeof v[5], "file:%s/permissions.p7s", own);
    dds_qos_t *q = dds_create_qos();
    dds_qset_prop(q, "dds.sec.auth.library.path", "dds_security_auth");
    dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
    dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
    dds_qset_prop(q, "dds.sec.crypto.library.path", "dds_security_crypto");
    dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
    dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
    dds_qset_prop(q, "dds.sec.access.library.path", "dds_security_ac");
    dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
    dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
    dds_qset_prop(q, "dds.sec.auth.identity_ca", v[0]);
    dds_qset_prop(q, "dds.sec.auth.identity_certificate", v[1]);
    dds_qset_prop(q, "dds.sec.auth.private_key", v[2]);
    dds_qset_prop(q, "dds.sec.access.permissions_ca", v[3]);
    dds_qset_prop(q, "dds.sec.access.governance", v[4]);
    dds_qset_prop(q, "dds.sec.access.permissions", v[5]);
    dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, q, NULL);
    dds_delete_qos(q);
    if (pp < 0) {
        printf("participant=0 (%s)\n", dds_strretcode(pp));
        return 0;
    }
    dds_entity_t treq =
        dds_create_topic(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t trep = dds_create_topic(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL);
    dds_entity_t tcmd =
        dds_create_topic(pp, &fieldsim_ForwarderCommand_desc,
                         fs_wire_machines[FS_WIRE_FORWARDER].command_topic, NULL, NULL);
    dds_qos_t *qr = fs_dds_qos_request();
    const char *admin = FS_DDS_PARTITION_ADMIN;
    dds_entity_t rep = dds_create_reader(pp, trep, qr, NULL);
    dds_qset_partition(qr, 1, &admin);
    dds_entity_t req = dds_create_writer(pp, treq, qr, NULL);
    dds_delete_qos(qr);
    dds_qos_t *qc = fs_dds_qos_command();
    dds_entity_t cmdw = dds_create_writer(pp, tcmd, qc, NULL);
    dds_delete_qos(qc);
    int replies = 0;
    for (int i = 0; i < 40; i++) {
        fieldsim_Request r;
        fs_dds_request_init(&r, fieldsim_OP_TAKE_CONTROL, inst);
        snprintf(r.client_id, sizeof r.client_id, "forged-admin");
        r.request_id = 1;
        r.server_id = server;
        dds_write(req, &r);
        fieldsim_ForwarderCommand c;
        memset(&c, 0, sizeof c);
        c.instance = inst;
        c.hdr.seq = seq;
        snprintf(c.hdr.client_id, sizeof c.hdr.client_id, "forged-admin");
        dds_write(cmdw, &c);
        fs_test_sleep(0.05);
        void *ptrs[4] = {0};
        dds_sample_info_t si[4];
        int n = dds_take(rep, ptrs, si, 4, 4);
        for (int k = 0; k < n; k++)
            replies += si[k].valid_data;
        if (n > 0)
            dds_return_loan(rep, ptrs, n);
    }
    printf("participant=1 writers=%d replies=%d\n", req > 0 && cmdw > 0, replies);
    fflush(stdout);
    dds_delete(pp);
    return 0;
}

/* ---- the test side ------------------------------------------------------------ */

/* Start argv with the security environment of `identity` in `pki` (NULL pki:
 * no security at all); its stdout into *out_fd when out_fd is given. */
static pid_t spawn_as(const char *pki, const char *identity, const char *const argv[], int *out_fd)
{
    int fds[2] = {-1, -1};
    if (out_fd && pipe(fds) != 0)
        return -1;
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent)
            _exit(127);
        if (out_fd) {
            dup2(fds[1], 1);
            close(fds[0]);
            close(fds[1]);
        } else if (!freopen("/dev/null", "w", stdout))
            _exit(127);
        if (pki) {
            setenv("CYCLONEDDS_URI", g_uri_secure, 1);
            setenv("FIELDSIM_PKI", pki, 1);
            setenv("FIELDSIM_IDENTITY", identity, 1);
        } else {
            setenv("CYCLONEDDS_URI", g_uri_plain, 1);
            unsetenv("FIELDSIM_PKI");
        }
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    if (out_fd) {
        close(fds[1]);
        *out_fd = fds[0];
    }
    return pid;
}

static int run(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    snprintf(g_dir, sizeof g_dir, "/tmp/fieldsim-secure-XXXXXX");
    if (!mkdtemp(g_dir))
        return -1;
    snprintf(g_pki, sizeof g_pki, "%s/pki", g_dir);
    snprintf(g_rogue, sizeof g_rogue, "%s/rogue", g_dir);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "sh %s -d %s >/dev/null", FS_MAKE_PKI, g_pki);
    if (run(cmd) != 0)
        return -1;
    /* a CA of its own, with the same subject names and an admin grant */
    snprintf(cmd, sizeof cmd,
             "sh %s -d %s -c 'rogue CA' controller:admin observer:admin >/dev/null", FS_MAKE_PKI,
             g_rogue);
    if (run(cmd) != 0)
        return -1;
    snprintf(g_uri_plain, sizeof g_uri_plain, "file://%s/config/cyclonedds.xml", FS_SOURCE_DIR);
    snprintf(g_uri_secure, sizeof g_uri_secure, "%s,file://%s/config/cyclonedds-secure.xml",
             g_uri_plain, FS_SOURCE_DIR);
    snprintf(g_config, sizeof g_config, "%s/fieldsimd.json", g_dir);
    FILE *f = fopen(g_config, "w");
    if (!f)
        return -1;
    fprintf(f,
            "{\"server\": {\"id\": %u, \"workers\": 1},\n"
            " \"dds\": {\"domain\": %d, \"directory_period_s\": 0.5},\n"
            " \"instances\": [{\"machine\": \"forwarder\", \"publish_hz\": 50}]}\n",
            SERVER_ID, g_domain);
    fclose(f);
    const char *argv[] = {FS_FIELDSIMD, "--config", g_config, "--no-gateway", NULL};
    g_server = spawn_as(g_pki, "server", argv, NULL);
    /* this process: the admin identity "gateway" */
    setenv("CYCLONEDDS_URI", g_uri_secure, 1);
    setenv("FIELDSIM_PKI", g_pki, 1);
    setenv("FIELDSIM_IDENTITY", "gateway", 1);
    char err[256];
    g_admin = fs_dds_client_create(g_domain, NULL, true, err, sizeof err);
    if (!g_admin) {
        fprintf(stderr, "admin client: %s\n", err);
        return -1;
    }
    if (fs_dds_wait_servers(g_admin, 1, 20.0) != 0)
        return -1;
    fs_dds_instance_entry e[8];
    for (int tries = 0; tries < 200 && !g_boot; tries++) {
        int n = fs_dds_list_instances(g_admin, e, 8);
        for (int i = 0; i < n && i < 8; i++)
            if (e[i].info.server_id == SERVER_ID && strcmp(e[i].info.machine, "forwarder") == 0)
                g_boot = e[i].info.instance;
        fs_test_sleep(0.05);
    }
    return g_boot ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    fs_dds_client_destroy(g_admin);
    if (g_server > 0) {
        kill(g_server, SIGTERM);
        fs_test_wait_exit(g_server, 10.0);
    }
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", g_dir);
    run(cmd);
    return 0;
}

/* Run a peer as `identity` from `pki`; its report line into out. */
static void peer(const char *pki, const char *identity, uint64_t seq, char *out, size_t len)
{
    char domain[16], server[16], inst[32], seqs[32];
    snprintf(domain, sizeof domain, "%d", g_domain);
    snprintf(server, sizeof server, "%u", SERVER_ID);
    snprintf(inst, sizeof inst, "%" PRIu64, g_boot);
    snprintf(seqs, sizeof seqs, "%" PRIu64, seq);
    const char *argv[] = {FS_SELF, "peer", domain, server, inst, seqs, NULL};
    int fd;
    pid_t pid = spawn_as(pki, identity, argv, &fd);
    assert_true(pid > 0);
    FILE *f = fdopen(fd, "r");
    out[0] = '\0';
    if (!fgets(out, (int)len, f))
        out[0] = '\0';
    fclose(f);
    assert_int_equal(fs_test_wait_exit(pid, 60.0), 0);
    out[strcspn(out, "\n")] = '\0';
    printf("    %s: %s\n", identity ? identity : "no security", out);
}

/* Was a command with this seq applied to the boot instance (its state
 * echoes the last applied seq), within `samples` state samples? */
static int applied(uint64_t seq, int samples)
{
    fieldsim_ForwarderState s;
    for (int i = 0; i < samples; i++) {
        if (fs_dds_wait_state(g_admin, FS_WIRE_FORWARDER, g_boot, 5.0, &s) != 0)
            fail_msg("no state from the boot instance");
        if (s.hdr.cmd_seq == seq)
            return 1;
    }
    return 0;
}

/* Wait until nobody holds the boot instance (a peer's lease ends with it). */
static void wait_free(void)
{
    fs_dds_instance_entry e;
    for (int i = 0; i < 200; i++) {
        if (fs_dds_wait_instance(g_admin, g_boot, true, 5.0, &e) == 0 && !e.info.controller[0])
            return;
        fs_test_sleep(0.05);
    }
    fail_msg("the boot instance stays held");
}

static void assert_server_alive(void)
{
    assert_int_equal(waitpid(g_server, NULL, WNOHANG), 0);
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_PING, 0);
    q.server_id = SERVER_ID;
    assert_int_equal(fs_dds_request(g_admin, &q, 5.0, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_OK);
}

static int instances_now(void)
{
    fs_dds_instance_entry e[16];
    return fs_dds_list_instances(g_admin, e, 16);
}

static void test_admin_does_everything(void **st)
{
    (void)st;
    char line[512];
    peer(g_pki, "controller", 0xad1, line, sizeof line);
    assert_string_equal(line, "participant=1 servers=1 create=ok take=ok command=1 raw_command=1 "
                              "raw_request_admin=1 raw_request_operator=1");
    /* its command was applied while it held the lease (and stays in effect,
     * echoed in every state, until another one is applied) */
    assert_true(applied(0xad1, 50));
    wait_free();
    assert_server_alive();
}

static void test_operator_commands_but_creates_nothing(void **st)
{
    (void)st;
    int before = instances_now();
    char line[512];
    peer(g_pki, "operator", 0x0e7, line, sizeof line);
    assert_string_equal(line, "participant=1 servers=1 create=not_permitted take=ok command=1 "
                              "raw_command=1 raw_request_admin=0 raw_request_operator=1");
    assert_true(applied(0x0e7, 50));
    assert_int_equal(instances_now(), before);
    wait_free();
    assert_server_alive();
}

static void test_observer_gets_nothing_done(void **st)
{
    (void)st;
    int before = instances_now();
    char line[512];
    peer(g_pki, "observer", 0x0b5, line, sizeof line);
    assert_string_equal(line, "participant=1 servers=1 create=not_permitted take=not_permitted "
                              "command=0 raw_command=0 raw_request_admin=0 raw_request_operator=0");
    assert_false(applied(0x0b5, 50));
    assert_int_equal(instances_now(), before);
    assert_server_alive();
}

static void test_forged_permissions_get_nothing_done(void **st)
{
    (void)st;
    char domain[16], server[16], inst[32];
    snprintf(domain, sizeof domain, "%d", g_domain);
    snprintf(server, sizeof server, "%u", SERVER_ID);
    snprintf(inst, sizeof inst, "%" PRIu64, g_boot);
    const char *argv[] = {FS_SELF, "forged", domain, server, inst, "4077", g_pki, g_rogue, NULL};
    int fd;
    pid_t pid = spawn_as(NULL, NULL, argv, &fd);
    assert_true(pid > 0);
    char line[256] = "";
    FILE *f = fdopen(fd, "r");
    if (!fgets(line, sizeof line, f))
        line[0] = '\0';
    fclose(f);
    assert_int_equal(fs_test_wait_exit(pid, 60.0), 0);
    line[strcspn(line, "\n")] = '\0';
    printf("    observer with forged admin permissions: %s\n", line);
    /* its own (forged) permissions let it make the writers; the server,
     * checking them against the real permissions CA, ignores it */
    assert_string_equal(line, "participant=1 writers=1 replies=0");
    assert_false(applied(4077, 50));
    assert_server_alive();
}

static void test_foreign_ca_gets_nothing_done(void **st)
{
    (void)st;
    int before = instances_now();
    char line[512];
    peer(g_rogue, "controller", 0xf0e, line, sizeof line);
    /* its own permissions let it make writers, but nobody talks to it */
    assert_string_equal(line, "participant=1 servers=0 create=no_answer take=no_answer command=1 "
                              "raw_command=1 raw_request_admin=1 raw_request_operator=1");
    assert_false(applied(0xf0e, 50));
    assert_int_equal(instances_now(), before);
    assert_server_alive();
}

static void test_no_security_gets_nothing_done(void **st)
{
    (void)st;
    int before = instances_now();
    char line[512];
    peer(NULL, NULL, 0x0de, line, sizeof line);
    assert_string_equal(line, "participant=1 servers=0 create=no_answer take=no_answer command=1 "
                              "raw_command=1 raw_request_admin=1 raw_request_operator=1");
    assert_false(applied(0x0de, 50));
    assert_int_equal(instances_now(), before);
    assert_server_alive();
}

/* A free TCP port on 127.0.0.1 (bound, read back, released). */
static int free_port(void)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t len = sizeof a;
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, sizeof a) != 0 ||
        getsockname(fd, (struct sockaddr *)&a, &len) != 0)
        fail_msg("no free port");
    close(fd);
    return ntohs(a.sin_port);
}

/* fieldsim_instances from the gateway's /metrics; -1 when it does not answer. */
static int gateway_instances(int port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a = {.sin_family = AF_INET,
                            .sin_port = htons((uint16_t)port),
                            .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
    const char req[] = "GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    if (write(fd, req, sizeof req - 1) != (ssize_t)(sizeof req - 1)) {
        close(fd);
        return -1;
    }
    static char buf[1 << 16];
    size_t n = 0;
    ssize_t k;
    while (n < sizeof buf - 1 && (k = read(fd, buf + n, sizeof buf - 1 - n)) > 0)
        n += (size_t)k;
    close(fd);
    buf[n] = '\0';
    /* fieldsim_instances{machine="...",server="..."} N, one line per group */
    int total = -1;
    for (const char *m = buf; (m = strstr(m, "\nfieldsim_instances{"));) {
        const char *v = strchr(m, '}');
        if (!v)
            break;
        total = (total < 0 ? 0 : total) + atoi(v + 2);
        m = v;
    }
    if (total < 0 && strstr(buf, "# TYPE fieldsim_instances gauge"))
        total = 0; /* the family without samples: no instances */
    return total;
}

/* A gateway-only fieldsimd takes the secure configuration like any client:
 * as the "gateway" identity it lists the server's instance; the same
 * gateway without security sees none. */
static void test_gateway_takes_the_secure_config(void **st)
{
    (void)st;
    char domain[16], port_s[2][16];
    snprintf(domain, sizeof domain, "%d", g_domain);
    int port[2] = {free_port(), 0};
    port[1] = free_port();
    snprintf(port_s[0], sizeof port_s[0], "%d", port[0]);
    snprintf(port_s[1], sizeof port_s[1], "%d", port[1]);
    const char *secure[] = {FS_FIELDSIMD, "--gateway-only", "--domain", domain,
                            "--port",     port_s[0],        NULL};
    const char *plain[] = {FS_FIELDSIMD, "--gateway-only", "--domain", domain,
                           "--port",     port_s[1],        NULL};
    pid_t gs = spawn_as(g_pki, "gateway", secure, NULL);
    pid_t gp = spawn_as(NULL, NULL, plain, NULL);
    int seen = -1, unsecured = -1;
    for (int i = 0; i < 200 && seen < 1; i++) {
        seen = gateway_instances(port[0]);
        fs_test_sleep(0.05);
    }
    /* the unsecured one has had as long, and discovery on loopback takes
     * well under a second */
    fs_test_sleep(1.0);
    for (int i = 0; i < 100 && unsecured < 0; i++) {
        unsecured = gateway_instances(port[1]);
        fs_test_sleep(0.05);
    }
    kill(gs, SIGTERM);
    kill(gp, SIGTERM);
    assert_int_equal(fs_test_wait_exit(gs, 10.0), 0);
    assert_int_equal(fs_test_wait_exit(gp, 10.0), 0);
    assert_int_equal(seen, instances_now());
    assert_int_equal(unsecured, 0);
    assert_server_alive();
}

static void test_controller_example_end_to_end(void **st)
{
    (void)st;
    char domain[16], server[16];
    snprintf(domain, sizeof domain, "%d", g_domain);
    snprintf(server, sizeof server, "%u", SERVER_ID);
    const char *argv[] = {FS_TRACK, "--domain", domain, "--server", server, "--rate", "4", NULL};
    pid_t pid = spawn_as(g_pki, "controller", argv, NULL);
    assert_int_equal(fs_test_wait_exit(pid, 90.0), 0);
    assert_server_alive();
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "peer") == 0)
        return peer_main(argc, argv);
    if (argc > 1 && strcmp(argv[1], "forged") == 0)
        return forged_main(argc, argv);
    signal(SIGPIPE, SIG_IGN);
    if (getenv("FS_TEST_FILTER"))
        cmocka_set_test_filter(getenv("FS_TEST_FILTER"));
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_admin_does_everything),
        cmocka_unit_test(test_operator_commands_but_creates_nothing),
        cmocka_unit_test(test_observer_gets_nothing_done),
        cmocka_unit_test(test_forged_permissions_get_nothing_done),
        cmocka_unit_test(test_foreign_ca_gets_nothing_done),
        cmocka_unit_test(test_no_security_gets_nothing_done),
        cmocka_unit_test(test_gateway_takes_the_secure_config),
        cmocka_unit_test(test_controller_example_end_to_end),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
