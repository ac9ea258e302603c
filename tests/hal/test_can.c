/* Tests of hal/can.c: the frame notation, the wrapper's spec and argument checks, the "auto" choice. */
#define _GNU_SOURCE
#include "can_test_util.h"

//---------------------------------------------------------------- notation

static void test_format_parse_roundtrip(void **state)
{
    (void)state;
    static const struct {
        lindy_can_frame_t f;
        const char *text;
    } cases[] = {
        {{0x123, 4, {0xDE, 0xAD, 0xBE, 0xEF}, 0}, "123#DEADBEEF"},
        {{0x000, 0, {0}, 0}, "000#"},
        {{0x7FF, 8, {1, 2, 3, 4, 5, 6, 7, 8}, 0}, "7FF#0102030405060708"},
        {{0x12345678 | LINDY_CAN_EFF_FLAG, 2, {0x11, 0x22}, 0}, "12345678#1122"},
        {{0x1 | LINDY_CAN_EFF_FLAG, 0, {0}, 0}, "00000001#"},
        {{0x123 | LINDY_CAN_RTR_FLAG, 0, {0}, 0}, "123#R"},
        {{0x123 | LINDY_CAN_RTR_FLAG, 3, {0}, 0}, "123#R3"},
        {{0x1ABCDEF0 | LINDY_CAN_EFF_FLAG | LINDY_CAN_RTR_FLAG, 8, {0}, 0}, "1ABCDEF0#R8"},
        {{0x4 | LINDY_CAN_ERR_FLAG, 8, {0, 0x10, 0, 0, 0, 0, 0, 0}, 0}, "20000004#0010000000000000"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char buf[LINDY_CAN_FRAME_STR_MAX];
        int n = lindy_can_frame_format(buf, sizeof buf, &cases[i].f);
        assert_int_equal(n, (int)strlen(cases[i].text));
        assert_string_equal(buf, cases[i].text);
        lindy_can_frame_t g;
        memset(&g, 0xA5, sizeof g);
        assert_int_equal(lindy_can_frame_parse(&g, cases[i].text), 0);
        assert_int_equal(g.id, cases[i].f.id);
        assert_int_equal(g.dlc, cases[i].f.dlc);
        assert_int_equal(g.t_us, 0);
        if (!(g.id & LINDY_CAN_RTR_FLAG)) assert_memory_equal(g.data, cases[i].f.data, g.dlc);
    }
    /* cansend's optional '.' separators and lower case */
    lindy_can_frame_t g;
    assert_int_equal(lindy_can_frame_parse(&g, "5aa#11.2233.44556677.88"), 0);
    assert_int_equal(g.id, 0x5AA);
    assert_int_equal(g.dlc, 8);
    assert_int_equal(g.data[7], 0x88);
}

static void test_parse_rejects(void **state)
{
    (void)state;
    static const char *const syntax[] = {
        "", "#", "12#00", "1234#00", "123", "123#1", "123#GG", "G23#00", "123#112233445566778899",
        "123##11", "123#R9", "123#RR", "123#R1x", "123#11_2", "123#1122 ", " 123#11", "123456789#",
    };
    lindy_can_frame_t f = mk(0x42, 1, 0x42);
    for (size_t i = 0; i < sizeof syntax / sizeof syntax[0]; i++) {
        int rc = lindy_can_frame_parse(&f, syntax[i]);
        if (rc != LINDY_CAN_EPARSE) fail_msg("parse(\"%s\") = %d, want LINDY_CAN_EPARSE", syntax[i], rc);
    }
    assert_int_equal(f.id, 0x42); /* untouched by failed parses */
    assert_int_equal(lindy_can_frame_parse(&f, "800#"), LINDY_CAN_EFRAME);        /* > 11 bits */
    assert_int_equal(lindy_can_frame_parse(&f, "FFFFFFFF#"), LINDY_CAN_EFRAME);   /* ERR with EFF/RTR */
    assert_int_equal(lindy_can_frame_parse(NULL, "123#"), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_frame_parse(&f, NULL), LINDY_CAN_EARG);
}

static void test_format_rejects(void **state)
{
    (void)state;
    char buf[LINDY_CAN_FRAME_STR_MAX];
    lindy_can_frame_t f = mk(0x123, 4, 0xEFBEADDE);
    assert_int_equal(lindy_can_frame_format(buf, 13, &f), 12); /* exactly fits */
    assert_int_equal(lindy_can_frame_format(buf, 12, &f), LINDY_CAN_ESPACE);
    assert_string_equal(buf, "");
    assert_int_equal(lindy_can_frame_format(NULL, 32, &f), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_frame_format(buf, 0, &f), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_frame_format(buf, sizeof buf, NULL), LINDY_CAN_EARG);
    f.dlc = 9;
    assert_int_equal(lindy_can_frame_format(buf, sizeof buf, &f), LINDY_CAN_EFRAME);
    f = mk(0x800, 0, 0);
    assert_int_equal(lindy_can_frame_format(buf, sizeof buf, &f), LINDY_CAN_EFRAME);
    f = mk(0x20000000 | LINDY_CAN_EFF_FLAG, 0, 0);
    assert_int_equal(lindy_can_frame_format(buf, sizeof buf, &f), LINDY_CAN_EFRAME);
    assert_string_equal(lindy_can_strerror(LINDY_CAN_EFRAME), "invalid CAN frame");
}

//---------------------------------------------------------------- wrapper checks

static void test_spec_and_argument_errors(void **state)
{
    (void)state;
    char info[256];
    lindy_can_t *bus = (lindy_can_t *)&info; /* must be reset to NULL on failure */
    static const char *const bad[] = {
        "", "can0", "loopbackX", "loopback:", "loopback:7670", "loopback:10.0.0.1:7670", "loopback:239.1.1.1:0",
        "loopback:239.1.1.1:70000", "loopback:239.1.1.1:12x", "loopback:nonsense:7670", "socketcan:",
        "socketcan:an_interface_name_far_too_long",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        info[0] = '\0';
        int rc = lindy_can_open(&bus, bad[i], info, sizeof info);
        if (rc != LINDY_CAN_ESPEC) fail_msg("open(\"%s\") = %d (%s), want LINDY_CAN_ESPEC", bad[i], rc, info);
        assert_null(bus);
        assert_true(strlen(info) > 0);
    }
    assert_int_equal(lindy_can_open(NULL, "loopback", info, sizeof info), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_open(&bus, NULL, NULL, 0), LINDY_CAN_EARG);

    bus = open_node();
    lindy_can_frame_t f = mk(0x123, 9, 0);
    assert_int_equal(lindy_can_send(bus, &f), LINDY_CAN_EFRAME);
    f = mk(0x800, 1, 0);
    assert_int_equal(lindy_can_send(bus, &f), LINDY_CAN_EFRAME);
    f = mk(0x20000000 | LINDY_CAN_EFF_FLAG, 1, 0);
    assert_int_equal(lindy_can_send(bus, &f), LINDY_CAN_EFRAME);
    assert_int_equal(lindy_can_send(bus, NULL), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_send(NULL, &f), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_recv(bus, NULL), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_recv(NULL, &f), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_fd(NULL), LINDY_CAN_EARG);
    lindy_can_stats_t st;
    assert_int_equal(lindy_can_stats(NULL, &st), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_stats(bus, NULL), LINDY_CAN_EARG);
    assert_int_equal(lindy_can_stats(bus, &st), 0);
    assert_int_equal(st.tx, 0); /* refused frames never reach the backend */
    assert_int_equal(st.tx_errors, 0);
    lindy_can_close(bus);
    lindy_can_close(NULL);
}

//---------------------------------------------------------------- auto

static void test_auto_selects(void **state)
{
    (void)state;
    char info[256] = "";
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, "auto", info, sizeof info);
    print_message("auto -> %s\n", info);
    assert_int_equal(rc, 0);
    if (host_has_vcan0()) {
        assert_string_equal(lindy_can_name(bus), "socketcan:vcan0");
    } else {
        assert_string_equal(lindy_can_name(bus), "loopback:" LINDY_CAN_LOOPBACK_GROUP ":7670");
        assert_non_null(strstr(info, "auto: loopback"));
        assert_true(strstr(info, "no CAN support") != NULL || strstr(info, "no vcan0") != NULL);
    }
    lindy_can_close(bus);
}

int main(void)
{
    can_spec_init();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_format_parse_roundtrip),
        cmocka_unit_test(test_parse_rejects),
        cmocka_unit_test(test_format_rejects),
        cmocka_unit_test(test_spec_and_argument_errors),
        cmocka_unit_test(test_auto_selects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
