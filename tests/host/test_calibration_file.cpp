// The calibration file: write then read gives back the same numbers bit for bit, and
// bad files are rejected with file and line.
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "calibration/calibration_file.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kRobot = R"(name: rp
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [10, 20, 30], rpy: [1, 2, 3]}
joints:
  - {type: R, theta: 0, d: 100, a: 50, alpha: 90}
  - {type: P, theta: 0, d: 10, a: 0, alpha: 0}
tool: {xyz: [0, 0, 50], rpy: [0, 0, 0]}
measure: position
)";

rcal::Calibration sample()
{
    const rcal::Robot robot = rcal::parse_robot(kRobot, "rp.yaml");
    rcal::Calibration cal = rcal::calibration_for(robot, "ipopt");
    cal.approach = "modinc";
    cal.created = "2026-12-13T09:00:00Z";
    cal.parameters = {{"dq1", "rotation", 0.0123456789, 0.0004, "deg"}, {"da0", "translation", -0.25, 0.01, "mm"}};
    cal.calibrated.link[1].p[0] += 1e-4 / 3.0;
    return cal;
}

void test_calibration_round_trip_is_exact(void**)
{
    const rcal::Calibration a = sample();
    const rcal::Calibration b = rcal::parse_calibration(rcal::format_calibration(a), "x.yaml");
    assert_string_equal(b.robot.c_str(), "rp");
    assert_true(a.model_hash == b.model_hash);
    assert_string_equal(b.joints.c_str(), "RP");
    assert_int_equal(b.G, 3);
    assert_int_equal(b.parameters.size(), 2);
    RCAL_ASSERT_NEAR(b.parameters[0].value, 0.0123456789, 1e-18, 0);
    assert_memory_equal(&a.nominal, &b.nominal, sizeof(a.nominal));
    assert_memory_equal(&a.calibrated, &b.calibrated, sizeof(a.calibrated));
}

// A std the data could not give is written .nan (not 0, which would claim an exact
// value) and read back as NaN; a file without the optional robot_link0 (every file of
// format 1 before it existed) has none, one with it gives it back bit for bit.
void test_calibration_unknown_std_and_robot_link0_round_trip(void**)
{
    rcal::Calibration a = sample();
    a.parameters[1].std = std::numeric_limits<double>::quiet_NaN();
    std::string text = rcal::format_calibration(a);
    assert_true(text.find("std: .nan") != std::string::npos);
    assert_true(text.find("robot_link0") == std::string::npos);
    rcal::Calibration b = rcal::parse_calibration(text, "x.yaml");
    assert_true(std::isnan(b.parameters[1].std));
    RCAL_ASSERT_NEAR(b.parameters[0].std, 0.0004, 1e-18, 0);
    assert_false(b.robot_link0.has_value());

    a.robot_link0 = a.nominal.link[0];
    a.robot_link0->p[2] += 1.25;
    text = rcal::format_calibration(a);
    b = rcal::parse_calibration(text, "x.yaml");
    assert_true(b.robot_link0.has_value());
    assert_memory_equal(&*b.robot_link0, &*a.robot_link0, sizeof(rcal_transform_t));
}

