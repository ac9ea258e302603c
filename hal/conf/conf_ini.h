/* The INI syntax of scenario and calibration files (DESIGN §5), read by one
 * strict reader of our own so that a file means the same to every owner
 * (conf_text.h): its behaviour is the contract, and a file it refuses is
 * refused by every process.
 *
 * The text is a sequence of lines, each ended by LF or CR LF (the last may
 * have no end). A UTF-8 byte-order mark before the first line is skipped.
 * Every line is one of:
 *   blank      nothing but spaces and tabs: ignored
 *   comment    ';' or '#' as its first character: ignored, whatever follows,
 *              so that a commented-out key or section never counts
 *   [name]     a section header: '[' as the first character, the name, ']',
 *              then nothing but blanks or an inline comment
 *   key = value
 *              the key as the first character; blanks around '=' and around
 *              the value are dropped; the value runs to the end of the line
 *              or to an inline comment, and may be empty. A ';' that follows
 *              no blank belongs to the value (waypoints = 0 0 0 0; 0.1 0 0 0)
 * An inline comment is a ';' preceded by a blank, and what follows it.
 *
 * Names: a section name is 1 to LINDY_INI_NAME_MAX characters, none of them a
 * blank, a control character, '[' or ']'; a key is 1 to LINDY_INI_NAME_MAX
 * letters, digits, '_', '.' or '-'. Each owner then judges the names it owns.
 *
 * Refused, each with "name:line: " and the reason:
 *   - an indented line (blanks, then anything). Other readers take it as the
 *     continuation of the previous value (inih, Python's configparser), so the
 *     same text would set another value there; taking it as an ordinary line
 *     here would disagree with them silently. Refusing it is the one reading
 *     on which every reader agrees that the file must change.
 *   - a line of no kind above (no '=', text after a section's ']').
 *   - a key before the first section.
 *   - a section given twice in the file, or a key given twice in one section,
 *     naming both lines: one reader takes the first, another the last value.
 *   - a text with no section at all (empty, or only blanks and comments): it
 *     would run every default while the author meant something else.
 *   - a control character other than a tab, or a CR not followed by LF. The
 *     text ends at its first NUL: lindy_cfg_read_file() refuses a file that
 *     holds one.
 *   - a value longer than LINDY_INI_VALUE_MAX characters, more than
 *     LINDY_INI_MAX_SECTIONS sections or more than LINDY_INI_MAX_KEYS keys in
 *     one section. A line is never split and a value never cut: a comment or
 *     blank line may be of any length.
 * Everything else (which sections and keys exist, what a value means and its
 * range) is the owner's, through the callbacks.
 *
 * No allocation: the reader walks the text in place and hands each piece to
 * the callbacks NUL-terminated in buffers of its own stack frame (about 8 KB).
 */
#ifndef LINDY_HAL_CONF_INI_H
#define LINDY_HAL_CONF_INI_H

#include <stddef.h>

#define LINDY_INI_NAME_MAX 63      /**< characters of a section or key name */
#define LINDY_INI_VALUE_MAX 4095   /**< characters of a value (32 waypoints at full precision fit) */
#define LINDY_INI_MAX_SECTIONS 64  /**< sections of one text */
#define LINDY_INI_MAX_KEYS 64      /**< keys of one section */

/**
 * An owner's view of the text. Each callback returns 0 to go on, or -1 with a
 * message in err (errsz bytes) that the reader reports as "name:line: message";
 * either may be NULL.
 *   section: a header, once per section, before its keys
 *   key:     a key of section, with its value
 */
typedef struct {
    int (*section)(void *user, const char *section, int line, char *err, size_t errsz);
    int (*key)(void *user, const char *section, const char *key, const char *value, int line, char *err, size_t errsz);
} lindy_ini_handler_t;

/**
 * Reads text (NUL-terminated) by the rules above; name labels the messages
 * (the file's path). Stops at the first error. Returns 0, or -1 with
 * "name:line: ..." in err.
 */
int lindy_ini_parse(const char *text, const char *name, const lindy_ini_handler_t *h, void *user, char *err, size_t errsz);

#endif /* LINDY_HAL_CONF_INI_H */
