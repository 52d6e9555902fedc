/* wire_desc_dump.c — print what decides the wire form of the machine types:
 * for each topic descriptor its type name, size, alignment, flags, keys,
 * serializer program (m_ops) and the XTypes TypeInformation and TypeMapping
 * bytes (the type identity peers match on).
 *
 * Built twice by tests/dds/CMakeLists.txt: once against the released machine
 * types (wire_v1_machines.idl) and once against the types fs_wiregen
 * generates from the models' field tables. The test dds_wire_compat compares
 * the two outputs: equal output means the same serializer program, the same
 * bytes for the same sample and the same type presented to every peer. */
#include <stdio.h>
#include <string.h>

#include <dds/ddsi/ddsi_cdrstream.h>

#include "fieldsim.h"

static void hex(const char *label, const unsigned char *p, size_t n)
{
    printf("  %s %zu:", label, n);
    for (size_t i = 0; i < n; i++)
        printf("%s%02x", i % 32 ? "" : "\n    ", p[i]);
    printf("\n");
}

static void dump(const dds_topic_descriptor_t *d)
{
    printf("%s size %u align %u flags %#x nkeys %u nops %u\n", d->m_typename, d->m_size, d->m_align,
           d->m_flagset, d->m_nkeys, d->m_nops);
    for (uint32_t k = 0; k < d->m_nkeys; k++)
        printf("  key %s offset %u idx %u\n", d->m_keys[k].m_name, d->m_keys[k].m_offset,
               d->m_keys[k].m_idx);
    /* The whole serializer program (nested header types included). */
    uint32_t nwords = dds_stream_countops(d->m_ops, d->m_nkeys, d->m_keys);
    printf("  ops %u:", nwords);
    for (uint32_t i = 0; i < nwords; i++)
        printf("%s%08x", i % 8 ? " " : "\n    ", d->m_ops[i]);
    printf("\n");
    hex("typeinfo", d->type_information.data, d->type_information.sz);
    hex("typemap", d->type_mapping.data, d->type_mapping.sz);
}

/* Serialize one sample whose every byte is a known pattern (strings made
 * valid: the command header's client_id) as XCDR1 and XCDR2, little-endian, and print the bytes. */
#define SERIALIZE(T, FIXUP)                                                                        \
    do {                                                                                           \
        T s;                                                                                       \
        unsigned char *b = (unsigned char *)&s;                                                    \
        for (size_t i = 0; i < sizeof s; i++)                                                      \
            b[i] = (unsigned char)(i * 37u + 11u);                                                 \
        FIXUP;                                                                                     \
        for (uint32_t v = 1; v <= 2; v++) {                                                        \
            dds_ostreamLE_t os;                                                                    \
            dds_ostreamLE_init(&os, 0, v /* XCDR version: 1 or 2 */);                              \
            dds_stream_writeLE(&os, (const char *)&s, T##_desc.m_ops);                             \
            printf("%s xcdr%u", #T, v);                                                            \
            hex("bytes", os.x.m_buffer, os.x.m_index);                                             \
            dds_ostreamLE_fini(&os);                                                               \
        }                                                                                          \
    } while (0)

int main(void)
{
    dump(&fieldsim_ForwarderState_desc);
    dump(&fieldsim_ForwarderCommand_desc);
    dump(&fieldsim_ShovelState_desc);
    dump(&fieldsim_ShovelCommand_desc);
    SERIALIZE(fieldsim_ForwarderState, (void)0);
    SERIALIZE(fieldsim_ForwarderCommand, memcpy(s.hdr.client_id, "pattern", 8));
    SERIALIZE(fieldsim_ShovelState, (void)0);
    SERIALIZE(fieldsim_ShovelCommand, memcpy(s.hdr.client_id, "pattern", 8));
    return 0;
}
