/* The binaries' --version; see cli.h. */
#include "cli.h"

#include <stdio.h>

#include "lindy_version.h"

const char *lindy_cli_version(void) { return LINDY_VERSION; }

const char *lindy_cli_git_id(void) { return LINDY_GIT_ID; }

void lindy_cli_print_version(const char *name)
{
    printf("%s %s (git %s)\n", name, LINDY_VERSION, LINDY_GIT_ID);
    fflush(stdout);
}
