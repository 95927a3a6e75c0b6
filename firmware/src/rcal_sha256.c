/* SHA-256 (FIPS 180-4 Sec. 6.2) and HMAC-SHA256 (RFC 2104). Plain C99 with explicit
 * big-endian loads and stores, so it runs unchanged on either byte order and needs no
 * aligned input. */
#include "rcal/rcal_sha256.h"

#include <string.h>

#include "rcal/rcal_config.h"
#include "rcal_internal.h"

/* FIPS 180-4 Sec. 4.2.2: the first 32 bits of the fractional parts of the cube roots of
 * the first 64 primes. */
static const uint32_t K[64] = {
    0x428a2f98U, 0x71374491U, 0xb5c0fbcfU, 0xe9b5dba5U, 0x3956c25bU, 0x59f111f1U, 0x923f82a4U, 0xab1c5ed5U,
    0xd807aa98U, 0x12835b01U, 0x243185beU, 0x550c7dc3U, 0x72be5d74U, 0x80deb1feU, 0x9bdc06a7U, 0xc19bf174U,
    0xe49b69c1U, 0xefbe4786U, 0x0fc19dc6U, 0x240ca1ccU, 0x2de92c6fU, 0x4a7484aaU, 0x5cb0a9dcU, 0x76f988daU,
    0x983e5152U, 0xa831c66dU, 0xb00327c8U, 0xbf597fc7U, 0xc6e00bf3U, 0xd5a79147U, 0x06ca6351U, 0x14292967U,
    0x27b70a85U, 0x2e1b2138U, 0x4d2c6dfcU, 0x53380d13U, 0x650a7354U, 0x766a0abbU, 0x81c2c92eU, 0x92722c85U,
    0xa2bfe8a1U, 0xa81a664bU, 0xc24b8b70U, 0xc76c51a3U, 0xd192e819U, 0xd6990624U, 0xf40e3585U, 0x106aa070U,
    0x19a4c116U, 0x1e376c08U, 0x2748774cU, 0x34b0bcb5U, 0x391c0cb3U, 0x4ed8aa4aU, 0x5b9cca4fU, 0x682e6ff3U,
    0x748f82eeU, 0x78a5636fU, 0x84c87814U, 0x8cc70208U, 0x90befffaU, 0xa4506cebU, 0xbef9a3f7U, 0xc67178f2U,
};

static uint32_t rotr(const uint32_t x, const unsigned n)
{
    return (x >> n) | (x << (32U - n));
}

