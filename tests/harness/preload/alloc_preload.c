/* A preloaded allocator counter for whole programs (LD_PRELOAD): counts the
 * main thread's malloc, calloc, realloc, aligned and free calls between
 * lindy_alloc_mark(1, 0) and lindy_alloc_mark(0, cycles), and writes
 * "<count> <cycles>" to $LINDY_ALLOC_COUNT_FILE at the second mark. The
 * program declares lindy_alloc_mark weak, so without the preload the marks
 * are no-ops. Other threads (LCM's receive thread) are not counted: they are
 * not the control cycle. */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <unistd.h>

void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t m);
void *__libc_realloc(void *p, size_t n);
void *__libc_memalign(size_t a, size_t n);
void __libc_free(void *p);

void lindy_alloc_mark(int on, long cycles);
void *malloc(size_t n);
void *calloc(size_t n, size_t m);
void *realloc(void *p, size_t n);
void *memalign(size_t a, size_t n);
int posix_memalign(void **out, size_t a, size_t n);
void *aligned_alloc(size_t a, size_t n);
void free(void *p);

static volatile int g_on;
static volatile long g_count;

static void note(void)
{
    if (g_on && syscall(SYS_gettid) == getpid()) g_count++;
}

void lindy_alloc_mark(int on, long cycles)
{
    if (on) {
        g_count = 0;
        g_on = 1;
        return;
    }
    g_on = 0;
    const char *path = getenv("LINDY_ALLOC_COUNT_FILE");
    if (!path) return;
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(f, "%ld %ld\n", g_count, cycles);
    fclose(f);
}

void *malloc(size_t n) { note(); return __libc_malloc(n); }
void *calloc(size_t n, size_t m) { note(); return __libc_calloc(n, m); }
void *realloc(void *p, size_t n) { note(); return __libc_realloc(p, n); }
void *memalign(size_t a, size_t n) { note(); return __libc_memalign(a, n); }
void *aligned_alloc(size_t a, size_t n) { note(); return __libc_memalign(a, n); }
int posix_memalign(void **out, size_t a, size_t n)
{
    note();
    void *p = __libc_memalign(a, n);
    if (!p) return 12;
    *out = p;
    return 0;
}
void free(void *p) { if (p) note(); __libc_free(p); }
