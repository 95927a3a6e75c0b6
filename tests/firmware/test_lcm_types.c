/* The LCM message types (shared/lcm/rcalmsg): each fingerprint pinned to a literal
 * and each encoded size, through lcm-gen's own C output. A failure here means a .lcm
 * file changed: that is a wire-format change, so bump the type's version, update
 * these literals and shared/CHANGELOG.md in the same commit (STYLE C9, C11). */
#include <string.h>

#include "rcal_test.h"
#include "rcalmsg_calibration_t.h"
#include "rcalmsg_controller_status_t.h"
#include "rcalmsg_joint_command_t.h"
#include "rcalmsg_joint_target_t.h"

static void test_lcm_fingerprints_are_pinned(void** state)
{
    (void)state;
    assert_true((uint64_t)__rcalmsg_calibration_t_get_hash() == UINT64_C(0xd6057012c01f5154));
    assert_true((uint64_t)__rcalmsg_controller_status_t_get_hash() == UINT64_C(0xf950145a08c27027));
    assert_true((uint64_t)__rcalmsg_joint_command_t_get_hash() == UINT64_C(0x4cc8291b9433a8fa));
    assert_true((uint64_t)__rcalmsg_joint_target_t_get_hash() == UINT64_C(0xb6e89ea3ac9a76ea));
}

static void test_lcm_encoded_sizes_are_fixed(void** state)
{
    (void)state;
    /* No strings or variable-length arrays: the size of a zero message is the size
     * of every message. */
    static rcalmsg_calibration_t cal;
    static rcalmsg_controller_status_t status;
    static rcalmsg_joint_command_t command;
    static rcalmsg_joint_target_t target;
    assert_int_equal(rcalmsg_calibration_t_encoded_size(&cal), 2014);
    assert_int_equal(rcalmsg_controller_status_t_encoded_size(&status), 208);
    assert_int_equal(rcalmsg_joint_command_t_encoded_size(&command), 161);
    assert_int_equal(rcalmsg_joint_target_t_encoded_size(&target), 85);
}

static void test_lcm_encoding_starts_with_the_fingerprint(void** state)
{
    (void)state;
    static rcalmsg_joint_target_t target;
    uint8_t buf[85];
    assert_int_equal(rcalmsg_joint_target_t_encode(buf, 0, (int)sizeof(buf), &target), 85);
    const uint8_t want[8] = {0xb6, 0xe8, 0x9e, 0xa3, 0xac, 0x9a, 0x76, 0xea};
    assert_memory_equal(buf, want, 8);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lcm_fingerprints_are_pinned),
        cmocka_unit_test(test_lcm_encoded_sizes_are_fixed),
        cmocka_unit_test(test_lcm_encoding_starts_with_the_fingerprint),
    };
    return cmocka_run_group_tests_name("lcm_types", tests, NULL, NULL);
}
