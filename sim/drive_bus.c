/* The plant's CAN side (see drive_bus.h). */
#include "drive_bus.h"

#include <stdio.h>
#include <string.h>

#include "drive/bus_timing.h"

/* Counts the frame into the cycle and occupies the bus for its
 * transmission time from the moment the bus is free (or from t, if later):
 * returns when the frame has fully arrived, the time its receivers act. */
static int64_t count_bits(lindy_drive_bus_t *db, const lindy_co_frame_t *f, int64_t t_us)
{
    int bits = lindy_bus_frame_bits(f) + LINDY_BUS_INTERMISSION_BITS;
    db->cycle_bits += bits;
    int64_t start = t_us > db->bus_free_us ? t_us : db->bus_free_us;
    db->bus_free_us = start + (lindy_bus_bits_ns(bits, db->bitrate_bps) + 999) / 1000;
    return db->bus_free_us;
}

/* A SYNC closes the cycle that the previous SYNC opened; the first SYNC only
 * opens one, since what came before it (boot-up, SDO set-up) is no cycle. */
static void close_cycle(lindy_drive_bus_t *db, int seen_sync_before)
{
    if (seen_sync_before) {
        double busy_ns = (double)lindy_bus_bits_ns((int)db->cycle_bits, db->bitrate_bps);
        db->load_last = busy_ns / (1e3 * (double)db->period_us);
        if (db->load_last > db->load_max) db->load_max = db->load_last;
        db->cycles++;
    }
    db->cycle_bits = 0;
}

static void send_all(lindy_drive_bus_t *db, const lindy_drive402_t *drv, lindy_co_frame_t *out, int n, int64_t now_us)
{
    for (int j = 0; j < n; j++) {
        if (db->edit) {
            const uint16_t cob = out[j].cob_id;
            const uint8_t dlc = out[j].dlc;
            db->edit(db->edit_user, drv, &out[j], now_us);
            out[j].cob_id = cob; /* the editor changes what a frame says, not which frame it is */
            out[j].dlc = dlc;
        }
        if (db->filter && !db->filter(db->filter_user, LINDY_DRIVE_BUS_TX, &out[j], now_us)) {
            db->st.tx_filtered++;
            continue;
        }
        lindy_can_frame_t cf = { .id = out[j].cob_id, .dlc = out[j].dlc };
        memcpy(cf.data, out[j].data, sizeof cf.data);
        if (lindy_can_send(db->can, &cf) == 0) {
            db->st.tx++;
            (void)count_bits(db, &out[j], now_us);
        } else {
            db->st.tx_failed++;
        }
    }
}

static void process_all(lindy_drive_bus_t *db, int64_t now_us, const double *q, const double *qd)
{
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    for (int i = 0; i < db->n; i++) {
        int n = 0;
        lindy_drive402_process(&db->drv[i], now_us, q[i], qd[i], out, LINDY_DRIVE402_MAX_TX, &n);
        send_all(db, &db->drv[i], out, n, now_us);
    }
}

int lindy_drive_bus_init(lindy_drive_bus_t *db, const lindy_robot_params_t *p, const char *spec,
                         const lindy_drive402_cfg_t *cfg, int64_t period_us, char *err, size_t errsz)
{
    if (!db || !p || !spec || period_us <= 0) {
        snprintf(err, errsz, "drive bus: bad argument");
        return -1;
    }
    memset(db, 0, sizeof *db);
    if (p->nleg < 1 || p->nleg > LINDY_DRIVE_BUS_MAX) {
        snprintf(err, errsz, "drive bus: %d legs, at most %d drives", p->nleg, LINDY_DRIVE_BUS_MAX);
        return -1;
    }
    db->n = p->nleg;
    db->bitrate_bps = LINDY_BUS_DEFAULT_BITRATE;
    db->period_us = period_us;
    for (int i = 0; i < db->n; i++) {
        int rc = lindy_drive402_init(&db->drv[i], (uint8_t)(i + 1), &p->leg[i].act, cfg);
        if (rc) {
            snprintf(err, errsz, "drive %d: %s", i + 1, rc == -2 ? "configuration out of range" : "actuator rejected");
            return -1;
        }
    }
    char info[256];
    int rc = lindy_can_open(&db->can, spec, info, sizeof info);
    if (rc) {
        snprintf(err, errsz, "CAN bus '%s': %s", spec, info);
        db->can = NULL;
        return -1;
    }
    return 0;
}

void lindy_drive_bus_set_filter(lindy_drive_bus_t *db, lindy_drive_bus_filter_fn fn, void *user)
{
    if (!db) return;
    db->filter = fn;
    db->filter_user = user;
}

