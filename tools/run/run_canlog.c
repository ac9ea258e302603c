/* lindy-run's record of the CAN bus; see run_canlog.h. */
#define _GNU_SOURCE
#include "run_canlog.h"

#include <errno.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "canopen/co_defs.h"
#include "canopen/co_master.h"
#include "lindy_types.h"
#include "run_grow.h"

/* How long the tap waits in poll() before it looks at its stop flag. */
#define POLL_MS 20

static int64_t clock_us(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (int64_t)t.tv_sec * 1000000 + t.tv_nsec / 1000;
}

int lindy_run_can_origin(uint32_t id)
{
    if (id & (LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG | LINDY_CAN_ERR_FLAG)) return LINDY_RUN_CAN_ORIGIN_UNKNOWN;
    const uint32_t fn = id & 0x780u, node = id & 0x7Fu;
    if (id == LINDY_CO_COB_NMT || id == LINDY_CO_COB_SYNC) return LINDY_RUN_CAN_ORIGIN_MASTER;
    if (node == 0) return LINDY_RUN_CAN_ORIGIN_UNKNOWN;
    switch (fn) {
    case LINDY_CO_COB_RPDO1: case LINDY_CO_COB_RPDO2: case LINDY_CO_COB_RPDO3: case LINDY_CO_COB_RPDO4:
    case LINDY_CO_COB_SDO_RX:
        return LINDY_RUN_CAN_ORIGIN_MASTER;
    case LINDY_CO_COB_EMCY: case LINDY_CO_COB_TPDO1: case LINDY_CO_COB_TPDO2: case LINDY_CO_COB_TPDO3:
    case LINDY_CO_COB_TPDO4: case LINDY_CO_COB_SDO_TX:
        return LINDY_RUN_CAN_ORIGIN_DRIVE;
    case LINDY_CO_COB_HEARTBEAT:
        /* the master produces a heartbeat of its own node id (README "Devices") */
        return node == LINDY_CO_MASTER_ID_DEFAULT ? LINDY_RUN_CAN_ORIGIN_MASTER : LINDY_RUN_CAN_ORIGIN_DRIVE;
    default:
        return LINDY_RUN_CAN_ORIGIN_UNKNOWN;
    }
}

int lindy_run_canlog_open(lindy_run_canlog_t *c, const char *bus, long max_frames, int realtime, char *err, size_t errsz)
{
    memset(c, 0, sizeof *c);
    c->max = max_frames;
    c->realtime = realtime;
    c->plant_tx = c->plant_rx = -1;
    c->published = -1;
    atomic_init(&c->stop, 0);
    char info[256];
    const int rc = lindy_can_open(&c->bus, bus, info, sizeof info);
    if (rc) {
        snprintf(err, errsz, "the CAN tap on %s: %s", bus, info);
        c->bus = NULL;
        return -1;
    }
    snprintf(c->name, sizeof c->name, "%s", lindy_can_name(c->bus));
    snprintf(c->ifname, sizeof c->ifname, "%s", lindy_can_ifname(c->bus));
    c->mono_to_epoch_us = clock_us(CLOCK_REALTIME) - clock_us(CLOCK_MONOTONIC);
    return 0;
}

static int is_sync(const lindy_can_frame_t *f) { return f->id == LINDY_CO_COB_SYNC && f->dlc <= 1; }

/* One frame heard: its time on the run's time line, then kept (or counted). */
static void take(lindy_run_canlog_t *c, const lindy_can_frame_t *f)
{
    int64_t t = 0;
    if (is_sync(f)) {
        c->sync_t_us = (int64_t)c->syncs * LINDY_PERIOD_US;
        c->sync_rx_us = f->t_us;
        c->syncs++;
        t = c->sync_t_us;
    } else if (c->syncs > 0) {
        int64_t in = c->realtime ? f->t_us - c->sync_rx_us : 0;
        if (in < 0) in = 0;
        if (in > LINDY_PERIOD_US - 1) in = LINDY_PERIOD_US - 1;
        t = c->sync_t_us + in;
    }
    if (c->n > 0 && t < c->f[c->n - 1].t_us) t = c->f[c->n - 1].t_us;
    switch (lindy_run_can_origin(f->id)) {
    case LINDY_RUN_CAN_ORIGIN_MASTER: c->from_master++; break;
    case LINDY_RUN_CAN_ORIGIN_DRIVE: c->from_drives++; break;
    default: c->from_unknown++; break;
    }
    if (c->n >= c->max) { c->beyond++; return; }
    if (lindy_run_grow((void **)&c->f, &c->cap, c->n + 1, sizeof *c->f)) { c->no_memory++; return; }
    lindy_run_can_rec_t *r = &c->f[c->n++];
    memset(r, 0, sizeof *r);
    r->t_us = t;
    r->rx_utime = f->t_us + c->mono_to_epoch_us;
    r->id = f->id;
    r->dlc = f->dlc;
    if (!(f->id & LINDY_CAN_RTR_FLAG)) memcpy(r->data, f->data, f->dlc);
    if (c->pub) {
        lindy_canbus_frame_t m;
        lindy_run_canlog_msg(c, c->n - 1, &m);
        if (lindy_lcm_publish_canbus_frame(c->pub, NULL, &m) == LINDY_LCM_OK) c->published++;
        else c->publish_errors++;
    }
}

