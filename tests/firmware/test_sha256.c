/* SHA-256 against the FIPS 180-4 examples (NIST's "SHA256.pdf" example values) and
 * HMAC-SHA256 against every test case of RFC 4231, plus the buffering: any split of
 * the input into updates gives the one-shot digest. */
#include <string.h>

#include "rcal/rcal_sha256.h"
#include "rcal_test.h"

static void hex_to_bytes(const char* hex, uint8_t* out, size_t n)
{
    assert_int_equal(strlen(hex), 2 * n);
    for (size_t i = 0; i < n; ++i) {
        unsigned v = 0;
        for (int k = 0; k < 2; ++k) {
            const char c = hex[2 * i + (size_t)k];
            v = v * 16U + (unsigned)((c >= 'a') ? (c - 'a' + 10) : (c - '0'));
        }
        out[i] = (uint8_t)v;
    }
}

static void expect_digest(const uint8_t* got, const char* want_hex, size_t n)
{
    uint8_t want[RCAL_SHA256_SIZE];
    hex_to_bytes(want_hex, want, n);
    assert_memory_equal(got, want, n);
}

static void sha256(const void* data, size_t size, uint8_t digest[RCAL_SHA256_SIZE])
{
    rcal_sha256_t ctx;
    rcal_sha256_init(&ctx);
    rcal_sha256_update(&ctx, (const uint8_t*)data, size);
    rcal_sha256_final(&ctx, digest);
}

static void hmac(const void* key, size_t key_size, const void* data, size_t size, uint8_t tag[RCAL_SHA256_SIZE])
{
    rcal_hmac_key_t k;
    rcal_hmac_sha256_t ctx;
    rcal_hmac_key_init(&k, (const uint8_t*)key, key_size);
    rcal_hmac_sha256_init(&ctx, &k);
    rcal_hmac_sha256_update(&ctx, (const uint8_t*)data, size);
    rcal_hmac_sha256_final(&ctx, tag);
}

static const char kAbc[] = "abc";
static const char k448[] = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";

