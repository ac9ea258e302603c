/* libFuzzer harness: lindy-plant's command line (lindy_plant_config_from_args,
 * sim/plant_config.h), the one tool whose option parsing is a public
 * function; the other tools' are static in their mains and are fuzzed by
 * tests/fuzz/cli_fuzz.py on the binaries.
 *
 * The input is the argument vector after argv[0], one argument per line
 * (or NUL-separated), at most 32. --config FILE reads FILE: a fuzzed path
 * only ever reads.
 */
#include <getopt.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "plant_config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_ARGS 32

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char text[4096 + 1];
    static lindy_plant_config_t c;
    if (size > 4096) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    char *argv[MAX_ARGS + 2];
    int argc = 0;
    argv[argc++] = (char *)"lindy-plant";
    char *s = text;
    for (size_t i = 0; i <= size && argc <= MAX_ARGS; i++) {
        if (i == size || text[i] == '\n' || text[i] == '\0') {
            text[i] = '\0';
            argv[argc++] = s;
            s = text + i + 1;
        }
    }
    argv[argc] = NULL;
    /* getopt's own messages on stderr would drown the fuzzer's */
    opterr = 0;
    char err[1024];
    lindy_plant_config_defaults(&c);
    (void)lindy_plant_config_from_args(&c, argc, argv, err, sizeof err);
    return 0;
}
