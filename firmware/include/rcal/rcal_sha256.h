/// SHA-256 (FIPS 180-4) and HMAC-SHA256 (RFC 2104), for authenticating calibration
/// messages (rcal_params.h).
///
/// Every context is a caller-owned struct; nothing allocates, recurses or keeps global
/// state, so all functions are reentrant for distinct contexts. Cost is linear in the
/// input: one 64-round compression per 64-byte block (about 2 300 integer operations),
/// no data-dependent branches or table lookups on secret data.
#ifndef RCAL_SHA256_H
#define RCAL_SHA256_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Bytes in a SHA-256 digest and an HMAC-SHA256 tag.
#define RCAL_SHA256_SIZE 32U
/// Bytes in a SHA-256 input block.
#define RCAL_SHA256_BLOCK 64U

/// A running SHA-256 computation. Fields are private to rcal_sha256.c.
typedef struct {
    uint32_t state[8];                ///< chaining value
    uint64_t length;                  ///< bytes hashed so far
    uint8_t block[RCAL_SHA256_BLOCK]; ///< pending input
    uint32_t fill;                    ///< bytes pending in block, 0..63
} rcal_sha256_t;

/// An HMAC-SHA256 key, prepared once: SHA-256 states after absorbing key XOR ipad and
/// key XOR opad. It is as secret as the key itself.
typedef struct {
    rcal_sha256_t inner;
    rcal_sha256_t outer;
} rcal_hmac_key_t;

/// A running HMAC-SHA256 computation.
typedef struct {
    rcal_sha256_t inner;
    rcal_sha256_t outer;
} rcal_hmac_sha256_t;

/// Starts a SHA-256 computation. Cannot fail by contract.
void rcal_sha256_init(rcal_sha256_t* ctx);

/// Hashes size bytes of data (data may be NULL when size is 0). Inputs up to 2^61 - 1
/// bytes in total. Cannot fail by contract. O(size).
void rcal_sha256_update(rcal_sha256_t* ctx, const uint8_t* data, size_t size);

/// Finishes the computation and writes the 32-byte digest; ctx must be initialised
/// again before reuse. Cannot fail by contract. One or two compressions.
void rcal_sha256_final(rcal_sha256_t* ctx, uint8_t digest[RCAL_SHA256_SIZE]);

/// Prepares key from size bytes of secret (RFC 2104: a secret longer than 64 bytes is
/// hashed first). An empty secret is allowed here, but tools refuse one.
/// Cannot fail by contract. Two compressions, three for a secret over 64 bytes.
void rcal_hmac_key_init(rcal_hmac_key_t* key, const uint8_t* secret, size_t size);

/// Starts an HMAC-SHA256 computation with a prepared key. Cannot fail by contract.
void rcal_hmac_sha256_init(rcal_hmac_sha256_t* ctx, const rcal_hmac_key_t* key);

/// Authenticates size more bytes of data. Cannot fail by contract. O(size).
void rcal_hmac_sha256_update(rcal_hmac_sha256_t* ctx, const uint8_t* data, size_t size);

/// Finishes and writes the 32-byte tag. Cannot fail by contract. Two or three
/// compressions.
void rcal_hmac_sha256_final(rcal_hmac_sha256_t* ctx, uint8_t tag[RCAL_SHA256_SIZE]);

/// True when the two 32-byte tags are equal. Its time does not depend on where they
/// differ (no early exit), so a forger learns nothing from timing.
bool rcal_tag_equal(const uint8_t a[RCAL_SHA256_SIZE], const uint8_t b[RCAL_SHA256_SIZE]);

#ifdef __cplusplus
}
#endif

#endif /* RCAL_SHA256_H */
