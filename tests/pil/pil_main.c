/* The PIL image (README "Processor in the loop"): lindy_cycle_step on the
 * Cortex-M7, fed by lindy-ctl over the channel of pil_chan.h.
 *
 *   MODEL -> check the parameter set, build the cycle model as lindy-ctl
 *            does (lindy_model_init on the compiled-in set, lindy_camera_init
 *            on the believed camera, lindy_traj_init around home,
 *            lindy_cycle_init) -> MODEL_ACK
 *   STEP  -> replay the app's events, one lindy_cycle_step inside the
 *            instruction-count window -> OUT
 *   QUIT  -> BYE (cycles, stack high-water mark), exit 0
 * A message that fails its checks gets an ERROR reply naming why, and the
 * image exits (10 + the code): a stream that carried one bad frame cannot be
 * trusted to be in step any more. End of file on the channel (lindy-ctl has
 * gone) exits 3.
 *
 * For the tests, the command line may hold "inject=KIND:CYCLE", a fault of
 * this side at that cycle: corrupt (a reply with a wrong CRC), stall (no
 * reply, ever), exit (the image stops).
 */
#include <string.h>

#include "cycle/cycle.h"
#include "pil_chan.h"
#include "pil_wire.h"
#include "port_target.h"

static uint8_t g_rx[PIL_WIRE_MAX_MSG], g_tx[PIL_WIRE_MAX_MSG];
static lindy_model_t g_model;
static lindy_camera_t g_cam;
static lindy_traj_t g_traj;
static lindy_cycle_model_t g_cm;
static lindy_cycle_t g_cy;
static pil_wire_model_t g_wm;
static pil_wire_step_t g_step;
static pil_wire_out_t g_out;

typedef enum { INJECT_NONE, INJECT_CORRUPT, INJECT_STALL, INJECT_EXIT } inject_t;
static inject_t g_inject;
static long g_inject_cycle = -1;

static void parse_cmdline(void)
{
    static char line[128];
    if (pil_chan_cmdline(line, sizeof line) != 0) return;
    const char *p = strstr(line, "inject=");
    if (!p) return;
    p += 7;
    static const struct { const char *name; inject_t kind; } kinds[] = {
        { "corrupt:", INJECT_CORRUPT }, { "stall:", INJECT_STALL }, { "exit:", INJECT_EXIT }
    };
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        const size_t n = strlen(kinds[i].name);
        if (strncmp(p, kinds[i].name, n) != 0) continue;
        long c = 0;
        for (const char *d = p + n; *d >= '0' && *d <= '9' && c < 100000000; d++) c = 10 * c + (*d - '0');
        g_inject = kinds[i].kind;
        g_inject_cycle = c;
    }
}

static int send(pil_wr_t *w, int type, uint32_t seq)
{
    const size_t n = pil_wire_end(w, type, seq);
    if (n == 0) return -1;
    if (g_inject == INJECT_CORRUPT && type == PIL_MSG_OUT && g_out.k == g_inject_cycle)
        g_tx[PIL_WIRE_HDR] ^= 0x01; /* after the CRC: the host must see the mismatch */
    return pil_chan_write(g_tx, n);
}

/* The ERROR reply, then the exit code of a refused request. */
static int refuse(int code, int detail, uint32_t seq)
{
    pil_wr_t w;
    pil_wire_begin(&w, g_tx, sizeof g_tx);
    pil_io_t io = { &w, NULL };
    pil_wire_error_t e = { code, detail };
    pil_wire_io_error(&io, &e);
    send(&w, PIL_MSG_ERROR, seq);
    port_puts("pil: request refused: ");
    port_puts(pil_wire_err_name(code));
    port_puts(", detail ");
    port_put_int(detail);
    port_puts("\n");
    return 10 + code;
}

/* One frame: header, then payload and CRC. PIL_OK, or why not (*len is then 0 when the
 * header itself was bad). */
