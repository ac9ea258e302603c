/* lindy-identify's runs: lindy-run --lockstep on a scenario it wrote, as
 * lindy-calibrate drives the HIL stack (a loopback bus of the run's own, so
 * that runs side by side do not hear each other). */
#ifndef LINDY_TOOLS_IDENT_RUN_H
#define LINDY_TOOLS_IDENT_RUN_H

#include <stddef.h>

/** lindy-run (beside this executable) on scen into run_dir, its output in run_dir.log, with
 *  --params params unless NULL; a line naming `what` first unless quiet. Its exit status, or -1
 *  when it could not be started. */
int ident_run_hil(const char *scen, const char *run_dir, const char *params, unsigned long long seed, int quiet, const char *what);

#endif
