/* mcap_writer.h — write MCAP files (the open log format Foxglove and the
 * ROS 2 bag tools read), following the published MCAP specification,
 * major version 0: magic, Header, a data section of Chunks (each with its
 * Schema/Channel records on first use and its Message Index records after
 * it), Data End with the data-section CRC, a summary (Schemas, Channels,
 * Statistics, Chunk Indexes), Summary Offsets, Footer with the summary CRC,
 * magic.
 *
 * Why by hand: Debian has no C MCAP library (there is only the C++
 * header-only one upstream, not packaged). CRC32 comes from zlib, zstd
 * compression from libzstd.
 *
 * Crash safety: records go to the file only as whole chunks, each flushed
 * to the kernel when it is written, so a file cut off by a crash holds
 * every chunk completed before it; the reader in mcap_reader.h (and
 * streaming readers) read such a file up to its last complete chunk.
 *
 * Threading: one writer is used by one thread at a time (the recorder's
 * writer thread). Ownership: the writer owns its FILE and buffers; every
 * pointer argument is copied before the call returns.
 * Times are nanoseconds (uint64) since the Unix epoch.
 */
#ifndef FS_MCAP_WRITER_H
#define FS_MCAP_WRITER_H

#include <stddef.h>
#include <stdint.h>

typedef enum { FS_MCAP_NONE = 0, FS_MCAP_ZSTD = 1 } fs_mcap_compression;

typedef struct fs_mcap_writer_options {
    fs_mcap_compression compression; /* DEFAULT FS_MCAP_ZSTD */
    size_t chunk_size;               /* a chunk is written once its records reach this many bytes;
                                        0 = 262144 (DEFAULT [P]: bounds what a crash loses) */
    const char *library;             /* Header.library; NULL = "fieldsim" */
} fs_mcap_writer_options;

typedef struct fs_mcap_writer fs_mcap_writer;

/* Create (truncate) `path` and write the magic and Header. NULL on failure
 * with the reason in err. opt NULL = defaults. */
fs_mcap_writer *fs_mcap_open(const char *path, const fs_mcap_writer_options *opt, char *err,
                             size_t errlen);

/* Register a schema; returns its id (>= 1), or 0 on error. encoding e.g.
 * "jsonschema". The record goes into the current chunk. */
uint16_t fs_mcap_add_schema(fs_mcap_writer *w, const char *name, const char *encoding,
                            const void *data, size_t len);

/* Register a channel; metadata is n_meta key/value pairs (keys[i], values[i]).
 * Returns its id (>= 1), or 0 on error. */
uint16_t fs_mcap_add_channel(fs_mcap_writer *w, uint16_t schema_id, const char *topic,
                             const char *message_encoding, const char *const *keys,
                             const char *const *values, unsigned n_meta);

/* Append one message; writes out the chunk when it is full. 0 or -1 (the
 * writer is then failed: every later call fails too). */
int fs_mcap_write(fs_mcap_writer *w, uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                  uint64_t publish_time, const void *data, size_t len);

/* Write out the current chunk now (no-op when it is empty). 0 or -1. */
int fs_mcap_flush(fs_mcap_writer *w);

/* Write the last chunk, Data End, summary, Footer and magic; close and free.
 * Returns 0, or -1 if anything failed since open (the file then ends at its
 * last complete chunk). NULL is accepted. */
int fs_mcap_close(fs_mcap_writer *w);

/* Close without a summary (the file stays a cut-off recording) and free. */
void fs_mcap_abandon(fs_mcap_writer *w);

/* The first error since open ("" if none). */
const char *fs_mcap_error(const fs_mcap_writer *w);

/* Bytes written to the file so far. */
uint64_t fs_mcap_bytes(const fs_mcap_writer *w);

#endif
