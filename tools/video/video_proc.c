/* The programs lindy-video and lindy-run --video start; see video_proc.h. */
#define _GNU_SOURCE
#include "video_proc.h"

#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

int lindy_video_find_ffmpeg(char *out, size_t outsz, char *err, size_t errsz)
{
    const char *env = getenv("LINDY_FFMPEG");
    if (env && *env) {
        if (env[0] != '/' || access(env, X_OK) != 0) {
            snprintf(err, errsz, "LINDY_FFMPEG=%s: not an executable absolute path", env);
            return -1;
        }
        snprintf(out, outsz, "%s", env);
        return 0;
    }
    const char *path = getenv("PATH");
    if (!path || !*path) path = "/usr/bin:/bin";
    for (const char *p = path; *p;) {
        const char *colon = strchr(p, ':');
        const size_t n = colon ? (size_t)(colon - p) : strlen(p);
        if (n > 0 && n + 8 < outsz) {
            snprintf(out, outsz, "%.*s/ffmpeg", (int)n, p);
            if (access(out, X_OK) == 0) return 0;
        }
        p += n + (colon ? 1 : 0);
    }
    snprintf(err, errsz, "ffmpeg not found on PATH (Debian package ffmpeg: make deps)");
    return -1;
}

int lindy_video_enc_open(lindy_video_enc_t *e, const char *ffmpeg, int w, int h, int fps, const char *path, char *err,
                         size_t errsz)
{
    char size[32], rate[16];
    snprintf(size, sizeof size, "%dx%d", w, h);
    snprintf(rate, sizeof rate, "%d", fps);
    /* -f mp4: the output's name need not end in .mp4 (it is written under a temporary name) */
    char *const argv[] = { (char *)ffmpeg, "-hide_banner", "-loglevel", "error", "-nostats", "-y", "-f", "rawvideo",
                           "-pix_fmt", "rgb24", "-s", size, "-r", rate, "-i", "-", "-an", "-c:v", "libx264",
                           "-preset", "veryfast", "-crf", "23", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                           "-f", "mp4", (char *)path, NULL };
    int fd[2];
    if (pipe(fd) != 0) {
        snprintf(err, errsz, "pipe: %s", strerror(errno));
        return -1;
    }
    const pid_t pid = fork();
    if (pid < 0) {
        snprintf(err, errsz, "fork: %s", strerror(errno));
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        signal(SIGPIPE, SIG_DFL);
        dup2(fd[0], STDIN_FILENO);
        close(fd[0]);
        close(fd[1]);
        execv(ffmpeg, argv);
        _exit(127);
    }
    close(fd[0]);
    e->pid = pid;
    e->in = fdopen(fd[1], "w");
    if (!e->in) {
        snprintf(err, errsz, "fdopen: %s", strerror(errno));
        close(fd[1]);
        waitpid(pid, NULL, 0);
        return -1;
    }
    return 0;
}

int lindy_video_enc_frame(lindy_video_enc_t *e, const unsigned char *rgb, size_t n)
{
    return fwrite(rgb, 1, n, e->in) == n ? 0 : -1;
}

static int wait_status(pid_t pid)
{
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return -1;
    if (WIFEXITED(st)) return WEXITSTATUS(st);
    return WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
}

int lindy_video_enc_close(lindy_video_enc_t *e, char *err, size_t errsz)
{
    const int closed = fclose(e->in);
    e->in = NULL;
    const int st = wait_status(e->pid);
    if (st == 0 && closed == 0) return 0;
    if (st == 127) snprintf(err, errsz, "ffmpeg could not be started (exit 127)");
    else if (st != 0) snprintf(err, errsz, "ffmpeg failed (exit status %d)", st);
    else snprintf(err, errsz, "ffmpeg stopped reading its input");
    return -1;
}

int lindy_video_run(char *const argv[])
{
    const pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        signal(SIGPIPE, SIG_DFL);
        execv(argv[0], argv);
        _exit(127);
    }
    return wait_status(pid);
}
