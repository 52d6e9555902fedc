/* mcap_reader.h — the small MCAP reader replay needs: a linear pass over
 * the data section of a file written by mcap_writer.h (or any MCAP file
 * with chunked or plain messages), delivering schemas, channels and
 * messages in file order. Chunk CRCs are verified; zstd chunks are
 * decompressed (libzstd); lz4 chunks are refused with a clear error.
 *
 * A file cut off by a crash (no Data End, a partial last record) is read up
 * to its last complete record and reported as truncated, not as an error.
 * Everything is bounds-checked: a hostile file gives an error, never a
 * read outside the buffer.
 *
 * Threading: no shared state; any thread. Ownership: the pointers passed
 * to the callbacks are valid only during the call. The file is read into
 * memory whole (a recording of one instance-hour at 50 Hz is a few MB).
 */
#ifndef FS_MCAP_READER_H
#define FS_MCAP_READER_H

#include <stddef.h>
#include <stdint.h>

typedef struct fs_mcap_visitor {
    /* Each returns 0 to go on, nonzero to stop the pass (returned as is).
     * Any may be NULL. Strings are NUL-terminated copies. */
    int (*schema)(void *user, uint16_t id, const char *name, const char *encoding,
                  const uint8_t *data, size_t len);
    int (*channel)(void *user, uint16_t id, uint16_t schema_id, const char *topic,
                   const char *message_encoding);
    int (*message)(void *user, uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                   const uint8_t *data, size_t len);
} fs_mcap_visitor;

typedef struct fs_mcap_read_info {
    int complete;  /* Data End found and its data-section CRC matched */
    int truncated; /* the file ends inside the data section (a crash) */
    uint64_t chunks, messages;
} fs_mcap_read_info;

/* Read `path`. Returns 0 (info filled; a truncated file is not an error),
 * -1 on a malformed or corrupted file or I/O error (reason in err), or the
 * nonzero value a callback returned. info may be NULL. */
int fs_mcap_read_file(const char *path, const fs_mcap_visitor *v, void *user,
                      fs_mcap_read_info *info, char *err, size_t errlen);

/* The same over a buffer in memory. */
int fs_mcap_read_buffer(const uint8_t *data, size_t len, const fs_mcap_visitor *v, void *user,
                        fs_mcap_read_info *info, char *err, size_t errlen);

#endif
