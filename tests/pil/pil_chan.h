/* The PIL image's channel to lindy-ctl: two host pipes opened through
 * semihosting (README "Processor in the loop" says why not the UART), and
 * the command line QEMU was given (-append). */
#ifndef LINDY_PIL_CHAN_H
#define LINDY_PIL_CHAN_H

#include <stddef.h>
#include <stdint.h>

/** Opens PIL_WIRE_PATH_IN for reading and PIL_WIRE_PATH_OUT for writing; 0 or -1. */
int pil_chan_open(void);
/** Reads exactly n bytes; 0, or -1 on end of file or a failed read. */
int pil_chan_read(uint8_t *buf, size_t n);
/** Writes n bytes; 0 or -1. */
int pil_chan_write(const uint8_t *buf, size_t n);
/** The command line into buf (NUL-terminated, "" without one); 0 or -1. */
int pil_chan_cmdline(char *buf, size_t size);

#endif
