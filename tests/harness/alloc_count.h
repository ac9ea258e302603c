/* Counting allocator for the test harness.
 *
 * In plain builds this file's companion interposes malloc, calloc, realloc,
 * free, aligned_alloc, memalign and posix_memalign for the whole process and
 * counts every allocation. Tests wrap each core call in LINDY_ASSERT_NO_ALLOC
 * so that one allocation anywhere below the core API fails the test.
 * Under ASan the sanitizer owns malloc, so interposition is compiled out and
 * alloc_count_enabled() returns 0; the plain build of the same test carries
 * the check.
 */
#ifndef LINDY_TEST_ALLOC_COUNT_H
#define LINDY_TEST_ALLOC_COUNT_H

/** Allocations (malloc/calloc/realloc/aligned) seen since process start. */
long alloc_count_get(void);
/** 1 when the interposer is active in this build, 0 under sanitizers. */
int alloc_count_enabled(void);
/** Total allocations counted inside LINDY_ASSERT_NO_ALLOC windows (for reporting). */
long alloc_count_windows(void);
void alloc_count_note_window(void);

/** Runs stmt and fails the current cmocka test if it allocated. */
#define LINDY_ASSERT_NO_ALLOC(stmt)                                   \
    do {                                                              \
        long lindy_alloc_before_ = alloc_count_get();                 \
        stmt;                                                         \
        long lindy_alloc_delta_ = alloc_count_get() - lindy_alloc_before_; \
        alloc_count_note_window();                                    \
        if (lindy_alloc_delta_ != 0) {                                \
            fail_msg("core call allocated %ld time(s): %s", lindy_alloc_delta_, #stmt); \
        }                                                             \
    } while (0)

#endif
