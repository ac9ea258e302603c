/* libFuzzer harness: the emulated CiA 402 drive's frame handling and SDO
 * server (sim/drive/drive402.h).
 *
 * An input picks the phase of the bus to start from (fuzz_bus.h: the
 * drives booted, configured, enabled, running with torque, stopping...) and
 * a drive, and is then a program: fuzzed frames to that drive (raw ones,
 * NMT, SYNC, PDOs and SDO requests on the objects of its dictionary), its
 * process() with fuzzed encoder readings (NaN and infinities too), time
 * steps, injected faults, and whole cycles with the master, so that a
 * frame can also arrive in the middle of the normal exchange. The torque it
 * produces must stay finite.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_bus.h"
#include "fuzz_frames.h"
#include "fuzz_in.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static fz_bus_t g_snap[FZ_SNAP_COUNT];
static int g_ready;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!g_ready) {
        fz_bus_snapshots(g_snap);
        g_ready = 1;
    }
    fz_in_t in = { data, size };
    static fz_bus_t b;
    b = g_snap[fz_u8(&in) % FZ_SNAP_COUNT];
    lindy_drive402_t *d = &b.d[fz_u8(&in) % FZ_NDRV];
    lindy_co_frame_t f, out[LINDY_DRIVE402_MAX_TX];
    int n = 0;
    for (int op = 0; op < FZ_MAX_OPS && fz_left(&in) > 0; op++) {
        switch (fz_u8(&in) % 8) {
        case 0:
        case 1:
        case 2:
            fz_frame(&in, &f);
            (void)lindy_drive402_rx(d, &f, b.now + (fz_u8(&in) & 0x7F) * 10);
            break;
        case 3: {
            const double q = fz_real(&in), qd = fz_real(&in);
            b.now += fz_u16(&in);
            /* out_cap below the worst case too: the drive must count what it drops */
            (void)lindy_drive402_process(d, b.now, q, qd, out, fz_u8(&in) % (LINDY_DRIVE402_MAX_TX + 1), &n);
            break;
        }
        case 4:
            b.now += (int64_t)fz_u16(&in) * 1000;
            break;
        case 5:
            (void)lindy_drive402_inject_fault(d, fz_u16(&in), b.now);
            break;
        case 6:
            fz_bus_cycle(&b, NULL);
            break;
        default:
            (void)lindy_drive402_statusword(d);
            break;
        }
        if (!isfinite(lindy_drive402_torque_nm(d, b.now))) abort();
    }
    return 0;
}
