/* Expedited SDO, CiA 301 "SDO download/upload protocol", initiate services. */
#include "canopen/co_sdo.h"

#include <stddef.h>

static int node_ok(uint8_t node_id)
{
    return node_id >= LINDY_CO_NODE_ID_MIN && node_id <= LINDY_CO_NODE_ID_MAX;
}

static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Every SDO frame is 8 bytes long: command, index (LE), sub-index, 4 data bytes. */
static void frame_start(lindy_co_frame_t *f, uint16_t cob_id, uint8_t cmd, uint16_t index, uint8_t sub)
{
    f->cob_id = cob_id;
    f->dlc = 8;
    f->data[0] = cmd;
    put_u16(&f->data[1], index);
    f->data[3] = sub;
    put_u32(&f->data[4], 0);
}

/* Keeps only the bytes an expedited transfer of `size` carries. */
static uint32_t mask_size(uint32_t v, uint8_t size)
{
    return size >= 4 || size == 0 ? v : v & ((1u << (8u * size)) - 1u);
}

int lindy_co_sdo_upload_req(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub)
{
    if (!f || !node_ok(node_id)) return -1;
    frame_start(f, (uint16_t)(LINDY_CO_COB_SDO_RX + node_id), LINDY_CO_SDO_CCS_UPLOAD_INIT, index, sub);
    return 0;
}

static uint8_t expedited_cmd(uint8_t cs, uint8_t size)
{
    return (uint8_t)(cs | ((uint8_t)(4u - size) << LINDY_CO_SDO_N_SHIFT) | LINDY_CO_SDO_BIT_EXPEDITED |
                     LINDY_CO_SDO_BIT_SIZE);
}

int lindy_co_sdo_download_req(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value,
                              uint8_t size)
{
    if (!f || !node_ok(node_id) || size < 1 || size > 4) return -1;
    frame_start(f, (uint16_t)(LINDY_CO_COB_SDO_RX + node_id), expedited_cmd(LINDY_CO_SDO_CCS_DOWNLOAD_INIT, size),
                index, sub);
    put_u32(&f->data[4], mask_size(value, size));
    return 0;
}

int lindy_co_sdo_upload_resp(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub, uint32_t value,
                             uint8_t size)
{
    if (!f || !node_ok(node_id) || size < 1 || size > 4) return -1;
    frame_start(f, (uint16_t)(LINDY_CO_COB_SDO_TX + node_id), expedited_cmd(LINDY_CO_SDO_SCS_UPLOAD_INIT, size),
                index, sub);
    put_u32(&f->data[4], mask_size(value, size));
    return 0;
}

int lindy_co_sdo_download_resp(lindy_co_frame_t *f, uint8_t node_id, uint16_t index, uint8_t sub)
{
    if (!f || !node_ok(node_id)) return -1;
    frame_start(f, (uint16_t)(LINDY_CO_COB_SDO_TX + node_id), LINDY_CO_SDO_SCS_DOWNLOAD_INIT, index, sub);
    return 0;
}

int lindy_co_sdo_abort(lindy_co_frame_t *f, uint16_t cob_base, uint8_t node_id, uint16_t index, uint8_t sub,
                       uint32_t abort_code)
{
    if (!f || !node_ok(node_id) || (cob_base != LINDY_CO_COB_SDO_TX && cob_base != LINDY_CO_COB_SDO_RX)) return -1;
    frame_start(f, (uint16_t)(cob_base + node_id), LINDY_CO_SDO_CS_ABORT, index, sub);
    put_u32(&f->data[4], abort_code);
    return 0;
}

/* Decodes the header shared by every SDO frame; 0 when it is not one on cob_id. */
static int parse_header(const lindy_co_frame_t *f, uint16_t cob_id, lindy_co_sdo_msg_t *m)
{
    if (!f || !m || f->cob_id != cob_id || f->dlc != 8) return 0;
    m->kind = LINDY_CO_SDO_INVALID;
    m->index = (uint16_t)(f->data[1] | (f->data[2] << 8));
    m->sub = f->data[3];
    m->size = 0;
    m->value = get_u32(&f->data[4]);
    m->abort_code = 0;
    return 1;
}

/* The data of an expedited transfer: s = 1 gives 4 - n bytes, s = 0 leaves
 * the size open (CiA 301: "d contains unspecified number of bytes"). */
static void parse_expedited_data(uint8_t cmd, lindy_co_sdo_msg_t *m)
{
    if (cmd & LINDY_CO_SDO_BIT_SIZE) {
        m->size = (uint8_t)(4u - ((cmd & LINDY_CO_SDO_N_MASK) >> LINDY_CO_SDO_N_SHIFT));
        m->value = mask_size(m->value, m->size);
    }
}

lindy_co_sdo_kind_t lindy_co_sdo_parse_response(const lindy_co_frame_t *f, uint8_t node_id, lindy_co_sdo_msg_t *out)
{
    if (!node_ok(node_id) || !parse_header(f, (uint16_t)(LINDY_CO_COB_SDO_TX + node_id), out))
        return LINDY_CO_SDO_INVALID;
    uint8_t cmd = f->data[0];
    switch (cmd & LINDY_CO_SDO_CS_MASK) {
    case LINDY_CO_SDO_SCS_UPLOAD_INIT:
        if (!(cmd & LINDY_CO_SDO_BIT_EXPEDITED)) {
            out->kind = LINDY_CO_SDO_UNSUPPORTED;
            break;
        }
        parse_expedited_data(cmd, out);
        out->kind = LINDY_CO_SDO_UPLOAD;
        break;
    case LINDY_CO_SDO_SCS_DOWNLOAD_INIT:
        out->value = 0;
        out->kind = LINDY_CO_SDO_DOWNLOAD;
        break;
    case LINDY_CO_SDO_CS_ABORT:
        out->abort_code = out->value;
        out->value = 0;
        out->kind = LINDY_CO_SDO_ABORT;
        break;
    default:
        out->kind = LINDY_CO_SDO_UNSUPPORTED;
        break;
    }
    return out->kind;
}

