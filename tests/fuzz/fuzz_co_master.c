/* libFuzzer harness: the CiA 402 master's frame handling (hal/canopen/co_master.h).
 *
 * An input picks the phase to start from (a snapshot of the fixture's bus,
 * fuzz_bus.h) and is then a program of operations on the master: fuzzed
 * frames in, firmware cycles with the drives answering, set-points
 * (non-finite ones too), shutdowns of every mode, time steps (backwards
 * too) and restarts. The master must refuse what is malformed and never
 * put a torque into an RPDO1 that does not enable operation (fuzz_bus.c).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_bus.h"
#include "fuzz_frames.h"
#include "fuzz_in.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static fz_bus_t g_snap[FZ_SNAP_COUNT];
static int g_ready;

static void check(const fz_bus_t *b)
{
    /* the master's own bounds: a violated one means it wrote outside its arrays */
    if (b->m.tx_n < 0 || b->m.tx_n > LINDY_CO_MASTER_TXQ || b->m.ev_n < 0 || b->m.ev_n > LINDY_CO_MASTER_EVENTS ||
        (int)b->m.phase < 0 || (int)b->m.phase > LINDY_CO_PHASE_FAILED)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!g_ready) {
        fz_bus_snapshots(g_snap);
        g_ready = 1;
    }
    fz_in_t in = { data, size };
    static fz_bus_t b;
    b = g_snap[fz_u8(&in) % FZ_SNAP_COUNT];
    b.mute = fz_u8(&in) & 0x0Fu;
    lindy_co_frame_t f;
    lindy_co_event_t ev;
    for (int op = 0; op < FZ_MAX_OPS && fz_left(&in) > 0; op++) {
        switch (fz_u8(&in) % 10) {
        case 0:
        case 1:
        case 2:
            fz_frame(&in, &f);
            (void)lindy_co_master_rx(&b.m, &f, b.now + (fz_u8(&in) & 0x7F) * 10);
            break;
        case 3: {
            double tau[FZ_NDRV];
            for (int i = 0; i < FZ_NDRV; i++) tau[i] = fz_real(&in);
            fz_bus_cycle(&b, tau);
            break;
        }
        case 4:
            (void)lindy_co_master_set_torque(&b.m, fz_u8(&in) % (FZ_NDRV + 2) - 1, fz_real(&in));
            break;
        case 5:
            (void)lindy_co_master_shutdown(&b.m, b.now, (lindy_co_shutdown_t)(fz_u8(&in) % 4));
            break;
        case 6:
            /* time steps up to 65 s, so that every timeout can expire */
            b.now += (int64_t)fz_u16(&in) * (fz_u8(&in) & 1 ? 1000 : 1);
            (void)lindy_co_master_process(&b.m, b.now);
            break;
        case 7:
            /* the clock going back: refused, nothing changes */
            (void)lindy_co_master_process(&b.m, b.now - 1 - fz_u16(&in));
            fz_frame(&in, &f);
            (void)lindy_co_master_rx(&b.m, &f, b.now - 1 - fz_u8(&in));
            break;
        case 8:
            fz_bus_to_drives(&b, b.now);
            fz_bus_drives_run(&b, b.now);
            (void)lindy_co_master_rx_complete(&b.m, fz_u8(&in) & 3u);
            (void)lindy_co_master_cycle_end(&b.m, b.now + 500);
            break;
        default:
            switch (fz_u8(&in) % 4) {
            case 0: (void)lindy_co_master_start(&b.m, b.now); break;
            case 1: lindy_co_master_clear_faults(&b.m); break;
            case 2: while (lindy_co_master_event_pop(&b.m, &ev) == 1) {} break;
            default: b.mute = fz_u8(&in) & 0x0Fu; break;
            }
            break;
        }
        check(&b);
    }
    return 0;
}
