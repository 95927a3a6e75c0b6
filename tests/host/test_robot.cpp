// Robot description loader (INTERFACE §1): units, conventions, strict errors with
// file and line.
#include <cmath>
#include <string>

#include "model/robot.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kSeed5 = R"(name: seed5
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0,  d: 252, a: 0,   alpha: 90,  limits: [-170, 170]}
  - {type: R, theta: 90, d: 0,   a: 320, alpha: 0,   limits: [-90, 90]}
  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90,  limits: [-120, 120]}
  - {type: R, theta: 0,  d: 330, a: 0,   alpha: -90, limits: [-180, 180]}
  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90}
tool: {xyz: [0, 0, 161], rpy: [0, 0, 0]}
measure: axis
)";

// Replaces the first occurrence of `from` in the seed5 text.
std::string edit(const std::string& from, const std::string& to)
{
    std::string s = kSeed5;
    const size_t at = s.find(from);
    assert_true(at != std::string::npos);
    return s.replace(at, from.size(), to);
}

// Asserts that parsing fails with a message starting "test.yaml:LINE:" containing `what`.
void expect_error(const std::string& text, const int line, const std::string& what)
{
    try {
        (void)rcal::parse_robot(text, "test.yaml");
    } catch (const rcal::InputError& e) {
        const std::string msg = e.what();
        const std::string prefix = "test.yaml:" + std::to_string(line) + ":";
        if (msg.rfind(prefix, 0) != 0 || msg.find(what) == std::string::npos) {
            print_error("message '%s' lacks '%s' or '%s'\n", msg.c_str(), prefix.c_str(), what.c_str());
            fail();
        }
        return;
    }
    fail_msg("no error for a description that should fail with '%s'", what.c_str());
}

void test_robot_seed5_loads_in_si_units(void**)
{
    const rcal::Robot r = rcal::parse_robot(kSeed5, "seed5.yaml");
    assert_string_equal(r.name.c_str(), "seed5");
    assert_int_equal(r.joint_count(), 5);
    assert_int_equal(r.G(), 5);
    assert_string_equal(r.joint_string().c_str(), "RRRRR");
    RCAL_ASSERT_NEAR(r.joints[0].d, 0.252, 1e-15, 0);
    RCAL_ASSERT_NEAR(r.joints[0].alpha, M_PI / 2, 1e-15, 0);
    RCAL_ASSERT_NEAR(r.joints[1].theta, M_PI / 2, 1e-15, 0);
    RCAL_ASSERT_NEAR(r.joints[1].a, 0.320, 1e-15, 0);
    RCAL_ASSERT_NEAR(r.joints[1].lower, -M_PI / 2, 1e-15, 0);
    // Default limits of +-180 deg where none are given.
    RCAL_ASSERT_NEAR(r.joints[4].upper, M_PI, 1e-15, 0);
    RCAL_ASSERT_NEAR(r.flange_T_tool.translation().z(), 0.161, 1e-15, 0);
    assert_int_equal(r.joints[2].line, 8);
}

void test_robot_metres_radians_and_mdh_load(void**)
{
    const std::string text = R"(name: two
units: {length: m, angle: rad}
convention: mdh
base: {xyz: [1, 2, 3], rpy: [0.1, 0.2, 0.3]}
joints:
  - {type: P, theta: 0, d: 0.5, a: 0.25, alpha: 1.5707963267948966, limits: [0, 2]}
  - {type: R, theta: 0.5, d: 0, a: 0, alpha: 0}
tool: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}
measure: position
)";
    const rcal::Robot r = rcal::parse_robot(text, "two.yaml");
    assert_true(r.convention == rcal::Convention::MDH);
    assert_true(r.joints[0].type == rcal::JointType::Prismatic);
    RCAL_ASSERT_NEAR(r.joints[0].upper, 2.0, 0, 0);
    RCAL_ASSERT_NEAR(r.joints[0].d, 0.5, 0, 0);
    RCAL_ASSERT_NEAR(r.world_T_base.translation().y(), 2.0, 0, 0);
    // rpy is fixed-axis: R = Rz(yaw) Ry(pitch) Rx(roll); check one entry by hand:
    // R(2,0) = -sin(pitch).
    RCAL_ASSERT_NEAR(r.world_T_base.linear()(2, 0), -std::sin(0.2), 1e-15, 0);
    assert_int_equal(r.G(), 3);
}

