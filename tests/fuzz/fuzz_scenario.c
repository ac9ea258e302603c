/* libFuzzer harness: the scenario reader, as lindy-run uses it
 * (tools/lindy_run.c setup()): the same text through the plant's loader
 * (sim/plant_config.h) and the controller's (tools/ctl/ctl_config.h), each
 * followed by its own check, then the trajectory planned around the robot's
 * home pose and the plan's length, which is where a value the parsers let
 * through would first be used.
 *
 * The input is the file's content: like lindy_cfg_read_file() the harness
 * refuses texts longer than LINDY_CFG_FILE_MAX or holding a NUL.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "conf/conf_text.h"
#include "ctl/ctl_config.h"
#include "plant_config.h"
#include "robot/robot_params.h"
#include "traj/traj.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char text[LINDY_CFG_FILE_MAX + 2];
    static lindy_plant_config_t pc;
    static lindy_ctl_config_t cc;
    static lindy_traj_t traj;
    char err[1024];
    if (size > LINDY_CFG_FILE_MAX || memchr(data, 0, size) != NULL) return 0;
    memcpy(text, data, size);
    text[size] = '\0';

    lindy_plant_config_defaults(&pc);
    if (lindy_plant_config_load_string(&pc, text, "fuzz.ini", err, sizeof err) == 0)
        (void)lindy_plant_config_check(&pc, err, sizeof err);
    lindy_ctl_config_defaults(&cc);
    if (lindy_ctl_config_load_string(&cc, text, "fuzz.ini", err, sizeof err) != 0) return 0;
    if (lindy_ctl_config_check(&cc, err, sizeof err) != 0) return 0;
    const lindy_robot_params_t *rp = lindy_params_find(cc.robot);
    if (rp == NULL || lindy_traj_init(&traj, &cc.traj, rp->home, NULL) != LINDY_OK) return 0;
    (void)lindy_ctl_plan_max_s(cc.duration_s, cc.settle_s, cc.hold_s, (double)lindy_traj_duration(&traj), rp);
    return 0;
}
