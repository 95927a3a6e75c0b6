// rcal publish: the message built from a calibration file goes out over LCM (memq://,
// in-process: no packet leaves the machine), comes back, and the firmware decoder
// verifies its tag and finds the file's content; key files; the command's exit codes.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "link/key_file.hpp"
#include "link/lcm_io.hpp"
#include "link/publish.hpp"
#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kKeyHex = "# test key\n00112233445566778899aabbccddeeff\n0123456789ABCDEF 0123456789abcdef\n";

std::string tmp_dir()
{
    static std::string dir;
    if (dir.empty()) {
        char tmpl[] = "/tmp/rcal-test-publish.XXXXXX";
        assert_non_null(mkdtemp(tmpl));
        dir = tmpl;
    }
    return dir;
}

std::string write(const std::string& name, const std::string& text, const mode_t mode = 0600)
{
    const std::string path = tmp_dir() + "/" + name;
    std::ofstream(path) << text;
    ::chmod(path.c_str(), mode);
    return path;
}

// seed5 with a calibrated chain 0.2 mm and 0.01 deg off the nominal one.
rcal::Calibration sample()
{
    const rcal::Robot robot = rcal::load_robot("tests/data/robots/seed5.yaml");
    rcal::Calibration cal = rcal::calibration_for(robot, "simulate");
    cal.approach = "modinc";
    cal.created = "2026-12-13T09:00:00Z";
    for (uint32_t i = 0; i <= cal.calibrated.joint_count; ++i) {
        cal.calibrated.link[i].p[0] += 2e-4 * std::cos(i);
        // a small turn about z: R <- R * Rz(1.7e-4 rad)
        const double c = std::cos(1.7e-4);
        const double s = std::sin(1.7e-4);
        for (int r = 0; r < 3; ++r) {
            double* row = &cal.calibrated.link[i].R[3 * r];
            const double x = row[0];
            const double y = row[1];
            row[0] = c * x + s * y;
            row[1] = -s * x + c * y;
        }
    }
    return cal;
}

std::string sample_file()
{
    const std::string path = tmp_dir() + "/cal.yaml";
    rcal::save_calibration(path, sample());
    return path;
}

void expect_chain(const rcal_model_t& got, const rcal_model_t& want)
{
    assert_int_equal(got.joint_count, want.joint_count);
    for (uint32_t i = 0; i < want.joint_count; ++i) {
        assert_int_equal(got.joint_type[i], want.joint_type[i]);
    }
    for (uint32_t i = 0; i <= want.joint_count; ++i) {
        assert_memory_equal(got.link[i].R, want.link[i].R, sizeof(want.link[i].R));
        assert_memory_equal(got.link[i].p, want.link[i].p, sizeof(want.link[i].p));
    }
}

