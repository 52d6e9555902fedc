/* mcap_format.h — constants of the MCAP format, major version 0 (from the
 * published MCAP specification's record tables). Shared by the writer and
 * the reader. */
#ifndef FS_MCAP_FORMAT_H
#define FS_MCAP_FORMAT_H

#define FS_MCAP_MAGIC     "\x89MCAP0\r\n"
#define FS_MCAP_MAGIC_LEN 8

enum {
    FS_MCAP_OP_HEADER = 0x01,
    FS_MCAP_OP_FOOTER = 0x02,
    FS_MCAP_OP_SCHEMA = 0x03,
    FS_MCAP_OP_CHANNEL = 0x04,
    FS_MCAP_OP_MESSAGE = 0x05,
    FS_MCAP_OP_CHUNK = 0x06,
    FS_MCAP_OP_MESSAGE_INDEX = 0x07,
    FS_MCAP_OP_CHUNK_INDEX = 0x08,
    FS_MCAP_OP_STATISTICS = 0x0B,
    FS_MCAP_OP_SUMMARY_OFFSET = 0x0E,
    FS_MCAP_OP_DATA_END = 0x0F
};

#endif
