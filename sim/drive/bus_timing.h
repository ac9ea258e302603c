/* CAN 2.0A bus timing: frame transmission times with bit stuffing, a bus
 * model that serializes frames in arbitration order and says when each one
 * arrives, and the bus load.
 *
 * Frame length (ISO 11898-1, base format data frame): SOF 1, identifier 11,
 * RTR 1, IDE 1, r0 1, DLC 4, data 8 n, CRC 15 = 34 + 8 n bits subject to
 * stuffing; CRC delimiter 1, ACK slot 1, ACK delimiter 1, EOF 7 = 10 bits
 * without stuffing; then the 3-bit intermission before the next SOF. A stuff
 * bit follows every 5 equal bits and counts towards the next run. The worst
 * case adds floor((34 + 8 n - 1) / 4) stuff bits; with the intermission a
 * frame then takes 8 n + 47 + floor((33 + 8 n) / 4) bit times (135 for 8
 * bytes, 55 for a SYNC without data).
 *
 * Load figures at 1 Mbit/s and 2 ms (lindy_bus_default_layout(), worst-case
 * stuffing, 4 drives; intermission counted as busy):
 *   per SYNC: SYNC 55 + 4 RPDO1 (4 bytes) 4 x 95 + 4 TPDO1 (6 bytes) 4 x 115
 *   = 895 us, plus one staggered TPDO2 (6 bytes) 115 us = 1010 us: 50.5 %
 *   in every cycle. Unstaggered, the cycle with all four TPDO2 takes 1355 us
 *   (67.75 %), the 4-cycle mean staying 50.5 %. Thirteen 8-byte-payload
 *   frames would take 55 + 12 x 135 = 1675 us, the "about 1.7 ms" figure:
 *   the mapped PDOs are shorter than 8 bytes, which is what leaves margin.
 * Six drives (a Gough-Stewart's, A.1): 55 + 6 x 95 + 6 x 115 = 1315 us a
 *   SYNC; staggered, one or two TPDO2s a cycle (nodes 1 and 5, 2 and 6
 *   share their SYNCs): 1430 or 1545 us, 77 % at most. Unstaggered, the
 *   cycle with all six takes 2005 us, more than the 2 ms period.
 *
 * Time: inputs in us as elsewhere; the model keeps ns internally so that bit
 * rates whose bit time is not a whole us (800 kbit/s) stay exact.
 */
#ifndef LINDY_BUS_TIMING_H
#define LINDY_BUS_TIMING_H

#include <stdint.h>

#include "canopen/co_defs.h"

#define LINDY_BUS_DEFAULT_BITRATE 1000000
#define LINDY_BUS_INTERMISSION_BITS 3
#define LINDY_BUS_QUEUE 64 /**< frames pending or in flight */

//---------------------------------- frame times --------------------------------

/** Bits of f on the wire from SOF to the end of EOF, with the stuff bits its
 *  actual content needs (CRC-15 computed); no intermission. 0 if f is invalid. */
int lindy_bus_frame_bits(const lindy_co_frame_t *f);

/** The same for the worst-case stuffing of a dlc-byte frame. */
int lindy_bus_frame_bits_worst(int dlc);

/** The CRC-15 (polynomial 0x4599) of a base data frame, over SOF..data. */
uint16_t lindy_bus_crc15(const lindy_co_frame_t *f);

/** Duration of `bits` bit times at bitrate_bps, ns. */
int64_t lindy_bus_bits_ns(int bits, int32_t bitrate_bps);

//---------------------------------- bus model ----------------------------------

/** A frame on its way. */
typedef struct {
    lindy_co_frame_t f;
    int sender;          /**< caller's tag (node index), reported back */
    int64_t ready_ns;    /**< queued for transmission */
    int64_t start_ns;    /**< SOF; valid once in flight */
    int64_t arrive_ns;   /**< end of EOF: receivers have it */
    uint32_t seq;        /**< submission order, ties between equal ids */
    uint8_t in_flight;
} lindy_bus_slot_t;

/** The bus: one transmitter at a time, lowest identifier wins arbitration
 *  among frames queued when the bus becomes idle. Caller-owned. */
typedef struct {
    int32_t bitrate_bps;
    int worst_case;              /**< 1: every frame takes its worst-case stuffed length */
    int64_t idle_ns;             /**< bus free from (end of the last intermission) */
    lindy_bus_slot_t q[LINDY_BUS_QUEUE];
    int n;
    uint32_t seq;
    int64_t busy_ns_total;       /**< frame + intermission time of every frame started */
    int64_t load_mark_ns, load_mark_busy_ns;
    uint32_t frames, dropped;
} lindy_bus_t;

/** Sets up an idle bus. bitrate 10 kbit/s..1 Mbit/s. Returns 0 or -1. */
int lindy_bus_init(lindy_bus_t *bus, int32_t bitrate_bps, int worst_case);

/** Queues f for transmission from now_us (not before the last poll).
 *  Returns 0, or -1 when invalid or the queue is full (counted in dropped). */
int lindy_bus_submit(lindy_bus_t *bus, const lindy_co_frame_t *f, int sender, int64_t now_us);

/** Runs the bus up to now_us and moves the frames that have arrived by then
 *  to out (arrival order), at most cap; *n gets the count. Arbitration is only
 *  decided at instants <= now_us, so frames submitted later still compete
 *  for a bus that is idle at now_us. Returns 0 or -1. */
int lindy_bus_poll(lindy_bus_t *bus, int64_t now_us, lindy_bus_slot_t *out, int cap, int *n);

/** Time of the next arrival or arbitration the bus has pending, us (rounded
 *  up), or INT64_MAX when the bus is empty: when to poll next. */
int64_t lindy_bus_next_event_us(const lindy_bus_t *bus);

/** Fraction of the time since the previous call (or init) the bus was busy,
 *  counting frames started by now; then restarts the window at now_us. */
double lindy_bus_load_take(lindy_bus_t *bus, int64_t now_us);

//---------------------------------- the default layout -------------------------

/** Bus time of one cycle of the default PDO layout for ndrive drives: SYNC,
 *  an RPDO1 (4 bytes) and a TPDO1 (6 bytes) per drive, and the TPDO2s
 *  (6 bytes) that fall on SYNC number `cycle` (1-based, TPDO2 every 4th with
 *  start value node id when staggered, start 0 otherwise). Worst-case
 *  stuffing, intermission included. Returns ns, or -1 on bad arguments. */
int64_t lindy_bus_default_cycle_ns(int ndrive, int cycle, int staggered, int32_t bitrate_bps);

#endif /* LINDY_BUS_TIMING_H */
