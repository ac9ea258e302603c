/* What the scenario-file parsers share (the plant's sections, [fault.N], the
 * controller's and the observer's sections, the trajectory): one way to read
 * the file, one table of which process owns which section, one way to report
 * an error into the caller's buffer and one syntax for a number, so that every
 * file and command line is judged alike.
 *
 * A scenario file (DESIGN §5) is one text for several owners, read by one
 * strict INI reader (conf_ini.h) whose rules are the syntax of every file.
 * Each owner's loader takes its own sections into its own struct and skips
 * the sections of the others by name, without reading their keys: the plant
 * (sim/plant_config.h) never sees the controller's options, and the firmware
 * (tools/ctl/ctl_config.h) never links the plant's parser. A section nobody
 * owns is an error in every loader.
 */
#ifndef LINDY_HAL_CONF_TEXT_H
#define LINDY_HAL_CONF_TEXT_H

#include <stddef.h>

#define LINDY_CFG_FILE_MAX 65536 /**< largest scenario file read (bytes) */

/** The longest run a scenario may ask for, simulated seconds: [scenario] duration_s, and the
 *  controller's whole run plan (tools/ctl/ctl_config.h), are refused beyond it. lindy-run keeps
 *  every telemetry and ground-truth message of a run in memory, 500 of each per simulated second
 *  (0.38 MB): an hour is 1.4 GB, a day (86400 s) 33 GB, more than a host has. */
#define LINDY_CFG_RUN_MAX_S 3600.0

#define LINDY_CFG_NAME_MAX 127 /**< characters of [scenario] name (the tools keep it in 128 bytes) */

/** Owners of a section (bits). */
#define LINDY_CFG_OWNER_PLANT 1u /**< lindy-plant: [noise], [plant], [camera], [fault.N] */
#define LINDY_CFG_OWNER_CTL 2u   /**< the controller side: [observer], [controller] */

/** Who reads section: [scenario] and [trajectory] both, the others one of them, 0 when the
 *  section is not part of the scenario contract. */
unsigned lindy_cfg_section_owner(const char *section);

/** The known section names, for messages. */
#define LINDY_CFG_SECTIONS "scenario, trajectory, noise, plant, camera, fault.N, observer, controller"

/**
 * Reads a text file into buf (LINDY_CFG_FILE_MAX + 2 bytes), NUL terminated:
 * refused when unreadable, larger than LINDY_CFG_FILE_MAX or holding a NUL
 * byte. Returns 0 or -1 with the message in err.
 */
int lindy_cfg_read_file(const char *path, char *buf, char *err, size_t errsz);

/** Formats the message into err (when err and errsz are set); returns -1. */
int lindy_cfg_fail(char *err, size_t errsz, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/** A whole string that is one finite number (strtod syntax, nothing after it): 0 and *out set, else -1. */
int lindy_cfg_number(const char *s, double *out);

#endif /* LINDY_HAL_CONF_TEXT_H */