void test_publish_message_arrives_and_verifies_against_the_file(void**)
{
    const std::string file = sample_file();
    const rcal::Calibration cal = rcal::load_calibration(file);
    const std::vector<uint8_t> key = rcal::parse_key(kKeyHex, "key");
    const std::vector<uint8_t> sent =
        rcal::signed_calibration(rcal::calibration_message(cal, 4242, rcal::CorrectionBounds{}, file), key);

    rcal::LcmBus bus("memq://");
    std::vector<std::vector<uint8_t>> received;
    bus.subscribe(rcal::kCalibrationChannel, [&](const std::string& channel, const uint8_t* data, size_t size) {
        assert_string_equal(channel.c_str(), "RCAL_CALIBRATION");
        received.emplace_back(data, data + size);
    });
    bus.publish(rcal::kCalibrationChannel, sent);
    assert_true(bus.handle(1000));
    assert_int_equal(received.size(), 1);
    const std::vector<uint8_t>& bytes = received[0];
    assert_int_equal(bytes.size(), RCAL_PARAMS_SIZE);
    assert_memory_equal(bytes.data(), sent.data(), bytes.size());

    rcal_hmac_key_t k;
    rcal_hmac_key_init(&k, key.data(), key.size());
    static rcal_params_t out;
    assert_int_equal(rcal_params_verify(&k, cal.model_hash, 0, bytes.data(), bytes.size(), &out), RCAL_OK);
    const rcal_calibration_t& record = out.calibration;
    assert_int_equal(record.sequence, 4242);
    assert_true(record.model_hash == cal.model_hash);
    assert_int_equal(record.task_dim, 5);
    assert_int_equal(out.utime, INT64_C(1797152400) * 1000000);  // 2026-12-13T09:00:00Z
    expect_chain(record.nominal, cal.nominal);
    expect_chain(record.calibrated, cal.calibrated);
    RCAL_ASSERT_NEAR(out.max_link_translation_m, 0.05, 0, 0);
    RCAL_ASSERT_NEAR(out.max_link_rotation_rad, 5 * M_PI / 180, 1e-17, 0);
    for (uint32_t i = 0; i < 5; ++i) {
        RCAL_ASSERT_NEAR(record.max_correction[i], 5 * M_PI / 180, 1e-17, 0);
        // The robot's joint limits, from the calibration file, bit for bit.
        assert_true(record.joint_min[i] == cal.joint_min[i] && record.joint_max[i] == cal.joint_max[i]);
        assert_true(record.joint_min[i] < record.joint_max[i]);
    }
    // LCM's own decoder reads the same message.
    int32_t version = 0;
    std::array<uint8_t, 32> tag{};
    const rcal_params_t m = rcal::decode_calibration(bytes, &version, &tag);
    assert_int_equal(version, RCAL_PARAMS_VERSION);
    assert_int_equal(m.calibration.nominal.joint_count, 5);
    assert_memory_equal(tag.data(), &bytes[RCAL_PARAMS_TAG_OFFSET], 32);
    // ... the same record the firmware decoded, field for field.
    assert_memory_equal(&m, &out, sizeof(m));
    // Another key or another robot: rejected, with its own reason.
    const std::vector<uint8_t> other = rcal::parse_key("ff00112233445566778899aabbccddee", "other");
    rcal_hmac_key_init(&k, other.data(), other.size());
    assert_int_equal(rcal_params_verify(&k, cal.model_hash, 0, bytes.data(), bytes.size(), &out), RCAL_E_MSG_AUTH);
    rcal_hmac_key_init(&k, key.data(), key.size());
    assert_int_equal(rcal_params_verify(&k, cal.model_hash + 1, 0, bytes.data(), bytes.size(), &out),
                     RCAL_E_MISMATCH);
}

void test_publish_link_deviation_and_bounds(void**)
{
    rcal::Calibration cal = sample();
    const rcal::LinkDeviation d = rcal::link_deviation(cal.nominal, cal.calibrated);
    RCAL_ASSERT_NEAR(d.translation_m, 2e-4, 1e-15, 0);
    assert_int_equal(d.translation_link, 0);
    RCAL_ASSERT_NEAR(d.rotation_rad, 1.7e-4, 1e-12, 0);
    // A calibration that moves a joint axis by 10 cm is refused before it is sent.
    cal.calibrated.link[3].p[2] += 0.1;
    try {
        (void)rcal::calibration_message(cal, 1, rcal::CorrectionBounds{}, "c.yaml");
        fail_msg("accepted a 10 cm link change");
    } catch (const rcal::InputError& e) {
        assert_non_null(std::strstr(e.what(), "moves link 3 by 100"));
    }
    rcal::CorrectionBounds wide;
    wide.max_link_translation_m = 0.2;
    (void)rcal::calibration_message(cal, 1, wide, "c.yaml");
    wide.max_link_rotation_rad = 1e-4;
    try {
        (void)rcal::calibration_message(cal, 1, wide, "c.yaml");
        fail_msg("accepted a rotation above the bound");
    } catch (const rcal::InputError& e) {
        assert_non_null(std::strstr(e.what(), "turns link"));
    }
}

