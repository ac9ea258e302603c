/* CAN driver interface: one API over SocketCAN and the loopback bus.
 *
 * The firmware and the plant talk CiA 402 through this interface, in the
 * role CANopenNode's CO_driver.h plays for its stack. A bus is opened from a
 * spec string:
 *
 *   "socketcan:IF"            AF_CAN/CAN_RAW on interface IF (vcan0, can0):
 *                             classic CAN 2.0 frames, non-blocking, error
 *                             frames subscribed, own frames not received.
 *   "loopback[:GROUP:PORT]"   UDP multicast on the loopback interface, for
 *                             kernels without CAN. Defaults 239.255.76.69 and
 *                             port 7670 (LCM uses 7667). ttl 0: nothing leaves
 *                             the host.
 *   "auto"                    socketcan:vcan0 when the kernel has AF_CAN and
 *                             vcan0 exists, loopback otherwise.
 *
 * Both transports have bus semantics: every node sees every other node's
 * frames, in the order they were sent, and never its own.
 *
 * Loopback wire format, one CAN frame per UDP datagram, 28 bytes:
 *
 *   offset size  field
 *        0    3  magic "LCF" (0x4C 0x43 0x46)
 *        3    1  version, 1
 *        4    8  sender id: random per open, so a node drops its own frames
 *       12    4  can_id, u32 little-endian, flag bits as in linux/can.h
 *                (bit 31 EFF, bit 30 RTR, bit 29 ERR)
 *       16    1  dlc, 0..8
 *       17    3  reserved, sent as 0, ignored on receive
 *       20    8  data; bytes past dlc sent as 0, ignored on receive
 *
 * Datagrams of another size, with another magic or version, dlc > 8 or an
 * id out of range are dropped and counted as malformed, per reason (size,
 * header, frame). SocketCAN frames get the same size and frame checks.
 *
 * Allocation happens in lindy_can_open() only; send and receive never
 * allocate. A bus handle is used from one thread.
 *
 * Return codes: 0 or a positive count on success, a negative LINDY_CAN_E*
 * code on failure; lindy_can_strerror() names each one.
 */
#ifndef LINDY_HAL_CAN_H
#define LINDY_HAL_CAN_H

#include <stddef.h>
#include <stdint.h>

//---------------------------------------------------------------- constants

/** Identifier flag bits, as CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG. */
#define LINDY_CAN_EFF_FLAG 0x80000000u /**< 29-bit extended frame format */
#define LINDY_CAN_RTR_FLAG 0x40000000u /**< remote transmission request */
#define LINDY_CAN_ERR_FLAG 0x20000000u /**< error frame (class bits in the id) */
#define LINDY_CAN_SFF_MASK 0x000007FFu /**< 11-bit identifier */
#define LINDY_CAN_EFF_MASK 0x1FFFFFFFu /**< 29-bit identifier */
#define LINDY_CAN_ERR_MASK 0x1FFFFFFFu /**< error class bits */
#define LINDY_CAN_MAX_DLC 8

/** Loopback defaults. */
#define LINDY_CAN_LOOPBACK_GROUP "239.255.76.69"
#define LINDY_CAN_LOOPBACK_PORT  7670
/** Loopback datagram size (see the layout above). */
#define LINDY_CAN_LOOPBACK_DGRAM 28
/** Kernel receive buffer asked for on every bus (bytes). A queued CAN frame
 *  costs about 830 bytes of it on Linux (skb overhead; measured for 28-byte
 *  datagrams), so the 212992-byte default holds 256 frames and this about
 *  5000. The kernel caps it at net.core.rmem_max unless the process may
 *  use SO_RCVBUFFORCE. */
#define LINDY_CAN_RCVBUF_BYTES 4194304

/** Longest text of lindy_can_frame_format(), NUL included:
 *  8 id digits, '#', 16 data digits ("12345678#1122334455667788"). */
#define LINDY_CAN_FRAME_STR_MAX 32
/** Longest resolved bus name ("loopback:239.255.76.69:7670"), NUL included. */
#define LINDY_CAN_NAME_MAX 48

/** Most datagrams one receive call skips (own frames, malformed) before it
 *  returns LINDY_CAN_EAGAIN; the fd then stays readable, so a level-triggered
 *  poll loop comes straight back. Keeps a flood from trapping the caller. */
#define LINDY_CAN_RECV_SKIP_MAX 256

/** Return codes (all negative). */
enum {
    LINDY_CAN_OK = 0,
    LINDY_CAN_EARG = -1,     /**< NULL pointer or invalid argument */
    LINDY_CAN_ENOSYS = -2,   /**< the backend does not implement this operation */
    LINDY_CAN_EAGAIN = -3,   /**< recv: no frame pending; send: transmit queue full */
    LINDY_CAN_ENOBUFS = -4,  /**< send: kernel out of buffers (SocketCAN's usual
                                  full-queue symptom); retry later */
    LINDY_CAN_ESPEC = -5,    /**< bus spec not understood */
    LINDY_CAN_ENOCAN = -6,   /**< kernel has no CAN support (EAFNOSUPPORT) */
    LINDY_CAN_ENODEV = -7,   /**< no such interface, or not a CAN interface */
    LINDY_CAN_EIO = -8,      /**< any other OS error (socket, bind, I/O) */
    LINDY_CAN_EFRAME = -9,   /**< frame invalid: dlc > 8 or id out of range */
    LINDY_CAN_ENOMEM = -10,  /**< allocation at open failed */
    LINDY_CAN_EPARSE = -11,  /**< frame text not in ID#DATA notation */
    LINDY_CAN_ESPACE = -12,  /**< output buffer too small */
};

