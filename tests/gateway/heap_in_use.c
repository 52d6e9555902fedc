/* heap_in_use.c — the live heap, from whichever allocator this build uses
 * (heap_in_use.h). */
#include "heap_in_use.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FS_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FS_SANITIZER_ALLOCATOR 1
#endif
#endif

#ifdef FS_SANITIZER_ALLOCATOR
/* The sanitizers' allocator interface (compiler-rt's
 * sanitizer/allocator_interface.h, which GCC 12 does not install; the
 * function is in libasan and libtsan alike). */
size_t __sanitizer_get_current_allocated_bytes(void);

size_t heap_in_use_bytes(void)
{
    return __sanitizer_get_current_allocated_bytes();
}
#else
#include <malloc.h>

size_t heap_in_use_bytes(void)
{
    struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}
#endif
