/* Tests of the emulated drive's object dictionary and SDO server
 * (sim/drive/drive402_sdo.c): every object read with its size and default,
 * writes, range checks and aborts, the segmented download, the expedited SDO
 * codec of hal/canopen/co_sdo that server and master share, and the shipped
 * EDS file against the drive's own mapping. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canopen/co_defs.h"
#include "canopen/co_sdo.h"
#include "drive/drive402.h"
#include "drive402_test_util.h"

//---------------------------------------------------------------- SDO

typedef struct {
    uint16_t index;
    uint8_t sub, size;
    uint32_t value; /* default */
    int rw;
} obj_t;

static void test_sdo_read_every_object(void **state)
{
    (void)state;
    master_start(NULL, 0);
    const obj_t objs[] = {
        { 0x1000, 0, 4, 0x00020192, 0 }, { 0x1001, 0, 1, 0, 0 },       { 0x1017, 0, 2, 100, 1 },
        { 0x1018, 0, 1, 4, 0 },          { 0x1018, 4, 4, NODE, 0 },    { 0x1400, 1, 4, 0x200 + NODE, 0 },
        { 0x1400, 2, 1, 1, 0 },          { 0x1400, 5, 2, 0, 1 },       { 0x1800, 1, 4, 0x40000180 + NODE, 0 },
        { 0x1800, 2, 1, 1, 0 },          { 0x1801, 1, 4, 0x40000280 + NODE, 0 }, { 0x1801, 2, 1, 4, 0 },
        { 0x1801, 6, 1, NODE, 0 },       { 0x603F, 0, 2, 0, 0 },       { 0x6040, 0, 2, 0, 1 },
        { 0x6041, 0, 2, 0x0240, 0 },     { 0x605A, 0, 2, 2, 1 },       { 0x6060, 0, 1, 10, 1 },
        { 0x6061, 0, 1, 10, 0 },         { 0x6064, 0, 4, 0, 0 },       { 0x606C, 0, 4, 0, 0 },
        { 0x6071, 0, 2, 0, 1 },          { 0x6072, 0, 2, 3000, 1 },    { 0x6076, 0, 4, 1300, 1 },
        { 0x6077, 0, 2, 0, 0 },          { 0x6502, 0, 4, 0x200, 0 },   { 0x1014, 0, 4, 0x80 + NODE, 0 },
        { 0x6087, 0, 4, 2000000, 1 },    { 0x1016, 0, 1, 1, 0 },       { 0x1016, 1, 4, 0, 1 },
        { 0x6007, 0, 2, 1, 1 },
    };
    for (size_t i = 0; i < sizeof objs / sizeof objs[0]; i++) {
        uint32_t v = 0xDEADBEEF;
        uint8_t size = 0;
        assert_int_equal(sdo_read(objs[i].index, objs[i].sub, &v, &size), 0);
        if (v != objs[i].value || size != objs[i].size)
            fail_msg("0x%04X:%u reads %u bytes 0x%X, expected %u bytes 0x%X", objs[i].index, objs[i].sub, size, v,
                     objs[i].size, objs[i].value);
        /* read-only objects refuse writes, with the right size or not */
        uint32_t code = sdo_write(objs[i].index, objs[i].sub, objs[i].value, objs[i].size);
        assert_int_equal(code, objs[i].rw ? 0 : LINDY_CO_SDO_ABORT_READ_ONLY);
        if (objs[i].rw) {
            uint8_t wrong = objs[i].size == 4 ? 2 : 4;
            assert_int_equal(sdo_write(objs[i].index, objs[i].sub, objs[i].value, wrong), LINDY_CO_SDO_ABORT_TYPE_LEN);
        }
    }
}

