/* Counting allocator: see alloc_count.h. */
#define _GNU_SOURCE
#include "alloc_count.h"

#include <stddef.h>
#include <stdint.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define LINDY_ALLOC_INTERPOSE 0
#else
#define LINDY_ALLOC_INTERPOSE 1
#endif

static volatile long g_alloc_calls;
static volatile long g_windows;

long alloc_count_get(void) { return __atomic_load_n(&g_alloc_calls, __ATOMIC_SEQ_CST); }
int alloc_count_enabled(void) { return LINDY_ALLOC_INTERPOSE; }
long alloc_count_windows(void) { return g_windows; }
void alloc_count_note_window(void) { g_windows++; }

#if LINDY_ALLOC_INTERPOSE
/* glibc exports its allocator under these names, so the definitions below
 * can forward to it while taking precedence over libc's malloc everywhere. */
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t s);
extern void *__libc_realloc(void *p, size_t n);
extern void __libc_free(void *p);
extern void *__libc_memalign(size_t a, size_t n);

void *malloc(size_t n);
void *calloc(size_t n, size_t s);
void *realloc(void *p, size_t n);
void free(void *p);
void *memalign(size_t a, size_t n);
void *aligned_alloc(size_t a, size_t n);
int posix_memalign(void **out, size_t a, size_t n);

static void count(void) { __atomic_add_fetch(&g_alloc_calls, 1, __ATOMIC_SEQ_CST); }

void *malloc(size_t n) { count(); return __libc_malloc(n); }
void *calloc(size_t n, size_t s) { count(); return __libc_calloc(n, s); }
void *realloc(void *p, size_t n) { count(); return __libc_realloc(p, n); }
void free(void *p) { __libc_free(p); }
void *memalign(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
void *aligned_alloc(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
int posix_memalign(void **out, size_t a, size_t n)
{
    count();
    void *p = __libc_memalign(a, n);
    if (p == NULL) return 12; /* ENOMEM */
    *out = p;
    return 0;
}
#endif
