/* lindy-ctl's own report, DIR/ctl.json, as lindy-run reads it: the file is
 * written by lindy-ctl (tools/lindy_ctl.c write_report) and inserted verbatim
 * into metrics.json; lindy-run takes a few values out of it for its summary
 * and its failure messages. The readers look a key up by its quoted name, so
 * they are meant for that one writer's output, not for JSON in general. */
#ifndef LINDY_TOOLS_RUN_CTL_JSON_H
#define LINDY_TOOLS_RUN_CTL_JSON_H

#include <stddef.h>

/** The file's text (at most 64 KiB, trailing blanks cut) in a static buffer, or NULL. */
char *lindy_run_read_small(const char *path);
/** The JSON array, object or string value of "key" in text, copied into out; dflt when absent. */
const char *lindy_run_json_value(const char *text, const char *key, char *out, size_t outsz, const char *dflt);
/** The number after "key": in text, or NAN. */
double lindy_run_json_number(const char *text, const char *key);
/** DIR/ctl.json's first fault as one line: kind, cause, time and cycle (static buffer). */
const char *lindy_run_first_fault(const char *dir);

#endif
