/* stride — a single-producer single-consumer lock-free ring of fixed-size records.
 *
 * One thread (the producer: the real-time loop, or the command subscriber) writes records, one
 * other thread (the consumer: the telemetry publisher, or the loop) reads them. The storage is
 * a caller-owned array of n_slots x slot_bytes; the ring never allocates. Indices are published
 * with GCC __atomic acquire/release, so a record is either wholly visible to the consumer or not
 * at all (no torn records). A full ring refuses the record and counts the drop: the producer
 * never waits.
 *
 * Records are (tag, length, bytes): the tag says what the bytes are (a telemetry channel, a
 * command kind); length is at most the slot payload.
 *
 * Thread-safety: tlm_ring_init() before both threads start; then push/reserve/commit from the
 * producer thread only, pop/peek/release from the consumer thread only; the counters from any
 * thread. All operations but init are RT-safe: O(1) (pop copies one record), no syscalls.
 */
#ifndef STRIDE_TLM_RING_H
#define STRIDE_TLM_RING_H

#include <stddef.h>
#include <stdint.h>

/* The header at the front of every slot. */
typedef struct {
    uint32_t tag;
    uint32_t len; /* payload bytes that follow the header */
} tlm_ring_rec_t;

typedef struct {
    uint8_t *slots;       /* n_slots x slot_bytes, caller-owned, aligned for tlm_ring_rec_t */
    uint32_t n_slots;     /* a power of two */
    uint32_t slot_bytes;  /* header + payload */
    uint32_t head;        /* next slot the producer writes (atomic) */
    uint32_t tail;        /* next slot the consumer reads (atomic) */
    uint64_t pushed;      /* records accepted (atomic) */
    uint64_t dropped;     /* records refused because the ring was full (atomic) */
    uint64_t too_big;     /* records refused because they did not fit a slot (atomic) */
} tlm_ring_t;

/* Payload bytes one slot can hold. */
#define TLM_RING_PAYLOAD(slot_bytes) ((slot_bytes) - (uint32_t)sizeof(tlm_ring_rec_t))

/* Set up the ring over storage. n_slots must be a power of two >= 2, slot_bytes > the header and
 * a multiple of 8, storage 8-byte aligned. Returns 0 or -EINVAL. Not RT-safe (call once). */
int tlm_ring_init(tlm_ring_t *r, void *storage, uint32_t n_slots, uint32_t slot_bytes);

/* Producer: copy one record in. Returns 0, -ENOSPC when full (counted in dropped), -EMSGSIZE when
 * len exceeds the payload (counted in too_big). Never blocks. */
int tlm_ring_push(tlm_ring_t *r, uint32_t tag, const void *data, uint32_t len);

/* Producer, zero-copy: a pointer to the next free slot's payload (TLM_RING_PAYLOAD bytes), or
 * NULL when full (the drop is counted). Fill it, then tlm_ring_commit() with its length; a
 * reserve without a commit is simply abandoned (the next reserve returns the same slot). */
void *tlm_ring_reserve(tlm_ring_t *r);
/* Publish the reserved slot. Returns 0, or -EMSGSIZE (len too big: counted, not published),
 * -EINVAL when no slot was reserved (the ring is full). */
int tlm_ring_commit(tlm_ring_t *r, uint32_t tag, uint32_t len);

/* Consumer: copy the oldest record out (at most cap bytes). Returns the record's length (>= 0)
 * with *tag set, -EAGAIN when empty, -EMSGSIZE when cap is too small (the record stays). */
int tlm_ring_pop(tlm_ring_t *r, uint32_t *tag, void *out, uint32_t cap);

/* Consumer, zero-copy: the oldest record in place (NULL when empty); tlm_ring_release() frees it. */
const tlm_ring_rec_t *tlm_ring_peek(tlm_ring_t *r);
void tlm_ring_release(tlm_ring_t *r);

/* Records waiting (a snapshot). */
uint32_t tlm_ring_count(const tlm_ring_t *r);
uint64_t tlm_ring_dropped(const tlm_ring_t *r);
uint64_t tlm_ring_pushed(const tlm_ring_t *r);

#endif /* STRIDE_TLM_RING_H */
