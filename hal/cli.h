/* What every lindy binary's command line shares (README "Versions and exit codes"):
 * --help prints the usage, with the exit codes, on stdout and exits 0; --version prints
 * one line "NAME VERSION (git GITID)" on stdout and exits 0.
 *
 * The release is the tree's VERSION file and the git id `git describe --always --dirty`
 * of the tree at build time ("unknown" outside a git checkout, e.g. from a tarball); the
 * Makefile writes both into build/gen/version/lindy_version.h, which only cli.c includes,
 * so a new commit recompiles one file.
 */
#ifndef LINDY_HAL_CLI_H
#define LINDY_HAL_CLI_H

/** The release, MAJOR.MINOR.PATCH. */
const char *lindy_cli_version(void);

/** The git id of the build's tree, or "unknown". */
const char *lindy_cli_git_id(void);

/** Writes "NAME VERSION (git GITID)" and a newline on stdout (the --version line). */
void lindy_cli_print_version(const char *name);

/**
 * The directory of the running executable (/proc/self/exe without its last component), where
 * the other binaries and the scripts are found. 0, or -1 when it cannot be read or does not fit
 * in cap.
 */
int lindy_cli_exe_dir(char *dir, int cap);

/**
 * The path of one of lindy's scripts (NAME, e.g. "plot_run.py") for a binary in exe_dir: the
 * build tree's tools/NAME (exe_dir is build/bin) if it is there, else the installed
 * share/lindy/NAME beside exe_dir's bin/ (make install). 0, or -1 when neither exists (out then
 * holds the build tree's path, for the message) or the path does not fit in cap.
 */
int lindy_cli_script_path(const char *exe_dir, const char *name, char *out, int cap);

#endif
