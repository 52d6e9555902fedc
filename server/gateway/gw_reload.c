/* gw_reload.c — SIGHUP: new tokens and TLS certificate, sessions kept.
 *
 * fs_gateway_reload() parses the new section on the caller's thread (main,
 * after SIGHUP) and hands it to the service thread through one atomic
 * pointer; the service thread swaps the tokens in at its next wake-up
 * (service_wakeup -> gw_reload_apply), so nothing that reads the token
 * table runs concurrently with the swap and no lock is needed. Connections
 * and sessions that already said hello keep their role; a new hello is
 * checked against the new tokens. The certificate and key are re-read from
 * the same paths (lws_tls_cert_updated). Listening address, port and TLS
 * on/off need a restart and are refused here with a reason. */
#include <libwebsockets.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gateway.h"
#include "gw_internal.h"

int fs_gateway_reload(fs_gateway *gw, const json_t *section, char *err, size_t errlen)
{
    gw_config *n = malloc(sizeof *n);
    if (!n) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    if (gw_config_parse(section, n, err, errlen) != 0) {
        free(n);
        return -1;
    }
    const char *why = NULL;
    if (strcmp(n->bind, gw->cfg.bind) != 0)
        why = "\"bind\"";
    else if (n->port != gw->cfg.port && n->port != 0 && n->port != gw->port)
        why = "\"port\"";
    else if (strcmp(n->tls_cert, gw->cfg.tls_cert) != 0 || strcmp(n->tls_key, gw->cfg.tls_key) != 0)
        why = "the TLS file paths (their contents are re-read)";
    if (why) {
        snprintf(err, errlen, "%s changed: that needs a restart; nothing reloaded", why);
        free(n);
        return -1;
    }
    free(atomic_exchange(&gw->reload_pending, n));
    if (gw->ctx)
        lws_cancel_service(gw->ctx);
    return 0;
}

void gw_reload_apply(fs_gateway *gw)
{
    gw_config *n = atomic_exchange(&gw->reload_pending, NULL);
    if (!n)
        return;
    memcpy(gw->cfg.tokens, n->tokens, sizeof gw->cfg.tokens);
    gw->cfg.n_tokens = n->n_tokens;
    memcpy(gw->cfg.tokens_file, n->tokens_file, sizeof gw->cfg.tokens_file);
    gw->cfg.min_token_length = n->min_token_length;
    gw->cfg.local_mode = n->local_mode;
    int tls = 0;
    if (gw->cfg.tls_cert[0])
        tls = lws_tls_cert_updated(gw->ctx, gw->cfg.tls_cert, gw->cfg.tls_key, NULL, 0, NULL, 0);
    fprintf(stderr, "gateway: reloaded: %u token(s)%s%s\n", gw->cfg.n_tokens,
            gw->cfg.tls_cert[0] ? "; TLS certificate " : "",
            gw->cfg.tls_cert[0] ? (tls == 0 ? "re-read" : "NOT re-read (kept the old one)") : "");
    gw->m.reloads++;
    free(n);
}