static int receive(int *type, uint32_t *seq, uint32_t *len)
{
    *seq = 0;
    *len = 0;
    if (pil_chan_read(g_rx, PIL_WIRE_HDR) != 0) return PIL_E_CHANNEL;
    const int rc = pil_wire_check_header(g_rx, PIL_WIRE_MAX_PAYLOAD, type, seq, len);
    if (rc != PIL_OK) return rc;
    if (pil_chan_read(g_rx + PIL_WIRE_HDR, *len + PIL_WIRE_CRC) != 0) return PIL_E_CHANNEL;
    return pil_wire_check_crc(g_rx, *len);
}

/* The model as lindy-ctl's set-up builds it (tools/lindy_ctl.c), from the parameter set
 * compiled in and the message's fields. PIL_OK, PIL_E_ROBOT or PIL_E_MODEL (*detail: the
 * core's status). */
static int build_model(const pil_wire_model_t *wm, int *detail)
{
    const lindy_robot_params_t *p = &lindy_params_quattro;
    *detail = 0;
    if (strcmp(wm->robot, p->name) != 0 || wm->params_digest != pil_wire_params_digest(p)) return PIL_E_ROBOT;
    if ((*detail = lindy_model_init(&g_model, p, NULL)) != LINDY_OK) return PIL_E_MODEL;
    if ((*detail = lindy_camera_init(&g_cam, &wm->cam)) != LINDY_OK) return PIL_E_MODEL;
    if ((*detail = lindy_traj_init(&g_traj, &wm->traj, p->home, NULL)) != LINDY_OK) return PIL_E_MODEL;
    memset(&g_cm, 0, sizeof g_cm);
    g_cm.model = &g_model;
    g_cm.cam = &g_cam;
    g_cm.traj = &g_traj;
    g_cm.edge = wm->edge;
    g_cm.roi = wm->roi;
    g_cm.obs = wm->obs;
    g_cm.ctc = wm->ctc;
    g_cm.es_edges = wm->es_edges;
    g_cm.acquisition = wm->acquisition;
    g_cm.gate_px = wm->gate_px;
    g_cm.regrab = wm->regrab;
    g_cm.ee_window = wm->ee_window;
    g_cm.sm = wm->sm;
    g_cm.period_us = wm->period_us;
    g_cm.lead_us = wm->lead_us;
    g_cm.exposure_us = wm->exposure_us;
    g_cm.duration_us = wm->duration_us;
    g_cm.settle_s = wm->settle_s;
    g_cm.hold_s = wm->hold_s;
    g_cm.approach_min_s = wm->approach_min_s;
    g_cm.approach_accel = wm->approach_accel;
    /* no timer: the cost on the target is counted in instructions, outside the image */
    if ((*detail = lindy_cycle_init(&g_cm, &g_cy)) != LINDY_OK) return PIL_E_MODEL;
    return PIL_OK;
}

static int on_model(uint32_t seq, uint32_t len)
{
    pil_rd_t r;
    pil_wire_reader(&r, g_rx, len);
    pil_io_t in = { NULL, &r };
    memset(&g_wm, 0, sizeof g_wm);
    pil_wire_io_model(&in, &g_wm);
    const int rc = pil_wire_read_done(&r);
    if (rc != PIL_OK) return refuse(rc, r.bad_field, seq);
    pil_wire_ack_t a;
    memset(&a, 0, sizeof a);
    a.status = build_model(&g_wm, &a.detail);
    memcpy(a.robot, lindy_params_quattro.name, sizeof a.robot);
    a.robot[sizeof a.robot - 1] = 0;
    a.params_digest = pil_wire_params_digest(&lindy_params_quattro);
    a.real_bytes = (int)sizeof(lindy_real_t);
    a.max_comp = LINDY_MAX_COMP;
    a.obs_max_window = LINDY_OBS_MAX_WINDOW;
    a.la_max_rows = LINDY_LA_MAX_ROWS;
    a.traj_max_waypoints = LINDY_TRAJ_MAX_WAYPOINTS;
    if (a.status == PIL_OK) {
        memcpy(a.undist, g_cam.undist, sizeof a.undist);
        a.undist_err_px = g_cam.undist_err_px;
        a.traj_end_s = lindy_traj_duration(&g_traj);
        memcpy(a.start_pose, g_cy.start_pose, sizeof a.start_pose);
    }
    pil_wr_t w;
    pil_wire_begin(&w, g_tx, sizeof g_tx);
    pil_io_t out = { &w, NULL };
    pil_wire_io_ack(&out, &a);
    if (send(&w, PIL_MSG_MODEL_ACK, seq) != 0) return 3;
    return a.status == PIL_OK ? 0 : 10 + a.status;
}

