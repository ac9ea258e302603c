/* Robot model: a validated copy of a parameter set plus the kinematic-element
 * decomposition derived from it (thesis 2.17, steps 1-2).
 *
 * The robot is a set of kinematic elements (2.12) grouped into legs (2.59),
 * nacelle elements shared out to the legs (2.9, 2.154) and the tool. Its
 * motion basis (2.67) is the list of "components": the direction velocity
 * x-dot of every element whose direction varies, d-dot and theta-dot of the
 * elements whose length or spin vary, plus E-dot and x_e-dot for the tool.
 * The model is constant once lindy_model_init() has returned.
 */
#ifndef LINDY_MODEL_H
#define LINDY_MODEL_H

#include "robot_params.h"

#define LINDY_MAX_CHAIN 2 /**< elements per leg chain */
/* Elements and motion-basis components. The defaults hold the worst case
 * of LINDY_MAX_LEGS legs and LINDY_MAX_NACELLE nacelle elements; a build for
 * one robot may lower them to what it needs (the Quattro: 13 elements, 12
 * components), and lindy_model_init refuses a parameter set that needs more. */
#ifndef LINDY_MAX_KE
#define LINDY_MAX_KE (LINDY_MAX_CHAIN * LINDY_MAX_LEGS + LINDY_MAX_NACELLE + 1)
#endif
#ifndef LINDY_MAX_COMP
#define LINDY_MAX_COMP (3 * LINDY_MAX_LEGS + LINDY_MAX_NACELLE + 2)
#endif
#define LINDY_MAX_KC 3 /**< kinematic-coordinate blocks of one element: 3 for every leg type (checked by init) */
#define LINDY_NQ_MAX LINDY_MAX_LEGS

/** Role of an element in the robot. */
typedef enum {
    LINDY_ROLE_UPPER = 0, /**< motorised upper arm [P_i A_i] */
    LINDY_ROLE_LOWER,     /**< parallelogram lower leg [A_i B_i] */
    LINDY_ROLE_SCREW,     /**< screw leg [P_i B_i] */
    LINDY_ROLE_NACELLE,   /**< nacelle or virtual platform element */
    LINDY_ROLE_TOOL,      /**< tool flange, spinning at kappa theta-dot */
    LINDY_ROLE_SLIDER,    /**< motorised slider [P_i A_i] of a prismatic leg: d varies, x fixed (A.4.2) */
    LINDY_ROLE_CYLINDER,  /**< cylinder of an S-P-S leg from A_i, constant length, along the leg's x (A.1.2) */
    LINDY_ROLE_PISTON     /**< its piston to B_i, driven in d; it shares the cylinder's x component */
} lindy_role_t;

/** What a motion-basis component is the velocity of. */
typedef enum {
    LINDY_COMP_DIR = 0, /**< x-dot of an element (3) */
    LINDY_COMP_LEN,     /**< d-dot (1) */
    LINDY_COMP_ROT,     /**< theta-dot of an element (1) */
    LINDY_COMP_POS      /**< E-dot (3), the tool's translation */
} lindy_comp_kind_t;

typedef struct {
    lindy_comp_kind_t kind;
    int dim;  /**< 1 or 3 */
    int elem; /**< element it belongs to */
} lindy_comp_desc_t;

/** One kinematic element, thesis (2.17) and (2.24). */
typedef struct {
    lindy_ke_type_t type;
    lindy_role_t role;
    int leg;           /**< carrying leg; -1 for the tool */
    int chain_pos;     /**< 0 or 1 inside the leg chain; LINDY_MAX_CHAIN for nacelle elements */
    int comp_x;        /**< component of x-dot, -1 when x is constant */
    int comp_d;        /**< component of d-dot, -1 when d is constant */
    int comp_th;       /**< component of theta-dot, -1 when theta is not tracked */
    int dir_sign;      /**< nacelle: x_b = dir_sign x_e */
    int ref_axis;      /**< inertia frame: 1 = z from a fixed axis (ref[]), 0 = axisymmetric about x */
    lindy_real_t ref[3];   /**< fixed axis completing the element frame (z) */
    lindy_real_t length;   /**< constant length d (0 when d varies) */
    lindy_real_t start[3]; /**< nacelle: input point minus B; tool: mass centre minus E */
    lindy_real_t com_frac;
    lindy_real_t com_off;  /**< mass centre at A + (com_frac d + com_off) x: a body at a fixed distance from the
                                element's end (a piston: com_frac 1, com_off < 0); 0 for the others (2.27) */
    lindy_real_t mass;
    lindy_real_t inertia[3];
    lindy_friction_params_t joint; /**< friction of the joint to its parent (nacelle) */
} lindy_ke_desc_t;

