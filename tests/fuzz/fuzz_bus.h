/* The CANopen fixture of the co_master and drive402 harnesses: lindy-ctl's
 * CiA 402 master (options as tools/ctl/ctl_drives.c sets them) against the
 * plant's four emulated drives (sim/drive/drive402, the quattro's
 * actuators), frames passed by hand in the order of one 2 ms cycle and a
 * fake clock, so that the harnesses can reach every phase of the boot and
 * the run and fuzz from there.
 *
 * Master and drives hold all their state in plain structs without pointers,
 * so a whole bus is a value: fz_bus_snapshots() runs one boot at start-up
 * and keeps a copy of the bus in each phase; an input starts from one of
 * them by assignment, which keeps every input independent of the others. */
#ifndef LINDY_FUZZ_BUS_H
#define LINDY_FUZZ_BUS_H

#include <stdint.h>

#include "canopen/co_master.h"
#include "drive/drive402.h"

#define FZ_NDRV 4
/** Operations one input runs at most: the phases come from the snapshots, so a deeper program
 *  adds little beside its cost (a cycle runs the master and four drives). */
#define FZ_MAX_OPS 128

typedef struct {
    lindy_co_master_t m;
    lindy_drive402_t d[FZ_NDRV];
    int64_t now;        /**< start of the next cycle, us */
    double q[FZ_NDRV];  /**< joint angles the drives' encoders read */
    unsigned mute;      /**< bit j: drive j's frames do not reach the master */
    unsigned deaf;      /**< bit j: drive j hears no frame of the master */
} fz_bus_t;

/** The snapshots: the phases in which a frame can arrive, and two in which a
 *  drive or the master is on its own (every frame lost one way). */
enum {
    FZ_SNAP_IDLE = 0,
    FZ_SNAP_RESET,      /**< NMT reset sent, no boot-up yet */
    FZ_SNAP_CONFIG,     /**< SDO set-up in flight */
    FZ_SNAP_ENABLE,     /**< NMT started, DS402 enable sequence */
    FZ_SNAP_RUN,        /**< every drive in operation enabled, torque applied */
    FZ_SNAP_SHUTDOWN,   /**< quick stop under way */
    FZ_SNAP_STOPPED,    /**< NMT stop sent */
    FZ_SNAP_FAILED,     /**< the boot failed: the drives went silent during the set-up */
    FZ_SNAP_COUNT
};

/** Runs the boot once and fills snap[FZ_SNAP_COUNT]; aborts if a phase is
 *  not reached (the fixture would then fuzz something else than it says). */
void fz_bus_snapshots(fz_bus_t snap[FZ_SNAP_COUNT]);

/** Master frames to the drives at t (RPDO1 set-point contract checked). */
void fz_bus_to_drives(fz_bus_t *b, int64_t t);
/** Drives run at t, their frames to the master at t + 50 us. */
void fz_bus_drives_run(fz_bus_t *b, int64_t t);
/** One cycle of the firmware loop at b->now with joint torques tau (NULL: none). */
void fz_bus_cycle(fz_bus_t *b, const double *tau);

#endif /* LINDY_FUZZ_BUS_H */