// What rcal publish sends, a controller bound by the message's own bounds accepts:
// bounds just around the calibration's largest link translation and rotation, where
// the publisher's figures (link_deviation) and the firmware's test (squared length,
// cosine of the angle) round differently. The verdict is the firmware's on both ends.
void test_publish_sends_only_what_a_controller_accepts(void**)
{
    const rcal::Calibration cal = sample();
    const rcal::LinkDeviation d = rcal::link_deviation(cal.nominal, cal.calibrated);
    const std::vector<uint8_t> key = rcal::parse_key(kKeyHex, "k.key");
    rcal_hmac_key_t k;
    rcal_hmac_key_init(&k, key.data(), key.size());
    // The controller's own limits are wide: the message's bounds decide.
    rcal_calibration_limits_t wide;
    wide.max_link_translation_m = 1.0;
    wide.max_link_rotation_rad = 1.0;
    wide.max_correction_revolute = 1.0;
    wide.max_correction_prismatic = 1.0;
    int sent = 0;
    int refused = 0;
    for (const double f : {1.0 - 1e-6, 1.0 - 1e-12, 1.0, 1.0 + 1e-12, 1.0 + 1e-6}) {
        for (const bool translation : {true, false}) {
            rcal::CorrectionBounds b;
            if (translation) {
                b.max_link_translation_m = d.translation_m * f;
            } else {
                b.max_link_rotation_rad = d.rotation_rad * f;
            }
            std::vector<uint8_t> bytes;
            try {
                bytes = rcal::signed_calibration(rcal::calibration_message(cal, 7, b, "c.yaml"), key);
            } catch (const rcal::InputError& e) {
                ++refused;
                assert_true(f <= 1.0 + 1e-12);
                assert_non_null(std::strstr(e.what(), translation ? "moves link 0 by" : "turns link"));
                continue;
            }
            ++sent;
            static rcal_slot_t slot;
            static rcal_link_t link;
            assert_int_equal(rcal_slot_init(&slot, &cal.nominal, cal.model_hash, &wide), RCAL_OK);
            rcal_link_init(&link, &slot, &k, nullptr, nullptr);
            assert_int_equal(rcal_link_receive(&link, bytes.data(), bytes.size()), RCAL_OK);
        }
    }
    // Well inside and well outside the bound the answer is clear.
    assert_true(sent >= 2 && refused >= 2);
}

void test_publish_utc_times_parse(void**)
{
    int64_t t = 0;
    assert_true(rcal::parse_utc_time("1970-01-01T00:00:00Z", &t));
    assert_int_equal(t, 0);
    assert_true(rcal::parse_utc_time("2026-12-13T09:00:00.25Z", &t));
    assert_int_equal(t, INT64_C(1797152400250000));
    assert_false(rcal::parse_utc_time("2026-12-13 09:00:00", &t));
    assert_false(rcal::parse_utc_time("2026-12-13T09:00:00Zjunk", &t));
    assert_false(rcal::parse_utc_time("2026-13-13T09:00:00Z", &t));
    assert_true(rcal::default_sequence() > INT64_C(1700000000) * 1000000);
}

void expect_key_error(const std::string& text, const char* what)
{
    try {
        (void)rcal::parse_key(text, "k.key");
        fail_msg("accepted the key '%s'", text.c_str());
    } catch (const rcal::InputError& e) {
        if (std::strstr(e.what(), what) == nullptr || std::strncmp(e.what(), "k.key", 5) != 0) {
            fail_msg("message '%s' lacks '%s'", e.what(), what);
        }
    }
}

void test_publish_key_files(void**)
{
    const std::vector<uint8_t> key = rcal::parse_key(kKeyHex, "k.key");
    assert_int_equal(key.size(), 32);
    assert_int_equal(key[0], 0x00);
    assert_int_equal(key[15], 0xff);
    assert_int_equal(key[16], 0x01);
    assert_int_equal(key[23], 0xef);
    expect_key_error("", "empty");
    expect_key_error("# only a comment\n\n  \n", "empty");
    expect_key_error("0011223344556677889", "odd number");
    expect_key_error("00112233445566778899aabbccddeeff\n00x1", "hex digits only");
    expect_key_error("00112233445566778899aabbccddee", "15 bytes");
    expect_key_error(std::string(130, 'a'), "65 bytes");
    expect_key_error("00112233445566778899aabbccddeeff # trailing", "hex digits only");
    try {
        (void)rcal::parse_key("00112233445566778899aabbccddeeff\nzz", "k.key");
    } catch (const rcal::InputError& e) {
        assert_non_null(std::strstr(e.what(), "k.key:2:"));
    }
    const std::string open = write("open.key", kKeyHex, 0644);
    const std::string closed = write("closed.key", kKeyHex, 0600);
    assert_true(rcal::key_file_is_exposed(open));
    assert_false(rcal::key_file_is_exposed(closed));
    assert_int_equal(rcal::load_key_file(closed).size(), 32);
}

