/* lindy-cansend: send one frame on a lindy CAN bus, as can-utils' cansend.
 *
 *   lindy-cansend BUS ID#DATA
 *
 * BUS is any lindy_can_open() spec: loopback[:GROUP:PORT], socketcan:IF,
 * auto. The frame is in cansend's notation (123#DEADBEEF, 12345678#11.22,
 * 123#R). It is the sending half of what lindy-candump watches, so a frame
 * can be injected into a running HIL bus from a shell on any host.
 *
 * Exit status: 0 the frame was sent; 1 bad usage, a frame that does not
 * parse, a bus that cannot be opened, or a send that failed.
 */
#define _GNU_SOURCE
#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "can.h"
#include "cli.h"

static void print_usage(FILE *f, const char *prog)
{
    fprintf(f,
            "Usage: %s [options] BUS ID#DATA\n"
            "Send one frame on a lindy CAN bus (can-utils' cansend; lindy-candump watches).\n"
            "\n"
            "BUS:      loopback[:GROUP:PORT]  UDP multicast on lo (default %s:%d)\n"
            "          socketcan:IF           SocketCAN interface (vcan0, can0)\n"
            "          auto                   socketcan:vcan0 if present, else loopback\n"
            "ID#DATA:  123#DEADBEEF (standard), 12345678#11.22 (extended), 123#R (remote)\n"
            "\n"
            "Options:\n"
            "  --bus SPEC  the bus, in place of the first argument\n"
            "  -v          print which bus was opened to stderr\n"
            "  -h, --help  this help\n"
            "  --version   the version line\n"
            "\n"
            "Exit status: 0 sent; 1 bad usage, a frame that does not parse, a bus that cannot be\n"
            "opened, or a send that failed.\n",
            prog, LINDY_CAN_LOOPBACK_GROUP, LINDY_CAN_LOOPBACK_PORT);
}

int main(int argc, char **argv)
{
    const char *bus_spec = NULL;
    int verbose = 0;
    static const struct option lo[] = {
        { "bus", required_argument, 0, 'b' }, { "help", no_argument, 0, 'h' }, { "version", no_argument, 0, 'V' }, { 0, 0, 0, 0 },
    };
    int opt;
    while ((opt = getopt_long(argc, argv, "vh", lo, NULL)) != -1) {
        switch (opt) {
        case 'b': bus_spec = optarg; break;
        case 'v': verbose = 1; break;
        case 'h': print_usage(stdout, argv[0]); return 0;
        case 'V': lindy_cli_print_version("lindy-cansend"); return 0;
        default: print_usage(stderr, argv[0]); return 1;
        }
    }
    if (!bus_spec && optind < argc) bus_spec = argv[optind++];
    if (!bus_spec || optind != argc - 1) {
        print_usage(stderr, argv[0]);
        return 1;
    }
    const char *text = argv[optind];
    lindy_can_frame_t f;
    int rc = lindy_can_frame_parse(&f, text);
    if (rc != 0) {
        fprintf(stderr, "lindy-cansend: '%s': %s (want ID#DATA, e.g. 123#DEADBEEF)\n", text, lindy_can_strerror(rc));
        return 1;
    }
    char info[256];
    lindy_can_t *bus = NULL;
    rc = lindy_can_open(&bus, bus_spec, info, sizeof info);
    if (rc != 0) {
        fprintf(stderr, "lindy-cansend: %s\n", info);
        return 1;
    }
    if (verbose) fprintf(stderr, "lindy-cansend: %s\n", info);
    /* A full queue is transient: give it a moment, as cansend would block. */
    for (int tries = 0; tries < 100; tries++) {
        rc = lindy_can_send(bus, &f);
        if (rc != LINDY_CAN_EAGAIN && rc != LINDY_CAN_ENOBUFS) break;
        struct timespec ts = { 0, 1000000 };
        nanosleep(&ts, NULL);
    }
    if (rc != 0) fprintf(stderr, "lindy-cansend: send on %s: %s\n", lindy_can_name(bus), lindy_can_strerror(rc));
    lindy_can_close(bus);
    return rc != 0;
}
