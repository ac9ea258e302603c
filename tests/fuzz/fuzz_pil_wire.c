/* libFuzzer harness: the PIL wire decoder (tools/pil/pil_wire.h), both
 * sides: a frame as the target reads a request (tests/pil/pil_main.c:
 * header, CRC, then MODEL or STEP decoded into its struct) and as the host
 * reads a reply (tools/pil/pil_host.c: MODEL_ACK, OUT, BYE, ERROR).
 *
 * Byte 0 bit 0 set: the CRC trailer is recomputed over the fuzzed header
 * and payload before the check, so that the fuzzer reaches the payload
 * decoders behind it (clear: the frame as given, CRC included, so that the
 * CRC check itself is fuzzed). A decoded MODEL is then handed to the core
 * the way the target builds its model (camera, trajectory).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "pil/pil_wire.h"
#include "robot/robot_params.h"
#include "traj/traj.h"
#include "vision/camera.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void decode(int type, const uint8_t *frame, uint32_t len)
{
    static pil_wire_model_t wm;
    static pil_wire_ack_t ack;
    static pil_wire_step_t step;
    static pil_wire_out_t out;
    static lindy_camera_t cam;
    static lindy_traj_t traj;
    pil_wire_bye_t bye;
    pil_wire_error_t e;
    pil_rd_t r;
    pil_wire_reader(&r, frame, len);
    pil_io_t io = { NULL, &r };
    switch (type) {
    case PIL_MSG_MODEL:
        memset(&wm, 0, sizeof wm);
        pil_wire_io_model(&io, &wm);
        if (pil_wire_read_done(&r) != PIL_OK) return;
        if (lindy_camera_init(&cam, &wm.cam) == LINDY_OK)
            (void)lindy_traj_init(&traj, &wm.traj, lindy_params_quattro.home, NULL);
        break;
    case PIL_MSG_MODEL_ACK: memset(&ack, 0, sizeof ack); pil_wire_io_ack(&io, &ack); break;
    case PIL_MSG_STEP: memset(&step, 0, sizeof step); pil_wire_io_step(&io, &step); break;
    case PIL_MSG_OUT: memset(&out, 0, sizeof out); pil_wire_io_out(&io, &out); break;
    case PIL_MSG_BYE: pil_wire_io_bye(&io, &bye); break;
    case PIL_MSG_ERROR: pil_wire_io_error(&io, &e); break;
    default: return;
    }
    (void)pil_wire_read_done(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint8_t rx[PIL_WIRE_MAX_MSG];
    if (size < 1 + PIL_WIRE_HDR || size - 1 > sizeof rx) return 0;
    const int fix_crc = data[0] & 1;
    memcpy(rx, data + 1, size - 1);
    int type;
    uint32_t seq, len;
    if (pil_wire_check_header(rx, PIL_WIRE_MAX_PAYLOAD, &type, &seq, &len) != PIL_OK) return 0;
    /* both sides read exactly HDR + len + CRC bytes: a shorter input is a short read */
    if ((size_t)PIL_WIRE_HDR + len + PIL_WIRE_CRC > size - 1) return 0;
    if (fix_crc) {
        const uint32_t c = pil_wire_crc32(rx, PIL_WIRE_HDR + len);
        for (int i = 0; i < 4; i++) rx[PIL_WIRE_HDR + len + (uint32_t)i] = (uint8_t)(c >> (8 * i));
    }
    if (pil_wire_check_crc(rx, len) != PIL_OK) return 0;
    decode(type, rx, len);
    return 0;
}
