/* LCM link: see lcm_link.h. */
#include "lcm_link.h"

#include <stdio.h>
#include <string.h>

//---------------------------------------------------------------- type tables

static int gt_decode(const void *buf, int len, void *msg) { return lindy_ground_truth_t_decode(buf, 0, len, msg); }
static int tick_decode(const void *buf, int len, void *msg) { return lindy_sim_tick_t_decode(buf, 0, len, msg); }
static int ack_decode(const void *buf, int len, void *msg) { return lindy_sim_ack_t_decode(buf, 0, len, msg); }
static int req_decode(const void *buf, int len, void *msg) { return lindy_roi_request_t_decode(buf, 0, len, msg); }
static int frame_decode(const void *buf, int len, void *msg) { return lindy_roi_frame_t_decode(buf, 0, len, msg); }
static int tel_decode(const void *buf, int len, void *msg) { return lindy_ctl_telemetry_t_decode(buf, 0, len, msg); }
static int rig_decode(const void *buf, int len, void *msg) { return lindy_rig_io_t_decode(buf, 0, len, msg); }
static int64_t rig_seq(const void *msg) { return ((const lindy_rig_io_t *)msg)->seq; }
static int64_t gt_seq(const void *msg) { return ((const lindy_ground_truth_t *)msg)->seq; }
static int64_t tick_seq(const void *msg) { return ((const lindy_sim_tick_t *)msg)->seq; }
static int64_t ack_seq(const void *msg) { return ((const lindy_sim_ack_t *)msg)->seq; }
static int64_t req_seq(const void *msg) { return ((const lindy_roi_request_t *)msg)->seq; }
static int64_t frame_seq(const void *msg) { return ((const lindy_roi_frame_t *)msg)->seq; }
static int64_t tel_seq(const void *msg) { return ((const lindy_ctl_telemetry_t *)msg)->seq; }

static const lindy_lcm_type_ops_t k_gt_ops = {"ground_truth_t", sizeof(lindy_ground_truth_t), gt_decode, gt_seq};
static const lindy_lcm_type_ops_t k_tick_ops = {"sim_tick_t", sizeof(lindy_sim_tick_t), tick_decode, tick_seq};
static const lindy_lcm_type_ops_t k_ack_ops = {"sim_ack_t", sizeof(lindy_sim_ack_t), ack_decode, ack_seq};
static const lindy_lcm_type_ops_t k_req_ops = {"roi_request_t", sizeof(lindy_roi_request_t), req_decode, req_seq};
static const lindy_lcm_type_ops_t k_frame_ops = {"roi_frame_t", sizeof(lindy_roi_frame_t), frame_decode, frame_seq};
static const lindy_lcm_type_ops_t k_rig_ops = {"rig_io_t", sizeof(lindy_rig_io_t), rig_decode, rig_seq};
static const lindy_lcm_type_ops_t k_tel_ops = {"ctl_telemetry_t", sizeof(lindy_ctl_telemetry_t), tel_decode, tel_seq};

/* Decoding goes to a zeroed scratch copy first, so that a payload rejected
 * halfway leaves the caller's last good message intact and the struct
 * padding the caller receives is always zero (logs of raw structs stay
 * bit-identical between runs). */
typedef union lindy_lcm_scratch {
    lindy_ground_truth_t gt;
    lindy_sim_tick_t tick;
    lindy_sim_ack_t ack;
    lindy_roi_request_t req;
    lindy_roi_frame_t frame;
    lindy_ctl_telemetry_t tel;
    lindy_rig_io_t rig;
} lindy_lcm_scratch_t;

//---------------------------------------------------------------- open / close

static void lindy_lcm_set_err(char *err, size_t err_len, const char *what, const char *url)
{
    if (err != NULL && err_len > 0) snprintf(err, err_len, "lcm: %s (url '%s')", what, url);
}

