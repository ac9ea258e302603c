/* The core from outside the tree: built against an installed lindy (make install) with
 *   cc home.c $(pkg-config --cflags --libs --static lindy-core) -o home
 * it builds the Quattro's model, solves the inverse kinematics at its home pose and prints the
 * joint angles and the installed release. tests/tools/install_test.sh builds and runs it. */
#include <stdio.h>

#include "cycle/cycle.h"
#include "kin/kin.h"
#include "lindy_core_version.h"
#include "robot/model.h"

static lindy_model_t m;
static lindy_kin_t k;

int main(void)
{
    if (lindy_model_init(&m, &lindy_params_quattro, NULL) != LINDY_OK) return 2;
    if (lindy_kin_ikm(&m, lindy_params_quattro.home, &k) != LINDY_OK) return 3;
    printf("version %s %d.%d.%d\n", LINDY_CORE_VERSION, LINDY_CORE_VERSION_MAJOR, LINDY_CORE_VERSION_MINOR,
           LINDY_CORE_VERSION_PATCH);
    printf("q %.9f %.9f %.9f %.9f\n", k.q[0], k.q[1], k.q[2], k.q[3]);
    return 0;
}
