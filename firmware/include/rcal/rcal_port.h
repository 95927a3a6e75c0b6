/// The platform port: the few 32-bit atomic operations rcal_slot needs, and nothing
/// else. The defaults use the gcc/clang __atomic builtins, which are lock-free
/// instructions for 32-bit words on every target we build (x86-64 LOCK XADD,
/// ARMv7-M LDREX/STREX, never a libatomic call; tools/check-symbols would reject one).
/// Only 32-bit atomics are used anywhere: a Cortex-M4 has no lock-free 64-bit ones.
///
/// To port to a compiler without __atomic builtins, define RCAL_PORT_HEADER to a
/// header of your own that defines RCAL_PORT_ATOMICS_DEFINED and these five functions
/// with the same names and memory-order guarantees (e.g. LDREX/STREX with DMB
/// barriers, or a short interrupt-disabled section on a single-core MCU; in the
/// latter case readers stay non-blocking as long as they never wait for the writer).
#ifndef RCAL_PORT_H
#define RCAL_PORT_H

#include <stdint.h>

#include "rcal_config.h"

#ifdef RCAL_PORT_HEADER
#include RCAL_PORT_HEADER
#endif

#ifndef RCAL_PORT_ATOMICS_DEFINED
#define RCAL_PORT_ATOMICS_DEFINED

#if !defined(__GNUC__)
/* cppcheck knows no compiler: it would stop here. */
// cppcheck-suppress preprocessorErrorDirective
#error "rcal_port.h: no __atomic builtins; define RCAL_PORT_HEADER (see this header)"
#endif

/// Atomic load of *p with acquire order: later reads and writes of this thread are
/// not moved before it.
static inline uint32_t rcal_port_load_acquire(const uint32_t* const p)
{
    return __atomic_load_n(p, __ATOMIC_ACQUIRE);
}

/// Atomic store of v to *p with release order (earlier reads and writes are not moved
/// after it).
static inline void rcal_port_store_release(uint32_t* const p, const uint32_t v)
{
    __atomic_store_n(p, v, __ATOMIC_RELEASE);
}

/// Atomic *p += v; returns the old value. Acquire order.
static inline uint32_t rcal_port_fetch_add_acquire(uint32_t* const p, const uint32_t v)
{
    return __atomic_fetch_add(p, v, __ATOMIC_ACQUIRE);
}

/// Atomic *p -= v; returns the old value. Release order.
static inline uint32_t rcal_port_fetch_sub_release(uint32_t* const p, const uint32_t v)
{
    return __atomic_fetch_sub(p, v, __ATOMIC_RELEASE);
}

/// Atomic *p ^= v; returns the old value. Release order.
static inline uint32_t rcal_port_fetch_xor_release(uint32_t* const p, const uint32_t v)
{
    return __atomic_fetch_xor(p, v, __ATOMIC_RELEASE);
}

#endif /* RCAL_PORT_ATOMICS_DEFINED */

#endif /* RCAL_PORT_H */
