/* Expedited SDO (CiA 301 "SDO protocols", initiate download/upload with
 * e = 1): frame builders and parsers for the client and the server side, and
 * a server helper that answers one request from an object dictionary given as
 * two callbacks. Segmented and block transfers are not implemented: every
 * object of the lindy drives is at most 4 bytes, so expedited transfer covers
 * them. A server answers segmented/block requests with an abort.
 *
 * Pure protocol logic: frames in and out, no allocation, no I/O.
 */
#ifndef LINDY_CO_SDO_H
#define LINDY_CO_SDO_H

#include <stdint.h>

#include "canopen/co_defs.h"

/** What a parsed SDO frame is. */
typedef enum {
    LINDY_CO_SDO_INVALID = 0,    /**< not an SDO frame for this node, wrong dlc, or unknown command */
    LINDY_CO_SDO_UPLOAD,         /**< request: read (client) / response: data read (server) */
    LINDY_CO_SDO_DOWNLOAD,       /**< request: write with data / response: write confirmed */
    LINDY_CO_SDO_ABORT,          /**< abort transfer, with abort code */
    LINDY_CO_SDO_UNSUPPORTED     /**< well-formed but not expedited (segmented, block) */
} lindy_co_sdo_kind_t;

/** A decoded SDO request or response. */
typedef struct {
    lindy_co_sdo_kind_t kind;
    uint16_t index;
    uint8_t sub;
    uint8_t size;        /**< data bytes 1..4; 0 = size not indicated (or no data) */
    uint32_t value;      /**< data, little-endian, unused bytes zero */
    uint32_t abort_code; /**< LINDY_CO_SDO_ABORT: the code received; LINDY_CO_SDO_UNSUPPORTED: the code to answer with */
} lindy_co_sdo_msg_t;

//---------------------------------- client side --------------------------------

/** Builds an upload (read) request to node_id. Returns 0, or -1 on a bad node id or NULL. */
int lindy_co_sdo_upload_req(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub);

/** Builds an expedited download (write) request of size 1..4 bytes with the
 *  size indicated. Returns 0, or -1 on a bad argument. */
int lindy_co_sdo_download_req(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value,
                              uint8_t size);

/** Parses a server response from node_id (COB-ID 0x580 + id, dlc 8).
 *  Returns the kind (LINDY_CO_SDO_INVALID for anything else). */
lindy_co_sdo_kind_t lindy_co_sdo_parse_response(const lindy_co_frame_t *f, uint8_t node_id, lindy_co_sdo_msg_t *out);

//---------------------------------- server side --------------------------------

/** Parses a client request to node_id (COB-ID 0x600 + id, dlc 8). */
lindy_co_sdo_kind_t lindy_co_sdo_parse_request(const lindy_co_frame_t *f, uint8_t node_id, lindy_co_sdo_msg_t *out);

/** Builds an expedited upload response carrying size (1..4) bytes. Returns 0 or -1. */
int lindy_co_sdo_upload_resp(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value,
                             uint8_t size);

/** Builds a download response (write confirmed). Returns 0 or -1. */
int lindy_co_sdo_download_resp(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub);

/** Builds an abort frame on cob_base + node_id (0x580 from a server, 0x600
 *  from a client). Returns 0 or -1. */
int lindy_co_sdo_abort(lindy_co_frame_t *f, uint16_t cob_base, uint8_t node_id, uint16_t index, uint8_t sub,
                       uint32_t abort_code);

/** The object dictionary as seen by the server helper. Both callbacks return
 *  0 on success or an SDO abort code. read sets *value and *size (1..4).
 *  write gets size 0 when the client did not indicate it; the callback then
 *  takes as many bytes as the object has. */
typedef struct {
    uint32_t (*read)(void *ctx, uint16_t index, uint8_t sub, uint32_t *value, uint8_t *size);
    uint32_t (*write)(void *ctx, uint16_t index, uint8_t sub, uint32_t value, uint8_t size);
    void *ctx;
} lindy_co_sdo_od_t;

/** Answers one request frame. Returns 1 when *resp holds a frame to send,
 *  0 when nothing is to be sent (the client aborted), -1 when the frame is not
 *  a valid request for node_id (ignored). *abort_code (may be NULL) receives
 *  the abort code sent, or 0. */
int lindy_co_sdo_server_handle(const lindy_co_frame_t *req, uint8_t node_id, const lindy_co_sdo_od_t *od,
                               lindy_co_frame_t *resp, uint32_t *abort_code);

#endif /* LINDY_CO_SDO_H */