typedef struct {
    lindy_robot_params_t p; /**< validated copy; the payload is folded into p.tool */
    int nleg;               /**< legs = actuators */
    int npose;              /**< degrees of freedom: the coordinates of p.pose_mask, or the six of a free
                                 rotation's twist; = nleg */
    int pose_idx[LINDY_NDOF_MAX]; /**< index of each of them in the minimal velocity (X4-dot, or the twist), in order */
    int nke;
    int ncomp;
    lindy_ke_desc_t ke[LINDY_MAX_KE];
    lindy_comp_desc_t comp[LINDY_MAX_COMP];
    int leg_ke[LINDY_MAX_LEGS][LINDY_MAX_CHAIN]; /**< chain elements of each leg, -1 unused */
    int leg_nchain[LINDY_MAX_LEGS];
    int act_ke[LINDY_MAX_LEGS];          /**< element each actuator drives */
    int act_force[LINDY_MAX_LEGS];       /**< 1: a force along the element's x (a slide), 0: a torque */
    int end_ke[LINDY_MAX_LEGS];          /**< element the leg's end joint B_i turns with: the tool for a leg
                                              with end_on_tool (the 3-RRR's platform), else -1: a body that
                                              only translates (the Quattro's lateral bars) */
    lindy_real_t act_inertia[LINDY_MAX_LEGS]; /**< joint-side I_m N^2 of (2.51)-(2.52) */
    int tool_ke;
    int comp_pos;            /**< E-dot component */
    int comp_xe;             /**< x_e-dot component */
    lindy_real_t payload_kg; /**< payload currently folded into the tool */
    lindy_body_params_t tool0;   /**< tool without payload */
    lindy_real_t tool_com0[3];
} lindy_model_t;

/* The degrees of freedom of model m and the index of the r-th in its
 * minimal velocity: constants where partial poses and the free rotation are
 * not built in (robot_params.h), so the loops over them fold. */
#define LINDY_NDOF(m) (LINDY_WITH_PARTIAL_POSE || LINDY_WITH_FREE_ROTATION ? (m)->npose : LINDY_NPOSE)
#define LINDY_DOF_IDX(m, r) (LINDY_WITH_PARTIAL_POSE || LINDY_WITH_FREE_ROTATION ? (m)->pose_idx[r] : (r))
/* Whether model m's platform turns freely (pose [E, R], twist velocity). */
#define LINDY_FREE_ROT(m) (LINDY_WITH_FREE_ROTATION && (m)->p.free_rotation)
/* Columns of model m's minimal velocity: the twist's six for a free
 * rotation, X4-dot's four otherwise. */
#define LINDY_NMIN(m) (LINDY_FREE_ROT(m) ? LINDY_NPOSE6 : LINDY_NPOSE)

/** Error detail of lindy_model_init: which part was rejected. */
typedef struct {
    int leg;         /**< leg index, or -1 */
    int nacelle;     /**< nacelle element index, or -1 */
    const char *what; /**< short static description of the failed check */
} lindy_model_err_t;

/**
 * Validates a parameter set and builds the model.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  a parameter is out of range or inconsistent; err names it
 * @retval LINDY_ERR_NONFINITE  a parameter is NaN or Inf
 * @retval LINDY_ERR_CAPACITY   more legs, nacelle elements, elements or components than compiled
 *                              in (LINDY_MAX_LEGS, LINDY_MAX_NACELLE, LINDY_MAX_KE,
 *                              LINDY_MAX_COMP), or an element with more than LINDY_MAX_KC
 *                              coordinate blocks
 */
int lindy_model_init(lindy_model_t *m, const lindy_robot_params_t *p, lindy_model_err_t *err);

/** Coordinate blocks (Table 2.3) the kinematics give element i, as init checked them; LINDY_ERR_ARG for a bad i. */
int lindy_model_ke_blocks(const lindy_model_t *m, int i);

/**
 * Sets a payload on the tool: mass at tool_com + com_z along z_e, and its
 * moment of inertia about z_e (thesis 2.8.3: the moving platform carries it).
 * Replaces any previous payload.
 */
int lindy_model_set_payload(lindy_model_t *m, lindy_real_t mass_kg, lindy_real_t izz_kgm2, lindy_real_t com_z_m);

#endif /* LINDY_MODEL_H */
