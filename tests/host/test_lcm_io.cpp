// The host's LCM layer against lcm-gen's own C++ bindings: fingerprints pinned, and
// over random messages the firmware decoder reads exactly what LCM's encoder wrote
// (re-encoding the decoded record gives the same bytes, byte for byte).
#include <cstring>
#include <vector>

#include "link/lcm_io.hpp"
#include "rcal/rcal.h"
#include "rcal_test_messages.h"
extern "C" {
#include "rcal_test_models.h"  // a C header without extern "C" of its own
}
#include "rcalmsg/calibration_t.hpp"
#include "rcalmsg/controller_status_t.hpp"
#include "rcalmsg/joint_command_t.hpp"
#include "rcalmsg/joint_target_t.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void put_chain(double link[9][12], const rcal_model_t& m)
{
    for (uint32_t i = 0; i < 9; ++i) {
        for (int k = 0; k < 12; ++k) {
            link[i][k] = i <= m.joint_count ? (k < 9 ? m.link[i].R[k] : m.link[i].p[k - 9]) : 0.0;
        }
    }
}

// The LCM struct of a decoded record (the inverse of the firmware's decoder).
rcalmsg::calibration_t from_params(const rcal_params_t& params, const uint8_t* tag)
{
    const rcal_calibration_t& p = params.calibration;
    rcalmsg::calibration_t c{};
    c.version = RCAL_PARAMS_VERSION;
    c.utime = params.utime;
    c.sequence = static_cast<int64_t>(p.sequence);
    std::memcpy(&c.model_hash, &p.model_hash, sizeof(c.model_hash));
    c.joint_count = static_cast<int8_t>(p.nominal.joint_count);
    for (uint32_t i = 0; i < 8; ++i) {
        c.joint_type[i] = static_cast<int8_t>(p.nominal.joint_type[i]);
        c.max_correction[i] = p.max_correction[i];
        c.joint_min[i] = p.joint_min[i];
        c.joint_max[i] = p.joint_max[i];
    }
    c.task_dim = static_cast<int8_t>(p.task_dim);
    put_chain(c.nominal_link, p.nominal);
    put_chain(c.calibrated_link, p.calibrated);
    c.max_link_translation_m = params.max_link_translation_m;
    c.max_link_rotation_rad = params.max_link_rotation_rad;
    std::memcpy(c.auth_tag, tag, sizeof(c.auth_tag));
    return c;
}

std::vector<uint8_t> lcm_encode(const rcalmsg::calibration_t& c)
{
    std::vector<uint8_t> bytes(static_cast<size_t>(c.getEncodedSize()));
    assert_int_equal(c.encode(bytes.data(), 0, static_cast<int>(bytes.size())), bytes.size());
    return bytes;
}

void test_lcm_fingerprints_are_pinned(void**)
{
    const rcal::LcmFingerprints f = rcal::lcm_fingerprints();
    assert_true(f.calibration == UINT64_C(0xd6057012c01f5154));
    assert_true(f.controller_status == UINT64_C(0xf950145a08c27027));
    assert_true(f.joint_command == UINT64_C(0x4cc8291b9433a8fa));
    assert_true(f.joint_target == UINT64_C(0xb6e89ea3ac9a76ea));
    assert_true(f.calibration == RCAL_PARAMS_FINGERPRINT);
    assert_int_equal(rcalmsg::calibration_t().getEncodedSize(), RCAL_PARAMS_SIZE);
}

