/* Linked into every firmware test with -Wl,--wrap=malloc,... : any allocation reached
 * from code in the test executable fails the running test. cmocka's own allocations
 * happen inside its shared library and are not redirected. */
#include <stddef.h>

#include "rcal_test.h"

void* __wrap_malloc(size_t size);
void* __wrap_calloc(size_t count, size_t size);
void* __wrap_realloc(void* ptr, size_t size);
void __wrap_free(void* ptr);

void* __wrap_malloc(const size_t size)
{
    fail_msg("firmware test allocated %zu bytes with malloc", size);
    return NULL;
}

void* __wrap_calloc(const size_t count, const size_t size)
{
    fail_msg("firmware test allocated %zu x %zu bytes with calloc", count, size);
    return NULL;
}

void* __wrap_realloc(void* const ptr, const size_t size)
{
    (void)ptr;
    fail_msg("firmware test reallocated to %zu bytes", size);
    return NULL;
}

void __wrap_free(void* const ptr)
{
    (void)ptr;
    fail_msg("firmware test called free");
}