static void test_sdo_writes_and_aborts(void **state)
{
    (void)state;
    master_start(NULL, 0);
    /* writes read back */
    assert_int_equal(sdo_write(0x6071, 0, (uint16_t)-1234, 2), 0);
    assert_int_equal((int16_t)sdo_read_v(0x6071, 0), -1234);
    assert_int_equal(sdo_write(0x6072, 0, 2000, 2), 0);
    assert_int_equal(sdo_read_v(0x6072, 0), 2000);
    assert_int_equal(sdo_write(0x6076, 0, 1500, 4), 0);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500);
    assert_int_equal(sdo_write(0x6076, 0, 0, 4), LINDY_CO_SDO_ABORT_VALUE_LOW);
    assert_int_equal(sdo_write(0x6087, 0, 50000, 4), 0);
    assert_int_equal(sdo_read_v(0x6087, 0), 50000);
    assert_int_equal(sdo_write(0x6087, 0, 0, 4), LINDY_CO_SDO_ABORT_VALUE_LOW); /* a ramp that never ends */
    assert_int_equal(sdo_read_v(0x6087, 0), 50000);
    assert_int_equal(sdo_write(0x1017, 0, 250, 2), 0);
    assert_int_equal(sdo_read_v(0x1017, 0), 250);
    assert_int_equal(sdo_write(0x6060, 0, 0, 1), 0);
    assert_int_equal(sdo_read_v(0x6061, 0), 0);
    assert_int_equal(sdo_write(0x6060, 0, LINDY_CO_MODE_CSP, 1), LINDY_CO_SDO_ABORT_VALUE_RANGE);
    assert_int_equal(sdo_write(0x6060, 0, LINDY_CO_MODE_CST, 1), 0);
    assert_int_equal((int8_t)sdo_read_v(0x6061, 0), LINDY_CO_MODE_CST);
    assert_int_equal(sdo_write(0x6040, 0, LINDY_CO_CW_CMD_SHUTDOWN, 2), 0);
    assert_int_equal(sdo_read_v(0x6040, 0), LINDY_CO_CW_CMD_SHUTDOWN);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);

    /* aborts */
    assert_int_equal(sdo_read(0x2000, 0, NULL, NULL), LINDY_CO_SDO_ABORT_NO_OBJECT);
    assert_int_equal(sdo_write(0x2000, 0, 1, 1), LINDY_CO_SDO_ABORT_NO_OBJECT);
    assert_int_equal(sdo_read(0x6040, 1, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_read(0x1A00, 3, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_read(0x1800, 4, NULL, NULL), LINDY_CO_SDO_ABORT_NO_SUB);
    assert_int_equal(sdo_write(0x1A00, 1, 0x60410010, 4), LINDY_CO_SDO_ABORT_READ_ONLY);
    assert_int_equal(sdo_write(0x6064, 0, 5, 4), LINDY_CO_SDO_ABORT_READ_ONLY);
    assert_int_equal(sdo_write(0x6040, 0, 6, 1), LINDY_CO_SDO_ABORT_TYPE_LEN);
    assert_int_equal(g_m.d.stat.sdo_aborts, 11);

    lindy_co_frame_t req;
    lindy_co_sdo_msg_t r;
    /* expedited download without the size: the object's size is taken */
    lindy_co_sdo_download_req(&req, NODE, 0x6071, 0, 77, 2);
    req.data[0] = LINDY_CO_SDO_CCS_DOWNLOAD_INIT | LINDY_CO_SDO_BIT_EXPEDITED;
    req.data[6] = 0xAA; /* unspecified bytes beyond the object are ignored */
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(sdo_read_v(0x6071, 0), 77);
    /* a segment without a transfer, and an undefined specifier */
    req.data[0] = LINDY_CO_SDO_CCS_UPLOAD_SEG;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_ABORT);
    assert_int_equal(r.abort_code, LINDY_CO_SDO_ABORT_CMD);
    req.data[0] = 0xE0;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_ABORT);
    assert_int_equal(r.abort_code, LINDY_CO_SDO_ABORT_CMD);
    /* a client abort gets no answer */
    lindy_co_sdo_abort(&req, LINDY_CO_COB_SDO_RX, NODE, 0x6071, 0, LINDY_CO_SDO_ABORT_TIMEOUT);
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
    /* wrong dlc and other nodes: ignored */
    uint32_t bad = g_m.d.stat.rx_malformed;
    lindy_co_sdo_upload_req(&req, NODE, 0x6041, 0);
    req.dlc = 7;
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
    assert_int_equal(g_m.d.stat.rx_malformed, bad + 1);
    lindy_co_sdo_upload_req(&req, NODE + 1, 0x6041, 0);
    assert_int_equal(sdo_xfer(&req, &r), LINDY_CO_SDO_INVALID);
}