static int on_step(uint32_t seq, uint32_t len)
{
    pil_rd_t r;
    pil_wire_reader(&r, g_rx, len);
    pil_io_t in = { NULL, &r };
    memset(&g_step, 0, sizeof g_step);
    pil_wire_io_step(&in, &g_step);
    const int rc = pil_wire_read_done(&r);
    if (rc != PIL_OK) return refuse(rc, r.bad_field, seq);
    if (g_step.events & PIL_EV_BOOTED) lindy_cycle_booted(&g_cy, g_step.booted_t_us);
    if (g_step.events & PIL_EV_RAISE)
        lindy_sm_raise(&g_cy.sm, (lindy_sm_cause_t)g_step.raise_cause, g_step.raise_detail, g_step.raise_t_us);
    memset(&g_out, 0, sizeof g_out);
    g_out.k = g_cy.k;
    if (g_inject == INJECT_EXIT && g_cy.k == g_inject_cycle) return 4;
    port_icount_start();
    lindy_cycle_step(&g_cm, &g_cy, &g_step.in, &g_out.out);
    port_icount_stop();
    if (g_inject == INJECT_STALL && g_out.k == g_inject_cycle)
        for (;;) __asm volatile("wfi");
    g_out.fault_cause = (int)g_cy.sm.fault.cause;
    g_out.fault_detail = g_cy.sm.fault.detail;
    pil_wr_t w;
    pil_wire_begin(&w, g_tx, sizeof g_tx);
    pil_io_t out = { &w, NULL };
    pil_wire_io_out(&out, &g_out);
    return send(&w, PIL_MSG_OUT, seq) == 0 ? 0 : 3;
}

static int on_quit(uint32_t seq, uint32_t len)
{
    if (len != 0) return refuse(PIL_E_LENGTH, 0, seq);
    pil_wire_bye_t b = { g_cy.k, port_stack_used() };
    pil_wr_t w;
    pil_wire_begin(&w, g_tx, sizeof g_tx);
    pil_io_t out = { &w, NULL };
    pil_wire_io_bye(&out, &b);
    return send(&w, PIL_MSG_BYE, seq) == 0 ? 0 : 3;
}

int main(void)
{
    parse_cmdline();
    if (pil_chan_open() != 0) {
        port_puts("pil: cannot open " PIL_WIRE_PATH_IN " and " PIL_WIRE_PATH_OUT "\n");
        return 3;
    }
    int have_model = 0;
    for (;;) {
        int type = 0;
        uint32_t seq, len;
        const int rc = receive(&type, &seq, &len);
        if (rc == PIL_E_CHANNEL) return 3;
        if (rc != PIL_OK) return refuse(rc, 0, seq);
        int exit_code;
        if (type == PIL_MSG_MODEL && !have_model) {
            exit_code = on_model(seq, len);
            have_model = 1;
        } else if (type == PIL_MSG_STEP && have_model) {
            exit_code = on_step(seq, len);
        } else if (type == PIL_MSG_QUIT) {
            return on_quit(seq, len);
        } else {
            exit_code = refuse(type == PIL_MSG_MODEL || type == PIL_MSG_STEP ? PIL_E_STATE : PIL_E_TYPE, type, seq);
        }
        if (exit_code != 0) return exit_code;
    }
}
