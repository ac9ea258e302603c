/* LCM link: typed, allocation-free publish and receive over liblcm 1.3.1.
 *
 * lindy_lcm_open() creates the LCM instance and is the only call that
 * allocates, together with lindy_lcm_subscribe_*() (LCM's own subscription
 * records). Per message, publish encodes into the link's static buffer and
 * receive decodes into a struct the caller owns; on udpm:// neither allocates.
 * memq:// (the in-process backend for tests) allocates 4 times per message
 * inside liblcm and is not for the cycle path.
 *
 * LCM drops messages silently when a queue is full, so every subscription
 * checks seq and counts gaps, duplicates and reordering.
 *
 * The group is open: anyone on the host may publish on it. A subscription may
 * carry a check (lindy_lcm_set_check()) that sees every decoded message
 * before any of it is used: a message it refuses is counted by reason
 * (lindy_lcm_reject_t) and is neither copied to the caller's struct, nor
 * counted in the seq statistics, nor passed to the callback. A payload that
 * does not decode is refused the same way (reason decode).
 *
 * A link is used from one thread: publishes share the link's encode buffer,
 * and handlers run inside lindy_lcm_handle().
 */
#ifndef LINDY_HAL_LCM_LINK_H
#define LINDY_HAL_LCM_LINK_H

#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "lindy_canbus_frame_t.h"
#include "lindy_ground_truth_t.h"
#include "lindy_ctl_telemetry_t.h"
#include "lindy_roi_frame_t.h"
#include "lindy_rig_io_t.h"
#include "lindy_roi_request_t.h"
#include "lindy_sim_ack_t.h"
#include "lindy_sim_tick_t.h"
#include "wire_pose.h"

//---------------------------------------------------------------- constants

/** Loopback-only default: ttl=0 keeps every datagram on this host. */
#define LINDY_LCM_URL_DEFAULT "udpm://239.255.76.67:7667?ttl=0"
/** Kernel receive buffer asked for on udpm:// URLs that do not set one (bytes). */
#define LINDY_LCM_RECV_BUF_SIZE 4194304
/** Longest URL after the receive-buffer option is appended (bytes, with NUL). */
#define LINDY_LCM_URL_MAX 256

/** Documented channel names. Channels are matched as regular expressions by
 *  liblcm, so names stay within [A-Z0-9_]. */
#define LINDY_LCM_CH_GROUND_TRUTH "LINDY_GROUND_TRUTH"
#define LINDY_LCM_CH_SIM_TICK     "LINDY_SIM_TICK"
#define LINDY_LCM_CH_SIM_ACK      "LINDY_SIM_ACK"
#define LINDY_LCM_CH_ROI_REQUEST  "LINDY_ROI_REQUEST"
#define LINDY_LCM_CH_ROI_FRAME    "LINDY_ROI_FRAME"
#define LINDY_LCM_CH_CTL_TELEMETRY "LINDY_CTL_TELEMETRY"
#define LINDY_LCM_CH_RIG_IO       "LINDY_RIG_IO"
/** The run log's record of the CAN bus (lindy-run, tools/run/run_canlog.h); no process subscribes to it. */
#define LINDY_LCM_CH_CAN_FRAME    "LINDY_CAN_FRAME"

/** Encoded sizes on the wire, 8-byte fingerprint included (bytes). The types
 *  have fixed-size arrays only, so these hold for every message;
 *  lindy_lcm_open() refuses to run if the generated code disagrees. */
#define LINDY_LCM_SIZE_GROUND_TRUTH 648
#define LINDY_LCM_SIZE_SIM_TICK     28
#define LINDY_LCM_SIZE_SIM_ACK      73
#define LINDY_LCM_SIZE_ROI_REQUEST  44
/** One datagram on udpm (below its 65499-byte limit), so never fragmented. */
#define LINDY_LCM_SIZE_ROI_FRAME    16440
#define LINDY_LCM_SIZE_CTL_TELEMETRY 529
#define LINDY_LCM_SIZE_RIG_IO       85
#define LINDY_LCM_SIZE_CAN_FRAME    47
/** Encode buffer of a link: the largest type above. */
#define LINDY_LCM_TX_MAX LINDY_LCM_SIZE_ROI_FRAME

/** Messages a subscription may queue before liblcm drops: 2 s at 500 Hz, and
 *  below udpm's pool of 2000 preallocated receive buffers, so a backlog
 *  neither allocates nor drops in normal operation. */
#define LINDY_LCM_QUEUE_CAPACITY 1000
/** Most messages one lindy_lcm_handle() call dispatches, so that a flood
 *  cannot keep the caller inside it. */
#define LINDY_LCM_HANDLE_BURST 4096

