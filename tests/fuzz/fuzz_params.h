/* The fuzz harness of rcal_params_verify (tests/fuzz/fuzz_params.c): its entry point
 * and the controller it plays, which the seed generator must match. */
#ifndef RCAL_FUZZ_PARAMS_H
#define RCAL_FUZZ_PARAMS_H

#include <stddef.h>
#include <stdint.h>

/* The pre-shared key, this robot's model hash, and the active sequence. */
#define FUZZ_KEY "rcal fuzz key, not a secret"
#define FUZZ_MODEL_HASH UINT64_C(0x8badf00d5ca1ab1e)
#define FUZZ_ACTIVE_SEQUENCE INT64_C(1000)

/* libFuzzer's entry point: verifies data as received, and once more re-signed with
 * the key (so that mutations reach every check behind the tag); aborts when an
 * invariant of rcal_params_verify breaks. Always returns 0. */
int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

#endif /* RCAL_FUZZ_PARAMS_H */