static void test_sdo_codec(void **state)
{
    (void)state;
    lindy_co_frame_t f;
    lindy_co_sdo_msg_t m;
    assert_int_equal(lindy_co_sdo_download_req(&f, 5, 0x6071, 0, 0xFFFFFC18u, 2), 0);
    assert_int_equal(f.cob_id, 0x605);
    assert_int_equal(f.dlc, 8);
    assert_int_equal(f.data[0], 0x2B); /* ccs 1, n 2, e, s */
    assert_int_equal(f.data[1], 0x71);
    assert_int_equal(f.data[2], 0x60);
    assert_int_equal(f.data[4], 0x18);
    assert_int_equal(f.data[5], 0xFC);
    assert_int_equal(f.data[6], 0);
    assert_int_equal(lindy_co_sdo_parse_request(&f, 5, &m), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(m.size, 2);
    assert_int_equal(m.value, 0xFC18);
    assert_int_equal(lindy_co_sdo_parse_request(&f, 6, &m), LINDY_CO_SDO_INVALID);
    assert_int_equal(lindy_co_sdo_upload_resp(&f, 5, 0x6064, 0, 0x12345678, 4), 0);
    assert_int_equal(f.cob_id, 0x585);
    assert_int_equal(f.data[0], 0x43);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_UPLOAD);
    assert_int_equal(m.value, 0x12345678);
    assert_int_equal(lindy_co_sdo_upload_resp(&f, 5, 0x6061, 0, 0x0A, 1), 0);
    assert_int_equal(f.data[0], 0x4F);
    assert_int_equal(lindy_co_sdo_download_resp(&f, 5, 0x6040, 0), 0);
    assert_int_equal(f.data[0], 0x60);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_DOWNLOAD);
    assert_int_equal(lindy_co_sdo_abort(&f, LINDY_CO_COB_SDO_TX, 5, 0x6040, 0, 0x06020000), 0);
    assert_int_equal(f.data[0], 0x80);
    assert_int_equal(f.data[7], 0x06);
    assert_int_equal(lindy_co_sdo_parse_response(&f, 5, &m), LINDY_CO_SDO_ABORT);
    assert_int_equal(m.abort_code, 0x06020000);
    /* argument checks */
    assert_int_equal(lindy_co_sdo_download_req(&f, 0, 0x6040, 0, 0, 2), -1);
    assert_int_equal(lindy_co_sdo_download_req(&f, 5, 0x6040, 0, 0, 5), -1);
    assert_int_equal(lindy_co_sdo_upload_req(NULL, 5, 0x6040, 0), -1);
    assert_int_equal(lindy_co_sdo_abort(&f, 0x700, 5, 0, 0, 0), -1);
    assert_int_equal(lindy_co_sdo_parse_response(NULL, 5, &m), LINDY_CO_SDO_INVALID);
}

//---------------------------------------------------------------- segmented SDO download

/* One raw SDO request frame to the drive; returns the response frame (or a
 * zeroed frame with dlc 0 when the drive sent none). */
static lindy_co_frame_t sdo_raw(uint8_t cmd, const uint8_t b[7])
{
    lindy_co_frame_t req = { (uint16_t)(LINDY_CO_COB_SDO_RX + NODE), 8, { cmd } };
    memcpy(&req.data[1], b, 7);
    send(&req);
    run();
    const lindy_co_frame_t *f = find(LINDY_CO_COB_SDO_TX + NODE);
    lindy_co_frame_t none = { 0, 0, { 0 } };
    return f ? *f : none;
}

static uint32_t abort_code_of(const lindy_co_frame_t *f)
{
    assert_int_equal(f->data[0], LINDY_CO_SDO_CS_ABORT);
    return (uint32_t)f->data[4] | (uint32_t)f->data[5] << 8 | (uint32_t)f->data[6] << 16 | (uint32_t)f->data[7] << 24;
}