int lindy_lcm_url_build(char *out, size_t out_len, const char *url)
{
    if (out == NULL || out_len == 0) return LINDY_LCM_EARG;
    const char *base = url != NULL ? url : LINDY_LCM_URL_DEFAULT;
    int n;
    if (strncmp(base, "udpm://", 7) == 0 && strstr(base, "recv_buf_size=") == NULL) {
        const char *sep = strchr(base, '?') != NULL ? "&" : "?";
        n = snprintf(out, out_len, "%s%srecv_buf_size=%d", base, sep, LINDY_LCM_RECV_BUF_SIZE);
    } else {
        n = snprintf(out, out_len, "%s", base);
    }
    if (n < 0 || (size_t)n >= out_len) {
        out[0] = '\0';
        return LINDY_LCM_EURL;
    }
    return LINDY_LCM_OK;
}

/* The publish buffer is sized by the LINDY_LCM_SIZE_* constants; a .lcm edit
 * that changes a size must fail here, not truncate messages later. */
static int lindy_lcm_check_sizes(void)
{
    lindy_ground_truth_t gt;
    lindy_sim_tick_t tick;
    lindy_sim_ack_t ack;
    lindy_roi_request_t req;
    lindy_ctl_telemetry_t tel;
    lindy_rig_io_t rig;
    lindy_canbus_frame_t can;
    static lindy_roi_frame_t frame; /* 16 KB: kept off the caller's stack */
    memset(&gt, 0, sizeof gt);
    memset(&tick, 0, sizeof tick);
    memset(&ack, 0, sizeof ack);
    memset(&req, 0, sizeof req);
    memset(&tel, 0, sizeof tel);
    memset(&rig, 0, sizeof rig);
    memset(&can, 0, sizeof can);
    return lindy_rig_io_t_encoded_size(&rig) == LINDY_LCM_SIZE_RIG_IO && lindy_ctl_telemetry_t_encoded_size(&tel) == LINDY_LCM_SIZE_CTL_TELEMETRY && lindy_ground_truth_t_encoded_size(&gt) == LINDY_LCM_SIZE_GROUND_TRUTH &&
           lindy_sim_tick_t_encoded_size(&tick) == LINDY_LCM_SIZE_SIM_TICK &&
           lindy_sim_ack_t_encoded_size(&ack) == LINDY_LCM_SIZE_SIM_ACK &&
           lindy_roi_request_t_encoded_size(&req) == LINDY_LCM_SIZE_ROI_REQUEST &&
           lindy_roi_frame_t_encoded_size(&frame) == LINDY_LCM_SIZE_ROI_FRAME &&
           lindy_canbus_frame_t_encoded_size(&can) == LINDY_LCM_SIZE_CAN_FRAME;
}

int lindy_lcm_open(lindy_lcm_link_t *link, const char *url, char *err, size_t err_len)
{
    if (err != NULL && err_len > 0) err[0] = '\0';
    if (link == NULL) return LINDY_LCM_EARG;
    memset(link, 0, sizeof *link);
    int rc = lindy_lcm_url_build(link->url, sizeof link->url, url);
    if (rc != LINDY_LCM_OK) {
        lindy_lcm_set_err(err, err_len, "URL too long", url != NULL ? url : "");
        return rc;
    }
    if (!lindy_lcm_check_sizes()) {
        lindy_lcm_set_err(err, err_len, "generated encoded sizes differ from LINDY_LCM_SIZE_*", link->url);
        return LINDY_LCM_ETYPE;
    }
    link->lcm = lcm_create(link->url);
    if (link->lcm == NULL) {
        lindy_lcm_set_err(err, err_len,
                          "lcm_create failed: unknown provider, bad address, or no multicast route "
                          "(ip route add 224.0.0.0/4 dev lo)",
                          link->url);
        return LINDY_LCM_ECREATE;
    }
    return LINDY_LCM_OK;
}

void lindy_lcm_close(lindy_lcm_link_t *link)
{
    if (link == NULL || link->lcm == NULL) return;
    lcm_destroy(link->lcm);
    link->lcm = NULL;
}

