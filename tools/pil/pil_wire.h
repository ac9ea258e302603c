/* The processor-in-the-loop wire protocol (README "Processor in the loop"),
 * shared by lindy-ctl (tools/pil/pil_host.c) and the Cortex-M image
 * (tests/pil/): the messages that carry the cycle's model once and its
 * inputs and outputs every cycle between an x86-64 host and an ARM32 target.
 *
 * The two sides do not share a struct layout (long and pointers are 8 bytes
 * on one and 4 on the other), so nothing is sent as a raw struct: every
 * field is written one by one, little-endian, integers at a fixed width and
 * reals as IEEE-754 binary64 bits. One function per struct walks its fields
 * for both directions (pil_io_t), so encoder and decoder cannot disagree on
 * the order. A frame is
 *     magic u32 | version u16 | type u16 | seq u32 | payload length u32
 *     | payload | CRC-32 (IEEE 802.3) u32 of everything before it
 * and every payload has one exact length for its type and counts, checked
 * before a field is read; each decoded integer is checked against its range.
 * The host numbers its requests; a reply carries the seq of its request.
 *
 * No OS calls, no allocation, no libc beyond memcpy/memset/strlen: the
 * target compiles this header and pil_wire.c as they are.
 */
#ifndef LINDY_TOOLS_PIL_WIRE_H
#define LINDY_TOOLS_PIL_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "cycle/cycle.h"
#include "robot/robot_params.h"
#include "traj/traj.h"

#define PIL_WIRE_MAGIC 0x4C49504Cu  /**< "LPIL" in the byte order of the wire */
#define PIL_WIRE_VERSION 3 /**< 3: the acquisition (sequential only), the gate and re-grab, a frame's window index */
#define PIL_WIRE_HDR 16             /**< header bytes */
#define PIL_WIRE_CRC 4              /**< trailer bytes */
#define PIL_WIRE_MAX_SIDE 128       /**< largest ROI side (LINDY_ROICAM_MAX_SIDE) */
#define PIL_WIRE_MAX_PAYLOAD 20480  /**< the largest payload: a STEP with a 128 x 128 frame */
#define PIL_WIRE_MAX_MSG (PIL_WIRE_HDR + PIL_WIRE_MAX_PAYLOAD + PIL_WIRE_CRC)

/* The channel: the target opens these host paths through semihosting (SYS_OPEN); the
 * host starts QEMU with its ends of two pipes on these descriptors. */
#define PIL_WIRE_PATH_IN "/dev/fd/3"  /**< host to target */
#define PIL_WIRE_PATH_OUT "/dev/fd/4" /**< target to host */

/** Message types; a reply's type is its request's + 1, or ERROR. */
typedef enum {
    PIL_MSG_MODEL = 1,     /**< host: the cycle model (pil_wire_model_t) */
    PIL_MSG_MODEL_ACK = 2, /**< target: accepted or refused (pil_wire_ack_t) */
    PIL_MSG_STEP = 3,      /**< host: one cycle's inputs (pil_wire_step_t) */
    PIL_MSG_OUT = 4,       /**< target: its outputs (pil_wire_out_t) */
    PIL_MSG_QUIT = 5,      /**< host: end of the run, no payload */
    PIL_MSG_BYE = 6,       /**< target: its figures, then it exits (pil_wire_bye_t) */
    PIL_MSG_ERROR = 7      /**< target: a request refused, then it exits (pil_wire_error_t) */
} pil_msg_type_t;

/** Why a message or the link failed (both sides). */
typedef enum {
    PIL_OK = 0,
    PIL_E_MAGIC = 1,    /**< not a frame of this protocol */
    PIL_E_VERSION = 2,  /**< another protocol version */
    PIL_E_TYPE = 3,     /**< unexpected message type */
    PIL_E_LENGTH = 4,   /**< payload length wrong for the type, or beyond the buffer */
    PIL_E_CRC = 5,      /**< checksum mismatch */
    PIL_E_SEQ = 6,      /**< reply to another request */
    PIL_E_FIELD = 7,    /**< a field out of its range */
    PIL_E_ROBOT = 8,    /**< parameter set name or digest differ from the image's */
    PIL_E_MODEL = 9,    /**< the core refused the model (lindy_*_init) */
    PIL_E_STATE = 10,   /**< a STEP before the model, or a second model */
    PIL_E_CHANNEL = 11, /**< read or write failed, or end of file */
    PIL_E_TIMEOUT = 12, /**< no reply in time (host) */
    PIL_E_TARGET = 13,  /**< the target refused a request (its ERROR reply) */
    PIL_E_CYCLE = 14,   /**< the reply is for another cycle */
    PIL_E_COUNT
} pil_err_t;

/** Short stable name of a pil_err_t ("crc", "timeout", ...). */
const char *pil_wire_err_name(int code);

//---------------------------------------------------------------- payloads

/** Everything lindy_cycle_init needs besides the compiled-in parameter set. */
typedef struct {
    char robot[LINDY_NAME_LEN];       /**< parameter set name, NUL-terminated */
    uint64_t params_digest;           /**< pil_wire_params_digest() of that set */
    lindy_camera_params_t cam;        /**< the camera the controller believes in */
    lindy_traj_spec_t traj;           /**< planned on the target around its home pose */
    lindy_edge_opts_t edge;
    lindy_roipred_opts_t roi;
    lindy_obs_opts_t obs;
    lindy_ctc_opts_t ctc;
    lindy_cycle_es_edges_t es_edges;
    lindy_cycle_acquisition_t acquisition; /**< sequential only on this wire */
    lindy_real_t gate_px;
    int regrab;
    int ee_window;
    lindy_sm_opts_t sm;
    int64_t period_us, lead_us, exposure_us, duration_us;
    lindy_real_t settle_s, hold_s, approach_min_s, approach_accel;
} pil_wire_model_t;

