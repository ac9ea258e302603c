/* Lookup of the shipped parameter sets by name. */
#include "robot_params.h"

static int same_name(const char *a, const char *b)
{
    for (int i = 0; i < LINDY_NAME_LEN; i++) {
        if (a[i] != b[i]) return 0;
        if (a[i] == '\0') return 1;
    }
    return 0;
}

const lindy_robot_params_t *lindy_params_find(const char *name)
{
    /* no pointer table: it would need a relocated, writable-at-load section */
    if (name == NULL) return NULL;
    if (same_name(name, lindy_params_quattro.name)) return &lindy_params_quattro;
    if (same_name(name, lindy_params_delta.name)) return &lindy_params_delta;
    if (same_name(name, lindy_params_five_bar.name)) return &lindy_params_five_bar;
    if (same_name(name, lindy_params_three_rrr.name)) return &lindy_params_three_rrr;
    if (same_name(name, lindy_params_orthoglide.name)) return &lindy_params_orthoglide;
#if LINDY_WITH_FREE_ROTATION
    if (same_name(name, lindy_params_gough_stewart.name)) return &lindy_params_gough_stewart;
#endif
    return NULL;
}