const char *lindy_lcm_strerror(int code)
{
    switch (code) {
    case LINDY_LCM_OK: return "ok";
    case LINDY_LCM_EARG: return "invalid argument";
    case LINDY_LCM_EURL: return "URL too long";
    case LINDY_LCM_ECREATE: return "lcm_create failed";
    case LINDY_LCM_ETYPE: return "encoded size mismatch";
    case LINDY_LCM_ESUBSCRIBE: return "lcm_subscribe failed";
    case LINDY_LCM_EENCODE: return "message does not fit the encode buffer";
    case LINDY_LCM_EPUBLISH: return "lcm_publish failed";
    case LINDY_LCM_EHANDLE: return "lcm_handle_timeout failed";
    case LINDY_LCM_ECLOSED: return "link not open";
    default: return "unknown error";
    }
}

//---------------------------------------------------------------- publish

static int lindy_lcm_send(lindy_lcm_link_t *link, const char *channel, int n)
{
    if (n < 0) return LINDY_LCM_EENCODE;
    if (lcm_publish(link->lcm, channel, link->tx, (unsigned int)n) != 0) return LINDY_LCM_EPUBLISH;
    return LINDY_LCM_OK;
}

static int lindy_lcm_tx_check(const lindy_lcm_link_t *link, const void *msg)
{
    if (link == NULL || msg == NULL) return LINDY_LCM_EARG;
    if (link->lcm == NULL) return LINDY_LCM_ECLOSED;
    return LINDY_LCM_OK;
}

int lindy_lcm_publish_ground_truth(lindy_lcm_link_t *link, const char *channel, const lindy_ground_truth_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_ground_truth_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_GROUND_TRUTH, n);
}

int lindy_lcm_publish_rig_io(lindy_lcm_link_t *link, const char *channel, const lindy_rig_io_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_rig_io_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_RIG_IO, n);
}

int lindy_lcm_publish_sim_tick(lindy_lcm_link_t *link, const char *channel, const lindy_sim_tick_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_sim_tick_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_SIM_TICK, n);
}

int lindy_lcm_publish_sim_ack(lindy_lcm_link_t *link, const char *channel, const lindy_sim_ack_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_sim_ack_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_SIM_ACK, n);
}

int lindy_lcm_publish_roi_request(lindy_lcm_link_t *link, const char *channel, const lindy_roi_request_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_roi_request_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_ROI_REQUEST, n);
}

int lindy_lcm_publish_roi_frame(lindy_lcm_link_t *link, const char *channel, const lindy_roi_frame_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_roi_frame_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_ROI_FRAME, n);
}

int lindy_lcm_publish_ctl_telemetry(lindy_lcm_link_t *link, const char *channel, const lindy_ctl_telemetry_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_ctl_telemetry_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_CTL_TELEMETRY, n);
}

int lindy_lcm_publish_canbus_frame(lindy_lcm_link_t *link, const char *channel, const lindy_canbus_frame_t *msg)
{
    int rc = lindy_lcm_tx_check(link, msg);
    if (rc != LINDY_LCM_OK) return rc;
    int n = lindy_canbus_frame_t_encode(link->tx, 0, (int)sizeof link->tx, msg);
    return lindy_lcm_send(link, channel != NULL ? channel : LINDY_LCM_CH_CAN_FRAME, n);
}

//---------------------------------------------------------------- receive counters

void lindy_lcm_rx_reset(lindy_lcm_rx_stats_t *stats)
{
    if (stats != NULL) memset(stats, 0, sizeof *stats);
}

void lindy_lcm_rx_note_seq(lindy_lcm_rx_stats_t *stats, int64_t seq)
{
    stats->received++;
    if (!stats->have_seq) {
        stats->have_seq = 1;
        stats->last_seq = seq;
        return;
    }
    if (seq == stats->last_seq) {
        stats->duplicates++;
    } else if (seq < stats->last_seq) {
        stats->out_of_order++;
    } else {
        /* in uint64_t: seq > last_seq, but their difference can exceed INT64_MAX (a forged seq) */
        const uint64_t step = (uint64_t)seq - (uint64_t)stats->last_seq;
        if (step > 1) {
            stats->gaps++;
            stats->lost += step - 1;
        }
        stats->last_seq = seq;
    }
}