/* Initiate (not expedited) for index:sub, size given when size > 0. */
static lindy_co_frame_t seg_init(uint16_t index, uint8_t sub, uint32_t size)
{
    const uint8_t b[7] = { (uint8_t)index, (uint8_t)(index >> 8), sub, (uint8_t)size, (uint8_t)(size >> 8), 0, 0 };
    return sdo_raw((uint8_t)(LINDY_CO_SDO_CCS_DOWNLOAD_INIT | (size ? LINDY_CO_SDO_BIT_SIZE : 0)), b);
}

/* A download segment with n data bytes, toggle t, last or not. */
static lindy_co_frame_t seg_data(const uint8_t *data, unsigned n, int t, int last)
{
    uint8_t b[7] = { 0 };
    memcpy(b, data, n);
    return sdo_raw((uint8_t)((t ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0)), b);
}

/* The transfer python-canopen makes with force_segment (and other masters
 * may choose for any object): initiate with the size, then segments. */
static void test_sdo_segmented_download(void **state)
{
    (void)state;
    master_start(NULL, 0);
    lindy_co_frame_t f = seg_init(0x6071, 0, 2);
    assert_int_equal(f.data[0], LINDY_CO_SDO_SCS_DOWNLOAD_INIT);
    assert_int_equal(f.data[1] | f.data[2] << 8, 0x6071);
    assert_int_equal(f.data[3], 0);
    const uint8_t v[2] = { 0x2E, 0xFB }; /* -1234 */
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(f.data[0], 0x20); /* download segment response, toggle 0 */
    assert_int_equal((int16_t)sdo_read_v(0x6071, 0), -1234);

    /* two segments, toggles 0 and 1, size not given: 0x6076 (4 bytes) */
    f = seg_init(0x6076, 0, 0);
    assert_int_equal(f.data[0], LINDY_CO_SDO_SCS_DOWNLOAD_INIT);
    const uint8_t r1[3] = { 0xDC, 0x05, 0x00 }, r2[1] = { 0x00 }; /* 1500 */
    f = seg_data(r1, 3, 0, 0);
    assert_int_equal(f.data[0], 0x20);
    f = seg_data(r2, 1, 1, 1);
    assert_int_equal(f.data[0], 0x30);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500);

    /* a controlword by segmented download acts at once, as by expedited */
    f = seg_init(0x6040, 0, 2);
    const uint8_t cw[2] = { LINDY_CO_CW_CMD_SHUTDOWN, 0 };
    f = seg_data(cw, 2, 0, 1);
    assert_int_equal(f.data[0], 0x20);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);

    /* refused at the initiate: missing, read-only, wrong size */
    f = seg_init(0x2000, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_NO_OBJECT);
    f = seg_init(0x6041, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_READ_ONLY);
    f = seg_init(0x6071, 0, 8);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
    f = seg_init(0x6076, 0, 2);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);

    /* toggle error, too many bytes, fewer bytes than announced */
    seg_init(0x6071, 0, 2);
    f = seg_data(v, 2, 1, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TOGGLE);
    seg_init(0x6071, 0, 0);
    const uint8_t many[7] = { 1, 2, 3, 4, 5, 6, 7 };
    f = seg_data(many, 7, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_HIGH);
    seg_init(0x6076, 0, 4);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_TYPE_LEN_LOW);
    assert_int_equal(sdo_read_v(0x6076, 0), 1500); /* nothing written by a failed transfer */

    /* a client abort ends the transfer without an answer; a segment after it
     * is a command error; so is a segment after an expedited request */
    seg_init(0x6071, 0, 2);
    const uint8_t ab[7] = { 0x71, 0x60, 0, 0, 0, 0x04, 0x05 };
    f = sdo_raw(LINDY_CO_SDO_CS_ABORT, ab);
    assert_int_equal(f.dlc, 0);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);
    seg_init(0x6071, 0, 2);
    assert_int_equal(sdo_read_v(0x6071, 0), (uint16_t)-1234);
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);

    /* NMT reset communication drops a transfer in progress */
    seg_init(0x6071, 0, 2);
    nmt(LINDY_CO_NMT_CMD_RESET_COMM, NODE);
    run();
    f = seg_data(v, 2, 0, 1);
    assert_int_equal(abort_code_of(&f), LINDY_CO_SDO_ABORT_CMD);
}