void test_robot_base_auto_is_accepted(void**)
{
    const rcal::Robot r = rcal::parse_robot(edit("base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}", "base: auto"), "x");
    assert_true(r.base_auto);
}

void test_robot_bad_descriptions_name_line_and_field(void**)
{
    expect_error(edit("name: seed5", "name: seed5\ncolour: red"), 2, "unknown key 'colour'");
    expect_error(edit("measure: axis\n", ""), 1, "missing key 'measure'");
    expect_error(edit("d: 252", "d: abc"), 6, "joints[0].d must be a number");
    expect_error(edit("d: 252", "d: .nan"), 6, "must be finite");
    expect_error(edit("a: 320", "a: .inf"), 7, "must be finite");
    expect_error(edit("d: 252", "d: 0x10"), 6, "joints[0].d must be a number (plain decimal), not '0x10'");
    expect_error(edit("d: 252", "d: 252mm"), 6, "joints[0].d must be a number");
    expect_error(edit("d: 252", "d: 1e999"), 6, "must be finite");
    expect_error(edit("length: mm", "length: inch"), 2, "units.length must be mm or m");
    expect_error(edit("type: R, theta: 90", "type: Q, theta: 90"), 7, "type must be R or P");
    expect_error(edit("limits: [-90, 90]", "limits: [90, -90]"), 7, "lower must be below upper");
    expect_error(edit("limits: [-90, 90]", "limits: [-90]"), 7, "limits must be [lower, upper]");
    expect_error(edit("alpha: 90,  limits: [-170, 170]", "alpha: 90, alpha: 1"), 6, "repeated");
    expect_error(edit("convention: dh", "convention: craig"), 3, "convention must be dh or mdh");
    expect_error(edit("measure: axis", "measure: [axis]"), 12, "measure must be a text value");
    expect_error(edit("xyz: [0, 0, 161]", "xyz: [0, 161]"), 11, "tool.xyz must be a list of 3 numbers");
    expect_error(edit("base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}", "base: somewhere"), 4, "base must be");
    expect_error(edit("  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90}\n", "  - {type: R, theta: 0, d: 0}\n"),
                 10, "missing key 'a'");
    expect_error("name: [unclosed\n", 2, "not valid YAML");
    std::string nine = kSeed5;
    const std::string row = "  - {type: R, theta: 0,  d: 0,   a: 0,   alpha: 90}\n";
    for (int i = 0; i < 4; ++i) {
        nine.insert(nine.find("tool:"), row);
    }
    expect_error(nine, 6, "1 to 8 joints, this one has 9");
}

