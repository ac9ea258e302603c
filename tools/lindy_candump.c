/* lindy-candump: watch a lindy CAN bus, as can-utils' candump -L.
 *
 *   lindy-candump [-n COUNT] [-T MSECS] [-s LEVEL] [-L] BUS
 *   lindy-candump [options] --bus BUS
 *
 * BUS is any lindy_can_open() spec: loopback[:GROUP:PORT], socketcan:IF, auto.
 * Output lines are "(sec.usec) IF ID#DATA" with wall-clock time, like
 * candump -L, so logs from the loopback bus and a real one read the same.
 * The options mean what candump's do: -n COUNT frames, -T a timeout in ms
 * without a frame, -s the silent level (0 prints, 1 and 2 print nothing and
 * only count), -L the log format (the only one). Sending is lindy-cansend's.
 *
 * Exit status: 0 done (COUNT frames, the -T timeout, or SIGINT/SIGTERM); 1 bad
 * usage, a bus that cannot be opened, or a receive that failed.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "can.h"
#include "cli.h"

static volatile sig_atomic_t running = 1;

static void sigterm(int sig)
{
    (void)sig;
    running = 0;
}

static void print_usage(FILE *f, const char *prog)
{
    fprintf(f,
            "Usage: %s [options] BUS\n"
            "Print every frame on a lindy CAN bus in candump -L format (can-utils' meanings of the\n"
            "options; to send a frame: lindy-cansend BUS ID#DATA).\n"
            "\n"
            "BUS:  loopback[:GROUP:PORT]  UDP multicast on lo (default %s:%d)\n"
            "      socketcan:IF           SocketCAN interface (vcan0, can0)\n"
            "      auto                   socketcan:vcan0 if present, else loopback\n"
            "\n"
            "Options:\n"
            "  --bus SPEC  the bus, in place of the argument\n"
            "  -n COUNT    exit after COUNT frames (default: until SIGINT)\n"
            "  -T MSECS    exit after MSECS without a frame\n"
            "  -s LEVEL    silent mode: 0 (default) prints, 1 and 2 print nothing (count with -n, -v)\n"
            "  -L          candump's log format (the only one; accepted for scripts written for candump)\n"
            "  -v          print which bus was opened, and on exit the frames seen, to stderr\n"
            "  -h, --help  this help\n"
            "  --version   the version line\n"
            "\n"
            "Exit status: 0 done (COUNT frames, the -T timeout, or SIGINT/SIGTERM); 1 bad usage,\n"
            "a bus that cannot be opened, or a receive that failed.\n",
            prog, LINDY_CAN_LOOPBACK_GROUP, LINDY_CAN_LOOPBACK_PORT);
}

/* candump -L stamps with wall-clock time; frames carry monotonic time. */
static void wall_time(int64_t t_mono_us, long long *sec, long *usec)
{
    struct timespec mono, real;
    clock_gettime(CLOCK_MONOTONIC, &mono);
    clock_gettime(CLOCK_REALTIME, &real);
    int64_t now_mono = (int64_t)mono.tv_sec * 1000000 + mono.tv_nsec / 1000;
    int64_t t = (int64_t)real.tv_sec * 1000000 + real.tv_nsec / 1000;
    if (t_mono_us > 0) t -= now_mono - t_mono_us;
    *sec = (long long)(t / 1000000);
    *usec = (long)(t % 1000000);
}

/* Frames until count (0: no limit), timeout_ms without one (0: none) or a signal; *seen counts them. */
static int dump(lindy_can_t *bus, long count, long timeout_ms, int silent, long *seen)
{
    struct pollfd pfd = {.fd = lindy_can_fd(bus), .events = POLLIN};
    while (running && (count <= 0 || *seen < count)) {
        lindy_can_frame_t f;
        int rc = lindy_can_recv(bus, &f);
        if (rc == LINDY_CAN_EAGAIN) {
            const int n = poll(&pfd, 1, timeout_ms > 0 ? (int)timeout_ms : -1);
            if (n < 0 && errno != EINTR) {
                perror("poll");
                return 1;
            }
            if (n == 0) return 0; /* -T: no frame for timeout_ms */
            continue;
        }
        if (rc != 0) {
            fprintf(stderr, "lindy-candump: receive on %s: %s\n", lindy_can_name(bus), lindy_can_strerror(rc));
            return 1;
        }
        (*seen)++;
        if (silent) continue;
        char text[LINDY_CAN_FRAME_STR_MAX];
        if (lindy_can_frame_format(text, sizeof text, &f) < 0) continue;
        long long sec;
        long usec;
        wall_time(f.t_us, &sec, &usec);
        printf("(%010lld.%06ld) %s %s\n", sec, usec, lindy_can_ifname(bus), text);
        fflush(stdout);
    }
    return 0;
}

/* A whole positive decimal of at most 1e9, or -1. */
static long positive(const char *s)
{
    char *end = NULL;
    errno = 0;
    const long v = strtol(s, &end, 10);
    return (*s == '\0' || *end != '\0' || errno || v <= 0 || v > 1000000000L) ? -1 : v;
}

int main(int argc, char **argv)
{
    long count = 0, timeout_ms = 0;
    const char *bus_spec = NULL;
    int verbose = 0, silent = 0;
    static const struct option lo[] = {
        { "bus", required_argument, 0, 'b' }, { "help", no_argument, 0, 'h' }, { "version", no_argument, 0, 'V' }, { 0, 0, 0, 0 },
    };
    int opt;
    while ((opt = getopt_long(argc, argv, "n:T:s:Lvh", lo, NULL)) != -1) {
        switch (opt) {
        case 'n':
            if ((count = positive(optarg)) < 0) {
                fprintf(stderr, "lindy-candump: -n wants a positive count, not '%s'\n", optarg);
                return 1;
            }
            break;
        case 'T':
            if ((timeout_ms = positive(optarg)) < 0 || timeout_ms > 86400000L) {
                fprintf(stderr, "lindy-candump: -T wants a timeout in ms, 1 .. 86400000, not '%s'\n", optarg);
                return 1;
            }
            break;
        case 's':
            if (strcmp(optarg, "0") && strcmp(optarg, "1") && strcmp(optarg, "2")) {
                fprintf(stderr, "lindy-candump: -s '%s': -s is candump's silent mode (0, 1 or 2); to send a frame: "
                                "lindy-cansend BUS ID#DATA\n", optarg);
                return 1;
            }
            silent = optarg[0] != '0';
            break;
        case 'L': break;
        case 'b': bus_spec = optarg; break;
        case 'v': verbose = 1; break;
        case 'h': print_usage(stdout, argv[0]); return 0;
        case 'V': lindy_cli_print_version("lindy-candump"); return 0;
        default: print_usage(stderr, argv[0]); return 1;
        }
    }
    if (!bus_spec && optind < argc) bus_spec = argv[optind++];
    if (!bus_spec || optind != argc) {
        print_usage(stderr, argv[0]);
        return 1;
    }
    char info[256];
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, bus_spec, info, sizeof info);
    if (rc != 0) {
        fprintf(stderr, "lindy-candump: %s\n", info);
        return 1;
    }
    if (verbose) fprintf(stderr, "lindy-candump: %s\n", info);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = sigterm; /* no SA_RESTART: poll() must return on Ctrl-C */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    long seen = 0;
    const int status = dump(bus, count, timeout_ms, silent, &seen);
    if (verbose) fprintf(stderr, "lindy-candump: %ld frames\n", seen);
    lindy_can_close(bus);
    return status;
}
