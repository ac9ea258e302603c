/* The IDM written linearly in the dynamic parameters, Gamma = Y(q, q-dot,
 * q-ddot, X, X-dot, X-ddot) pi, and its reduction to base parameters.
 *
 * Every effort of the IDM (idm.h) is linear in the dynamic parameters once
 * the geometry is fixed: gravity and inertia (2.50), (2.54) in the mass, the
 * first moments and the inertia, friction (2.55)-(2.57), (2.161)-(2.163) in
 * its viscous and Coulomb coefficients, the rotor term (2.157) in I_m N^2.
 * The dynamic coordinates (2.165) are linear in those efforts, so b of
 * A Gamma + b = 0 (2.173)-(2.174) is B pi, and with A (which depends on the
 * kinematics only) Gamma = -A^-1 B pi (2.175): Y = -A^-1 B. The thesis leaves
 * this rewriting as an open step (its conclusion, "rewritten in a linear form
 * in terms of the dynamic parameters"); it is the observation matrix of
 * (1.75).
 *
 * Parameter vector pi: the layout (lindy_regr_layout) walks the elements in
 * the model's order and gives each its body parameters followed by the
 * friction of its joints and its actuator:
 *
 *   leg i upper arm    M MX IXX IYY IZZ, then act IA FV FC
 *   leg i lower leg    M MX IXX IRR, then elbow FV FC, wrist FV FC
 *   leg i screw        M IXX IRR, then slide FV FC, act IA FV FC
 *   nacelle, rotating  M MX IXX IYY IZZ, then joint FV FC
 *   nacelle, translat. M IXX IYY IZZ
 *   tool               M MZ IRR IZZ, then payload M MZ IZZ
 *
 * Body parameters are those of the standard (Khalil-Dombre) set that the
 * model can hold, taken about a reference point O of the element and in the
 * element frame (x, y, z of lindy_ke_state_t): M the mass, MX / MZ the first
 * moment M (S - O) along x / z, IXX.. the moments of inertia about the axes
 * through O (IRR: the equal moments about y and z of an axisymmetric
 * element, about x and y for the tool). O is the input point A of the
 * element (2.26) for the bars of a leg chain and the nacelle, E for the tool,
 * and the mass centre S for the screw element, whose length varies so that
 * no point of it other than S carries a constant first moment. Friction
 * parameters are Nm s/rad and Nm (N s/m and N for the slide); IA is the
 * joint-side rotor inertia I_m N^2 of (2.51)-(2.52). The payload of
 * lindy_model_set_payload gets its own three, on the tool's axis, so that a
 * payload can be identified on top of a known robot.
 *
 * Base parameters: the columns of Y stacked over many states are dependent
 * (some parameters never do work, some only in fixed combinations). A
 * column-pivoted QR of the stack (qr_pivot.h) gives the rank r, the base set
 * (the first r pivot columns) and K with W_d = W_b K, so that
 * Y pi = Y_b beta for beta = pi_b + K pi_d, the identifiable combinations.
 *
 * Nothing here allocates; every array is sized by LINDY_REGR_MAX_NP and
 * lives in structs the caller owns.
 */
#ifndef LINDY_REGRESSOR_H
#define LINDY_REGRESSOR_H

#include "../kin/ke_coords.h"
#include "../kin/kin.h"

/** Parameters of the largest robot the capacities allow: 16 per RSS leg (5 + 4 body,
 *  2 + 2 friction, 3 actuator), 7 per nacelle element, 4 + 3 for the tool and payload. */
#define LINDY_REGR_MAX_NP (16 * LINDY_MAX_LEGS + 7 * LINDY_MAX_NACELLE + 7)
#define LINDY_REGR_NAME_LEN 24