void test_lcm_random_messages_round_trip_byte_for_byte(void**)
{
    rcal_hmac_key_t key;
    rcal_test_key(&key);
    uint64_t rng = 11;
    static rcal_model_t nominal;
    static rcal_model_t calibrated;
    static rcal_params_t out;
    for (int trial = 0; trial < 300; ++trial) {
        const auto n = static_cast<uint32_t>(1 + trial % 8);
        rcal_test_random_model(&nominal, &rng, n);
        rcal_test_perturb_model(&calibrated, &nominal, &rng, 0.05, 0.01);
        rcalmsg::calibration_t c{};
        c.version = RCAL_PARAMS_VERSION;
        c.utime = static_cast<int64_t>(rcal_test_uniform(&rng, -9e18, 9e18));
        c.sequence = static_cast<int64_t>(rcal_test_uniform(&rng, 1.0, 9e18));
        c.model_hash = static_cast<int64_t>(rcal_test_uniform(&rng, -9e18, 9e18));
        c.joint_count = static_cast<int8_t>(n);
        for (uint32_t i = 0; i < n; ++i) {
            c.joint_type[i] = static_cast<int8_t>(nominal.joint_type[i]);
            c.max_correction[i] = rcal_test_uniform(&rng, 1e-9, 10.0);
            c.joint_min[i] = rcal_test_uniform(&rng, -10.0, 0.0);
            c.joint_max[i] = rcal_test_uniform(&rng, 0.0, 10.0);
        }
        const int8_t dims[3] = {3, 5, 6};
        c.task_dim = dims[trial % 3];
        put_chain(c.nominal_link, nominal);
        put_chain(c.calibrated_link, calibrated);
        c.max_link_translation_m = rcal_test_uniform(&rng, 1e-9, 10.0);
        c.max_link_rotation_rad = rcal_test_uniform(&rng, 1e-9, 10.0);
        std::vector<uint8_t> bytes = lcm_encode(c);
        assert_int_equal(rcal_params_sign(&key, bytes.data(), bytes.size()), RCAL_OK);
        uint64_t hash;
        std::memcpy(&hash, &c.model_hash, sizeof(hash));
        assert_int_equal(rcal_params_verify(&key, hash, c.sequence - 1, bytes.data(), bytes.size(), &out), RCAL_OK);
        const std::vector<uint8_t> again = lcm_encode(from_params(out, &bytes[RCAL_PARAMS_TAG_OFFSET]));
        assert_int_equal(again.size(), bytes.size());
        assert_memory_equal(again.data(), bytes.data(), bytes.size());
        // and the host's own translation (lcm_io) is lossless both ways
        std::array<uint8_t, 32> tag{};
        const rcal_params_t m = rcal::decode_calibration(bytes, nullptr, &tag);
        assert_true(m.calibration.model_hash == hash);
        assert_memory_equal(&m, &out, sizeof(m));  // LCM's decoder reads what the firmware's does
        // Field by field, by the one set of names the message, the firmware's decoder
        // (out) and the host's (m) share: the 64-bit identity and the link bounds.
        const rcal_params_t* const decoded[2] = {&out, &m};
        for (const rcal_params_t* d : decoded) {
            assert_true(d->calibration.sequence == static_cast<uint64_t>(c.sequence));
            assert_true(d->calibration.model_hash == hash);
            assert_true(d->calibration.task_dim == static_cast<uint32_t>(c.task_dim));
            assert_true(d->utime == c.utime);
            assert_true(static_cast<double>(d->max_link_translation_m) == c.max_link_translation_m);
            assert_true(static_cast<double>(d->max_link_rotation_rad) == c.max_link_rotation_rad);
            for (uint32_t i = 0; i < n; ++i) {
                assert_true(static_cast<double>(d->calibration.max_correction[i]) == c.max_correction[i]);
            }
        }
        std::vector<uint8_t> host = rcal::encode_calibration(m);
        std::memcpy(&host[RCAL_PARAMS_TAG_OFFSET], tag.data(), tag.size());
        assert_memory_equal(host.data(), bytes.data(), bytes.size());
    }
}

void test_lcm_decode_refuses_other_bytes(void**)
{
    std::vector<uint8_t> bytes = rcal::encode_calibration(rcal_params_t{});
    bytes.pop_back();
    bool threw = false;
    try {
        (void)rcal::decode_calibration(bytes);
    } catch (const std::exception&) {
        threw = true;
    }
    assert_true(threw);
    rcal_params_t m{};
    m.calibration.nominal.joint_count = 200;
    threw = false;
    try {
        (void)rcal::encode_calibration(m);
    } catch (const std::exception& e) {
        threw = std::strstr(e.what(), "int8") != nullptr;
    }
    assert_true(threw);
}

