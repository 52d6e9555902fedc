/* mcap_writer.c — the MCAP writer (see mcap_writer.h for the layout and why
 * it is written by hand). Record layouts follow the MCAP specification's
 * record tables field by field; opcodes are named below. */
#include "mcap_writer.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <zlib.h>
#include <zstd.h>

#include "mcap_buf.h"
#include "mcap_format.h"

#define ZSTD_LEVEL                                                                                 \
    1 /* DEFAULT [P]: fastest regular level; 20 % less writer CPU than 3 (callgrind,               \
         docs/recording.md) */

/* (log_time, offset) pairs of one channel's messages in the current chunk. */
typedef struct chan_index {
    fs_buf entries;
    uint64_t total; /* messages on this channel in the whole file */
} chan_index;

struct fs_mcap_writer {
    FILE *f;
    fs_mcap_writer_options opt;
    uint64_t pos;   /* bytes written to the file */
    uLong data_crc; /* CRC32 of every byte written before Data End */
    char err[160];

    fs_buf chunk;                /* records of the open chunk (uncompressed) */
    uint64_t chunk_t0, chunk_t1; /* its message time range */
    uint64_t chunk_msgs;
    fs_buf packed; /* compression output (reused) */
    ZSTD_CCtx *zctx;

    fs_buf schemas, channels; /* whole records, repeated in the summary */
    fs_buf chunk_indexes;     /* whole Chunk Index records */
    chan_index *chans;        /* by channel id - 1 */
    uint16_t n_schemas, n_channels;

    uint64_t messages, t0, t1;
    uint32_t chunks;
};

static void fail(fs_mcap_writer *w, const char *what)
{
    if (!w->err[0])
        snprintf(w->err, sizeof w->err, "%s: %s", what, errno ? strerror(errno) : "failed");
}

static int failed(const fs_mcap_writer *w)
{
    return w->err[0] != 0;
}

static void file_put(fs_mcap_writer *w, const void *p, size_t n, uLong *crc)
{
    if (failed(w) || n == 0)
        return;
    errno = 0;
    if (fwrite(p, 1, n, w->f) != n) {
        fail(w, "write");
        return;
    }
    if (crc)
        *crc = crc32(*crc, p, (uInt)n);
    w->pos += n;
}

/* One record <op><u64 length><content> to the file. */
static void file_record(fs_mcap_writer *w, uint8_t op, const fs_buf *content, uLong *crc)
{
    fs_buf h = {0};
    fs_buf_u8(&h, op);
    fs_buf_u64(&h, content->n);
    if (h.oom || content->oom) {
        errno = ENOMEM;
        fail(w, "record");
    }
    file_put(w, h.p, h.n, crc);
    file_put(w, content->p, content->n, crc);
    fs_buf_free(&h);
}

/* One record into a buffer (the open chunk, the summary copies). */
static void buf_record(fs_buf *dst, uint8_t op, const fs_buf *content)
{
    fs_buf_u8(dst, op);
    fs_buf_u64(dst, content->n);
    fs_buf_put(dst, content->p, content->n);
    if (content->oom)
        dst->oom = 1;
}

fs_mcap_writer *fs_mcap_open(const char *path, const fs_mcap_writer_options *opt, char *err,
                             size_t errlen)
{
    fs_mcap_writer *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    if (opt)
        w->opt = *opt;
    else
        w->opt.compression = FS_MCAP_ZSTD;
    if (w->opt.chunk_size == 0)
        w->opt.chunk_size = 262144;
    if (!w->opt.library)
        w->opt.library = "fieldsim";
    w->data_crc = crc32(0L, Z_NULL, 0);
    w->f = fopen(path, "wb");
    if (!w->f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        free(w);
        return NULL;
    }
    if (w->opt.compression == FS_MCAP_ZSTD && !(w->zctx = ZSTD_createCCtx())) {
        snprintf(err, errlen, "zstd: out of memory");
        fclose(w->f);
        free(w);
        return NULL;
    }
    file_put(w, FS_MCAP_MAGIC, FS_MCAP_MAGIC_LEN, &w->data_crc);
    fs_buf h = {0};
    fs_buf_str(&h, ""); /* profile: none of the well-known ones */
    fs_buf_str(&h, w->opt.library);
    file_record(w, FS_MCAP_OP_HEADER, &h, &w->data_crc);
    fs_buf_free(&h);
    if (fflush(w->f) != 0)
        fail(w, "flush");
    if (failed(w)) {
        snprintf(err, errlen, "%s: %s", path, w->err);
        fs_mcap_abandon(w);
        return NULL;
    }
    return w;
}