/** What a parameter is. */
typedef enum {
    LINDY_PAR_M = 0, /**< mass, kg */
    LINDY_PAR_MX,    /**< first moment along x about O, kg m */
    LINDY_PAR_MZ,    /**< first moment along z about O, kg m */
    LINDY_PAR_IXX,   /**< moment of inertia about x through O, kg m^2 */
    LINDY_PAR_IYY,
    LINDY_PAR_IZZ,
    LINDY_PAR_IRR,   /**< axisymmetric element: the two equal transverse moments */
    LINDY_PAR_FV,    /**< viscous friction */
    LINDY_PAR_FC,    /**< Coulomb friction */
    LINDY_PAR_IA     /**< joint-side rotor inertia I_m N^2 */
} lindy_par_kind_t;

/** Whose parameter it is. */
typedef enum {
    LINDY_PAR_BODY = 0, /**< the element's body */
    LINDY_PAR_ACT,      /**< the actuator driving the element */
    LINDY_PAR_ELBOW,    /**< ball joints at A_i (RSS lower leg) */
    LINDY_PAR_WRIST,    /**< ball joints at B_i (RSS lower leg) */
    LINDY_PAR_JOINT,    /**< revolute joints of a rotating nacelle element */
    LINDY_PAR_SLIDE,    /**< prismatic joint of the screw leg */
    LINDY_PAR_PAYLOAD   /**< the payload on the tool */
} lindy_par_owner_t;

typedef struct {
    lindy_par_kind_t kind;
    lindy_par_owner_t owner;
    int elem; /**< element of the model it belongs to */
    lindy_role_t role; /**< that element's role */
    int leg;  /**< its leg, -1 for the tool and payload */
    int part; /**< nacelle element index for nacelle elements, -1 otherwise */
} lindy_regr_par_t;

typedef struct {
    int np;                                /**< parameters */
    int nq;                                /**< actuators = rows of Y */
    int nke;                               /**< elements of the model it was built for */
    lindy_regr_par_t par[LINDY_REGR_MAX_NP];
} lindy_regr_layout_t;

/** Payload as lindy_model_set_payload takes it. */
typedef struct {
    lindy_real_t mass_kg, izz_kgm2, com_z_m;
} lindy_regr_payload_t;

/** Output and scratch of lindy_regressor. */
typedef struct {
    lindy_real_t y[LINDY_NQ_MAX * LINDY_REGR_MAX_NP]; /**< Y, nq x np row-major, row stride np */
    lindy_real_t b[LINDY_NPOSE * LINDY_REGR_MAX_NP];  /**< B (b = B pi of (2.174)), npose x np, row stride np */
    lindy_real_t a[LINDY_NPOSE * LINDY_NQ_MAX];       /**< A (2.174), npose x nq, row stride nq: the rows of
                                                           the degrees of freedom, as lindy_idm_t's */
    lindy_real_t rdiag_min;                           /**< smallest |R_kk| / |R_00| of A's pivoted QR */
    /* scratch */
    lindy_ke_coords_t kc[LINDY_MAX_KE];
    lindy_real_t qr[LINDY_NPOSE * LINDY_NQ_MAX], tau[LINDY_NQ_MAX], work[LINDY_NQ_MAX], rhs[LINDY_NPOSE];
    int perm[LINDY_NQ_MAX];
} lindy_regr_t;

/** Base-parameter reduction of a stacked regressor. */
typedef struct {
    int np;                                 /**< parameters */
    int rank;                               /**< number of base parameters */
    int perm[LINDY_REGR_MAX_NP];            /**< pivot order: perm[0..rank) are the base parameters */
    int is_base[LINDY_REGR_MAX_NP];         /**< 1 for a base parameter, by parameter index */
    lindy_real_t rdiag[LINDY_REGR_MAX_NP];  /**< |R_kk| / |R_00| in pivot order: the gap at rank shows the rank */
    lindy_real_t k[LINDY_REGR_MAX_NP * LINDY_REGR_MAX_NP]; /**< K, rank x (np - rank), row stride np */
    lindy_real_t tau[LINDY_REGR_MAX_NP];    /**< Householder factors of the factorised stack */
    lindy_real_t work[LINDY_REGR_MAX_NP];
} lindy_regr_base_t;