// Runs build/bin/rcal with env and args; returns the exit code, fills out and err.
int run_rcal(const std::string& env, const std::string& args, std::string* out, std::string* err)
{
    const std::string o = tmp_dir() + "/stdout";
    const std::string e = tmp_dir() + "/stderr";
    // LCM_DEFAULT_URL=memq:// first, so that no test can reach the network even if
    // an option is dropped: memq is LCM's in-process provider.
    const std::string cmd = "env -u RCAL_KEY_FILE LCM_DEFAULT_URL=memq:// " + env + " build/bin/rcal publish " + args +
                            " >" + o + " 2>" + e;
    const int status = std::system(cmd.c_str());
    *out = rcal::read_file(o);
    *err = rcal::read_file(e);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_exit(const std::string& env, const std::string& args, const int code, const char* in_output)
{
    std::string out;
    std::string err;
    const int got = run_rcal(env, args, &out, &err);
    if (got != code || (std::strstr(out.c_str(), in_output) == nullptr && std::strstr(err.c_str(), in_output) == nullptr)) {
        fail_msg("rcal publish %s: exit %d (want %d), stdout '%s', stderr '%s' (want '%s')", args.c_str(), got, code,
                 out.c_str(), err.c_str(), in_output);
    }
}

// An option's deprecated spelling (OptionSpec::alias_of) is read as the option itself.
void test_publish_deprecated_option_is_an_alias(void**)
{
    const std::vector<rcal::OptionSpec> specs = {
        {"max-correction", true, "bound"},
        {"max-joint-step", true, "deprecated spelling of --max-correction", {}, "max-correction"},
    };
    const rcal::Args old("publish", specs, {"--max-joint-step", "0.25"});
    assert_true(old.number("max-correction") == 0.25);
    assert_false(old.number("max-joint-step").has_value());
    const rcal::Args now("publish", specs, {"--max-correction=0.5"});
    assert_true(now.number("max-correction") == 0.5);
    bool threw = false;
    try {
        const rcal::Args both("publish", specs, {"--max-correction", "1", "--max-joint-step", "2"});
    } catch (const rcal::UsageError& e) {
        threw = std::strstr(e.what(), "'--max-correction' given twice") != nullptr;
    }
    assert_true(threw);
}

void test_publish_command_exit_codes(void**)
{
    const std::string cal = sample_file();
    const std::string key = write("good.key", kKeyHex);
    // LCM_DEFAULT_URL is honoured (proved with a URL that fails) before any run
    // relies on it for memq://.
    expect_exit("LCM_DEFAULT_URL=bogus://", cal + " --key " + key, 1, "cannot create LCM");
    expect_exit("", cal + " --key " + key + " --channel OTHER", 0, "on OTHER");
    expect_exit("", cal + " --lcm-url memq:// --key " + key, 0, "HMAC-SHA256 tagged");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --sequence 42", 0, "as sequence 42 on RCAL_CALIBRATION");
    expect_exit("RCAL_KEY_FILE=" + key, cal + " --lcm-url memq://", 0, "tagged");
    // bad input: exit 2
    expect_exit("", cal + " --lcm-url memq://", 2, "no key");
    expect_exit("", cal + " --lcm-url memq:// --key " + tmp_dir() + "/missing.key", 2, "missing.key");
    expect_exit("", cal + " --lcm-url memq:// --key " + write("empty.key", ""), 2, "the key is empty");
    expect_exit("", cal + " --lcm-url memq:// --key " + write("bad.key", "xyz"), 2, "hex digits only");
    expect_exit("", tmp_dir() + "/missing.yaml --lcm-url memq:// --key " + key, 2, "missing.yaml");
    expect_exit("", write("bad.yaml", "format: 1\n") + " --lcm-url memq:// --key " + key, 2, "bad.yaml");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --sequence 0", 2, "--sequence");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --max-link-translation 0.1", 2, "moves link");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --bogus", 2, "bogus");
    // --max-joint-step is the deprecated spelling of --max-correction: the same option
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --max-correction 0", 2, "must be positive");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --max-joint-step 0", 2, "must be positive");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --max-correction 1 --max-joint-step 1", 2,
                "'--max-correction' given twice");
    expect_exit("", cal + " --lcm-url memq:// --key " + key + " --max-joint-step 1", 0, "tagged");
    // LCM cannot be created from the option either: exit 1
    expect_exit("", cal + " --lcm-url bogus:// --key " + key, 1, "cannot create LCM");
    // a key file others can read works, with a warning
    expect_exit("", cal + " --lcm-url memq:// --key " + write("open.key", kKeyHex, 0644), 0, "readable by others");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_publish_message_arrives_and_verifies_against_the_file),
        cmocka_unit_test(test_publish_link_deviation_and_bounds),
        cmocka_unit_test(test_publish_sends_only_what_a_controller_accepts),
        cmocka_unit_test(test_publish_utc_times_parse),
        cmocka_unit_test(test_publish_deprecated_option_is_an_alias),
        cmocka_unit_test(test_publish_key_files),
        cmocka_unit_test(test_publish_command_exit_codes),
    };
    const int failed = cmocka_run_group_tests_name("publish", tests, nullptr, nullptr);
    std::system(("rm -rf " + tmp_dir()).c_str());
    return failed;
}