uint16_t fs_mcap_add_schema(fs_mcap_writer *w, const char *name, const char *encoding,
                            const void *data, size_t len)
{
    if (!w || failed(w) || w->n_schemas == UINT16_MAX)
        return 0;
    uint16_t id = (uint16_t)(w->n_schemas + 1);
    fs_buf c = {0};
    fs_buf_u16(&c, id);
    fs_buf_str(&c, name);
    fs_buf_str(&c, encoding);
    fs_buf_u32(&c, (uint32_t)len);
    fs_buf_put(&c, data, len);
    buf_record(&w->chunk, FS_MCAP_OP_SCHEMA, &c);
    buf_record(&w->schemas, FS_MCAP_OP_SCHEMA, &c);
    fs_buf_free(&c);
    if (w->chunk.oom || w->schemas.oom) {
        errno = ENOMEM;
        fail(w, "schema");
        return 0;
    }
    w->n_schemas = id;
    return id;
}

uint16_t fs_mcap_add_channel(fs_mcap_writer *w, uint16_t schema_id, const char *topic,
                             const char *message_encoding, const char *const *keys,
                             const char *const *values, unsigned n_meta)
{
    if (!w || failed(w) || w->n_channels == UINT16_MAX || schema_id > w->n_schemas)
        return 0;
    chan_index *ch = realloc(w->chans, (w->n_channels + 1u) * sizeof *ch);
    if (!ch) {
        errno = ENOMEM;
        fail(w, "channel");
        return 0;
    }
    w->chans = ch;
    memset(&ch[w->n_channels], 0, sizeof *ch);
    uint16_t id = (uint16_t)(w->n_channels + 1);
    fs_buf meta = {0};
    for (unsigned i = 0; i < n_meta; i++) {
        fs_buf_str(&meta, keys[i]);
        fs_buf_str(&meta, values[i]);
    }
    fs_buf c = {0};
    fs_buf_u16(&c, id);
    fs_buf_u16(&c, schema_id);
    fs_buf_str(&c, topic);
    fs_buf_str(&c, message_encoding);
    fs_buf_u32(&c, (uint32_t)meta.n);
    fs_buf_put(&c, meta.p, meta.n);
    if (meta.oom)
        c.oom = 1;
    buf_record(&w->chunk, FS_MCAP_OP_CHANNEL, &c);
    buf_record(&w->channels, FS_MCAP_OP_CHANNEL, &c);
    fs_buf_free(&c);
    fs_buf_free(&meta);
    if (w->chunk.oom || w->channels.oom) {
        errno = ENOMEM;
        fail(w, "channel");
        return 0;
    }
    w->n_channels = id;
    return id;
}

int fs_mcap_write(fs_mcap_writer *w, uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                  uint64_t publish_time, const void *data, size_t len)
{
    if (!w || failed(w))
        return -1;
    if (channel_id == 0 || channel_id > w->n_channels) {
        errno = EINVAL;
        fail(w, "message on an unknown channel");
        return -1;
    }
    chan_index *ch = &w->chans[channel_id - 1];
    fs_buf_u64(&ch->entries, log_time);
    fs_buf_u64(&ch->entries, w->chunk.n); /* offset of the record in the chunk */
    fs_buf_u8(&w->chunk, FS_MCAP_OP_MESSAGE);
    fs_buf_u64(&w->chunk, 2 + 4 + 8 + 8 + (uint64_t)len);
    fs_buf_u16(&w->chunk, channel_id);
    fs_buf_u32(&w->chunk, sequence);
    fs_buf_u64(&w->chunk, log_time);
    fs_buf_u64(&w->chunk, publish_time);
    fs_buf_put(&w->chunk, data, len);
    if (w->chunk.oom || ch->entries.oom) {
        errno = ENOMEM;
        fail(w, "message");
        return -1;
    }
    if (w->chunk_msgs == 0 || log_time < w->chunk_t0)
        w->chunk_t0 = log_time;
    if (w->chunk_msgs == 0 || log_time > w->chunk_t1)
        w->chunk_t1 = log_time;
    if (w->messages == 0 || log_time < w->t0)
        w->t0 = log_time;
    if (w->messages == 0 || log_time > w->t1)
        w->t1 = log_time;
    w->chunk_msgs++;
    w->messages++;
    ch->total++;
    if (w->chunk.n >= w->opt.chunk_size)
        return fs_mcap_flush(w);
    return 0;
}

