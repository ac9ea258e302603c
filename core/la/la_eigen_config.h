/* Force-included ahead of every Eigen header in the Eigen backend.
 *
 * Eigen's EIGEN_NO_MALLOC turns each heap request into eigen_assert(false).
 * With the default assert that becomes __assert_fail (and stdio) in debug
 * builds, and under NDEBUG the call to malloc survives as dead-but-linked
 * code. A trapping assert is noreturn in every build, so the compiler drops
 * the allocation paths behind it and no heap, stdio or abort symbol reaches
 * the object; a violated precondition stops the target instead of
 * continuing with garbage.
 */
#ifndef LINDY_LA_EIGEN_CONFIG_H
#define LINDY_LA_EIGEN_CONFIG_H

/* Eigen puts a runtime-sized temporary on the stack (alloca) below this byte
 * count and on the heap above it, and its cleanup keeps a reference to free()
 * that the compiler cannot prove dead. Every size here is bounded by the
 * compile-time capacities, so the limit is raised to the largest size_t:
 * the heap branch folds away and temporaries always go on the stack. */
#define EIGEN_STACK_ALLOCATION_LIMIT __SIZE_MAX__

/* The stack branch above exists only where EIGEN_ALLOCA is defined, and Eigen
 * defines it only on Linux and macOS or when alloca is a macro (<alloca.h>).
 * On arm-none-eabi (newlib) it is neither, so every runtime-sized temporary
 * went to the heap path, i.e. to the EIGEN_NO_MALLOC assertion, and the
 * Cortex-M images trapped. GCC merges all the trap sites of a function into
 * one instruction, so the debug info named whichever assertion it kept
 * (CwiseNullaryOp in applyHouseholderOnTheLeft). The compiler builtin is what
 * glibc's alloca expands to, so host code is unchanged. */
#define EIGEN_ALLOCA __builtin_alloca

#define eigen_assert(x)              \
    do {                             \
        if (!(x)) __builtin_trap();  \
    } while (0)

#endif /* LINDY_LA_EIGEN_CONFIG_H */
