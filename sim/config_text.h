/* What the scenario-file parsers share (the plant's sections, [fault.N],
 * lindy-observe's and lindy-ctl's sections): one way to report an error into
 * the caller's buffer and one syntax for a number, so that every file and
 * command line is judged alike. */
#ifndef LINDY_CONFIG_TEXT_H
#define LINDY_CONFIG_TEXT_H

#include <stddef.h>

/** Formats the message into err (when err and errsz are set); returns -1. */
int lindy_cfg_fail(char *err, size_t errsz, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/** A whole string that is one finite number (strtod syntax, nothing after it): 0 and *out set, else -1. */
int lindy_cfg_number(const char *s, double *out);

#endif /* LINDY_CONFIG_TEXT_H */