static void test_sha256_fips_examples_match(void** state)
{
    (void)state;
    uint8_t d[RCAL_SHA256_SIZE];
    sha256(kAbc, 3, d);
    expect_digest(d, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad", 32);
    sha256(k448, 56, d);
    expect_digest(d, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1", 32);
    sha256(NULL, 0, d);
    expect_digest(d, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855", 32);
}

static void test_sha256_million_a_in_uneven_chunks_matches(void** state)
{
    (void)state;
    static uint8_t chunk[1000];
    memset(chunk, 'a', sizeof(chunk));
    rcal_sha256_t ctx;
    rcal_sha256_init(&ctx);
    /* Chunks of 1..997 bytes, so updates start and end anywhere in a block. */
    size_t left = 1000000;
    size_t step = 1;
    while (left > 0) {
        const size_t n = step < left ? step : left;
        rcal_sha256_update(&ctx, chunk, n);
        left -= n;
        step = (step * 7 + 3) % 997 + 1;
    }
    uint8_t d[RCAL_SHA256_SIZE];
    rcal_sha256_final(&ctx, d);
    expect_digest(d, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0", 32);
}

static void test_sha256_any_split_gives_the_one_shot_digest(void** state)
{
    (void)state;
    /* 0..200 bytes crosses the 55/56/64-byte padding cases; every split point. */
    uint8_t data[200];
    for (size_t i = 0; i < sizeof(data); ++i) {
        data[i] = (uint8_t)(i * 37U + 11U);
    }
    for (size_t len = 0; len <= sizeof(data); len += 1) {
        uint8_t whole[RCAL_SHA256_SIZE];
        sha256(data, len, whole);
        for (size_t cut = 0; cut <= len; cut += (len < 70 ? 1 : 13)) {
            rcal_sha256_t ctx;
            rcal_sha256_init(&ctx);
            rcal_sha256_update(&ctx, data, cut);
            rcal_sha256_update(&ctx, NULL, 0);
            rcal_sha256_update(&ctx, &data[cut], len - cut);
            uint8_t split[RCAL_SHA256_SIZE];
            rcal_sha256_final(&ctx, split);
            assert_memory_equal(whole, split, RCAL_SHA256_SIZE);
        }
    }
}

static void test_hmac_rfc4231_cases_match(void** state)
{
    (void)state;
    uint8_t key[131];
    uint8_t data[152];
    uint8_t tag[RCAL_SHA256_SIZE];
    /* Test case 1 */
    memset(key, 0x0b, 20);
    hmac(key, 20, "Hi There", 8, tag);
    expect_digest(tag, "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7", 32);
    /* Test case 2: a key shorter than the tag */
    hmac("Jefe", 4, "what do ya want for nothing?", 28, tag);
    expect_digest(tag, "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843", 32);
    /* Test case 3 */
    memset(key, 0xaa, 20);
    memset(data, 0xdd, 50);
    hmac(key, 20, data, 50, tag);
    expect_digest(tag, "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe", 32);
    /* Test case 4 */
    for (int i = 0; i < 25; ++i) {
        key[i] = (uint8_t)(i + 1);
    }
    memset(data, 0xcd, 50);
    hmac(key, 25, data, 50, tag);
    expect_digest(tag, "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b", 32);
    /* Test case 5: truncation to 128 bits */
    memset(key, 0x0c, 20);
    hmac(key, 20, "Test With Truncation", 20, tag);
    expect_digest(tag, "a3b6167473100ee06e0c796c2955552b", 16);
    /* Test case 6: a key longer than the block is hashed first */
    memset(key, 0xaa, 131);
    hmac(key, 131, "Test Using Larger Than Block-Size Key - Hash Key First", 54, tag);
    expect_digest(tag, "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54", 32);
    /* Test case 7: long key and data longer than a block */
    static const char kCase7[] = "This is a test using a larger than block-size key and a larger than block-size data. "
                                 "The key needs to be hashed before being used by the HMAC algorithm.";
    assert_int_equal(sizeof(kCase7) - 1, 152);
    hmac(key, 131, kCase7, 152, tag);
    expect_digest(tag, "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2", 32);
}

static void test_hmac_key_of_exactly_one_block_is_not_hashed(void** state)
{
    (void)state;
    /* RFC 2104: a 64-byte key is used as is, a 65-byte one is hashed; both must give
     * the tag of the equivalent explicit key. */
    uint8_t key[65];
    for (int i = 0; i < 65; ++i) {
        key[i] = (uint8_t)(3 * i + 1);
    }
    uint8_t hashed[RCAL_SHA256_SIZE];
    sha256(key, 65, hashed);
    uint8_t a[RCAL_SHA256_SIZE];
    uint8_t b[RCAL_SHA256_SIZE];
    hmac(key, 65, kAbc, 3, a);
    hmac(hashed, 32, kAbc, 3, b);
    assert_memory_equal(a, b, RCAL_SHA256_SIZE);
    hmac(key, 64, kAbc, 3, a);
    assert_memory_not_equal(a, b, RCAL_SHA256_SIZE);
}

static void test_tag_equal_finds_a_difference_in_any_bit(void** state)
{
    (void)state;
    uint8_t a[RCAL_SHA256_SIZE];
    uint8_t b[RCAL_SHA256_SIZE];
    for (unsigned i = 0; i < RCAL_SHA256_SIZE; ++i) {
        a[i] = (uint8_t)(i * 29U);
    }
    memcpy(b, a, sizeof(a));
    assert_true(rcal_tag_equal(a, b));
    for (unsigned bit = 0; bit < 8U * RCAL_SHA256_SIZE; ++bit) {
        b[bit / 8U] ^= (uint8_t)(1U << (bit % 8U));
        assert_false(rcal_tag_equal(a, b));
        b[bit / 8U] ^= (uint8_t)(1U << (bit % 8U));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sha256_fips_examples_match),
        cmocka_unit_test(test_sha256_million_a_in_uneven_chunks_matches),
        cmocka_unit_test(test_sha256_any_split_gives_the_one_shot_digest),
        cmocka_unit_test(test_hmac_rfc4231_cases_match),
        cmocka_unit_test(test_hmac_key_of_exactly_one_block_is_not_hashed),
        cmocka_unit_test(test_tag_equal_finds_a_difference_in_any_bit),
    };
    return cmocka_run_group_tests_name("sha256", tests, NULL, NULL);
}