/** Error codes (all negative). */
enum {
    LINDY_LCM_OK = 0,
    LINDY_LCM_EARG = -1,      /**< NULL or out-of-range argument */
    LINDY_LCM_EURL = -2,      /**< URL too long for LINDY_LCM_URL_MAX */
    LINDY_LCM_ECREATE = -3,   /**< lcm_create() failed (bad URL, no multicast route) */
    LINDY_LCM_ETYPE = -4,     /**< generated encoded size differs from LINDY_LCM_SIZE_* */
    LINDY_LCM_ESUBSCRIBE = -5,/**< lcm_subscribe() failed */
    LINDY_LCM_EENCODE = -6,   /**< message does not fit the encode buffer */
    LINDY_LCM_EPUBLISH = -7,  /**< lcm_publish() failed */
    LINDY_LCM_EHANDLE = -8,   /**< lcm_handle_timeout() failed */
    LINDY_LCM_ECLOSED = -9,   /**< link not open */
};

//---------------------------------------------------------------- types

/** Link to one LCM instance. */
typedef struct lindy_lcm_link {
    lcm_t *lcm;                         /**< NULL when closed */
    char url[LINDY_LCM_URL_MAX];        /**< URL given to lcm_create(), set by lindy_lcm_open() */
    uint8_t tx[LINDY_LCM_TX_MAX];       /**< encode buffer shared by the publish helpers */
} lindy_lcm_link_t;

/** Why a received message was refused: the index into lindy_lcm_rx_stats_t.rejected. */
typedef enum {
    LINDY_LCM_REJ_NONE = 0,      /**< accepted (returned by a check) */
    LINDY_LCM_REJ_DECODE,        /**< wrong fingerprint, truncated or oversized payload */
    LINDY_LCM_REJ_SEQ,           /**< seq outside the window the receiver can expect */
    LINDY_LCM_REJ_DUPLICATE,     /**< seq already taken */
    LINDY_LCM_REJ_TIMESTAMP,     /**< timestamp inconsistent with seq or with the receiver's time */
    LINDY_LCM_REJ_NONFINITE,     /**< NaN or Inf in a number */
    LINDY_LCM_REJ_RANGE,         /**< a field outside its documented range */
    LINDY_LCM_REJ_CONFLICT,      /**< seq taken by a different message: one of them is forged */
    LINDY_LCM_REJ_COUNT
} lindy_lcm_reject_t;

/** Per-subscription receive counters. */
typedef struct lindy_lcm_rx_stats {
    uint64_t received;       /**< messages accepted, duplicates and reordered ones included */
    uint64_t decode_errors;  /**< wrong fingerprint, truncated or oversized payloads */
    uint64_t rejected[LINDY_LCM_REJ_COUNT]; /**< messages refused, by reason (decode errors included) */
    uint64_t gaps;           /**< forward seq jumps larger than 1 */
    uint64_t lost;           /**< seq values skipped by those jumps */
    uint64_t duplicates;     /**< seq equal to the last one */
    uint64_t out_of_order;   /**< seq lower than the last one (a late message or a restarted sender) */
    int64_t last_seq;        /**< highest seq seen, valid when have_seq */
    int have_seq;            /**< 0 until the first good message */
} lindy_lcm_rx_stats_t;

typedef struct lindy_lcm_sub lindy_lcm_sub_t;
/** Called after each good message; the message is in the struct given to
 *  the subscribe helper, stats already updated. */
typedef void (*lindy_lcm_on_msg_fn)(const lindy_lcm_sub_t *sub, void *user);

/** A subscription's check of a decoded message (msg, not yet in sub->dst): LINDY_LCM_REJ_NONE
 *  to accept it, or the reason it is refused. user is the subscription's. */
typedef lindy_lcm_reject_t (*lindy_lcm_check_fn)(const lindy_lcm_sub_t *sub, const void *msg, void *user);

/** How one message type is decoded (one table per type, in lcm_link.c). */
typedef struct lindy_lcm_type_ops {
    const char *name;                                        /**< type name for messages */
    size_t msg_size;                                         /**< sizeof the decoded struct */
    int (*decode)(const void *buf, int len, void *msg);      /**< bytes used or < 0 */
    int64_t (*seq)(const void *msg);                         /**< the message's seq field */
} lindy_lcm_type_ops_t;

/** One subscription, storage owned by the caller. liblcm keeps its address,
 *  so it must not move or go out of scope while the link is open. */
struct lindy_lcm_sub {
    lcm_subscription_t *sub;          /**< liblcm handle, set by lindy_lcm_subscribe_*() */
    const lindy_lcm_type_ops_t *ops;  /**< message type */
    void *dst;                        /**< caller's struct, overwritten by each good message */
    lindy_lcm_on_msg_fn on_msg;       /**< optional callback */
    lindy_lcm_check_fn check;         /**< optional check, run before anything is used */
    void *user;                       /**< passed to on_msg and check */
    lindy_lcm_rx_stats_t stats;       /**< counters, zeroed at subscribe */
};