//---------------------------------------------------------------- subscribe

/* Runs inside lcm_handle_timeout(), on the thread of lindy_lcm_handle(). */
static void lindy_lcm_on_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    lindy_lcm_sub_t *sub = user;
    lindy_lcm_scratch_t tmp;
    (void)channel;
    memset(&tmp, 0, sub->ops->msg_size); /* the frame member is 16 KB; small types clear only their own */
    /* Trailing bytes mean a sender with a different idea of the type even if
     * the fingerprint matched, so they count as an error too. */
    int n = sub->ops->decode(rbuf->data, (int)rbuf->data_size, &tmp);
    if (n < 0 || (uint32_t)n != rbuf->data_size) {
        sub->stats.decode_errors++;
        sub->stats.rejected[LINDY_LCM_REJ_DECODE]++;
        return;
    }
    if (sub->check != NULL) {
        const lindy_lcm_reject_t why = sub->check(sub, &tmp, sub->user);
        if (why != LINDY_LCM_REJ_NONE) {
            /* an unknown reason from a check is still a refusal: counted as a range error */
            sub->stats.rejected[why > LINDY_LCM_REJ_NONE && why < LINDY_LCM_REJ_COUNT ? why : LINDY_LCM_REJ_RANGE]++;
            return;
        }
    }
    memcpy(sub->dst, &tmp, sub->ops->msg_size);
    lindy_lcm_rx_note_seq(&sub->stats, sub->ops->seq(sub->dst));
    if (sub->on_msg != NULL) sub->on_msg(sub, sub->user);
}

static int lindy_lcm_subscribe(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                               const lindy_lcm_type_ops_t *ops, void *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    if (link == NULL || sub == NULL || dst == NULL || channel == NULL) return LINDY_LCM_EARG;
    if (link->lcm == NULL) return LINDY_LCM_ECLOSED;
    memset(sub, 0, sizeof *sub);
    sub->ops = ops;
    sub->dst = dst;
    sub->on_msg = on_msg;
    sub->user = user;
    sub->sub = lcm_subscribe(link->lcm, channel, lindy_lcm_on_raw, sub);
    if (sub->sub == NULL) return LINDY_LCM_ESUBSCRIBE;
    if (lcm_subscription_set_queue_capacity(sub->sub, LINDY_LCM_QUEUE_CAPACITY) != 0) {
        lcm_unsubscribe(link->lcm, sub->sub);
        sub->sub = NULL;
        return LINDY_LCM_ESUBSCRIBE;
    }
    return LINDY_LCM_OK;
}

int lindy_lcm_subscribe_ground_truth(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                     lindy_ground_truth_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_GROUND_TRUTH, &k_gt_ops, dst,
                               on_msg, user);
}

int lindy_lcm_subscribe_rig_io(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel, lindy_rig_io_t *dst,
                               lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_RIG_IO, &k_rig_ops, dst, on_msg, user);
}

int lindy_lcm_subscribe_sim_tick(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                 lindy_sim_tick_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_SIM_TICK, &k_tick_ops, dst,
                               on_msg, user);
}

int lindy_lcm_subscribe_sim_ack(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                lindy_sim_ack_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_SIM_ACK, &k_ack_ops, dst, on_msg,
                               user);
}

int lindy_lcm_subscribe_roi_request(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                    lindy_roi_request_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_ROI_REQUEST, &k_req_ops, dst,
                               on_msg, user);
}

int lindy_lcm_subscribe_roi_frame(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                  lindy_roi_frame_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_ROI_FRAME, &k_frame_ops, dst,
                               on_msg, user);
}

