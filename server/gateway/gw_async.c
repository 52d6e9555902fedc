/* gw_async.c — backend requests that may block (the DDS backend waits up to
 * about a second for a remote server's reply) run on one request thread, so
 * the service thread keeps serving every other client meanwhile.
 *
 * Flow: the service thread validates a request (gw_dispatch.c), pauses
 * reading from that connection (so one client's requests still complete in
 * the order it sent them) and queues a job. The request thread makes the
 * backend call and moves the job to the done list, then wakes the service
 * thread with lws_cancel_service(). The service thread (gw_async_complete)
 * finishes the job — records a lease, sends the reply or the error, matched
 * to the request by its id — and resumes reading. Replies and errors are
 * never dropped: a job whose connection has gone is answered on the
 * session's new connection if it resumed, and a lease taken for a session
 * that no longer exists is handed back.
 *
 * One thread is enough: the DDS client serialises its requests anyway, and a
 * FIFO keeps backend operations in arrival order across clients.
 *
 * Threading: jobs are owned by the queue they are on (queue_mu); the backend
 * functions a job calls are the ones gw_backend.h marks callable off the
 * service thread for a backend whose blocks() says so. */
#include "gw_internal.h"
#include "catalog.h"
#include "fs_thread.h"

#include <stdlib.h>
#include <string.h>

static void *request_main(void *arg)
{
    fs_gateway *gw = arg;
    gw_async *a = &gw->async;
    pthread_mutex_lock(&a->mu);
    for (;;) {
        while (!a->todo && !a->stop)
            pthread_cond_wait(&a->cv, &a->mu);
        if (!a->todo) /* stop, and nothing left to do */
            break;
        gw_job *j = a->todo;
        a->todo = j->next;
        if (!a->todo)
            a->todo_tail = NULL;
        pthread_mutex_unlock(&a->mu);

        void *impl = gw->be.impl;
        const gw_backend_ops *ops = gw->be.ops;
        switch (j->kind) {
        case GW_JOB_CREATE:
            j->rc = ops->create(impl, fs_catalog_find(j->req.model), j->req.params, &j->req.copts,
                                &j->out_id, &j->err);
            break;
        case GW_JOB_DESTROY:
            j->rc = ops->destroy(impl, j->iid, &j->err);
            break;
        case GW_JOB_TIME:
            j->rc = ops->time_control(impl, j->iid, j->time_op, j->arg, &j->err);
            break;
        case GW_JOB_TAKE:
            j->rc = ops->take_lease(impl, j->iid, j->session, j->req.force, &j->err);
            break;
        case GW_JOB_RELEASE:
            j->rc = ops->release_lease(impl, j->iid, j->session, &j->err);
            break;
        case GW_JOB_WANT_RATE:
            ops->want_rate(impl, j->iid, j->arg);
            j->rc = 0;
            break;
        case GW_JOB_REPORT:
            j->rc = gw_instructor_report(j->path, j->req.name, &j->result, &j->err);
            break;
        }

        pthread_mutex_lock(&a->mu);
        j->next = a->done;
        a->done = j;
        pthread_mutex_unlock(&a->mu);
        atomic_store(&gw->async_done, 1);
        if (!atomic_exchange(&gw->wake_pending, 1))
            gw_wake(gw);
        pthread_mutex_lock(&a->mu);
    }
    pthread_mutex_unlock(&a->mu);
    return NULL;
}

int gw_async_start(fs_gateway *gw)
{
    gw_async *a = &gw->async;
    a->stop = 0;
    if (pthread_create(&a->thread, NULL, request_main, gw) != 0)
        return -1;
    fs_thread_name(a->thread, "fs-gw-requests");
    a->running = 1;
    return 0;
}

static void job_free(gw_job *j)
{
    gw_request_free(&j->req);
    free(j->path);
    json_decref(j->result);
    free(j);
}

void gw_async_stop(fs_gateway *gw)
{
    gw_async *a = &gw->async;
    if (!a->running)
        return;
    pthread_mutex_lock(&a->mu);
    a->stop = 1;
    pthread_cond_signal(&a->cv);
    pthread_mutex_unlock(&a->mu);
    pthread_join(a->thread, NULL); /* runs what was queued (lease releases) first */
    a->running = 0;
    while (a->done) {
        gw_job *j = a->done;
        a->done = j->next;
        job_free(j);
    }
}

gw_job *gw_job_new(gw_job_kind kind, gw_iid id, uint64_t session)
{
    gw_job *j = calloc(1, sizeof *j);
    if (!j)
        return NULL;
    j->kind = kind;
    j->iid = id;
    if (id)
        snprintf(j->id, sizeof j->id, "%llu", (unsigned long long)id);
    j->session = session;
    return j;
}

void gw_async_submit(fs_gateway *gw, gw_conn *c, gw_job *j)
{
    gw_async *a = &gw->async;
    if (c) {
        /* Hold this client's next messages until the reply is queued. */
        j->conn_serial = c->serial;
        c->async_pending++;
        if (c->wsi)
            lws_rx_flow_control(c->wsi, 0);
    }
    j->next = NULL;
    pthread_mutex_lock(&a->mu);
    if (a->todo_tail)
        a->todo_tail->next = j;
    else
        a->todo = j;
    a->todo_tail = j;
    pthread_cond_signal(&a->cv);
    pthread_mutex_unlock(&a->mu);
}