/**
 * Parameter layout of model m (documented above).
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  NULL, or a tool whose mass centre is off its axis z_e (its
 *                        first moment would turn with the tool, which the model's tool
 *                        element does not represent)
 * @retval LINDY_ERR_CAPACITY more than LINDY_REGR_MAX_NP parameters
 */
int lindy_regr_layout(const lindy_model_t *m, lindy_regr_layout_t *l);

/** Name of parameter j, e.g. "leg1.upper.MX", "leg1.lower.IRR", "leg2.elbow.FC", "leg4.screw.M",
 *  "nac2.IZZ", "tool.MZ", "payload.M"
 *  (legs and nacelle elements numbered from 1); LINDY_ERR_ARG for a bad j or a buffer
 *  shorter than LINDY_REGR_NAME_LEN. */
int lindy_regr_par_name(const lindy_regr_layout_t *l, int j, char *buf, int len);

/**
 * pi of the model's current parameters, so that Y pi is lindy_idm's Gamma to rounding.
 * @retval LINDY_OK, LINDY_ERR_ARG (NULL, or l built for another model)
 */
int lindy_regr_pack(const lindy_model_t *m, const lindy_regr_layout_t *l, lindy_real_t *pi);

/**
 * The inverse of lindy_regr_pack: the parameter set (a copy of m->p with the dynamic
 * parameters of pi written in) and the payload that give pi back. Central moments
 * follow from those about O by the parallel-axis rule, mass centres from the first
 * moments.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG  NULL, l built for another model, or a pi the model cannot hold:
 *                        a first moment on a zero mass, a mass centre off the element
 *                        beyond [-1, 2] of its length, a negative central moment
 */
int lindy_regr_unpack(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_real_t *pi,
                      lindy_robot_params_t *p, lindy_regr_payload_t *payload);

/**
 * Y for the state in k (k->order must be 2); out->y holds nq rows of np.
 * @retval LINDY_OK
 * @retval LINDY_ERR_ARG       NULL, k not at order 2, or l built for another model
 * @retval LINDY_ERR_SINGULAR  A rank deficient (parallel singularity, as lindy_idm); out->y zeroed
 * @retval LINDY_ERR_NONFINITE a non-finite entry of Y; out->y zeroed
 */
int lindy_regressor(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_layout_t *l, lindy_regr_t *out);

/**
 * Columns cols[0..ncols) of Y only, as lindy_regressor() computes them (to the bit), for a
 * caller that needs a few (the payload's, payload_est.h): out->y's other columns are not
 * written (on an error all of out->y is zeroed).
 * @retval as lindy_regressor(), and LINDY_ERR_ARG for cols NULL, ncols outside 1 .. np or a
 *         column outside 0 .. np - 1
 */
int lindy_regressor_columns(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_layout_t *l, const int *cols,
                            int ncols, lindy_regr_t *out);

/**
 * Base parameters of the stacked regressor w (rows x np, row stride np, rows >= np,
 * destroyed: it holds the factorisation afterwards) by column-pivoted QR.
 * @param rcond relative pivot below which a column counts as dependent
 * @retval LINDY_OK, LINDY_ERR_ARG (NULL, sizes, rcond out of (0, 1)),
 *         LINDY_ERR_CAPACITY (np > LINDY_REGR_MAX_NP), LINDY_ERR_NONFINITE
 */
int lindy_regr_base(lindy_real_t *w, int rows, int np, lindy_real_t rcond, lindy_regr_base_t *out);

/** beta = pi_b + K pi_d (rank values, in pivot order perm[0..rank)). */
void lindy_regr_beta(const lindy_regr_base_t *bp, const lindy_real_t *pi, lindy_real_t *beta);

#endif /* LINDY_REGRESSOR_H */
