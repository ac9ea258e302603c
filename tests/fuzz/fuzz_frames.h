/* Frames worth sending to a CANopen node: a raw identifier, or one built
 * from a function code and a node id (configured, foreign or broadcast) so
 * that the fuzzer reaches the per-object handlers without having to guess
 * an 11-bit id; SDO requests get a command specifier and an object of the
 * drive's dictionary most of the time. Shared by the co_master and drive402
 * harnesses. */
#ifndef LINDY_FUZZ_FRAMES_H
#define LINDY_FUZZ_FRAMES_H

#include "canopen/co_defs.h"
#include "fuzz_in.h"

static const uint16_t k_fz_fc[] = {
    LINDY_CO_COB_NMT,   LINDY_CO_COB_EMCY /* SYNC with node 0 */, 0x100u /* TIME */, LINDY_CO_COB_TPDO1,  LINDY_CO_COB_RPDO1,
    LINDY_CO_COB_TPDO2, LINDY_CO_COB_RPDO2,  LINDY_CO_COB_TPDO3,  LINDY_CO_COB_SDO_TX, LINDY_CO_COB_SDO_RX,
    LINDY_CO_COB_HEARTBEAT,
};

/* Objects of sim/drive's dictionary and of the master's set-up (hal/canopen/lindy_drive.eds). */
static const uint16_t k_fz_od[] = {
    0x1000, 0x1001, 0x1014, 0x1017, 0x1018, 0x1400, 0x1600, 0x1800, 0x1801, 0x1A00, 0x1A01, 0x603F, 0x6040,
    0x6041, 0x605A, 0x6060, 0x6061, 0x6064, 0x606C, 0x6071, 0x6072, 0x6076, 0x6077, 0x6087, 0x6502,
};

static const uint8_t k_fz_sdo_cs[] = {
    0x2F, 0x2B, 0x27, 0x23, 0x22, 0x21, 0x20, 0x40, 0x00, 0x10, 0x01, 0x0B, 0x60, 0x70, 0x80, 0x4F, 0x4B, 0x43, 0xA0, 0xC0,
};

#define FZ_NELEM(a) (sizeof(a) / sizeof((a)[0]))

static inline void fz_frame(fz_in_t *in, lindy_co_frame_t *f)
{
    const uint8_t how = fz_u8(in);
    memset(f, 0, sizeof *f);
    if (how & 1u) {
        f->cob_id = fz_u16(in); /* any 16-bit value: ids above 0x7FF must be refused */
        f->dlc = fz_u8(in);     /* and dlc above 8 */
        fz_bytes(in, f->data, 8);
        return;
    }
    const uint16_t fc = k_fz_fc[(how >> 1) % FZ_NELEM(k_fz_fc)];
    const uint8_t node = fz_u8(in) % 10; /* 0 broadcast, 1..4 the drives, 5..9 nobody */
    f->cob_id = (uint16_t)(fc == LINDY_CO_COB_NMT || fc == 0x100u ? fc : fc + node);
    f->dlc = (uint8_t)(fz_u8(in) % 9);
    fz_bytes(in, f->data, 8);
    if ((fc == LINDY_CO_COB_SDO_RX || fc == LINDY_CO_COB_SDO_TX) && (how & 0x40u)) {
        const uint16_t od = k_fz_od[f->data[1] % FZ_NELEM(k_fz_od)];
        f->data[0] = k_fz_sdo_cs[f->data[0] % FZ_NELEM(k_fz_sdo_cs)];
        f->data[1] = (uint8_t)od;
        f->data[2] = (uint8_t)(od >> 8);
        f->data[3] %= 8;
        f->dlc = 8;
    }
}

#endif /* LINDY_FUZZ_FRAMES_H */