lindy_co_sdo_kind_t lindy_co_sdo_parse_request(const lindy_co_frame_t *f, uint8_t node_id, lindy_co_sdo_msg_t *out)
{
    if (!node_ok(node_id) || !parse_header(f, (uint16_t)(LINDY_CO_COB_SDO_RX + node_id), out))
        return LINDY_CO_SDO_INVALID;
    uint8_t cmd = f->data[0];
    switch (cmd & LINDY_CO_SDO_CS_MASK) {
    case LINDY_CO_SDO_CCS_UPLOAD_INIT:
        out->value = 0;
        out->kind = LINDY_CO_SDO_UPLOAD;
        break;
    case LINDY_CO_SDO_CCS_DOWNLOAD_INIT:
        if (!(cmd & LINDY_CO_SDO_BIT_EXPEDITED)) {
            out->abort_code = LINDY_CO_SDO_ABORT_UNSUPPORTED; /* a segmented download would follow */
            out->kind = LINDY_CO_SDO_UNSUPPORTED;
            break;
        }
        parse_expedited_data(cmd, out);
        out->kind = LINDY_CO_SDO_DOWNLOAD;
        break;
    case LINDY_CO_SDO_CS_ABORT:
        out->abort_code = out->value;
        out->value = 0;
        out->kind = LINDY_CO_SDO_ABORT;
        break;
    case LINDY_CO_SDO_CCS_DOWNLOAD_SEG:
    case LINDY_CO_SDO_CCS_UPLOAD_SEG:
    case LINDY_CO_SDO_CCS_BLOCK_UPLOAD:
    case LINDY_CO_SDO_CCS_BLOCK_DOWNLOAD:
        out->abort_code = LINDY_CO_SDO_ABORT_CMD; /* no segmented or block transfer is ever in progress */
        out->kind = LINDY_CO_SDO_UNSUPPORTED;
        break;
    default:
        out->kind = LINDY_CO_SDO_INVALID; /* ccs 7 is not defined */
        break;
    }
    return out->kind;
}

static int answer_upload(const lindy_co_sdo_msg_t *m, uint8_t node_id, const lindy_co_sdo_od_t *od,
                         lindy_co_frame_t *resp, uint32_t *abort_code)
{
    uint32_t v = 0;
    uint8_t size = 0;
    uint32_t code = od->read ? od->read(od->ctx, m->index, m->sub, &v, &size) : LINDY_CO_SDO_ABORT_WRITE_ONLY;
    if (code == 0 && (size < 1 || size > 4)) code = LINDY_CO_SDO_ABORT_GENERAL; /* needs a segmented transfer */
    *abort_code = code;
    if (code) return lindy_co_sdo_abort(resp, LINDY_CO_COB_SDO_TX, node_id, m->index, m->sub, code) == 0;
    return lindy_co_sdo_upload_resp(resp, node_id, m->index, m->sub, v, size) == 0;
}

static int answer_download(const lindy_co_sdo_msg_t *m, uint8_t node_id, const lindy_co_sdo_od_t *od,
                           lindy_co_frame_t *resp, uint32_t *abort_code)
{
    uint32_t code = od->write ? od->write(od->ctx, m->index, m->sub, m->value, m->size) : LINDY_CO_SDO_ABORT_READ_ONLY;
    *abort_code = code;
    if (code) return lindy_co_sdo_abort(resp, LINDY_CO_COB_SDO_TX, node_id, m->index, m->sub, code) == 0;
    return lindy_co_sdo_download_resp(resp, node_id, m->index, m->sub) == 0;
}

int lindy_co_sdo_server_handle(const lindy_co_frame_t *req, uint8_t node_id, const lindy_co_sdo_od_t *od,
                               lindy_co_frame_t *resp, uint32_t *abort_code)
{
    uint32_t dummy = 0;
    if (!abort_code) abort_code = &dummy;
    *abort_code = 0;
    if (!od || !resp) return -1;
    lindy_co_sdo_msg_t m = { 0 };
    switch (lindy_co_sdo_parse_request(req, node_id, &m)) {
    case LINDY_CO_SDO_UPLOAD:
        return answer_upload(&m, node_id, od, resp, abort_code) ? 1 : -1;
    case LINDY_CO_SDO_DOWNLOAD:
        return answer_download(&m, node_id, od, resp, abort_code) ? 1 : -1;
    case LINDY_CO_SDO_ABORT:
        return 0; /* CiA 301: an abort is not confirmed */
    case LINDY_CO_SDO_UNSUPPORTED:
        *abort_code = m.abort_code;
        return lindy_co_sdo_abort(resp, LINDY_CO_COB_SDO_TX, node_id, m.index, m.sub, *abort_code) == 0 ? 1 : -1;
    case LINDY_CO_SDO_INVALID:
    default:
        if (req && req->cob_id == LINDY_CO_COB_SDO_RX + node_id && req->dlc == 8) {
            /* addressed to us but with an undefined command specifier */
            *abort_code = LINDY_CO_SDO_ABORT_CMD;
            return lindy_co_sdo_abort(resp, LINDY_CO_COB_SDO_TX, node_id, m.index, m.sub, *abort_code) == 0 ? 1 : -1;
        }
        return -1;
    }
}