// in_robot_frame of a calibration fitted in a registered frame G: both chains start
// at the robot's own link 0, every other link is untouched; without a registration
// (nominal link 0 already the robot's) nothing changes, bit for bit.
void test_calibration_in_robot_frame_puts_frame_0_at_the_robot_s(void**)
{
    rcal::Calibration cal = sample();
    cal.calibrated.link[0].p[1] += 2e-4;
    const Eigen::Isometry3d G_T_robot = Eigen::Translation3d(1.5, -0.7, 0.3) *
                                        Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized());
    const rcal_transform_t robot_link0 = cal.nominal.link[0];
    rcal::Calibration registered = cal;  // what a fit in the measurement frame G writes
    registered.nominal.link[0] = rcal::to_firmware(G_T_robot * rcal::from_firmware(cal.nominal.link[0]));
    registered.calibrated.link[0] = rcal::to_firmware(G_T_robot * rcal::from_firmware(cal.calibrated.link[0]));
    registered.robot_link0 = robot_link0;
    const rcal::Calibration back = rcal::in_robot_frame(registered);
    assert_false(back.robot_link0.has_value());
    assert_memory_equal(&back.nominal.link[0], &robot_link0, sizeof(robot_link0));
    assert_memory_equal(&back.calibrated.link[0], &robot_link0, sizeof(robot_link0));
    for (uint32_t i = 1; i <= cal.nominal.joint_count; ++i) {
        assert_memory_equal(&back.nominal.link[i], &cal.nominal.link[i], sizeof(rcal_transform_t));
        assert_memory_equal(&back.calibrated.link[i], &cal.calibrated.link[i], sizeof(rcal_transform_t));
    }
    const rcal::Calibration same = rcal::in_robot_frame(cal, robot_link0);
    assert_memory_equal(&same.calibrated, &cal.calibrated, sizeof(cal.calibrated));
    assert_memory_equal(&same.nominal, &cal.nominal, sizeof(cal.nominal));
}

void test_calibration_matches_only_its_robot(void**)
{
    const rcal::Calibration cal = sample();
    const rcal::Robot same = rcal::parse_robot(kRobot, "rp.yaml");
    rcal::check_calibration_matches(cal, same, "c.yaml");
    std::string other = kRobot;
    other.replace(other.find("a: 50"), 5, "a: 51");
    bool threw = false;
    try {
        rcal::check_calibration_matches(cal, rcal::parse_robot(other, "other.yaml"), "c.yaml");
    } catch (const rcal::InputError& e) {
        threw = std::strstr(e.what(), "model hash") != nullptr;
    }
    assert_true(threw);
}

void expect_error(const std::string& from, const std::string& to, const std::string& what)
{
    std::string text = rcal::format_calibration(sample());
    const size_t at = text.find(from);
    assert_true(at != std::string::npos);
    text.replace(at, from.size(), to);
    try {
        (void)rcal::parse_calibration(text, "bad.yaml");
    } catch (const rcal::InputError& e) {
        if (std::strstr(e.what(), what.c_str()) == nullptr || std::strncmp(e.what(), "bad.yaml:", 9) != 0) {
            fail_msg("message '%s' lacks '%s'", e.what(), what.c_str());
        }
        return;
    }
    fail_msg("accepted a file that should fail with '%s'", what.c_str());
}

void test_calibration_bad_files_are_rejected(void**)
{
    expect_error("format: 1", "format: 2", "not supported");
    expect_error("G: 3", "G: 4", "G must be 3, 5 or 6");
    expect_error("joints: RP", "joints: RX", "joints must be");
    expect_error("joints: RP", "joints: RPR", "must have 4 transforms");
    expect_error("solver: ipopt", "solver: ipopt\nextra: 1", "unknown key 'extra'");
    expect_error("kind: rotation", "kind: spin", "kind must be rotation or translation");
    expect_error("value: 0.0123456789", "value: .nan", "must be finite");
    expect_error("value: 0.0123456789", "value: 0x10", "must be a number (plain decimal), not '0x10'");
    expect_error("std: 0.0004", "std: -1", "must be >= 0 (or .nan: unknown)");
    expect_error("std: 0.0004", "std: .inf", "must be finite");
    expect_error("chain:\n", "chain:\n  robot_link0: {R: [2, 0, 0, 0, 1, 0, 0, 0, 1], p: [0, 0, 0]}\n",
                 "robot_link0 is not a valid transform");
    // A scaled rotation is no rotation: the chain check catches it.
    expect_error("{R: [1, 0, 0", "{R: [1.5, 0, 0", "not a valid chain");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_calibration_round_trip_is_exact),
        cmocka_unit_test(test_calibration_matches_only_its_robot),
        cmocka_unit_test(test_calibration_unknown_std_and_robot_link0_round_trip),
        cmocka_unit_test(test_calibration_in_robot_frame_puts_frame_0_at_the_robot_s),
        cmocka_unit_test(test_calibration_bad_files_are_rejected),
    };
    return cmocka_run_group_tests_name("calibration_file", tests, nullptr, nullptr);
}
