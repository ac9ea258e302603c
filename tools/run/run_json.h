/* JSON for lindy-run's metrics.json, valid for every input: strings escaped
 * (a quote in a scenario or file name), numbers that are not finite written
 * as null and their names listed (JSON has no NaN), text from the other
 * processes' records checked before it is inserted, and the per-channel
 * refusal counts of the three processes merged. */
#ifndef LINDY_TOOLS_RUN_JSON_H
#define LINDY_TOOLS_RUN_JSON_H

#include <stddef.h>
#include <stdio.h>

/** The names of the numbers written as null, for metrics.json "nonfinite". */
typedef struct {
    char names[2048];
    size_t len;
    int n;
} lindy_json_nonfinite_t;

/** s as a JSON string, quotes included. */
void lindy_json_string(FILE *f, const char *s);

/** v with fmt (a printf double format), or null when not finite, then name is listed in nf. */
void lindy_json_number(FILE *f, lindy_json_nonfinite_t *nf, const char *name, const char *fmt, double v);

/** "name": v (lindy_json_number), preceded by ", " unless first. */
void lindy_json_field(FILE *f, lindy_json_nonfinite_t *nf, int first, const char *name, const char *fmt, double v);

/** The list of nf as a JSON array of strings. */
void lindy_json_nonfinite_list(FILE *f, const lindy_json_nonfinite_t *nf);

/** 1 when text is exactly one JSON value (blanks around it allowed), 0 otherwise (NULL too). */
int lindy_json_valid(const char *text);

#define LINDY_JSON_COUNTS_MAX 32
/** Counts by channel and reason: {channel: {reason: count}}. */
typedef struct {
    struct {
        char channel[48], reason[32];
        long long count;
    } e[LINDY_JSON_COUNTS_MAX];
    int n;
    int dropped; /**< entries that did not fit (counted in no total) */
} lindy_json_counts_t;

/** Adds count to (channel, reason); zero counts are not kept. */
void lindy_json_counts_add(lindy_json_counts_t *c, const char *channel, const char *reason, long long count);

/** Adds every entry of an object {channel: {reason: count}} from text (a process's record).
 *  Returns 0, or -1 when the text is not of that shape (nothing added then). */
int lindy_json_counts_parse(lindy_json_counts_t *c, const char *text);

/** Sum of every count. */
long long lindy_json_counts_total(const lindy_json_counts_t *c);

/** The table as {channel: {reason: count}}, channels in order of first appearance. */
void lindy_json_counts_write(FILE *f, const lindy_json_counts_t *c);

#endif
