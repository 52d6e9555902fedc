/* heap_in_use.h — bytes this process has allocated and not yet freed, for
 * the tests that bound a server's memory (gw_test_host's "heap" command).
 *
 * Not RSS: resident pages move without the program holding more. Under
 * AddressSanitizer freed blocks wait in a quarantine before reuse and every
 * fresh heap page brings shadow pages; glibc keeps freed pages mapped. Both
 * move VmRSS by hundreds of KiB while the live heap stays the same, which is
 * what made a 1 MiB RSS bound fail now and then under ASan. The live heap is
 * exactly what a growing queue or a leak adds to.
 *
 * Any thread; the count is a snapshot (other threads allocate meanwhile). */
#ifndef FS_TEST_HEAP_IN_USE_H
#define FS_TEST_HEAP_IN_USE_H

#include <stddef.h>

/* Under ASan or TSan: the sanitizer allocator's count of user bytes
 * allocated minus freed (a block in the quarantine counts as freed).
 * Otherwise glibc's mallinfo2(): bytes in use in every arena plus mmapped
 * blocks. */
size_t heap_in_use_bytes(void);

#endif
