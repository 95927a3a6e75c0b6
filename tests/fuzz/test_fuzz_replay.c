/* Replays every input in tests/data/fuzz/ (crashes the fuzzer once found, and edge
 * cases) through the fuzz harness's entry point, built without libFuzzer as a normal
 * test in every firmware variant. The harness aborts on a broken invariant. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_params.h"
#include "rcal_test.h"

#define FUZZ_DATA "tests/data/fuzz"

static void test_fuzz_regression_inputs_replay_cleanly(void** state)
{
    (void)state;
    static uint8_t input[1 << 16];
    DIR* const dir = opendir(FUZZ_DATA);
    assert_non_null(dir);
    int replayed = 0;
    const struct dirent* entry;
    while ((entry = readdir(dir)) != NULL) {
        if (entry->d_name[0] == '.' || strcmp(entry->d_name, "README.md") == 0) {
            continue;
        }
        char path[512];
        snprintf(path, sizeof(path), "%s/%s", FUZZ_DATA, entry->d_name);
        FILE* const f = fopen(path, "rb");
        assert_non_null(f);
        const size_t size = fread(input, 1, sizeof(input), f);
        assert_int_equal(ferror(f), 0);
        fclose(f);
        (void)LLVMFuzzerTestOneInput(input, size);
        ++replayed;
    }
    closedir(dir);
    print_message("replayed %d inputs from %s\n", replayed, FUZZ_DATA);
    assert_true(replayed > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fuzz_regression_inputs_replay_cleanly),
    };
    return cmocka_run_group_tests_name("fuzz_replay", tests, NULL, NULL);
}
