/* EMCY consumer side [301 "Emergency object"]: the 8-byte frame a device
 * sends on 0x080 + node id, decoded into a small record.
 *
 *   byte 0..1  emergency error code, little-endian (0x0000 = error reset)
 *   byte 2     error register 0x1001
 *   byte 3..7  manufacturer-specific error field
 *
 * A frame of another length is refused rather than zero-padded: CiA 301
 * fixes the length at 8, and a short frame is more likely a stray than a
 * device that saves bytes.
 */
#ifndef LINDY_CO_EMCY_H
#define LINDY_CO_EMCY_H

#include <stdint.h>

#include "canopen/co_defs.h"

#define LINDY_CO_EMCY_MFR_BYTES 5

/** One decoded emergency message. */
typedef struct {
    uint16_t code;                          /**< emergency error code */
    uint8_t error_register;                 /**< 0x1001 at the time of the error */
    uint8_t mfr[LINDY_CO_EMCY_MFR_BYTES];   /**< manufacturer-specific bytes 3..7 */
    int64_t t_us;                           /**< when it was received */
} lindy_co_emcy_t;

/** Decodes f if it is an EMCY frame (COB-ID 0x081..0x0FF, dlc 8): *node_id
 *  gets the sender, *out the record stamped t_us.
 *  @retval 0 decoded  @retval -1 not an EMCY frame, wrong dlc or NULL */
int lindy_co_emcy_decode(const lindy_co_frame_t *f, int64_t t_us, uint8_t *node_id, lindy_co_emcy_t *out);

#endif /* LINDY_CO_EMCY_H */