static void store_be32(uint8_t* const p, const uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

/* One round, written so that eight calls with the variables rotated by one each time
 * need no register moves between rounds (the usual unrolling by eight). */
#define ROUND(a, b, c, d, e, f, g, h, i)                                                        \
    do {                                                                                        \
        const uint32_t t1 = (h) + (rotr((e), 6U) ^ rotr((e), 11U) ^ rotr((e), 25U)) +          \
                            (((e) & (f)) ^ (~(e) & (g))) + K[i] + w[i];                         \
        const uint32_t t2 = (rotr((a), 2U) ^ rotr((a), 13U) ^ rotr((a), 22U)) +                \
                            (((a) & (b)) ^ ((a) & (c)) ^ ((b) & (c)));                          \
        (d) += t1;                                                                              \
        (h) = t1 + t2;                                                                          \
    } while (0)

static void compress(uint32_t state[8], const uint8_t block[RCAL_SHA256_BLOCK])
{
    uint32_t w[64];
    for (unsigned i = 0U; i < 16U; ++i) {
        w[i] = load_be32(&block[4U * i]);
    }
    for (unsigned i = 16U; i < 64U; ++i) {
        const uint32_t s0 = rotr(w[i - 15U], 7U) ^ rotr(w[i - 15U], 18U) ^ (w[i - 15U] >> 3);
        const uint32_t s1 = rotr(w[i - 2U], 17U) ^ rotr(w[i - 2U], 19U) ^ (w[i - 2U] >> 10);
        w[i] = w[i - 16U] + s0 + w[i - 7U] + s1;
    }
    uint32_t a = state[0];
    uint32_t b = state[1];
    uint32_t c = state[2];
    uint32_t d = state[3];
    uint32_t e = state[4];
    uint32_t f = state[5];
    uint32_t g = state[6];
    uint32_t h = state[7];
    for (unsigned i = 0U; i < 64U; i += 8U) {
        ROUND(a, b, c, d, e, f, g, h, i + 0U);
        ROUND(h, a, b, c, d, e, f, g, i + 1U);
        ROUND(g, h, a, b, c, d, e, f, i + 2U);
        ROUND(f, g, h, a, b, c, d, e, i + 3U);
        ROUND(e, f, g, h, a, b, c, d, i + 4U);
        ROUND(d, e, f, g, h, a, b, c, i + 5U);
        ROUND(c, d, e, f, g, h, a, b, i + 6U);
        ROUND(b, c, d, e, f, g, h, a, i + 7U);
    }
    state[0] += a;
    state[1] += b;
    state[2] += c;
    state[3] += d;
    state[4] += e;
    state[5] += f;
    state[6] += g;
    state[7] += h;
}

void rcal_sha256_init(rcal_sha256_t* const ctx)
{
    RCAL_ASSERT(ctx != NULL);
    /* FIPS 180-4 Sec. 5.3.3. */
    static const uint32_t H0[8] = {0x6a09e667U, 0xbb67ae85U, 0x3c6ef372U, 0xa54ff53aU,
                                   0x510e527fU, 0x9b05688cU, 0x1f83d9abU, 0x5be0cd19U};
    memcpy(ctx->state, H0, sizeof(H0));
    ctx->length = 0U;
    ctx->fill = 0U;
    memset(ctx->block, 0, sizeof(ctx->block));
}

void rcal_sha256_update(rcal_sha256_t* const ctx, const uint8_t* const data, const size_t size)
{
    RCAL_ASSERT((ctx != NULL) && ((data != NULL) || (size == 0U)) && (ctx->fill < RCAL_SHA256_BLOCK));
    if (size == 0U) {
        return; /* data may be NULL, which memcpy must not see */
    }
    size_t at = 0U;
    ctx->length += (uint64_t)size;
    if (ctx->fill > 0U) {
        const size_t room = (size_t)(RCAL_SHA256_BLOCK - ctx->fill);
        const size_t take = (size < room) ? size : room;
        memcpy(&ctx->block[ctx->fill], data, take);
        ctx->fill += (uint32_t)take;
        at = take;
        if (ctx->fill < RCAL_SHA256_BLOCK) {
            return;
        }
        compress(ctx->state, ctx->block);
        ctx->fill = 0U;
    }
    /* Whole blocks straight from the input, without copying. */
    while ((size - at) >= RCAL_SHA256_BLOCK) {
        compress(ctx->state, &data[at]);
        at += RCAL_SHA256_BLOCK;
    }
    if (at < size) {
        memcpy(ctx->block, &data[at], size - at);
        ctx->fill = (uint32_t)(size - at);
    }
}

void rcal_sha256_final(rcal_sha256_t* const ctx, uint8_t digest[RCAL_SHA256_SIZE])
{
    RCAL_ASSERT((ctx != NULL) && (digest != NULL) && (ctx->fill < RCAL_SHA256_BLOCK));
    /* FIPS 180-4 Sec. 5.1.1: a 1 bit, zeros, then the length in bits as 64 bits. */
    const uint64_t bits = ctx->length * 8U;
    uint32_t fill = ctx->fill;
    ctx->block[fill] = 0x80U;
    ++fill;
    if (fill > (RCAL_SHA256_BLOCK - 8U)) {
        memset(&ctx->block[fill], 0, RCAL_SHA256_BLOCK - fill);
        compress(ctx->state, ctx->block);
        fill = 0U;
    }
    memset(&ctx->block[fill], 0, (RCAL_SHA256_BLOCK - 8U) - fill);
    store_be32(&ctx->block[56], (uint32_t)(bits >> 32));
    store_be32(&ctx->block[60], (uint32_t)bits);
    compress(ctx->state, ctx->block);
    for (unsigned i = 0U; i < 8U; ++i) {
        store_be32(&digest[4U * i], ctx->state[i]);
    }
    ctx->fill = 0U;
}

void rcal_hmac_key_init(rcal_hmac_key_t* const key, const uint8_t* const secret, const size_t size)
{
    RCAL_ASSERT((key != NULL) && ((secret != NULL) || (size == 0U)));
    uint8_t k0[RCAL_SHA256_BLOCK];
    memset(k0, 0, sizeof(k0));
    if (size > RCAL_SHA256_BLOCK) {
        rcal_sha256_init(&key->inner);
        rcal_sha256_update(&key->inner, secret, size);
        rcal_sha256_final(&key->inner, k0);
    } else if (size > 0U) {
        memcpy(k0, secret, size);
    }
    uint8_t pad[RCAL_SHA256_BLOCK];
    for (unsigned i = 0U; i < RCAL_SHA256_BLOCK; ++i) {
        pad[i] = (uint8_t)(k0[i] ^ 0x36U);
    }
    rcal_sha256_init(&key->inner);
    rcal_sha256_update(&key->inner, pad, sizeof(pad));
    for (unsigned i = 0U; i < RCAL_SHA256_BLOCK; ++i) {
        pad[i] = (uint8_t)(k0[i] ^ 0x5cU);
    }
    rcal_sha256_init(&key->outer);
    rcal_sha256_update(&key->outer, pad, sizeof(pad));
    /* Do not leave key material on the stack. volatile keeps the clears. */
    volatile uint8_t* const wipe_k0 = k0;
    volatile uint8_t* const wipe_pad = pad;
    for (unsigned i = 0U; i < RCAL_SHA256_BLOCK; ++i) {
        wipe_k0[i] = 0U;
        wipe_pad[i] = 0U;
    }
}

void rcal_hmac_sha256_init(rcal_hmac_sha256_t* const ctx, const rcal_hmac_key_t* const key)
{
    RCAL_ASSERT((ctx != NULL) && (key != NULL));
    ctx->inner = key->inner;
    ctx->outer = key->outer;
}

void rcal_hmac_sha256_update(rcal_hmac_sha256_t* const ctx, const uint8_t* const data, const size_t size)
{
    RCAL_ASSERT(ctx != NULL);
    rcal_sha256_update(&ctx->inner, data, size);
}

void rcal_hmac_sha256_final(rcal_hmac_sha256_t* const ctx, uint8_t tag[RCAL_SHA256_SIZE])
{
    RCAL_ASSERT((ctx != NULL) && (tag != NULL));
    uint8_t inner[RCAL_SHA256_SIZE];
    rcal_sha256_final(&ctx->inner, inner);
    rcal_sha256_update(&ctx->outer, inner, sizeof(inner));
    rcal_sha256_final(&ctx->outer, tag);
}

bool rcal_tag_equal(const uint8_t a[RCAL_SHA256_SIZE], const uint8_t b[RCAL_SHA256_SIZE])
{
    RCAL_ASSERT((a != NULL) && (b != NULL));
    uint32_t diff = 0U;
    for (unsigned i = 0U; i < RCAL_SHA256_SIZE; ++i) {
        diff |= (uint32_t)(a[i] ^ b[i]);
    }
    return diff == 0U;
}
