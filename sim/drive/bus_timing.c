/* CAN 2.0A frame timing and a serializing bus model; see bus_timing.h. */
#include "drive/bus_timing.h"

#include <stddef.h>
#include <string.h>

#define STUFFED_MAX (34 + 64)  /* SOF..CRC of an 8-byte frame */
#define TAIL_BITS 10           /* CRC delimiter, ACK slot, ACK delimiter, EOF */

static int frame_ok(const lindy_co_frame_t *f) { return f && f->cob_id <= LINDY_CO_COB_ID_MAX && f->dlc <= 8; }

/* SOF..data, unstuffed, one bit per byte; returns the count. */
static int header_data_bits(const lindy_co_frame_t *f, uint8_t *b)
{
    int n = 0;
    b[n++] = 0; /* SOF, dominant */
    for (int i = 10; i >= 0; i--) b[n++] = (uint8_t)((f->cob_id >> i) & 1u);
    b[n++] = 0; /* RTR: data frame */
    b[n++] = 0; /* IDE: base format */
    b[n++] = 0; /* r0 */
    for (int i = 3; i >= 0; i--) b[n++] = (uint8_t)((f->dlc >> i) & 1u);
    for (int k = 0; k < f->dlc; k++)
        for (int i = 7; i >= 0; i--) b[n++] = (uint8_t)((f->data[k] >> i) & 1u);
    return n;
}

static uint16_t crc15_bits(const uint8_t *b, int n)
{
    uint16_t crc = 0;
    for (int i = 0; i < n; i++) {
        int nxt = b[i] ^ ((crc >> 14) & 1);
        crc = (uint16_t)((crc << 1) & 0x7FFF);
        if (nxt) crc ^= 0x4599;
    }
    return crc;
}

uint16_t lindy_bus_crc15(const lindy_co_frame_t *f)
{
    if (!frame_ok(f)) return 0;
    uint8_t b[STUFFED_MAX];
    return crc15_bits(b, header_data_bits(f, b));
}

/* Stuff bits a transmitter inserts: after 5 equal bits one of the opposite
 * level, which itself starts the next run. */
static int stuff_count(const uint8_t *b, int n)
{
    int stuff = 0, run = 0;
    uint8_t last = 2;
    for (int i = 0; i < n; i++) {
        if (b[i] == last) run++;
        else {
            last = b[i];
            run = 1;
        }
        if (run == 5) {
            stuff++;
            last = (uint8_t)!last;
            run = 1;
        }
    }
    return stuff;
}

int lindy_bus_frame_bits(const lindy_co_frame_t *f)
{
    if (!frame_ok(f)) return 0;
    uint8_t b[STUFFED_MAX];
    int n = header_data_bits(f, b);
    uint16_t crc = crc15_bits(b, n);
    for (int i = 14; i >= 0; i--) b[n++] = (uint8_t)((crc >> i) & 1u);
    return n + stuff_count(b, n) + TAIL_BITS;
}

int lindy_bus_frame_bits_worst(int dlc)
{
    if (dlc < 0 || dlc > 8) return 0;
    int stuffed = 34 + 8 * dlc;
    return stuffed + (stuffed - 1) / 4 + TAIL_BITS;
}

int64_t lindy_bus_bits_ns(int bits, int32_t bitrate_bps)
{
    if (bits <= 0 || bitrate_bps <= 0) return 0;
    return ((int64_t)bits * 1000000000 + bitrate_bps - 1) / bitrate_bps;
}

//---------------------------------- bus model ----------------------------------

int lindy_bus_init(lindy_bus_t *bus, int32_t bitrate_bps, int worst_case)
{
    if (!bus || bitrate_bps < 10000 || bitrate_bps > 1000000) return -1;
    memset(bus, 0, sizeof *bus);
    bus->bitrate_bps = bitrate_bps;
    bus->worst_case = worst_case ? 1 : 0;
    return 0;
}

int lindy_bus_submit(lindy_bus_t *bus, const lindy_co_frame_t *f, int sender, int64_t now_us)
{
    if (!bus || !frame_ok(f)) return -1;
    if (bus->n >= LINDY_BUS_QUEUE) {
        bus->dropped++;
        return -1;
    }
    lindy_bus_slot_t *s = &bus->q[bus->n++];
    memset(s, 0, sizeof *s);
    s->f = *f;
    s->sender = sender;
    s->ready_ns = now_us * 1000;
    s->seq = bus->seq++;
    return 0;
}

static int slot_bits(const lindy_bus_t *bus, const lindy_co_frame_t *f)
{
    return bus->worst_case ? lindy_bus_frame_bits_worst(f->dlc) : lindy_bus_frame_bits(f);
}

