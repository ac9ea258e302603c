/* lindy-run --video: ffmpeg looked for before the run, so that a run is not
 * made for a video that cannot be encoded, and lindy-video run on the run's
 * directory after it (tools/lindy_video.c). */
#ifndef LINDY_TOOLS_VIDEO_RUN_H
#define LINDY_TOOLS_VIDEO_RUN_H

/** 0 when ffmpeg is there (video_proc.h), else -1 with the reason printed. */
int lindy_run_video_check(void);

/** bin_dir/lindy-video DIR --out DIR/camera.mp4 --index DIR/camera.csv. 0 when it wrote the video, else -1 with the reason printed. */
int lindy_run_video(const char *bin_dir, const char *dir);

#endif
