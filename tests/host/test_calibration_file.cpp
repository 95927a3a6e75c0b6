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
    cal.joint_min = {-2.5, -0.1 / 3.0};
    cal.joint_max = {2.5, 0.2};
    return cal;
}

void test_calibration_round_trip_is_exact(void**)
{
    const rcal::Calibration a = sample();
    const rcal::Calibration b = rcal::parse_calibration(rcal::format_calibration(a), "x.yaml");
    assert_string_equal(b.robot.c_str(), "rp");
    assert_true(a.model_hash == b.model_hash);
    assert_string_equal(b.joints.c_str(), "RP");
    assert_int_equal(b.task_dim, 3);
    assert_int_equal(b.parameters.size(), 2);
    RCAL_ASSERT_NEAR(b.parameters[0].value, 0.0123456789, 1e-18, 0);
    assert_memory_equal(&a.nominal, &b.nominal, sizeof(a.nominal));
    assert_memory_equal(&a.calibrated, &b.calibrated, sizeof(a.calibrated));
    assert_true(b.joint_min == a.joint_min && b.joint_max == a.joint_max);
    assert_memory_equal(&a.registration, &b.registration, sizeof(a.registration));
}

// calibration_for takes the joint limits from the robot description, in SI: the
// description's own limits where it gives them, else its defaults.
void test_calibration_carries_the_description_s_joint_limits(void**)
{
    std::string text = kRobot;
    text.replace(text.find("alpha: 90}"), 10, "alpha: 90, limits: [-170, 120]}");
    const rcal::Robot robot = rcal::parse_robot(text, "rp.yaml");
    const rcal::Calibration cal = rcal::calibration_for(robot, "ipopt");
    assert_int_equal(cal.joint_min.size(), 2);
    RCAL_ASSERT_NEAR(cal.joint_min[0], -170.0 * M_PI / 180.0, 1e-15, 0);
    RCAL_ASSERT_NEAR(cal.joint_max[0], 120.0 * M_PI / 180.0, 1e-15, 0);
    assert_true(cal.joint_min[1] == robot.joints[1].lower && cal.joint_max[1] == robot.joints[1].upper);
    assert_true(cal.joint_min[1] < cal.joint_max[1]);
}

// A std the data could not give is written .nan (not 0, which would claim an exact
// value) and read back as NaN; a registration gives itself back bit for bit, and
// measurement_chain applies it to link 0 alone (identity: the chain itself, bit for bit).
void test_calibration_unknown_std_and_registration_round_trip(void**)
{
    rcal::Calibration a = sample();
    a.parameters[1].std = std::numeric_limits<double>::quiet_NaN();
    std::string text = rcal::format_calibration(a);
    assert_true(text.find("std: .nan") != std::string::npos);
    rcal::Calibration b = rcal::parse_calibration(text, "x.yaml");
    assert_true(std::isnan(b.parameters[1].std));
    RCAL_ASSERT_NEAR(b.parameters[0].std, 0.0004, 1e-18, 0);
    const rcal_model_t same = rcal::measurement_chain(b);
    assert_memory_equal(&same, &b.calibrated, sizeof(same));

    const Eigen::Isometry3d G_T_robot = Eigen::Translation3d(1.5, -0.7, 0.3) *
                                        Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized());
    a.registration = rcal::to_firmware(G_T_robot);
    b = rcal::parse_calibration(rcal::format_calibration(a), "x.yaml");
    assert_memory_equal(&b.registration, &a.registration, sizeof(rcal_transform_t));
    const rcal_model_t measured = rcal::measurement_chain(b);
    const Eigen::Isometry3d want = G_T_robot * rcal::from_firmware(a.calibrated.link[0]);
    assert_true((rcal::from_firmware(measured.link[0]).matrix() - want.matrix()).norm() < 1e-15);
    for (uint32_t i = 1; i <= a.calibrated.joint_count; ++i) {
        assert_memory_equal(&measured.link[i], &a.calibrated.link[i], sizeof(rcal_transform_t));
    }
}

// A file of format 1 (chains perhaps in the measurement frame, no joint limits) is
// refused naming the file, its line and the format, and what to do.
void test_calibration_format_1_is_refused_by_name(void**)
{
    const std::string text = "format: 1\nrobot: \"rp\"\nG: 3\nchain:\n  nominal: []\n";
    try {
        (void)rcal::parse_calibration(text, "old.yaml");
    } catch (const rcal::InputError& e) {
        assert_true(std::strncmp(e.what(), "old.yaml:1:", 11) == 0);
        assert_true(std::strstr(e.what(), "format 1 is no longer read") != nullptr);
        assert_true(std::strstr(e.what(), "fit again") != nullptr);
        return;
    }
    fail_msg("format 1 was accepted");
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
    expect_error("format: 2", "format: 3", "not supported (this rcal reads format 2)");
    expect_error("task_dim: 3", "task_dim: 4", "task_dim must be 3, 5 or 6");
    expect_error("joint_min: [-2.5, ", "joint_min: [2.5, ", "joint_min[0] must be below joint_max[0]");
    expect_error("joint_max: [2.5, ", "joint_max: [", "joint_max must be a list of 2 numbers");
    expect_error("joint_max: [2.5, ", "joint_max: [2.5, .inf, ", "joint_max must be a list of 2 numbers");
    expect_error("joint_max: [2.5, ", "joint_max: [.inf, ", "joint_max[0] must be finite");
    expect_error("joints: RP", "joints: RX", "joints must be");
    expect_error("joints: RP", "joints: RPR", "must have 4 transforms");
    expect_error("solver: ipopt", "solver: ipopt\nextra: 1", "unknown key 'extra'");
    expect_error("kind: rotation", "kind: spin", "kind must be rotation or translation");
    expect_error("value: 0.0123456789", "value: .nan", "must be finite");
    expect_error("value: 0.0123456789", "value: 0x10", "must be a number (plain decimal), not '0x10'");
    expect_error("std: 0.0004", "std: -1", "must be >= 0 (or .nan: unknown)");
    expect_error("std: 0.0004", "std: .inf", "must be finite");
    expect_error("registration: {R: [1, 0", "registration: {R: [2, 0", "registration is not a valid transform");
    expect_error("registration: {R: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [0, 0, 0]}", "", "missing key 'registration'");
    // A scaled rotation is no rotation: the chain check catches it.
    expect_error("{R: [1, 0, 0", "{R: [1.5, 0, 0", "not a valid chain");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_calibration_round_trip_is_exact),
        cmocka_unit_test(test_calibration_matches_only_its_robot),
        cmocka_unit_test(test_calibration_carries_the_description_s_joint_limits),
        cmocka_unit_test(test_calibration_unknown_std_and_registration_round_trip),
        cmocka_unit_test(test_calibration_format_1_is_refused_by_name),
        cmocka_unit_test(test_calibration_bad_files_are_rejected),
    };
    return cmocka_run_group_tests_name("calibration_file", tests, nullptr, nullptr);
}