int gw_async_blocks(fs_gateway *gw, gw_iid id, const gw_create_opts *options)
{
    return gw->async.running && gw->be.ops->blocks && gw->be.ops->blocks(gw->be.impl, id, options);
}

static gw_session *session_by_num(fs_gateway *gw, uint64_t num)
{
    for (gw_session *s = gw->sessions; s; s = s->next)
        if (s->num == num)
            return s;
    return NULL;
}

void gw_destroy_orphan(fs_gateway *gw, gw_iid id)
{
    gw_job *j;
    if (gw_async_blocks(gw, id, NULL) && (j = gw_job_new(GW_JOB_DESTROY, id, 0)) != NULL) {
        gw_async_submit(gw, NULL, j);
        return;
    }
    gw_error e;
    gw->be.ops->destroy(gw->be.impl, id, &e);
}

/* A lease the backend granted that nobody will hold: give it back. */
static void hand_back(fs_gateway *gw, gw_iid id, uint64_t session)
{
    gw_job *r = gw_job_new(GW_JOB_RELEASE, id, session);
    if (r)
        gw_async_submit(gw, NULL, r);
}

/* The service-thread half of take_control (the backend granted the lease). */
static int finish_take(fs_gateway *gw, gw_session *s, gw_job *j, gw_error *e)
{
    if (gw_session_lease(s, j->iid))
        return 0; /* a resumed connection asked twice: one lease */
    if (s->n_leases == GW_MAX_LEASES)
        return gw_fail(e, GW_E_LIMIT, "a session holds at most %d leases", GW_MAX_LEASES);
    gw_inst *in = gw_inst_get(gw, j->iid, e);
    if (!in)
        return -1;
    unsigned char *cmd = calloc(1, in->model->command_size + 1);
    if (!cmd) {
        gw_inst_release(gw, in);
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    gw_session_add_lease(gw, s, in, cmd);
    return 0;
}

static void complete(fs_gateway *gw, gw_job *j)
{
    gw_conn *asker = NULL;
    for (gw_conn *c = gw->conns; c && j->conn_serial; c = c->next)
        if (c->serial == j->conn_serial)
            asker = c;
    gw_session *s = j->session ? session_by_num(gw, j->session) : NULL;
    gw_conn *to = s ? s->conn : NULL;
    if (j->kind == GW_JOB_TAKE && j->rc == 0) {
        if (!s)
            hand_back(gw, j->iid, j->session);
        else if (finish_take(gw, s, j, &j->err) != 0) {
            hand_back(gw, j->iid, j->session);
            j->rc = -1;
        }
    }
    json_t *answer = NULL;
    if (j->conn_serial) { /* a request that expects an answer */
        if (j->rc != 0)
            answer = gw_answer_error(&j->req, j->req.op, &j->err);
        else if (j->kind == GW_JOB_CREATE)
            answer = gw_answer_reply(&j->req, gw_created_reply(j->out_id, j->req.model));
        else if (j->kind == GW_JOB_REPORT) {
            answer = gw_answer_reply(&j->req, j->result);
            j->result = NULL; /* the answer has it */
        } else if (j->kind == GW_JOB_TAKE)
            answer =
                gw_answer_reply(&j->req, json_pack("{s:s, s:b}", "instance", j->id, "lease", 1));
        else
            answer = gw_answer_reply(&j->req, json_pack("{s:s}", "instance", j->id));
        if (j->rc != 0)
            gw->m.errors_out++;
    }
    if (answer && to && !to->close_code) {
        gw_conn_send(to, answer);
    } else if (answer && s) {
        /* Detached: the answer waits for the resume (or the session's end). */
        if (!s->parked)
            s->parked = json_array();
        if (!s->parked || json_array_append_new(s->parked, answer) != 0)
            json_decref(answer);
    } else {
        json_decref(answer);
    }
    if (!s && j->kind == GW_JOB_CREATE && j->rc == 0)
        gw_destroy_orphan(gw, j->out_id); /* its session ended meanwhile */
    if (asker && asker->async_pending && --asker->async_pending == 0 && asker->wsi)
        lws_rx_flow_control(asker->wsi, 1);
}

void gw_async_complete(fs_gateway *gw)
{
    if (!atomic_exchange(&gw->async_done, 0))
        return;
    gw_async *a = &gw->async;
    pthread_mutex_lock(&a->mu);
    gw_job *list = a->done;
    a->done = NULL;
    pthread_mutex_unlock(&a->mu);
    /* The done list is newest first: answer in the order they were asked. */
    gw_job *fifo = NULL;
    while (list) {
        gw_job *j = list;
        list = j->next;
        j->next = fifo;
        fifo = j;
    }
    while (fifo) {
        gw_job *j = fifo;
        fifo = j->next;
        complete(gw, j);
        job_free(j);
    }
}