/* Takes every frame queued now; 1 when there were some. */
static int drain(lindy_run_canlog_t *c)
{
    int any = 0;
    for (;;) {
        lindy_can_frame_t f;
        const int rc = lindy_can_recv(c->bus, &f);
        if (rc == LINDY_CAN_EAGAIN) return any;
        if (rc) { c->rx_errors++; return any; }
        take(c, &f);
        any = 1;
    }
}

static void *tap(void *arg)
{
    lindy_run_canlog_t *c = arg;
    struct pollfd pfd = { .fd = lindy_can_fd(c->bus), .events = POLLIN };
    while (!atomic_load(&c->stop)) {
        const int rc = poll(&pfd, 1, POLL_MS);
        if (rc < 0 && errno != EINTR) { c->rx_errors++; break; }
        if (rc > 0) drain(c);
    }
    return NULL;
}

int lindy_run_canlog_publish(lindy_run_canlog_t *c, const char *lcm_url, char *err, size_t errsz)
{
    c->pub = calloc(1, sizeof *c->pub);
    if (!c->pub) { snprintf(err, errsz, "no memory for the CAN tap's LCM link"); return -1; }
    char why[256];
    if (lindy_lcm_open(c->pub, lcm_url, why, sizeof why) != LINDY_LCM_OK) {
        snprintf(err, errsz, "the CAN tap's LCM link: %s", why);
        free(c->pub);
        c->pub = NULL;
        return -1;
    }
    c->published = 0;
    return 0;
}

int lindy_run_canlog_start(lindy_run_canlog_t *c)
{
    if (!c->bus || pthread_create(&c->thread, NULL, tap, c)) return -1;
    c->started = 1;
    return 0;
}

void lindy_run_canlog_stop(lindy_run_canlog_t *c)
{
    if (c->started) {
        atomic_store(&c->stop, 1);
        pthread_join(c->thread, NULL);
        c->started = 0;
    }
    if (!c->bus) return;
    /* the processes have ended: what they sent is in the socket's queue (a datagram on lo is
     * delivered within its sendto()); a short wait covers a frame still in the kernel's softirq */
    for (int i = 0; i < 3; i++) {
        drain(c);
        const struct timespec ts = { 0, 10 * 1000 * 1000 };
        nanosleep(&ts, NULL);
    }
    drain(c);
    lindy_can_stats(c->bus, &c->st);
    lindy_can_close(c->bus);
    c->bus = NULL;
    if (c->pub) {
        lindy_lcm_close(c->pub);
        free(c->pub);
        c->pub = NULL;
    }
}

void lindy_run_canlog_compare(lindy_run_canlog_t *c, const char *plant_log)
{
    c->lost = (long)c->st.rx_overflow + c->beyond + c->no_memory;
    FILE *f = fopen(plant_log, "r");
    if (!f) return;
    char line[1024];
    unsigned long long rx, tx, failed, dropped, rxerr, syncs, frx;
    int found = 0;
    while (fgets(line, sizeof line, f)) {
        const char *p = strncmp(line, "  CAN ", 6) ? NULL : strstr(line, ": rx ");
        if (p && sscanf(p, ": rx %llu, tx %llu (failed %llu), dropped %llu, rx errors %llu, SYNCs %llu, fault-dropped rx %llu",
                        &rx, &tx, &failed, &dropped, &rxerr, &syncs, &frx) == 7)
            found = 1;
    }
    fclose(f);
    if (!found) return;
    /* the plant's drives sent tx frames, and it heard rx + dropped + fault-dropped of the others
     * (it may stop before it has read the controller's last ones, so only what it counted and the
     * tap did not hear is lost) */
    c->plant_tx = (long long)tx;
    c->plant_rx = (long long)(rx + dropped + frx);
    const long long heard_drives = c->from_drives, heard_others = c->from_master + c->from_unknown;
    if (c->plant_tx > heard_drives) c->lost += (long)(c->plant_tx - heard_drives);
    if (c->plant_rx > heard_others) c->lost += (long)(c->plant_rx - heard_others);
}