//---------------------------------------------------------------- EDS

static void test_eds_sections(void **state)
{
    (void)state;
    FILE *fp = fopen("hal/canopen/lindy_drive.eds", "r");
    if (!fp) fp = fopen("../../hal/canopen/lindy_drive.eds", "r");
    if (!fp) fail_msg("hal/canopen/lindy_drive.eds not found (run from the repository root)");
    static const char *const want[] = { "1000", "1001", "1014", "1016", "1016sub0", "1016sub1", "1017", "6007", "1018", "1400", "1600", "1800", "1801",
                                        "1A00", "1A01", "603F", "6040", "6041", "605A", "6060", "6061",
                                        "6064", "606C", "6071", "6072", "6076", "6077", "6087", "6502",
                                        "1A00sub1", "1A00sub2", "1A01sub1", "1A01sub2", "1600sub1", "1600sub2",
                                        "FileInfo", "DeviceInfo", "MandatoryObjects", "OptionalObjects" };
    enum { NW = sizeof want / sizeof want[0] };
    int seen[NW] = { 0 };
    /* objects whose EDS default must be what the drive reads after reset */
    static const struct {
        const char *section;
        uint16_t index;
        uint8_t sub;
    } defaults[] = { { "1016sub0", 0x1016, 0 }, { "1016sub1", 0x1016, 1 }, { "1017", 0x1017, 0 },
                     { "6007", 0x6007, 0 },     { "605A", 0x605A, 0 },     { "6087", 0x6087, 0 } };
    enum { ND = sizeof defaults / sizeof defaults[0] };
    long def_value[ND];
    int def_seen[ND] = { 0 };
    uint32_t map_default[3][3] = { { 0 } }; /* 1600, 1A00, 1A01 sub 1..2 */
    char line[256], section[64] = "";
    int lines = 0;
    while (fgets(line, sizeof line, fp) && lines++ < 10000) {
        if (line[0] == '[') {
            char *end = strchr(line, ']');
            assert_non_null(end);
            *end = 0;
            snprintf(section, sizeof section, "%.63s", line + 1);
            for (int i = 0; i < NW; i++) seen[i] += strcmp(section, want[i]) == 0;
            continue;
        }
        if (strncmp(line, "DefaultValue=", 13) == 0)
            for (int i = 0; i < ND; i++)
                if (strcmp(section, defaults[i].section) == 0) {
                    def_value[i] = strtol(line + 13, NULL, 0);
                    def_seen[i]++;
                }
        unsigned v;
        if (sscanf(line, "DefaultValue=0x%x", &v) == 1) {
            const char *maps[3] = { "1600sub", "1A00sub", "1A01sub" };
            for (int m = 0; m < 3; m++)
                if (strncmp(section, maps[m], 7) == 0 && (section[7] == '1' || section[7] == '2'))
                    map_default[m][section[7] - '0'] = v;
        }
    }
    fclose(fp);
    for (int i = 0; i < NW; i++)
        if (seen[i] != 1) fail_msg("EDS section [%s] appears %d times", want[i], seen[i]);
    /* the EDS mapping is the drive's */
    master_start(NULL, 0);
    const uint16_t mi[3] = { 0x1600, 0x1A00, 0x1A01 };
    for (int m = 0; m < 3; m++)
        for (uint8_t s = 1; s <= 2; s++) assert_int_equal(map_default[m][s], sdo_read_v(mi[m], s));
    for (int i = 0; i < ND; i++) {
        if (def_seen[i] != 1) fail_msg("EDS [%s]: %d DefaultValue lines", defaults[i].section, def_seen[i]);
        if ((uint32_t)def_value[i] != sdo_read_v(defaults[i].index, defaults[i].sub))
            fail_msg("EDS [%s] default %ld, the drive reads %u", defaults[i].section, def_value[i],
                     sdo_read_v(defaults[i].index, defaults[i].sub));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sdo_read_every_object),
        cmocka_unit_test(test_sdo_writes_and_aborts),
        cmocka_unit_test(test_sdo_segmented_download),
        cmocka_unit_test(test_sdo_codec),
        cmocka_unit_test(test_eds_sections),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