int lindy_lcm_subscribe_ctl_telemetry(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub, const char *channel,
                                      lindy_ctl_telemetry_t *dst, lindy_lcm_on_msg_fn on_msg, void *user)
{
    return lindy_lcm_subscribe(link, sub, channel != NULL ? channel : LINDY_LCM_CH_CTL_TELEMETRY, &k_tel_ops, dst,
                               on_msg, user);
}

int lindy_lcm_set_check(lindy_lcm_sub_t *sub, lindy_lcm_check_fn check)
{
    if (sub == NULL) return LINDY_LCM_EARG;
    sub->check = check;
    return LINDY_LCM_OK;
}

const char *lindy_lcm_reject_name(int reason)
{
    switch (reason) {
    case LINDY_LCM_REJ_NONE: return "none";
    case LINDY_LCM_REJ_DECODE: return "decode";
    case LINDY_LCM_REJ_SEQ: return "seq";
    case LINDY_LCM_REJ_DUPLICATE: return "duplicate";
    case LINDY_LCM_REJ_TIMESTAMP: return "timestamp";
    case LINDY_LCM_REJ_NONFINITE: return "nonfinite";
    case LINDY_LCM_REJ_RANGE: return "range";
    case LINDY_LCM_REJ_CONFLICT: return "conflict";
    default: return "unknown";
    }
}

uint64_t lindy_lcm_rejected_total(const lindy_lcm_rx_stats_t *stats)
{
    uint64_t n = 0;
    for (int i = LINDY_LCM_REJ_NONE + 1; stats != NULL && i < LINDY_LCM_REJ_COUNT; i++) n += stats->rejected[i];
    return n;
}

int lindy_lcm_rejected_json(const lindy_lcm_rx_stats_t *stats, char *out, size_t outsz)
{
    if (stats == NULL || out == NULL || outsz < 3) return -1;
    size_t len = 0;
    out[len++] = '{';
    for (int i = LINDY_LCM_REJ_NONE + 1; i < LINDY_LCM_REJ_COUNT; i++) {
        if (stats->rejected[i] == 0) continue;
        const int n = snprintf(out + len, outsz - len, "%s\"%s\": %llu", len > 1 ? ", " : "", lindy_lcm_reject_name(i),
                               (unsigned long long)stats->rejected[i]);
        if (n < 0 || (size_t)n >= outsz - len) return -1;
        len += (size_t)n;
    }
    if (len + 2 > outsz) return -1;
    out[len++] = '}';
    out[len] = 0;
    return (int)len;
}

int lindy_lcm_unsubscribe(lindy_lcm_link_t *link, lindy_lcm_sub_t *sub)
{
    if (link == NULL || sub == NULL || sub->sub == NULL) return LINDY_LCM_EARG;
    if (link->lcm == NULL) return LINDY_LCM_ECLOSED;
    int rc = lcm_unsubscribe(link->lcm, sub->sub);
    sub->sub = NULL;
    return rc == 0 ? LINDY_LCM_OK : LINDY_LCM_EARG;
}

//---------------------------------------------------------------- receive loop

int lindy_lcm_handle(lindy_lcm_link_t *link, int timeout_ms)
{
    if (link == NULL || timeout_ms < 0) return LINDY_LCM_EARG;
    if (link->lcm == NULL) return LINDY_LCM_ECLOSED;
    int r = lcm_handle_timeout(link->lcm, timeout_ms);
    if (r < 0) return LINDY_LCM_EHANDLE;
    if (r == 0) return 0;
    int handled = 1;
    /* A failure after some messages were dispatched returns the count; the
     * next call reports the error. */
    while (handled < LINDY_LCM_HANDLE_BURST && lcm_handle_timeout(link->lcm, 0) > 0) handled++;
    return handled;
}

int lindy_lcm_fileno(const lindy_lcm_link_t *link)
{
    if (link == NULL) return LINDY_LCM_EARG;
    if (link->lcm == NULL) return LINDY_LCM_ECLOSED;
    return lcm_get_fileno(link->lcm);
}