// Hayati's beta (Eq. 16) on a dh row: optional, in the file's angle unit; refused in
// mdh and when not a number, naming line and field; no beta and beta: 0 are the same
// robot (and hash), a beta is a different one.
void test_robot_hayati_beta(void**)
{
    const std::string with = edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: 0.5,");
    const rcal::Robot r = rcal::parse_robot(with, "beta.yaml");
    RCAL_ASSERT_NEAR(r.joints[1].beta, 0.5 * M_PI / 180.0, 1e-17, 0);
    assert_true(r.joints[0].beta == 0.0 && r.joints[2].beta == 0.0);
    const rcal::Robot plain = rcal::parse_robot(kSeed5, "a.yaml");
    const rcal::Robot zero = rcal::parse_robot(edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: 0,"), "z.yaml");
    assert_true(rcal::model_hash(plain) == rcal::model_hash(zero));
    assert_true(rcal::model_hash(plain) != rcal::model_hash(r));
    expect_error(edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: tilted,"), 7, "joints[1].beta must be a number");
    expect_error(edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: .inf,"), 7, "must be finite");
    std::string mdh = edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: 1,");
    mdh.replace(mdh.find("convention: dh"), 14, "convention: mdh");
    expect_error(mdh, 7, "joints[1].beta: Hayati's beta is a parameter of convention dh");
    expect_error(edit("a: 320, alpha: 0,", "a: 320, alpha: 0, beta: 1, beta: 2,"), 7, "key 'beta' repeated");
}

void test_robot_encoder_noise(void**)
{
    // seed5 is all revolute: one key, in the file's angle unit; not part of the hash.
    const std::string with = edit("measure: axis\n", "measure: axis\nencoder_noise: {revolute: 0.005}\n");
    const rcal::Robot r = rcal::parse_robot(with, "noise.yaml");
    RCAL_ASSERT_NEAR(r.encoder_noise.revolute, 0.005 * M_PI / 180.0, 1e-18, 0);
    assert_true(r.encoder_noise.prismatic == 0.0 && r.encoder_noise.given());
    assert_false(rcal::parse_robot(kSeed5, "plain.yaml").encoder_noise.given());
    assert_true(rcal::model_hash(r) == rcal::model_hash(rcal::parse_robot(kSeed5, "plain.yaml")));
    // A prismatic joint: both keys, the prismatic one in the length unit (mm -> m).
    std::string rp = edit("measure: axis\n", "measure: axis\nencoder_noise: {revolute: 0.01, prismatic: 0.02}\n");
    const std::string joint3 = "type: R, theta: 0,  d: 0,   a: 0,   alpha: 90,  limits: [-120, 120]";
    rp.replace(rp.find(joint3), joint3.size(), "type: P, theta: 0, d: 0, a: 0, alpha: 90, limits: [0, 300]");
    const rcal::Robot p = rcal::parse_robot(rp, "rp.yaml");
    RCAL_ASSERT_NEAR(p.encoder_noise.prismatic, 0.02e-3, 1e-18, 0);
    RCAL_ASSERT_NEAR(p.encoder_noise.revolute, 0.01 * M_PI / 180.0, 1e-18, 0);
    const auto noise = [](const std::string& value) {
        return edit("measure: axis\n", "measure: axis\nencoder_noise: " + value + "\n");
    };
    expect_error(noise("{revolute: 0}"), 13, "encoder_noise.revolute must be > 0");
    expect_error(noise("{revolute: -0.01}"), 13, "encoder_noise.revolute must be > 0");
    expect_error(noise("{revolute: fine}"), 13, "encoder_noise.revolute must be a number");
    expect_error(noise("{revolute: 0.01, prismatic: 0.01}"), 13, "unknown key 'prismatic'");
    expect_error(noise("{}"), 13, "missing key 'revolute'");
    expect_error(noise("0.01"), 13, "encoder_noise (one key per joint type of this robot) must be a mapping");
    std::string rp_missing = rp;
    rp_missing.replace(rp_missing.find(", prismatic: 0.02"), 17, "");
    expect_error(rp_missing, 13, "missing key 'prismatic'");
}

void test_robot_model_hash_is_stable_and_sensitive(void**)
{
    const rcal::Robot a = rcal::parse_robot(kSeed5, "a.yaml");
    const rcal::Robot b = rcal::parse_robot(std::string("# comment\n") + kSeed5, "b.yaml");
    assert_true(rcal::model_hash(a) == rcal::model_hash(b));
    const rcal::Robot c = rcal::parse_robot(edit("d: 330", "d: 330.001"), "c.yaml");
    assert_true(rcal::model_hash(a) != rcal::model_hash(c));
    assert_int_equal(rcal::model_hash_text(0x0123456789abcdefULL).size(), 18);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_robot_seed5_loads_in_si_units),
        cmocka_unit_test(test_robot_metres_radians_and_mdh_load),
        cmocka_unit_test(test_robot_base_auto_is_accepted),
        cmocka_unit_test(test_robot_bad_descriptions_name_line_and_field),
        cmocka_unit_test(test_robot_hayati_beta),
        cmocka_unit_test(test_robot_encoder_noise),
        cmocka_unit_test(test_robot_model_hash_is_stable_and_sensitive),
    };
    return cmocka_run_group_tests_name("robot", tests, nullptr, nullptr);
}
