/* record_sample.c — record the scripted session (record_session.h) into
 * DIR/session.mcap and write DIR/session.json, the manifest the node test
 * checks the file against with @mcap/core: the channels and their metadata
 * as this program created them, and every message as fieldsim's own reader
 * saw it (so the two readers must agree message for message).
 *
 *   record-sample DIR
 */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mcap_reader.h"
#include "record_session.h"

typedef struct ctx {
    json_t *schemas, *channels, *messages;
    const fs_session_result *res;
} ctx;

static int on_schema(void *u, uint16_t id, const char *name, const char *enc, const uint8_t *d,
                     size_t n)
{
    ctx *c = u;
    json_array_append_new(c->schemas, json_pack("{s:i,s:s,s:s,s:s%}", "id", id, "name", name,
                                                "encoding", enc, "data", (const char *)d, n));
    return 0;
}

static int on_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    ctx *c = u;
    unsigned inst = 0;
    sscanf(topic, "/fieldsim/%u/", &inst);
    const char *machine = inst == c->res->ids[0] ? "forwarder" : "shovel";
    char id_text[16];
    snprintf(id_text, sizeof id_text, "%u", inst);
    json_array_append_new(c->channels,
                          json_pack("{s:i,s:i,s:s,s:s,s:{s:s,s:s}}", "id", id, "schema_id", schema,
                                    "topic", topic, "encoding", enc, "metadata", "machine", machine,
                                    "instance", id_text));
    return 0;
}

static int on_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    ctx *c = u;
    char ts[32];
    snprintf(ts, sizeof ts, "%llu", (unsigned long long)t);
    json_array_append_new(c->messages, json_pack("{s:i,s:i,s:s,s:s%}", "channel", ch, "sequence",
                                                 seq, "log_time", ts, "data", (const char *)d, n));
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: record-sample DIR\n");
        return 2;
    }
    char path[4096], err[256];
    snprintf(path, sizeof path, "%s/session.mcap", argv[1]);
    fs_session_result res;
    if (fs_record_session(path, 50, &res, err, sizeof err) != 0) {
        fprintf(stderr, "record-sample: %s\n", err);
        return 1;
    }
    ctx c = {json_array(), json_array(), json_array(), &res};
    fs_mcap_visitor v = {on_schema, on_channel, on_message};
    fs_mcap_read_info info;
    if (fs_mcap_read_file(path, &v, &c, &info, err, sizeof err) != 0 || !info.complete) {
        fprintf(stderr, "record-sample: %s\n", info.complete ? err : "incomplete file");
        return 1;
    }
    json_t *m =
        json_pack("{s:{s:s,s:b,s:o,s:o,s:o}}", "session.mcap", "expect", "complete", "fieldsim", 1,
                  "schemas", c.schemas, "channels", c.channels, "messages", c.messages);
    snprintf(path, sizeof path, "%s/session.json", argv[1]);
    if (json_dump_file(m, path, JSON_INDENT(1)) != 0) {
        fprintf(stderr, "record-sample: cannot write %s\n", path);
        return 1;
    }
    json_decref(m);
    return 0;
}