void lindy_drive_bus_set_editor(lindy_drive_bus_t *db, lindy_drive_bus_edit_fn fn, void *user)
{
    if (!db) return;
    db->edit = fn;
    db->edit_user = user;
}

void lindy_drive_bus_close(lindy_drive_bus_t *db)
{
    if (!db) return;
    lindy_can_close(db->can);
    db->can = NULL;
}

int lindy_drive_bus_tick(lindy_drive_bus_t *db, int64_t now_us, const double *q, const double *qd)
{
    if (!db || !db->can || !q || !qd) return -1;
    process_all(db, now_us, q, qd);
    return 0;
}

int lindy_drive_bus_poll(lindy_drive_bus_t *db, int64_t now_us, const double *q, const double *qd)
{
    if (!db || !db->can || !q || !qd) return -1;
    for (int k = 0; k < LINDY_DRIVE_BUS_POLL_MAX; k++) {
        lindy_can_frame_t cf;
        int rc = lindy_can_recv(db->can, &cf);
        if (rc == LINDY_CAN_EAGAIN) return 0;
        if (rc) {
            db->st.rx_errors++;
            return 0;
        }
        if (cf.id & (LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG | LINDY_CAN_ERR_FLAG)) {
            db->st.rx_dropped++;
            continue;
        }
        lindy_co_frame_t f = { .cob_id = (uint16_t)(cf.id & LINDY_CAN_SFF_MASK), .dlc = cf.dlc };
        memcpy(f.data, cf.data, sizeof f.data);
        int is_sync = f.cob_id == LINDY_CO_COB_SYNC;
        if (db->filter && !db->filter(db->filter_user, LINDY_DRIVE_BUS_RX, &f, now_us)) {
            db->st.rx_filtered++;
            if (is_sync) return 1;
            continue;
        }
        db->st.rx++;
        if (is_sync) {
            close_cycle(db, db->st.syncs > 0);
            db->st.syncs++;
        }
        /* the drives act when the frame has crossed the wire (item 6 of the
         * devices issue): its transmission time after the bus was free */
        int64_t at = count_bits(db, &f, now_us);
        if (is_sync) db->last_sync_us = at;
        for (int i = 0; i < db->n; i++) lindy_drive402_rx(&db->drv[i], &f, at);
        process_all(db, at, q, qd);
        if (is_sync) return 1;
    }
    return 0;
}

double lindy_drive_bus_torque(const lindy_drive_bus_t *db, int i, int64_t now_us)
{
    if (!db || i < 0 || i >= db->n) return 0.0;
    return lindy_drive402_torque_nm(&db->drv[i], now_us);
}

double lindy_drive_bus_load(const lindy_drive_bus_t *db) { return db ? db->load_last : 0.0; }

int64_t lindy_drive_bus_sync_us(const lindy_drive_bus_t *db) { return db ? db->last_sync_us : 0; }

int lindy_drive_bus_fd(const lindy_drive_bus_t *db) { return db && db->can ? lindy_can_fd(db->can) : -1; }

void lindy_drive_bus_print(const lindy_drive_bus_t *db, FILE *out)
{
    if (!db || !out) return;
    lindy_can_stats_t cs;
    if (db->can && lindy_can_stats(db->can, &cs) == 0)
        fprintf(out,
                "  CAN layer: malformed %llu (size %llu, header %llu, frame %llu), kernel overflow drops %llu, "
                "error frames %llu\n",
                (unsigned long long)cs.rx_malformed, (unsigned long long)cs.rx_bad_size,
                (unsigned long long)cs.rx_bad_header, (unsigned long long)cs.rx_bad_frame,
                (unsigned long long)cs.rx_overflow, (unsigned long long)cs.rx_err_frames);
    for (int i = 0; i < db->n; i++) {
        const lindy_drive402_t *d = &db->drv[i];
        fprintf(out, "  drive %d: %s, statusword 0x%04x, SYNCs %u, RPDO timeouts %u, malformed %u, refused:", d->node_id,
                lindy_drive402_state_name(d->state), lindy_drive402_statusword(d), d->stat.syncs,
                d->stat.rpdo_timeouts, d->stat.rx_malformed);
        for (int r = 0; r < LINDY_DRIVE402_RX_REASONS; r++)
            fprintf(out, " %s %u", lindy_drive402_rx_reason_name((lindy_drive402_rx_reason_t)r), d->stat.rx_bad[r]);
        fprintf(out, "; RPDO copies taken as one %u\n", d->stat.rx_repeated);
    }
}