// The controller's messages: the host encoders write what lcm-gen's decoder reads,
// field by field, and the host decoders read it back; other bytes are refused.
void test_lcm_controller_messages_round_trip(void**)
{
    rcal::ControllerStatus s;
    s.utime = 1797152400123456;
    s.active_sequence = 1797152400000000;
    s.model_hash = UINT64_C(0xF00DFACE12345678);
    s.accepted = 3;
    for (size_t i = 0; i < 8; ++i) {
        s.rejected[i] = static_cast<int64_t>(10 * i + 1);
    }
    s.last_error = RCAL_E_MSG_AUTH;
    s.ticks = 123456;
    s.period_mean_us = 1000.25;
    s.jitter_p99_us = 12.5;
    s.jitter_max_us = 99.75;
    s.missed_deadlines = 2;
    s.correction_mean_us = 1.5;
    s.correction_max_us = 7.25;
    s.active_since_utime = 1797152400002000;
    s.tool_error_mean_mm = 0.125;
    s.tool_error_max_mm = 0.5;
    s.correction_change_max = 3.25e-4;
    s.correction_change_limit = 5e-4;
    uint8_t buf[256];
    const size_t size = rcal::encode_status(s, buf, sizeof(buf));
    assert_int_equal(size, rcal::kControllerStatusSize);
    rcalmsg::controller_status_t c;
    assert_int_equal(c.decode(buf, 0, static_cast<int>(size)), static_cast<int>(size));
    assert_int_equal(c.version, 2);
    assert_true(c.correction_change_max == 3.25e-4 && c.correction_change_limit == 5e-4);
    assert_true(c.active_sequence == s.active_sequence);
    assert_true(static_cast<uint64_t>(c.model_hash) == s.model_hash);
    assert_int_equal(c.rejected[7], 71);
    assert_int_equal(c.last_error, RCAL_E_MSG_AUTH);
    assert_true(c.period_mean_us == 1000.25 && c.jitter_max_us == 99.75 && c.correction_max_us == 7.25);
    assert_true(c.active_since_utime == s.active_since_utime && c.tool_error_max_mm == 0.5);
    rcal::ControllerStatus back;
    assert_true(rcal::decode_status(buf, size, &back));
    assert_memory_equal(&back.rejected, &s.rejected, sizeof(s.rejected));
    assert_true(back.utime == s.utime && back.ticks == s.ticks && back.missed_deadlines == 2);
    assert_true(back.tool_error_mean_mm == 0.125 && back.jitter_p99_us == 12.5);
    assert_true(back.correction_change_max == 3.25e-4 && back.correction_change_limit == 5e-4);
    assert_false(rcal::decode_status(buf, size - 1, &back));
    assert_false(rcal::decode_status(nullptr, 0, &back));
    buf[3] ^= 1U;  // the fingerprint
    assert_false(rcal::decode_status(buf, size, &back));
    bool threw = false;
    try {
        (void)rcal::encode_status(s, buf, 100);
    } catch (const std::exception&) {
        threw = true;
    }
    assert_true(threw);

    rcal::JointCommand cmd;
    cmd.utime = 42;
    cmd.active_sequence = 7;
    cmd.joint_count = 6;
    for (size_t i = 0; i < 6; ++i) {
        cmd.q_target[i] = 0.1 * static_cast<double>(i);
        cmd.q_corrected[i] = 0.1 * static_cast<double>(i) + 1e-4;
    }
    cmd.status = RCAL_E_CLAMPED;
    assert_int_equal(rcal::encode_command(cmd, buf, sizeof(buf)), rcal::kJointCommandSize);
    rcalmsg::joint_command_t lc;
    assert_int_equal(lc.decode(buf, 0, static_cast<int>(rcal::kJointCommandSize)),
                     static_cast<int>(rcal::kJointCommandSize));
    assert_int_equal(lc.joint_count, 6);
    assert_true(lc.q_corrected[5] == cmd.q_corrected[5] && lc.status == RCAL_E_CLAMPED);
    rcal::JointCommand cmd_back;
    assert_true(rcal::decode_command(buf, rcal::kJointCommandSize, &cmd_back));
    assert_memory_equal(cmd_back.q_target.data(), cmd.q_target.data(), sizeof(cmd.q_target));
    rcal::JointTarget not_a_target;
    assert_false(rcal::decode_target(buf, rcal::kJointCommandSize, &not_a_target));  // another type

    rcal::JointTarget t;
    t.utime = 9;
    t.joint_count = 5;
    t.q_target = {0.5, -0.5, 0.25, 1.0, -1.0, 0.0, 0.0, 0.0};
    assert_int_equal(rcal::encode_target(t, buf, sizeof(buf)), rcal::kJointTargetSize);
    rcalmsg::joint_target_t lt;
    assert_int_equal(lt.decode(buf, 0, static_cast<int>(rcal::kJointTargetSize)), static_cast<int>(rcal::kJointTargetSize));
    assert_true(lt.joint_count == 5 && lt.q_target[3] == 1.0);
    rcal::JointTarget t_back;
    assert_true(rcal::decode_target(buf, rcal::kJointTargetSize, &t_back));
    assert_true(t_back.utime == 9 && t_back.q_target[4] == -1.0);
    assert_false(rcal::decode_command(buf, rcal::kJointTargetSize, &cmd_back));
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lcm_fingerprints_are_pinned),
        cmocka_unit_test(test_lcm_random_messages_round_trip_byte_for_byte),
        cmocka_unit_test(test_lcm_decode_refuses_other_bytes),
        cmocka_unit_test(test_lcm_controller_messages_round_trip),
    };
    return cmocka_run_group_tests_name("lcm_io", tests, nullptr, nullptr);
}
