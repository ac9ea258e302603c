/* The [fault.N] sections of a scenario (DESIGN §5): their keys, values and
 * rules, shared by every process that reads the scenario (the plant injects
 * them, sim/faults.h, nan_torque through the rig's fault-injection line).
 *
 * Section name: fault.N with N a positive integer without leading zeros (at
 * most 999999); at most LINDY_FAULT_MAX sections.
 * Keys (defaults in parentheses; a key given twice in one section is an error):
 *   kind        required: drive_fault | can_drop | bus_silence | camera_blackout
 *               | occlusion | frame_corrupt | nan_torque | encoder_glitch
 *               | torque_saturation | tracking_divergence | occluder | payload_change
 *   at_s        (0) [0, 86400] plant (simulated) seconds from the plant's start
 *   duration_s  (0) [0, 86400]; 0 = from at_s to the end of the run, except:
 *               drive_fault is an event that latches (the drive stays in Fault
 *               until the master resets it): only 0 is accepted for it;
 *               nan_torque and encoder_glitch: 0 = one period (one SYNC);
 *               occluder: the time its body takes to cross the image, > 0;
 *               payload_change is a step that stays: only 0 is accepted
 *   target      (0) integer in [0, 4]: the drive node (drive_fault, can_drop,
 *               nan_torque, encoder_glitch, torque_saturation) or the leg
 *               (occlusion) where it applies, 0 = all. Refused for
 *               bus_silence, camera_blackout and frame_corrupt, which act on
 *               the whole bus or camera link, and for tracking_divergence,
 *               occluder and payload_change, which act on the platform and
 *               the whole image
 *   rate        (1) [0, 1] probability per frame; can_drop and frame_corrupt
 *               only, refused for the other kinds
 *   magnitude   encoder_glitch only, required: the step added to the position
 *               actual the drive reports, degrees of the joint, nonzero in
 *               [-180, 180]
 *   limit_frac  torque_saturation only, required: the drive's torque capped
 *               at limit_frac x its peak torque, (0, 1]
 *   force_n     tracking_divergence only, required: the external force on
 *               the platform, N, (0, 1000]
 *   direction   tracking_divergence only (+x): the force's direction, one of
 *               +x -x +y -y +z -z (base frame; z up, so -z pushes down)
 *   mass_kg     payload_change only, required: the payload's mass from at_s
 *               on, kg, [0, 20] (as [noise] payload_kg)
 *   izz_kgm2    payload_change only (0): its inertia about the tool axis
 *               z_e, kg m^2, [0, 1] (as [noise] payload_izz_kgm2)
 * Refusing keys that do not apply keeps a scenario from promising what it
 * does not do (a duration on a latching fault, a target on the whole bus).
 * What each kind does: sim/faults.h.
 */
#ifndef LINDY_SIM_FAULT_SPEC_H
#define LINDY_SIM_FAULT_SPEC_H

#include <stddef.h>

#define LINDY_FAULT_MAX 16         /**< [fault.N] sections per scenario */
#define LINDY_FAULT_TARGET_MAX 6   /**< highest drive node / leg index (the Gough-Stewart's); the robot's own
                                       count is checked with the robot (lindy_plant_config_check()) */
#define LINDY_FAULT_NUMBER_MAX 999999
#define LINDY_FAULT_MAGNITUDE_MAX_DEG 180.0 /**< encoder_glitch: half a turn, beyond which a step is no smaller the other way */
#define LINDY_FAULT_FORCE_MAX_N 1000.0      /**< tracking_divergence: far beyond what the drives can resist */
#define LINDY_FAULT_PAYLOAD_MAX_KG 20.0     /**< payload_change: the plant's payload_kg range */
#define LINDY_FAULT_PAYLOAD_IZZ_MAX 1.0     /**< payload_change: the plant's payload_izz_kgm2 range */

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
    LINDY_FAULT_ENCODER_GLITCH,
    LINDY_FAULT_TORQUE_SATURATION,
    LINDY_FAULT_TRACKING_DIVERGENCE,
    LINDY_FAULT_OCCLUDER,
    LINDY_FAULT_PAYLOAD_CHANGE,
    LINDY_FAULT_NKINDS
} lindy_fault_kind_t;

/** Keys of a section, as bits of lindy_fault_spec_t.given. */
typedef enum {
    LINDY_FAULT_KEY_KIND = 0,
    LINDY_FAULT_KEY_AT,
    LINDY_FAULT_KEY_DURATION,
    LINDY_FAULT_KEY_TARGET,
    LINDY_FAULT_KEY_RATE,
    LINDY_FAULT_KEY_MAGNITUDE,
    LINDY_FAULT_KEY_LIMIT_FRAC,
    LINDY_FAULT_KEY_FORCE,
    LINDY_FAULT_KEY_DIRECTION,
    LINDY_FAULT_KEY_MASS,
    LINDY_FAULT_KEY_IZZ,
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
    double magnitude_deg; /**< encoder_glitch: joint degrees */
    double limit_frac;   /**< torque_saturation: fraction of the peak torque */
    double force_n;      /**< tracking_divergence: N */
    int axis;            /**< tracking_divergence: 0, 1, 2 for x, y, z */
    int sign;            /**< tracking_divergence: +1 or -1 */
    double mass_kg;      /**< payload_change: the payload's mass from at_s on */
    double izz_kgm2;     /**< payload_change: its inertia about z_e */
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

/** The unit vector of the direction (tracking_divergence's force), base frame. */
void lindy_fault_direction(const lindy_fault_spec_t *f, double dir[3]);

/** Names ("drive_fault", "at_s", ...), "?" out of range. */
const char *lindy_fault_kind_name(int kind);
const char *lindy_fault_key_name(int key);

#endif
