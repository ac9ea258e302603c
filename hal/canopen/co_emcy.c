/* EMCY decoding (co_emcy.h). */
#include "canopen/co_emcy.h"

#include <stddef.h>

int lindy_co_emcy_decode(const lindy_co_frame_t *f, int64_t t_us, uint8_t *node_id, lindy_co_emcy_t *out)
{
    if (!f || !node_id || !out) return -1;
    if (f->cob_id <= LINDY_CO_COB_EMCY || f->cob_id > LINDY_CO_COB_EMCY + LINDY_CO_NODE_ID_MAX || f->dlc != 8)
        return -1;
    *node_id = (uint8_t)(f->cob_id - LINDY_CO_COB_EMCY);
    out->code = (uint16_t)(f->data[0] | (f->data[1] << 8));
    out->error_register = f->data[2];
    for (int i = 0; i < LINDY_CO_EMCY_MFR_BYTES; i++) out->mfr[i] = f->data[3 + i];
    out->t_us = t_us;
    return 0;
}