void lindy_run_canlog_msg(const lindy_run_canlog_t *c, long i, lindy_canbus_frame_t *m)
{
    const lindy_run_can_rec_t *r = &c->f[i];
    memset(m, 0, sizeof *m);
    m->timestamp_us = r->t_us;
    m->seq = i;
    m->recv_utime = r->rx_utime;
    const int eff = (r->id & LINDY_CAN_EFF_FLAG) != 0;
    m->id = (int32_t)(r->id & (eff ? LINDY_CAN_EFF_MASK : (r->id & LINDY_CAN_ERR_FLAG) ? LINDY_CAN_ERR_MASK : LINDY_CAN_SFF_MASK));
    m->flags = (int8_t)(eff | (r->id & LINDY_CAN_RTR_FLAG ? 2 : 0) | (r->id & LINDY_CAN_ERR_FLAG ? 4 : 0));
    m->dlc = (int8_t)r->dlc;
    memcpy(m->data, r->data, sizeof m->data);
    m->origin = (int8_t)lindy_run_can_origin(r->id);
}

lindy_lcm_reject_t lindy_run_check_can_frame(const lindy_canbus_frame_t *m, int64_t seq, int64_t t_max_us)
{
    if (m->seq != seq) return LINDY_LCM_REJ_SEQ;
    if (m->timestamp_us < 0 || m->timestamp_us > t_max_us) return LINDY_LCM_REJ_TIMESTAMP;
    if (m->flags < 0 || m->flags > 7 || m->dlc < 0 || m->dlc > LINDY_CAN_MAX_DLC || m->origin < 0 || m->origin > 2)
        return LINDY_LCM_REJ_RANGE;
    const uint32_t id = (uint32_t)m->id;
    const uint32_t mask = (m->flags & 1) ? LINDY_CAN_EFF_MASK : (m->flags & 4) ? LINDY_CAN_ERR_MASK : LINDY_CAN_SFF_MASK;
    if (m->id < 0 || (id & ~mask)) return LINDY_LCM_REJ_RANGE;
    for (int i = (m->flags & 2) ? 0 : m->dlc; i < 8; i++)
        if (m->data[i]) return LINDY_LCM_REJ_RANGE;
    const uint32_t full = id | ((m->flags & 1) ? LINDY_CAN_EFF_FLAG : 0) | ((m->flags & 2) ? LINDY_CAN_RTR_FLAG : 0) |
                          ((m->flags & 4) ? LINDY_CAN_ERR_FLAG : 0);
    if (m->origin != lindy_run_can_origin(full)) return LINDY_LCM_REJ_RANGE;
    return LINDY_LCM_REJ_NONE;
}

int lindy_run_canlog_write(const lindy_run_canlog_t *c, const char *path, int64_t epoch_us)
{
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "lindy-run: cannot create %s: %s\n", path, strerror(errno)); return -1; }
    for (long i = 0; i < c->n; i++) {
        const lindy_run_can_rec_t *r = &c->f[i];
        lindy_can_frame_t fr;
        memset(&fr, 0, sizeof fr);
        fr.id = r->id;
        fr.dlc = r->dlc;
        memcpy(fr.data, r->data, sizeof fr.data);
        char text[LINDY_CAN_FRAME_STR_MAX];
        if (lindy_can_frame_format(text, sizeof text, &fr) < 0) continue; /* checked on receive: cannot happen */
        const int64_t t = epoch_us + r->t_us;
        fprintf(f, "(%lld.%06lld) %s %s\n", (long long)(t / 1000000), (long long)(t % 1000000), c->ifname, text);
    }
    if (fclose(f)) { fprintf(stderr, "lindy-run: cannot write %s\n", path); return -1; }
    return 0;
}

void lindy_run_canlog_json(const lindy_run_canlog_t *c, char *buf, size_t bufsz)
{
    /* the name holds the interface the command line named: quotes, backslashes and control
     * characters would break the JSON, so they become '?' */
    char name[LINDY_CAN_NAME_MAX];
    size_t k = 0;
    for (const unsigned char *p = (const unsigned char *)c->name; *p && k + 1 < sizeof name; p++)
        name[k++] = (*p == '"' || *p == '\\' || *p < 0x20) ? '?' : (char)*p;
    name[k] = 0;
    snprintf(buf, bufsz,
             "{\"bus\": \"%s\", \"frames\": %ld, \"syncs\": %ld, \"from_master\": %ld, \"from_drives\": %ld, "
             "\"from_unknown\": %ld, \"plant_tx\": %lld, \"plant_rx\": %lld, \"kernel_dropped\": %llu, "
             "\"malformed\": %llu, \"beyond_bound\": %ld, \"no_memory\": %ld, \"rx_errors\": %ld, \"published\": %ld, "
             "\"publish_errors\": %ld, \"lost\": %ld}",
             name, c->n, c->syncs, c->from_master, c->from_drives, c->from_unknown, c->plant_tx, c->plant_rx,
             (unsigned long long)c->st.rx_overflow, (unsigned long long)c->st.rx_malformed, c->beyond, c->no_memory,
             c->rx_errors, c->published, c->publish_errors, c->lost);
}

void lindy_run_canlog_free(lindy_run_canlog_t *c)
{
    if (c->started || c->bus) lindy_run_canlog_stop(c);
    free(c->f);
    c->f = NULL;
    c->n = c->cap = 0;
}