/* The chunk's records field: compressed into w->packed, or as is. */
static int pack(fs_mcap_writer *w, const uint8_t **out, size_t *out_n, const char **name)
{
    *out = w->chunk.p;
    *out_n = w->chunk.n;
    *name = "";
    if (w->opt.compression != FS_MCAP_ZSTD)
        return 0;
    size_t bound = ZSTD_compressBound(w->chunk.n);
    w->packed.n = 0;
    if (fs_buf_reserve(&w->packed, bound) != 0) {
        errno = ENOMEM;
        fail(w, "chunk");
        return -1;
    }
    size_t n = ZSTD_compressCCtx(w->zctx, w->packed.p, bound, w->chunk.p, w->chunk.n, ZSTD_LEVEL);
    if (ZSTD_isError(n)) {
        errno = 0;
        snprintf(w->err, sizeof w->err, "zstd: %s", ZSTD_getErrorName(n));
        return -1;
    }
    *out = w->packed.p;
    *out_n = n;
    *name = "zstd";
    return 0;
}

int fs_mcap_flush(fs_mcap_writer *w)
{
    if (!w || failed(w))
        return -1;
    if (w->chunk.n == 0)
        return 0;
    const uint8_t *records;
    size_t records_n;
    const char *compression;
    if (pack(w, &records, &records_n, &compression) != 0)
        return -1;
    uint32_t crc = (uint32_t)crc32(crc32(0L, Z_NULL, 0), w->chunk.p, (uInt)w->chunk.n);
    uint64_t t0 = w->chunk_msgs ? w->chunk_t0 : 0, t1 = w->chunk_msgs ? w->chunk_t1 : 0;

    fs_buf c = {0};
    fs_buf_u64(&c, t0);
    fs_buf_u64(&c, t1);
    fs_buf_u64(&c, w->chunk.n);
    fs_buf_u32(&c, crc);
    fs_buf_str(&c, compression);
    fs_buf_u64(&c, records_n);
    fs_buf_put(&c, records, records_n);
    uint64_t chunk_start = w->pos;
    file_record(w, FS_MCAP_OP_CHUNK, &c, &w->data_crc);
    uint64_t chunk_len = w->pos - chunk_start;
    fs_buf_free(&c);

    /* Message Index records, one per channel with messages in this chunk. */
    fs_buf offsets = {0}; /* Map<uint16, uint64> entries for the Chunk Index */
    uint64_t index_start = w->pos;
    for (uint16_t i = 0; i < w->n_channels; i++) {
        chan_index *ch = &w->chans[i];
        if (ch->entries.n == 0)
            continue;
        fs_buf_u16(&offsets, (uint16_t)(i + 1));
        fs_buf_u64(&offsets, w->pos);
        fs_buf m = {0};
        fs_buf_u16(&m, (uint16_t)(i + 1));
        fs_buf_u32(&m, (uint32_t)ch->entries.n);
        fs_buf_put(&m, ch->entries.p, ch->entries.n);
        file_record(w, FS_MCAP_OP_MESSAGE_INDEX, &m, &w->data_crc);
        fs_buf_free(&m);
        ch->entries.n = 0;
    }
    uint64_t index_len = w->pos - index_start;

    fs_buf ci = {0};
    fs_buf_u64(&ci, t0);
    fs_buf_u64(&ci, t1);
    fs_buf_u64(&ci, chunk_start);
    fs_buf_u64(&ci, chunk_len);
    fs_buf_u32(&ci, (uint32_t)offsets.n);
    fs_buf_put(&ci, offsets.p, offsets.n);
    fs_buf_u64(&ci, index_len);
    fs_buf_str(&ci, compression);
    fs_buf_u64(&ci, records_n);
    fs_buf_u64(&ci, w->chunk.n);
    if (offsets.oom)
        ci.oom = 1;
    buf_record(&w->chunk_indexes, FS_MCAP_OP_CHUNK_INDEX, &ci);
    fs_buf_free(&ci);
    fs_buf_free(&offsets);
    if (w->chunk_indexes.oom) {
        errno = ENOMEM;
        fail(w, "chunk index");
    }

    w->chunk.n = 0;
    w->chunk_msgs = 0;
    w->chunks++;
    errno = 0;
    if (!failed(w) && fflush(w->f) != 0)
        fail(w, "flush");
    return failed(w) ? -1 : 0;
}

