/* TCG plugin: exact count of executed guest instructions between two marker
 * addresses (the first instruction of port_icount_start and of
 * port_icount_stop). Every instruction adds 1 to a counter inline; the
 * markers snapshot it. One line per window is written to out= at once, so
 * the result survives however QEMU exits.
 *   -plugin libicount.so,start=0x...,stop=0x...,out=FILE[,counts=FILE2]
 * counts= (optional, and enough without out=) also records every window's
 * count as one 8-byte little-endian integer, in window order, for a reader
 * that wants the per-window figures of a long run (the PIL's per-cycle
 * counts, tools/pil/pil_host.c) without parsing text. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_min.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;
QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv);

static uint64_t g_count, g_mark, g_start, g_stop;
static long g_window;
static FILE *g_out, *g_counts;

static void on_start(unsigned int vcpu, void *u)
{
    (void)vcpu;
    (void)u;
    g_mark = g_count;
}

static void on_stop(unsigned int vcpu, void *u)
{
    (void)vcpu;
    (void)u;
    const uint64_t n = g_count - g_mark;
    if (g_out) {
        fprintf(g_out, "window %ld %" PRIu64 "\n", g_window, n);
        fflush(g_out);
    }
    if (g_counts) {
        unsigned char b[8];
        for (int i = 0; i < 8; i++) b[i] = (unsigned char)(n >> (8 * i));
        fwrite(b, 1, sizeof b, g_counts);
        fflush(g_counts);
    }
    g_window++;
}

static void on_tb(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    const size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        const uint64_t pc = qemu_plugin_insn_vaddr(insn);
        if (pc == g_start) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_start, QEMU_PLUGIN_CB_NO_REGS, NULL);
        if (pc == g_stop) qemu_plugin_register_vcpu_insn_exec_cb(insn, on_stop, QEMU_PLUGIN_CB_NO_REGS, NULL);
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &g_count, 1);
    }
}

static void on_exit_cb(qemu_plugin_id_t id, void *u)
{
    (void)id;
    (void)u;
    if (g_out) {
        fprintf(g_out, "total %" PRIu64 "\n", g_count);
        fclose(g_out);
    }
    if (g_counts) fclose(g_counts);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv)
{
    (void)info;
    const char *out = NULL, *counts = NULL;
    for (int i = 0; i < argc; i++) {
        if (strncmp(argv[i], "start=", 6) == 0) g_start = strtoull(argv[i] + 6, NULL, 0);
        else if (strncmp(argv[i], "stop=", 5) == 0) g_stop = strtoull(argv[i] + 5, NULL, 0);
        else if (strncmp(argv[i], "out=", 4) == 0) out = argv[i] + 4;
        else if (strncmp(argv[i], "counts=", 7) == 0) counts = argv[i] + 7;
    }
    if (!g_start || !g_stop || (!out && !counts) || (out && !(g_out = fopen(out, "w"))) ||
        (counts && !(g_counts = fopen(counts, "wb")))) {
        fprintf(stderr, "icount: need start=ADDR,stop=ADDR and out=FILE or counts=FILE\n");
        return -1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb);
    qemu_plugin_register_atexit_cb(id, on_exit_cb, NULL);
    return 0;
}
