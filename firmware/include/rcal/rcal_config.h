/// Build-time configuration of the rcal firmware library.
///
/// Every macro here may be set on the compiler command line or in the integrator's
/// own header named by RCAL_CONFIG_HEADER (included first). All have safe defaults.
///
///   RCAL_SINGLE_PRECISION  0 = double (default; e.g. Cortex-M7 FPv5-D16),
///                          1 = float  (single-precision FPUs such as Cortex-M4F).
///   RCAL_MAX_JOINTS        capacity of every fixed-size array, 1..16 (default 8).
///   RCAL_ASSERT(x)         programmer-error check (default: assert from <assert.h>;
///                          define NDEBUG in release builds or redefine it).
#ifndef RCAL_CONFIG_H
#define RCAL_CONFIG_H

#ifdef RCAL_CONFIG_HEADER
#include RCAL_CONFIG_HEADER
#endif

#ifndef RCAL_SINGLE_PRECISION
#define RCAL_SINGLE_PRECISION 0
#endif

#ifndef RCAL_MAX_JOINTS
#define RCAL_MAX_JOINTS 8
#endif
#if (RCAL_MAX_JOINTS < 1) || (RCAL_MAX_JOINTS > 16)
#error "RCAL_MAX_JOINTS must be in 1..16"
#endif

#if RCAL_SINGLE_PRECISION
/// The one real type of the library (float build).
typedef float rcal_real_t;
#else
/// The one real type of the library (double build).
typedef double rcal_real_t;
#endif

/// A real constant in the library's real type; folded at compile time, so a float
/// build never touches software double routines.
#define RCAL_REAL_C(x) ((rcal_real_t)(x))

#ifndef RCAL_ASSERT
#include <assert.h>
#define RCAL_ASSERT(x) assert(x)
#endif

#endif /* RCAL_CONFIG_H */
