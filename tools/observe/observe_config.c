/* lindy-observe configuration; see observe_config.h. */
#include "observe_config.h"

#include <stdio.h>
#include <string.h>

#include "conf/conf_ini.h"
#include "conf/conf_set.h"
#include "conf/conf_text.h"

void lindy_observe_config_defaults(lindy_observe_config_t *c)
{
    memset(c, 0, sizeof *c);
    lindy_plant_config_defaults(&c->plant);
    c->plant.source = LINDY_PLANT_SRC_PLAYBACK;
    c->plant.camera = 1;
    lindy_conf_observer_defaults(&c->ob);
}

/* One key of the observer side; 1 when the key is not the observer's. */
static int set_observer_key(lindy_observe_config_t *c, const char *sec, const char *key, const char *v, char *err,
                            size_t errsz)
{
    if (!strcmp(sec, "scenario") && !strcmp(key, "name")) {
        snprintf(c->name, sizeof c->name, "%s", v);
        return 1;
    }
    if (strcmp(sec, "observer")) return 1;
    return lindy_conf_observer_set(&c->ob, key, v, err, errsz);
}

static int on_key(void *user, const char *sec, const char *key, const char *v, int line, char *err, size_t errsz)
{
    (void)line;
    return set_observer_key(user, sec, key, v, err, errsz) < 0 ? -1 : 0;
}

int lindy_observe_config_load(lindy_observe_config_t *c, const char *path, const char *const *sets, int nsets, char *err,
                              size_t errsz)
{
    static char buf[LINDY_CFG_FILE_MAX + 2];
    static const lindy_ini_handler_t h = { NULL, on_key };
    char name[1100];
    if (lindy_cfg_read_with_sets(path, sets, nsets, buf, name, sizeof name, err, errsz)) return -1;
    /* the plant's loader judges the text's syntax and sections first; this pass takes the observer's keys */
    if (lindy_plant_config_load_string(&c->plant, buf, name, err, errsz)) return -1;
    return lindy_ini_parse(buf, name, &h, c, err, errsz);
}

int lindy_observe_config_check(const lindy_observe_config_t *c, char *err, size_t errsz)
{
    if (c->plant.source != LINDY_PLANT_SRC_PLAYBACK)
        return lindy_cfg_fail(err, errsz, "[plant] source = %s: lindy-observe moves the plant itself (playback only)",
                              lindy_plant_src_name(c->plant.source));
    if (c->plant.mode != LINDY_PLANT_LOCKSTEP)
        return lindy_cfg_fail(err, errsz, "[plant] mode = %s: lindy-observe runs in lockstep only",
                              lindy_plant_mode_name(c->plant.mode));
    if (lindy_plant_config_check(&c->plant, err, errsz)) return -1;
    return lindy_conf_observer_check(&c->ob, err, errsz);
}
