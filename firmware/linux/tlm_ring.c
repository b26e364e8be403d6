/* stride — the SPSC record ring (tlm_ring.h). */
#include "tlm_ring.h"

#include <errno.h>
#include <string.h>

int tlm_ring_init(tlm_ring_t *r, void *storage, uint32_t n_slots, uint32_t slot_bytes)
{
    if (r == NULL || storage == NULL || n_slots < 2u || (n_slots & (n_slots - 1u)) != 0u ||
        slot_bytes <= sizeof(tlm_ring_rec_t) || (slot_bytes % 8u) != 0u ||
        ((uintptr_t)storage % 8u) != 0u || n_slots > (1u << 30))
        return -EINVAL;
    memset(r, 0, sizeof *r);
    r->slots = storage;
    r->n_slots = n_slots;
    r->slot_bytes = slot_bytes;
    __atomic_store_n(&r->head, 0u, __ATOMIC_RELEASE);
    __atomic_store_n(&r->tail, 0u, __ATOMIC_RELEASE);
    return 0;
}

static tlm_ring_rec_t *slot_at(const tlm_ring_t *r, uint32_t index)
{
    /* Slots are 8-byte multiples on 8-byte aligned storage. */
    void *p = r->slots + (size_t)(index & (r->n_slots - 1u)) * r->slot_bytes;
    return (tlm_ring_rec_t *)p;
}

void *tlm_ring_reserve(tlm_ring_t *r)
{
    uint32_t head = __atomic_load_n(&r->head, __ATOMIC_RELAXED); /* only we write it */
    uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_ACQUIRE);
    if (head - tail >= r->n_slots) {
        __atomic_add_fetch(&r->dropped, 1u, __ATOMIC_RELAXED);
        return NULL;
    }
    return slot_at(r, head) + 1;
}

int tlm_ring_commit(tlm_ring_t *r, uint32_t tag, uint32_t len)
{
    uint32_t head = __atomic_load_n(&r->head, __ATOMIC_RELAXED);
    uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_ACQUIRE);
    if (head - tail >= r->n_slots)
        return -EINVAL;
    if (len > TLM_RING_PAYLOAD(r->slot_bytes)) {
        __atomic_add_fetch(&r->too_big, 1u, __ATOMIC_RELAXED);
        return -EMSGSIZE;
    }
    tlm_ring_rec_t *s = slot_at(r, head);
    s->tag = tag;
    s->len = len;
    /* Release: the record's bytes are visible before the consumer sees the new head. */
    __atomic_store_n(&r->head, head + 1u, __ATOMIC_RELEASE);
    __atomic_add_fetch(&r->pushed, 1u, __ATOMIC_RELAXED);
    return 0;
}

int tlm_ring_push(tlm_ring_t *r, uint32_t tag, const void *data, uint32_t len)
{
    if (len > TLM_RING_PAYLOAD(r->slot_bytes)) {
        __atomic_add_fetch(&r->too_big, 1u, __ATOMIC_RELAXED);
        return -EMSGSIZE;
    }
    void *p = tlm_ring_reserve(r);
    if (p == NULL)
        return -ENOSPC;
    if (len > 0u)
        memcpy(p, data, len);
    return tlm_ring_commit(r, tag, len);
}

const tlm_ring_rec_t *tlm_ring_peek(tlm_ring_t *r)
{
    uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_RELAXED); /* only we write it */
    uint32_t head = __atomic_load_n(&r->head, __ATOMIC_ACQUIRE);
    if (tail == head)
        return NULL;
    return slot_at(r, tail);
}

void tlm_ring_release(tlm_ring_t *r)
{
    uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_RELAXED);
    uint32_t head = __atomic_load_n(&r->head, __ATOMIC_ACQUIRE);
    if (tail == head)
        return;
    /* Release: we are done reading the slot before the producer may reuse it. */
    __atomic_store_n(&r->tail, tail + 1u, __ATOMIC_RELEASE);
}

int tlm_ring_pop(tlm_ring_t *r, uint32_t *tag, void *out, uint32_t cap)
{
    const tlm_ring_rec_t *s = tlm_ring_peek(r);
    if (s == NULL)
        return -EAGAIN;
    if (s->len > cap)
        return -EMSGSIZE;
    uint32_t len = s->len;
    if (tag != NULL)
        *tag = s->tag;
    if (len > 0u)
        memcpy(out, s + 1, len);
    tlm_ring_release(r);
    return (int)len;
}

uint32_t tlm_ring_count(const tlm_ring_t *r)
{
    uint32_t tail = __atomic_load_n(&r->tail, __ATOMIC_ACQUIRE);
    uint32_t head = __atomic_load_n(&r->head, __ATOMIC_ACQUIRE);
    return head - tail;
}

uint64_t tlm_ring_dropped(const tlm_ring_t *r)
{
    return __atomic_load_n(&r->dropped, __ATOMIC_RELAXED);
}

uint64_t tlm_ring_pushed(const tlm_ring_t *r)
{
    return __atomic_load_n(&r->pushed, __ATOMIC_RELAXED);
}