//---------------------------------------------------------------- types

/** One classic CAN frame. */
typedef struct lindy_can_frame {
    uint32_t id;      /**< 11- or 29-bit identifier plus LINDY_CAN_*_FLAG bits */
    uint8_t dlc;      /**< payload length 0..8 (requested length for RTR) */
    uint8_t data[8];  /**< payload; bytes past dlc are unspecified */
    int64_t t_us;     /**< receive time, CLOCK_MONOTONIC µs; 0 if unknown or sent */
} lindy_can_frame_t;

/** Counters of one bus handle since open. */
typedef struct lindy_can_stats {
    uint64_t tx;           /**< frames sent */
    uint64_t rx;           /**< frames received (error frames included) */
    uint64_t tx_full;      /**< sends refused with LINDY_CAN_EAGAIN */
    uint64_t tx_nobufs;    /**< sends refused with LINDY_CAN_ENOBUFS */
    uint64_t tx_errors;    /**< other send failures */
    uint64_t rx_errors;    /**< receive failures other than "nothing pending" */
    uint64_t rx_overflow;  /**< frames the kernel dropped on a full receive queue
                                (SO_RXQ_OVFL) */
    uint64_t rx_err_frames;/**< error frames received (LINDY_CAN_ERR_FLAG) */
    uint64_t rx_malformed; /**< datagrams dropped as malformed: the sum of the three below */
    uint64_t rx_bad_size;  /**< ... of the wrong size or truncated */
    uint64_t rx_bad_header;/**< ... with another magic or version (loopback) */
    uint64_t rx_bad_frame; /**< ... whose frame fails lindy_can_frame_check() (dlc > 8, id and flags) */
    uint64_t rx_own;       /**< own frames dropped (loopback: multicast loop) */
    uint64_t rcvbuf_bytes; /**< kernel receive buffer granted at open (SO_RCVBUF) */
    int last_errno;        /**< errno of the latest failed send or receive, 0 if none */
} lindy_can_stats_t;

/** An open bus. */
typedef struct lindy_can lindy_can_t;

//---------------------------------------------------------------- API

/** Opens a bus from spec ("socketcan:IF", "loopback[:GROUP:PORT]", "auto").
 *  On success *out is the handle and info (if not NULL) says which transport
 *  was opened and, for "auto", why; on failure info holds the error message.
 *  @retval 0 opened
 *  @retval LINDY_CAN_EARG out or spec NULL
 *  @retval LINDY_CAN_ESPEC spec not understood
 *  @retval LINDY_CAN_ENOCAN kernel without AF_CAN (socketcan)
 *  @retval LINDY_CAN_ENODEV interface missing or not CAN (socketcan), lo down
 *                           (loopback)
 *  @retval LINDY_CAN_EIO socket setup failed
 *  @retval LINDY_CAN_ENOMEM allocation failed */
int lindy_can_open(lindy_can_t **out, const char *spec, char *info, size_t infosz);

/** Queues one frame for transmission without blocking.
 *  @retval 0 queued
 *  @retval LINDY_CAN_EAGAIN transmit queue full, frame not sent (tx_full)
 *  @retval LINDY_CAN_ENOBUFS kernel out of buffers, frame not sent (tx_nobufs)
 *  @retval LINDY_CAN_EFRAME invalid frame
 *  @retval LINDY_CAN_EIO other failure (tx_errors) */
int lindy_can_send(lindy_can_t *bus, const lindy_can_frame_t *f);

/** Takes the next received frame without blocking.
 *  @retval 0 *f holds a frame
 *  @retval LINDY_CAN_EAGAIN nothing pending; poll lindy_can_fd() for POLLIN
 *  @retval LINDY_CAN_EIO receive failure (rx_errors) */
int lindy_can_recv(lindy_can_t *bus, lindy_can_frame_t *f);

/** File descriptor for poll/epoll (readable when frames are pending), or
 *  LINDY_CAN_EARG. */
int lindy_can_fd(const lindy_can_t *bus);

/** Copies the counters. */
int lindy_can_stats(const lindy_can_t *bus, lindy_can_stats_t *st);

/** Resolved bus name ("socketcan:vcan0", "loopback:239.255.76.69:7670"). */
const char *lindy_can_name(const lindy_can_t *bus);
/** Interface token for candump-style logs ("vcan0", "loopback"). */
const char *lindy_can_ifname(const lindy_can_t *bus);