static int find_in_flight(const lindy_bus_t *bus)
{
    for (int i = 0; i < bus->n; i++)
        if (bus->q[i].in_flight) return i;
    return -1;
}

/* Start of the next arbitration: the bus is idle and some frame is waiting. */
static int64_t next_start_ns(const lindy_bus_t *bus)
{
    int64_t first = INT64_MAX;
    for (int i = 0; i < bus->n; i++)
        if (bus->q[i].ready_ns < first) first = bus->q[i].ready_ns;
    return first == INT64_MAX ? first : (first > bus->idle_ns ? first : bus->idle_ns);
}

/* Arbitration [ISO 11898-1]: the lowest identifier among the frames waiting
 * at t wins; equal identifiers go in submission order. */
static int arbitrate(const lindy_bus_t *bus, int64_t t_ns)
{
    int best = -1;
    for (int i = 0; i < bus->n; i++) {
        const lindy_bus_slot_t *s = &bus->q[i];
        if (s->ready_ns > t_ns) continue;
        if (best < 0 || s->f.cob_id < bus->q[best].f.cob_id ||
            (s->f.cob_id == bus->q[best].f.cob_id && s->seq < bus->q[best].seq))
            best = i;
    }
    return best;
}

static void start_frame(lindy_bus_t *bus, int i, int64_t t_ns)
{
    lindy_bus_slot_t *s = &bus->q[i];
    int bits = slot_bits(bus, &s->f);
    s->in_flight = 1;
    s->start_ns = t_ns;
    s->arrive_ns = t_ns + lindy_bus_bits_ns(bits, bus->bitrate_bps);
    bus->busy_ns_total += lindy_bus_bits_ns(bits + LINDY_BUS_INTERMISSION_BITS, bus->bitrate_bps);
}

static void remove_slot(lindy_bus_t *bus, int i)
{
    for (int k = i; k + 1 < bus->n; k++) bus->q[k] = bus->q[k + 1];
    bus->n--;
}

int lindy_bus_poll(lindy_bus_t *bus, int64_t now_us, lindy_bus_slot_t *out, int cap, int *n)
{
    if (n) *n = 0;
    if (!bus || !n || (!out && cap > 0)) return -1;
    int64_t now_ns = now_us * 1000;
    /* Each pass starts or delivers one frame: two passes per queued frame. */
    for (int pass = 0; pass < 2 * LINDY_BUS_QUEUE + 1; pass++) {
        int k = find_in_flight(bus);
        if (k >= 0) {
            if (bus->q[k].arrive_ns > now_ns || *n >= cap) break;
            out[(*n)++] = bus->q[k];
            bus->idle_ns = bus->q[k].arrive_ns + lindy_bus_bits_ns(LINDY_BUS_INTERMISSION_BITS, bus->bitrate_bps);
            bus->frames++;
            remove_slot(bus, k);
            continue;
        }
        int64_t t = next_start_ns(bus);
        if (t == INT64_MAX || t > now_ns) break;
        start_frame(bus, arbitrate(bus, t), t);
    }
    return 0;
}

int64_t lindy_bus_next_event_us(const lindy_bus_t *bus)
{
    if (!bus || bus->n == 0) return INT64_MAX;
    int k = find_in_flight(bus);
    int64_t t = k >= 0 ? bus->q[k].arrive_ns : next_start_ns(bus);
    return (t + 999) / 1000;
}

double lindy_bus_load_take(lindy_bus_t *bus, int64_t now_us)
{
    if (!bus) return 0.0;
    int64_t now_ns = now_us * 1000;
    int64_t span = now_ns - bus->load_mark_ns, busy = bus->busy_ns_total - bus->load_mark_busy_ns;
    bus->load_mark_ns = now_ns;
    bus->load_mark_busy_ns = bus->busy_ns_total;
    return span > 0 ? (double)busy / (double)span : 0.0;
}

int64_t lindy_bus_default_cycle_ns(int ndrive, int cycle, int staggered, int32_t bitrate_bps)
{
    if (ndrive < 0 || ndrive > (int)LINDY_CO_NODE_ID_MAX || cycle < 1 || bitrate_bps <= 0) return -1;
    const int ifs = LINDY_BUS_INTERMISSION_BITS;
    int64_t bits = lindy_bus_frame_bits_worst(0) + ifs;
    bits += (int64_t)ndrive * (lindy_bus_frame_bits_worst(4) + ifs + lindy_bus_frame_bits_worst(6) + ifs);
    for (int id = 1; id <= ndrive; id++) {
        int start = staggered ? id % 4 : 0;
        if ((cycle + 4 - start) % 4 == 0) bits += lindy_bus_frame_bits_worst(6) + ifs;
    }
    return lindy_bus_bits_ns((int)bits, bitrate_bps);
}
