/* The [fault.N] sections of a scenario (DESIGN §5): their keys, values and
 * rules, shared by every process that reads the scenario (the plant injects
 * them, sim/faults.h, nan_torque through the rig's fault-injection line).
 *
 * Section name: fault.N with N a positive integer without leading zeros (at
 * most 999999); at most LINDY_FAULT_MAX sections.
 * Keys (defaults in parentheses; a key given twice in one section is an error):
 *   kind        required: drive_fault | can_drop | bus_silence | camera_blackout
 *               | occlusion | frame_corrupt | nan_torque
 *   at_s        (0) [0, 86400] plant (simulated) seconds from the plant's start
 *   duration_s  (0) [0, 86400]; 0 = from at_s to the end of the run.
 *               drive_fault is an event that latches (the drive stays in Fault
 *               until the master resets it): only 0 is accepted for it
 *   target      (0) integer in [0, 4]: the drive node (drive_fault, can_drop,
 *               nan_torque) or the leg (occlusion) where it applies, 0 = all.
 *               Refused for bus_silence, camera_blackout and frame_corrupt,
 *               which act on the whole bus or camera link
 *   rate        (1) [0, 1] probability per frame; can_drop and frame_corrupt
 *               only, refused for the other kinds
 * Refusing keys that do not apply keeps a scenario from promising what it
 * does not do (a duration on a latching fault, a target on the whole bus).
 */
#ifndef LINDY_SIM_FAULT_SPEC_H
#define LINDY_SIM_FAULT_SPEC_H

#include <stddef.h>

#define LINDY_FAULT_MAX 16         /**< [fault.N] sections per scenario */
#define LINDY_FAULT_TARGET_MAX 4   /**< highest drive node / leg index (the Quattro's) */
#define LINDY_FAULT_NUMBER_MAX 999999

/** How a message names a bad section name. */
#define LINDY_FAULT_SECTION_HELP \
    "a fault section is [fault.N] with N a positive integer without leading zeros (fault.1, fault.2, ...)"

typedef enum {
    LINDY_FAULT_DRIVE_FAULT = 0,
    LINDY_FAULT_CAN_DROP,
    LINDY_FAULT_BUS_SILENCE,
    LINDY_FAULT_CAMERA_BLACKOUT,
    LINDY_FAULT_OCCLUSION,
    LINDY_FAULT_FRAME_CORRUPT,
    LINDY_FAULT_NAN_TORQUE,
    LINDY_FAULT_NKINDS
} lindy_fault_kind_t;

/** Keys of a section, as bits of lindy_fault_spec_t.given. */
typedef enum {
    LINDY_FAULT_KEY_KIND = 0,
    LINDY_FAULT_KEY_AT,
    LINDY_FAULT_KEY_DURATION,
    LINDY_FAULT_KEY_TARGET,
    LINDY_FAULT_KEY_RATE,
    LINDY_FAULT_NKEYS
} lindy_fault_key_t;

/** One [fault.N] section. */
typedef struct {
    int number;          /**< N, >= 1 */
    int kind;            /**< lindy_fault_kind_t; -1 until kind is set */
    double at_s;         /**< plant seconds from the plant's start */
    double duration_s;   /**< 0: from at_s on */
    int target;          /**< drive node / leg 1..4, 0 = all */
    double rate;         /**< per-frame probability */
    unsigned given;      /**< bit k: key k (lindy_fault_key_t) was set */
    int line;            /**< of the section's header in its file; 0 when not read from one */
} lindy_fault_spec_t;

/** N of a section named "fault.N"; 0 when the name is not of the fault family
 *  (neither "fault" nor "fault." + anything); -1 when it is but N is bad. */
int lindy_fault_section_number(const char *section);

/** A section with number N and the defaults, kind unset. */
void lindy_fault_spec_init(lindy_fault_spec_t *f, int number);

/** The entry of section N in tab[0..n), or NULL. */
lindy_fault_spec_t *lindy_fault_find(const lindy_fault_spec_t *tab, int n, int number);

/**
 * Sets one key of section N in the table tab (*n entries, LINDY_FAULT_MAX
 * capacity), appending the section when it is new. Returns 0, or -1 with
 * "[fault.N] key ..." in err: unknown key, bad value, key given twice, table
 * full.
 */
int lindy_fault_set(lindy_fault_spec_t *tab, int *n, int number, const char *key, const char *value, char *err,
                    size_t errsz);

/** The rules over a whole section (kind given, keys that apply to it).
 *  Returns 0, or -1 with the message in err and in *key the key at fault
 *  (lindy_fault_key_t), -1 when it is the section itself. */
int lindy_fault_check(const lindy_fault_spec_t *f, int *key, char *err, size_t errsz);

/** Whether the fault starts within a run that lasts at least run_s plant seconds from the
 *  plant's start: at_s < run_s. A later one might never fire, and a scenario that promises a
 *  fault it does not inject means something other than it says. 0, or -1 with
 *  "[fault.N] at_s = ...: ..." in err. */
int lindy_fault_check_run(const lindy_fault_spec_t *f, double run_s, char *err, size_t errsz);

/** Index of a key name (lindy_fault_key_t), or -1. */
int lindy_fault_key_index(const char *key);

/** Names ("drive_fault", "at_s", ...), "?" out of range. */
const char *lindy_fault_kind_name(int kind);
const char *lindy_fault_key_name(int key);

#endif