//---------------------------------------------------------------- open / close

/** Writes the URL lindy_lcm_open() would use for url (NULL = the default):
 *  udpm:// URLs without recv_buf_size get LINDY_LCM_RECV_BUF_SIZE appended.
 *  Returns 0 or LINDY_LCM_EARG / LINDY_LCM_EURL. */
int lindy_lcm_url_build(char *out, size_t out_len, const char *url);

/** Opens the link. On failure returns a negative code and, when err is not
 *  NULL, writes a one-line reason into err (always NUL-terminated). */
int lindy_lcm_open(lindy_lcm_link_t *link, const char *url, char *err, size_t err_len);

/** Destroys the LCM instance and with it every subscription of the link. */
void lindy_lcm_close(lindy_lcm_link_t *link);

/** Human-readable text for a LINDY_LCM_* code. */
const char *lindy_lcm_strerror(int code);

//---------------------------------------------------------------- publish

/** Encodes msg into the link buffer and publishes it on channel (NULL = the
 *  documented default channel of the type). Returns 0 or a negative code. */
int lindy_lcm_publish_ground_truth(lindy_lcm_link_t *link, const char *channel, const lindy_ground_truth_t *msg);
int lindy_lcm_publish_rig_io(lindy_lcm_link_t *link, const char *channel, const lindy_rig_io_t *msg);
int lindy_lcm_publish_sim_tick(lindy_lcm_link_t *link, const char *channel, const lindy_sim_tick_t *msg);
int lindy_lcm_publish_sim_ack(lindy_lcm_link_t *link, const char *channel, const lindy_sim_ack_t *msg);
int lindy_lcm_publish_roi_request(lindy_lcm_link_t *link, const char *channel, const lindy_roi_request_t *msg);
int lindy_lcm_publish_roi_frame(lindy_lcm_link_t *link, const char *channel, const lindy_roi_frame_t *msg);
int lindy_lcm_publish_ctl_telemetry(lindy_lcm_link_t *link, const char *channel, const lindy_ctl_telemetry_t *msg);
int lindy_lcm_publish_canbus_frame(lindy_lcm_link_t *link, const char *channel, const lindy_canbus_frame_t *msg);

//---------------------------------------------------------------- subscribe

/** Subscribes sub to channel (NULL = the type's default channel); each good
 *  message is decoded into dst. The queue capacity is set to
 *  LINDY_LCM_QUEUE_CAPACITY. on_msg may be NULL. Returns 0 or a negative code. */
int lindy_lcm_subscribe_ground_truth(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                     lindy_ground_truth_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_rig_io(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel, lindy_rig_io_t *dst,
                               lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_sim_tick(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                 lindy_sim_tick_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_sim_ack(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                lindy_sim_ack_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_roi_request(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                    lindy_roi_request_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_roi_frame(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                  lindy_roi_frame_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);
int lindy_lcm_subscribe_ctl_telemetry(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                      lindy_ctl_telemetry_t *dst, lindy_lcm_on_msg_fn on_msg, void *user);

/** Installs (or with NULL removes) the check of a subscription. Returns 0 or LINDY_LCM_EARG. */
int lindy_lcm_set_check(lindy_lcm_sub_t *sub, lindy_lcm_check_fn check);

/** Short stable name of a reason ("decode", "seq", ...), for records. */
const char *lindy_lcm_reject_name(int reason);

/** Messages refused for any reason. */
uint64_t lindy_lcm_rejected_total(const lindy_lcm_rx_stats_t *stats);

/** The refused counts of stats as a JSON object of the reasons that occurred, e.g.
 *  {"decode": 2, "seq": 1} ({} when none). Returns the length, or -1 when out is too small. */
int lindy_lcm_rejected_json(const lindy_lcm_rx_stats_t *stats, char *out, size_t outsz);

/** Removes a subscription made on this link. Returns 0 or a negative code. */
int lindy_lcm_unsubscribe(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub);

/** Zeroes the counters, e.g. when the sender restarts its seq. */
void lindy_lcm_rx_reset(lindy_lcm_rx_stats_t *stats);

/** Updates stats for one received seq (exposed for tests and replays). */
void lindy_lcm_rx_note_seq(lindy_lcm_rx_stats_t *stats, int64_t seq);

//---------------------------------------------------------------- receive loop

/** Waits up to timeout_ms (0 = do not wait) for a message, then dispatches
 *  everything already queued, at most LINDY_LCM_HANDLE_BURST messages.
 *  Returns the number of messages handled (0 on timeout) or a negative code. */
int lindy_lcm_handle(lindy_lcm_link_t *link, int timeout_ms);

/** File descriptor that becomes readable when a message is queued, for
 *  poll() loops; negative code when the link is closed. */
int lindy_lcm_fileno(const lindy_lcm_link_t *link);

#endif
