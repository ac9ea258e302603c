/* --set SECTION.KEY=VALUE: one key of a scenario changed on the command line,
 * the same way in every tool that reads a scenario (lindy-run, lindy-ctl,
 * lindy-plant, lindy-calibrate; lindy-observe and lindy-replay take the same
 * syntax).
 *
 * The change is made on the scenario's text, before any owner reads it, so
 * that the owners' own loaders judge the result exactly as they judge a file
 * (conf_ini.h, conf_text.h): a --set is valid when the file it makes is, and
 * lindy-run hands the file it makes (DIR/scenario.ini) to both processes, so
 * that the plant and the controller read the same text.
 *
 * SECTION is the text before the first '.', or fault.N (N digits) when the
 * assignment starts so; KEY runs to the '='. The key's line in its section is
 * replaced by "KEY = VALUE"; a key not in the file is added as the first line
 * of its section, and a section not in the file is added at its end.
 */
#ifndef LINDY_HAL_CONF_SET_H
#define LINDY_HAL_CONF_SET_H

#include <stddef.h>

#define LINDY_CFG_SET_MAX 64 /**< --set options of one command line */

/**
 * Applies one assignment to the NUL-terminated INI text in buf (cap bytes in
 * all). Refused with -1 and the reason in err: an assignment not of the form
 * SECTION.KEY=VALUE, a name the INI syntax does not allow, a value with a
 * line break or control character, or one that an inline comment (" ;")
 * would cut, and a text that would not fit in cap. Returns 0.
 */
int lindy_cfg_text_set(char *buf, size_t cap, const char *assignment, char *err, size_t errsz);

/** Appends "[section]" on a line of its own (after a blank line) to the NUL-terminated text in
 *  buf of cap bytes: how a tool composes the scenario of a run it starts. 0, or -1 when it does
 *  not fit (buf unchanged). */
int lindy_cfg_text_add_section(char *buf, size_t cap, const char *section);

/** Appends the line "key = value" to the text in buf, as above. 0, or -1 when it does not fit. */
int lindy_cfg_text_add_key(char *buf, size_t cap, const char *key, const char *value);

/**
 * A scenario as a tool reads it: the file at path (lindy_cfg_read_file(); NULL
 * for an empty text) into buf, LINDY_CFG_FILE_MAX + 2 bytes, with the nsets
 * assignments applied in order, the later winning. name gets what messages
 * call the text: the path, with " (with --set)" when a set was applied (the
 * line numbers are then those of the changed text). 0, or -1 with err.
 */
int lindy_cfg_read_with_sets(const char *path, const char *const *sets, int nsets, char *buf, char *name, size_t namesz, char *err,
                             size_t errsz);

#endif /* LINDY_HAL_CONF_SET_H */
