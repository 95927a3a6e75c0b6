/* Proves the allocation guard works: firmware tests are linked with
 * -Wl,--wrap=malloc,... so this malloc must fail the test and the executable must
 * exit non-zero (the runner expects that of every test_*_fail). */
#include <stdlib.h>

#include "rcal_test.h"

static void test_malloc_in_firmware_test_fails(void** state)
{
    (void)state;
    /* volatile: gcc would otherwise drop the unused malloc/free pair. */
    void* volatile p = malloc(16);  // cppcheck-suppress unusedAllocatedMemory
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_malloc_in_firmware_test_fails),
    };
    return cmocka_run_group_tests_name("alloc_guard_fail", tests, NULL, NULL) == 1 ? 1 : 0;
}