/** MODEL_ACK: status PIL_OK, or why the model was refused, with the image's own figures. */
typedef struct {
    int status;                       /**< pil_err_t */
    int detail;                       /**< PIL_E_MODEL: the core's status; PIL_E_FIELD: the field's index */
    char robot[LINDY_NAME_LEN];       /**< the image's parameter set */
    uint64_t params_digest;
    int real_bytes;                   /**< sizeof(lindy_real_t) on the target */
    int max_comp, obs_max_window, la_max_rows, traj_max_waypoints; /**< its capacities */
    /* what the target's libm made of the model, for the host to compare with its own */
    lindy_real_t undist[LINDY_CAMERA_UNDIST_TERMS]; /**< the camera's fitted undistortion */
    lindy_real_t undist_err_px;       /**< ... and its worst error */
    lindy_real_t traj_end_s;          /**< the planned trajectory's duration */
    lindy_real_t start_pose[4];       /**< and its start */
} pil_wire_ack_t;

/* Events of the app's own calls on the supervisor between two steps, replayed on the
 * target before its step so that both supervisors see the same history. */
#define PIL_EV_BOOTED 1 /**< lindy_cycle_booted(t_us = booted_t_us) */
#define PIL_EV_RAISE 2  /**< lindy_sm_raise(raise_cause, raise_detail, raise_t_us) */

typedef struct {
    int events;                       /**< PIL_EV_* */
    int64_t booted_t_us;
    int raise_cause, raise_detail;
    int64_t raise_t_us;
    lindy_cycle_in_t in;              /**< in.frame[0].pixels: w x h bytes when present; decoded in place */
} pil_wire_step_t;

typedef struct {
    long k;                           /**< the target's cycle count before this step */
    lindy_cycle_out_t out;            /**< stage_us are 0: the target has no clock */
    int fault_cause, fault_detail;    /**< the target supervisor's latched fault */
} pil_wire_out_t;

typedef struct {
    long cycles;                      /**< steps done */
    uint32_t stack_used;              /**< painted stack high-water mark, bytes */
} pil_wire_bye_t;

typedef struct {
    int code;                         /**< pil_err_t */
    int detail;                       /**< field index or core status */
} pil_wire_error_t;

//---------------------------------------------------------------- framing and fields

/** A writer over buf[0..cap); buf NULL only hashes (FNV-1a 64 of every byte). */
typedef struct {
    uint8_t *buf;
    size_t cap, n;
    int overflow;
    uint64_t hash;
} pil_wr_t;

/** A reader over buf[0..len); bad latches the first failure, field counts what was read. */
typedef struct {
    const uint8_t *buf;
    size_t len, n;
    int bad;                          /**< pil_err_t: PIL_E_LENGTH or PIL_E_FIELD */
    int bad_field;                    /**< index of the first bad field */
    int field;
} pil_rd_t;

/** One walk over a struct: writes from it (w) or reads into it (r), exactly one set. */
typedef struct {
    pil_wr_t *w;
    pil_rd_t *r;
} pil_io_t;

/** CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of p[0..n). */
uint32_t pil_wire_crc32(const uint8_t *p, size_t n);

/** A writer for the payload of a message at buf (cap bytes in all, header and trailer included). */
void pil_wire_begin(pil_wr_t *w, uint8_t *buf, size_t cap);
/** Writes header and CRC around the payload written so far; the frame's length, 0 on overflow. */
size_t pil_wire_end(pil_wr_t *w, int type, uint32_t seq);

/** Checks a header (PIL_WIRE_HDR bytes): magic, version, type 1..7, length <= max_payload. */
int pil_wire_check_header(const uint8_t *hdr, size_t max_payload, int *type, uint32_t *seq, uint32_t *len);
/** Checks the CRC of a whole frame of PIL_WIRE_HDR + len + PIL_WIRE_CRC bytes. */
int pil_wire_check_crc(const uint8_t *frame, uint32_t len);
/** A reader over the payload of a checked frame. */
void pil_wire_reader(pil_rd_t *r, const uint8_t *frame, uint32_t len);
/** PIL_OK when r read its payload exactly and every field was in range, else why not. */
int pil_wire_read_done(const pil_rd_t *r);

/** The FNV-1a 64 digest of a parameter set, over its fields in wire order. */
uint64_t pil_wire_params_digest(const lindy_robot_params_t *p);

void pil_wire_io_model(pil_io_t *io, pil_wire_model_t *m);
void pil_wire_io_ack(pil_io_t *io, pil_wire_ack_t *a);
void pil_wire_io_step(pil_io_t *io, pil_wire_step_t *s);
void pil_wire_io_out(pil_io_t *io, pil_wire_out_t *o);
void pil_wire_io_bye(pil_io_t *io, pil_wire_bye_t *b);
void pil_wire_io_error(pil_io_t *io, pil_wire_error_t *e);

#endif
