/* libFuzzer harness: the calibration-file reader (hal/conf/conf_camera.h),
 * which lindy-ctl --calibration FILE runs on a file it is given.
 *
 * lindy_conf_camera_load() takes a path, so each input is written to an
 * anonymous in-memory file (memfd) and read back through /proc/self/fd:
 * nothing is written to any file system. An accepted camera is written out
 * again (lindy_conf_camera_write, to /dev/null) as lindy-run does with the
 * one it makes.
 */
#define _GNU_SOURCE
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "conf/conf_camera.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int g_fd = -1;
static char g_path[64];
static FILE *g_null;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (g_fd < 0) {
        g_fd = memfd_create("lindy-fuzz-camera", MFD_CLOEXEC);
        g_null = fopen("/dev/null", "w");
        if (g_fd < 0 || g_null == NULL) abort();
        snprintf(g_path, sizeof g_path, "/proc/self/fd/%d", g_fd);
    }
    if (ftruncate(g_fd, 0) != 0 || pwrite(g_fd, data, size, 0) != (ssize_t)size) abort();
    lindy_camera_params_t cam;
    char err[512];
    if (lindy_conf_camera_load(&cam, g_path, err, sizeof err) == 0) (void)lindy_conf_camera_write(g_null, &cam, "fuzz");
    return 0;
}
