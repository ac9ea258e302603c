/* The programs lindy-video and lindy-run --video start: ffmpeg, found on
 * PATH or named by LINDY_FFMPEG (an absolute path, which tests use to
 * stand in a missing or failing encoder), fed raw RGB frames on a pipe; and
 * lindy-video itself, which lindy-run runs after the run. Children are
 * started with fork and execv (no shell: a path may hold any character)
 * and waited for. */
#ifndef LINDY_TOOLS_VIDEO_PROC_H
#define LINDY_TOOLS_VIDEO_PROC_H

#include <stddef.h>
#include <stdio.h>
#include <sys/types.h>

/** The ffmpeg to run into out: LINDY_FFMPEG when set, else the first on PATH. 0, or -1 with the reason in err. */
int lindy_video_find_ffmpeg(char *out, size_t outsz, char *err, size_t errsz);

/** A running encoder: frames written to in, the file made at the end. */
typedef struct {
    pid_t pid;
    FILE *in;
} lindy_video_enc_t;

/**
 * Starts ffmpeg reading w x h rgb24 frames at fps from its standard input
 * and writing an H.264 (yuv420p) MP4 to path. 0, or -1 with err.
 */
int lindy_video_enc_open(lindy_video_enc_t *e, const char *ffmpeg, int w, int h, int fps, const char *path, char *err,
                         size_t errsz);

/** One frame (3 w h bytes). 0, or -1 when the encoder no longer reads (it failed). */
int lindy_video_enc_frame(lindy_video_enc_t *e, const unsigned char *rgb, size_t n);

/** Ends the input and waits for the encoder: 0 when it exited 0, else -1 with err. */
int lindy_video_enc_close(lindy_video_enc_t *e, char *err, size_t errsz);

/** Runs argv[0] (a path) with argv and waits: its exit status, 128 + signal, or -1 when it cannot start. */
int lindy_video_run(char *const argv[]);

#endif