/** Closes the bus and frees the handle; NULL is ignored. */
void lindy_can_close(lindy_can_t *bus);

/** Checks id range, flags and dlc.
 *  @retval 0 valid  @retval LINDY_CAN_EFRAME invalid  @retval LINDY_CAN_EARG NULL */
int lindy_can_frame_check(const lindy_can_frame_t *f);

/** Writes f in cansend/candump -L notation: "123#DEADBEEF" (11-bit id, 3
 *  digits), "12345678#..." (29-bit, 8 digits), "123#R" or "123#R4" (RTR with
 *  dlc), error frames as 8 digits with the ERR bit ("20000004#...").
 *  @return length written (without NUL), or LINDY_CAN_EARG / EFRAME /
 *          ESPACE (buf then holds ""). */
int lindy_can_frame_format(char *buf, size_t size, const lindy_can_frame_t *f);

/** Parses cansend notation ("123#DEADBEEF", "12345678#11.22", "123#R",
 *  "123#R4", "123#"). 8-digit ids are extended unless the ERR bit is set, as
 *  in can-utils. CAN FD ("##") and raw DLC ("_") are refused. t_us is set to 0.
 *  @retval 0 parsed  @retval LINDY_CAN_EPARSE bad notation
 *  @retval LINDY_CAN_EFRAME id out of range  @retval LINDY_CAN_EARG NULL */
int lindy_can_frame_parse(lindy_can_frame_t *f, const char *s);

/** Static text for a return code. */
const char *lindy_can_strerror(int code);

//---------------------------------------------------------------- backend contract

/** Each backend defines its own struct lindy_can_port in its .c file. */
struct lindy_can_port;

/** Operations of one backend. The wrapper checks every argument and every
 *  frame before calling in, and counts tx/rx/tx_full/tx_nobufs/tx_errors/
 *  rx_errors/rx_err_frames itself; backends count rx_overflow, rx_malformed,
 *  rx_own, rcvbuf_bytes and last_errno in the stats block they get at open.
 *  An op left NULL makes the wrapper return LINDY_CAN_ENOSYS. Send and recv
 *  return 0 or a LINDY_CAN_E* code and must not allocate. */
typedef struct lindy_can_ops {
    const char *prefix; /**< spec prefix, "socketcan" */
    /** arg is the spec text after "prefix:" ("" if none); writes the resolved
     *  name and interface token (LINDY_CAN_NAME_MAX each). */
    int (*open)(struct lindy_can_port **port, const char *arg, lindy_can_stats_t *st,
                char *name, char *ifname, char *err, size_t errsz);
    int (*send)(struct lindy_can_port *port, const lindy_can_frame_t *f);
    int (*recv)(struct lindy_can_port *port, lindy_can_frame_t *f);
    int (*fd)(const struct lindy_can_port *port);
    void (*close)(struct lindy_can_port *port);
} lindy_can_ops_t;

extern const lindy_can_ops_t lindy_can_socketcan_ops;
extern const lindy_can_ops_t lindy_can_loopback_ops;

/** Receive time in CLOCK_MONOTONIC µs from a SO_TIMESTAMP value (CLOCK_REALTIME
 *  s and µs), or the current monotonic time when the kernel gave none
 *  (tv_sec == 0 && tv_usec == 0). Shared by the backends. */
int64_t lindy_can_rx_time_us(int64_t tv_sec, int64_t tv_usec);

/** One non-blocking recvmsg of at most len bytes on a backend's socket, with
 *  the SO_TIMESTAMP and SO_RXQ_OVFL control messages read: *n the byte
 *  count, *truncated from MSG_TRUNC, *t_us as lindy_can_rx_time_us(), and
 *  st->rx_overflow the kernel's drop counter when it sent one. Returns 0,
 *  1 when interrupted by a signal (call again), LINDY_CAN_EAGAIN when
 *  nothing is queued, or LINDY_CAN_EIO with st->last_errno set. Shared by
 *  the backends. */
int lindy_can_recv_dgram(int fd, void *buf, size_t len, lindy_can_stats_t *st, size_t *n, int *truncated,
                         int64_t *t_us);

/** Decodes one loopback datagram d[0..n) (the layout above) received with
 *  MSG_TRUNC set or not; own_sender is the receiving node's sender id. The
 *  loopback backend's receive path, exposed as a pure function for tests and
 *  fuzzing. Returns 0 with *f set (t_us 0), 1 for the node's own frame, or
 *  for a malformed datagram its reason, < 0 (*f untouched but for 0). */
#define LINDY_CAN_LB_BAD_SIZE (-1)   /**< wrong size or truncated (rx_bad_size) */
#define LINDY_CAN_LB_BAD_HEADER (-2) /**< another magic or version (rx_bad_header) */
#define LINDY_CAN_LB_BAD_FRAME (-3)  /**< the frame fails lindy_can_frame_check() (rx_bad_frame) */
int lindy_can_loopback_decode(const uint8_t own_sender[8], const uint8_t *d, size_t n, int truncated,
                              lindy_can_frame_t *f);

#endif
