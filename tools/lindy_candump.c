/* lindy-candump: watch or feed a lindy CAN bus, candump/cansend style.
 *
 *   lindy-candump [-n COUNT] BUS        print frames in candump -L format
 *   lindy-candump -s ID#DATA BUS        send one frame (as cansend)
 *
 * BUS is any lindy_can_open() spec: loopback[:GROUP:PORT], socketcan:IF, auto.
 * Output lines are "(sec.usec) IF ID#DATA" with wall-clock time, like
 * candump -L, so logs from the loopback bus and a real one read the same.
 *
 * Exit status: 0 done (COUNT frames printed, stopped by SIGINT/SIGTERM, or the
 * frame sent); 1 bad usage, a bus that cannot be opened, or a send or receive
 * that failed.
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
            "Print every frame on a lindy CAN bus in candump -L format, or send one.\n"
            "\n"
            "BUS:  loopback[:GROUP:PORT]  UDP multicast on lo (default %s:%d)\n"
            "      socketcan:IF           SocketCAN interface (vcan0, can0)\n"
            "      auto                   socketcan:vcan0 if present, else loopback\n"
            "\n"
            "Options:\n"
            "  -n COUNT    exit after COUNT frames (default: until SIGINT)\n"
            "  -s ID#DATA  send one frame and exit (cansend notation: 123#DEADBEEF,\n"
            "              12345678#11.22, 123#R)\n"
            "  -v          print which bus was opened to stderr\n"
            "  -h, --help  this help\n"
            "  --version   the version line\n"
            "\n"
            "Exit status: 0 done (COUNT frames, SIGINT/SIGTERM, or the frame sent), 1 bad usage,\n"
            "a bus that cannot be opened, or a send or receive that failed.\n",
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

static int send_one(lindy_can_t *bus, const char *text)
{
    lindy_can_frame_t f;
    int rc = lindy_can_frame_parse(&f, text);
    if (rc != 0) {
        fprintf(stderr, "lindy-candump: '%s': %s (want ID#DATA, e.g. 123#DEADBEEF)\n", text, lindy_can_strerror(rc));
        return 1;
    }
    /* A full queue is transient: give it a moment, as cansend would block. */
    for (int tries = 0; tries < 100; tries++) {
        rc = lindy_can_send(bus, &f);
        if (rc != LINDY_CAN_EAGAIN && rc != LINDY_CAN_ENOBUFS) break;
        struct timespec ts = {0, 1000000};
        nanosleep(&ts, NULL);
    }
    if (rc != 0) {
        fprintf(stderr, "lindy-candump: send on %s: %s\n", lindy_can_name(bus), lindy_can_strerror(rc));
        return 1;
    }
    return 0;
}

static int dump(lindy_can_t *bus, long count)
{
    struct pollfd pfd = {.fd = lindy_can_fd(bus), .events = POLLIN};
    long seen = 0;
    while (running && (count <= 0 || seen < count)) {
        lindy_can_frame_t f;
        int rc = lindy_can_recv(bus, &f);
        if (rc == LINDY_CAN_EAGAIN) {
            if (poll(&pfd, 1, -1) < 0 && errno != EINTR) {
                perror("poll");
                return 1;
            }
            continue;
        }
        if (rc != 0) {
            fprintf(stderr, "lindy-candump: receive on %s: %s\n", lindy_can_name(bus), lindy_can_strerror(rc));
            return 1;
        }
        char text[LINDY_CAN_FRAME_STR_MAX];
        if (lindy_can_frame_format(text, sizeof text, &f) < 0) continue;
        long long sec;
        long usec;
        wall_time(f.t_us, &sec, &usec);
        printf("(%010lld.%06ld) %s %s\n", sec, usec, lindy_can_ifname(bus), text);
        fflush(stdout);
        seen++;
    }
    return 0;
}

int main(int argc, char **argv)
{
    long count = 0;
    const char *to_send = NULL;
    int verbose = 0;
    static const struct option lo[] = {
        { "help", no_argument, 0, 'h' }, { "version", no_argument, 0, 'V' }, { 0, 0, 0, 0 },
    };
    int opt;
    while ((opt = getopt_long(argc, argv, "n:s:vh", lo, NULL)) != -1) {
        switch (opt) {
        case 'n': {
            char *end = NULL;
            count = strtol(optarg, &end, 10);
            if (*optarg == '\0' || *end != '\0' || count <= 0) {
                fprintf(stderr, "lindy-candump: -n wants a positive count, not '%s'\n", optarg);
                return 1;
            }
            break;
        }
        case 's': to_send = optarg; break;
        case 'v': verbose = 1; break;
        case 'h': print_usage(stdout, argv[0]); return 0;
        case 'V': lindy_cli_print_version("lindy-candump"); return 0;
        default: print_usage(stderr, argv[0]); return 1;
        }
    }
    if (optind != argc - 1) {
        print_usage(stderr, argv[0]);
        return 1;
    }

    char info[256];
    lindy_can_t *bus = NULL;
    int rc = lindy_can_open(&bus, argv[optind], info, sizeof info);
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

    int status = to_send != NULL ? send_one(bus, to_send) : dump(bus, count);
    lindy_can_close(bus);
    return status;
}