/* Write a group of summary records and its Summary Offset entry. */
static void summary_group(fs_mcap_writer *w, uint8_t op, const fs_buf *records, uLong *crc,
                          fs_buf *offsets)
{
    if (records->n == 0)
        return;
    uint64_t start = w->pos;
    file_put(w, records->p, records->n, crc);
    fs_buf_u8(offsets, FS_MCAP_OP_SUMMARY_OFFSET);
    fs_buf_u64(offsets, 1 + 8 + 8);
    fs_buf_u8(offsets, op);
    fs_buf_u64(offsets, start);
    fs_buf_u64(offsets, records->n);
}

static void write_tail(fs_mcap_writer *w)
{
    fs_mcap_flush(w);
    fs_buf de = {0};
    fs_buf_u32(&de, (uint32_t)w->data_crc);
    file_record(w, FS_MCAP_OP_DATA_END, &de, NULL);
    fs_buf_free(&de);

    uint64_t summary_start = w->pos;
    uLong crc = crc32(0L, Z_NULL, 0);
    fs_buf offsets = {0};
    summary_group(w, FS_MCAP_OP_SCHEMA, &w->schemas, &crc, &offsets);
    summary_group(w, FS_MCAP_OP_CHANNEL, &w->channels, &crc, &offsets);

    fs_buf counts = {0};
    for (uint16_t i = 0; i < w->n_channels; i++) {
        fs_buf_u16(&counts, (uint16_t)(i + 1));
        fs_buf_u64(&counts, w->chans[i].total);
    }
    fs_buf s = {0};
    fs_buf_u64(&s, w->messages);
    fs_buf_u16(&s, w->n_schemas);
    fs_buf_u32(&s, w->n_channels);
    fs_buf_u32(&s, 0); /* attachments */
    fs_buf_u32(&s, 0); /* metadata */
    fs_buf_u32(&s, w->chunks);
    fs_buf_u64(&s, w->messages ? w->t0 : 0);
    fs_buf_u64(&s, w->messages ? w->t1 : 0);
    fs_buf_u32(&s, (uint32_t)counts.n);
    fs_buf_put(&s, counts.p, counts.n);
    fs_buf stats = {0};
    buf_record(&stats, FS_MCAP_OP_STATISTICS, &s);
    summary_group(w, FS_MCAP_OP_STATISTICS, &stats, &crc, &offsets);
    summary_group(w, FS_MCAP_OP_CHUNK_INDEX, &w->chunk_indexes, &crc, &offsets);
    fs_buf_free(&stats);
    fs_buf_free(&s);
    fs_buf_free(&counts);

    uint64_t offsets_start = w->pos;
    file_put(w, offsets.p, offsets.n, &crc);
    if (offsets.oom) {
        errno = ENOMEM;
        fail(w, "summary");
    }
    fs_buf_free(&offsets);

    /* Footer: the summary CRC covers the summary, the offsets and the
     * footer's own bytes up to summary_offset_start. */
    fs_buf ft = {0};
    fs_buf_u8(&ft, FS_MCAP_OP_FOOTER);
    fs_buf_u64(&ft, 8 + 8 + 4);
    fs_buf_u64(&ft, summary_start);
    fs_buf_u64(&ft, offsets_start);
    crc = crc32(crc, ft.p, (uInt)ft.n);
    fs_buf_u32(&ft, (uint32_t)crc);
    file_put(w, ft.p, ft.n, NULL);
    fs_buf_free(&ft);
    file_put(w, FS_MCAP_MAGIC, FS_MCAP_MAGIC_LEN, NULL);
}

static void writer_free(fs_mcap_writer *w)
{
    fs_buf_free(&w->chunk);
    fs_buf_free(&w->packed);
    fs_buf_free(&w->schemas);
    fs_buf_free(&w->channels);
    fs_buf_free(&w->chunk_indexes);
    for (uint16_t i = 0; i < w->n_channels; i++)
        fs_buf_free(&w->chans[i].entries);
    free(w->chans);
    ZSTD_freeCCtx(w->zctx);
    free(w);
}

int fs_mcap_close(fs_mcap_writer *w)
{
    if (!w)
        return 0;
    if (!failed(w))
        write_tail(w);
    errno = 0;
    if (fclose(w->f) != 0)
        fail(w, "close");
    int rc = failed(w) ? -1 : 0;
    writer_free(w);
    return rc;
}

void fs_mcap_abandon(fs_mcap_writer *w)
{
    if (!w)
        return;
    fclose(w->f);
    writer_free(w);
}

const char *fs_mcap_error(const fs_mcap_writer *w)
{
    return w ? w->err : "no writer";
}

uint64_t fs_mcap_bytes(const fs_mcap_writer *w)
{
    return w ? w->pos : 0;
}
