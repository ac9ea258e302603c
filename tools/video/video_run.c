/* lindy-run --video; see video_run.h. */
#include "video_run.h"

#include <stdio.h>

#include "video_proc.h"

int lindy_run_video_check(void)
{
    char ffmpeg[1024], err[512];
    if (lindy_video_find_ffmpeg(ffmpeg, sizeof ffmpeg, err, sizeof err) == 0) return 0;
    fprintf(stderr, "lindy-run: --video: %s; nothing was run\n", err);
    return -1;
}

int lindy_run_video(const char *bin_dir, const char *dir)
{
    char tool[1200], out[1200], index[1200];
    if ((size_t)snprintf(tool, sizeof tool, "%s/lindy-video", bin_dir) >= sizeof tool ||
        (size_t)snprintf(out, sizeof out, "%s/camera.mp4", dir) >= sizeof out ||
        (size_t)snprintf(index, sizeof index, "%s/camera.csv", dir) >= sizeof index) {
        fprintf(stderr, "lindy-run: --video: path too long\n");
        return -1;
    }
    fflush(stdout);
    fflush(stderr);
    char *const argv[] = { tool, (char *)dir, "--out", out, "--index", index, NULL };
    const int st = lindy_video_run(argv);
    if (st == 0) return 0;
    if (st < 0 || st == 127) fprintf(stderr, "lindy-run: --video: cannot run %s\n", tool);
    else fprintf(stderr, "lindy-run: --video: lindy-video exited %d: %s not written\n", st, out);
    return -1;
}
