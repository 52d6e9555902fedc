/* fuzz_proto.c — libFuzzer target for the gateway's inbound path: every byte
 * string goes through gw_request_parse(), and what parses goes on through
 * command decoding and field selection against the test machine's tables,
 * exactly as the dispatcher would use them. Crashes, leaks (ASan), undefined
 * behaviour (UBSan) and broken invariants (abort below) are findings. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gw_fields.h"
#include "gw_proto.h"
#include "test_cart.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gw_request r;
    gw_error e;
    int rc = gw_request_parse((const char *)data, size, &r, &e);
    const fs_model *m = &test_cart_model;
    if (rc != 0) {
        /* Every refusal names a code and says why. */
        if (e.code == GW_OK || e.message[0] == 0)
            abort();
    } else if (r.op == GW_OP_COMMAND) {
        test_cart_command cmd, before;
        memset(&cmd, 0, sizeof cmd);
        before = cmd;
        if (gw_decode_command(m->command_fields, m->n_command_fields, m->command_size, r.fields,
                              r.events, &cmd, &e) != 0 &&
            memcmp(&cmd, &before, sizeof cmd) != 0)
            abort(); /* all or nothing */
    } else if (r.op == GW_OP_SUBSCRIBE) {
        gw_mask mask;
        if (gw_mask_select(m->obs_fields, m->n_obs_fields, r.fields, &mask, &e) == 0) {
            test_cart_obs obs;
            memset(&obs, 0, sizeof obs);
            json_t *j = gw_encode_fields(m->obs_fields, m->n_obs_fields, &obs, &mask);
            if (!j)
                abort();
            json_decref(j);
        }
    }
    if (r.instance[0] && strlen(r.instance) >= GW_ID_MAX)
        abort();
    gw_request_free(&r);
    return 0;
}
