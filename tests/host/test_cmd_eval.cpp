// `rcal eval` end to end (INTERFACE §3-5), running build/bin/rcal on files written
// here: known errors come back as statistics, --json is one object, calibration files
// are checked against the robot, base: auto is registered, bad input exits 2.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "data/dataset.hpp"
#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal_test_cli.hpp"
#include "util/io.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kRobot = R"(name: arm3
units: {length: mm, angle: deg}
convention: dh
base: BASE
joints:
  - {type: R, theta: 0, d: 300, a: 50, alpha: 90}
  - {type: R, theta: 0, d: 0, a: 400, alpha: 0}
  - {type: P, theta: 0, d: 100, a: 0, alpha: 0}
tool: {xyz: [0, 0, 100], rpy: [0, 0, 0]}
measure: position
)";

using rcal_test::Run;
const std::string& dir = rcal_test::scratch_dir();

Run rcal(const std::string& args) { return rcal_test::run_rcal(args); }

std::string robot_text(const std::string& base)
{
    std::string s = kRobot;
    return s.replace(s.find("BASE"), 4, base);
}



// 20 poses of arm3 with measured points displaced by 1..20 um times `scale` from the
// host's own FK (not the firmware's) of the robot with the given base.
rcal::Dataset displaced_data(const rcal::Robot& robot, const Eigen::Isometry3d& world_T_base, const double scale)
{
    rcal::Robot truth = robot;
    truth.world_T_base = world_T_base;
    const rcal::Chain chain = rcal::nominal_chain(truth);
    rcal::Dataset d;
    d.G = 3;
    d.joint_count = 3;
    d.has_set = true;
    rcal::Rng rng(5);
    for (int k = 0; k < 20; ++k) {
        rcal::Pose p;
        p.q.resize(3);
        p.q << rng.uniform(-2, 2), rng.uniform(-1, 1), rng.uniform(0, 0.2);
        const Eigen::Vector3d dir3 = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
        p.position = chain.fk(Eigen::VectorXd(p.q)).translation() + scale * 1e-6 * (k + 1) * dir3;
        p.set = k < 15 ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
        d.poses.push_back(p);
    }
    return d;
}

int setup(void**) { return rcal_test::make_scratch_dir("eval"); }

int teardown(void**) { return rcal_test::remove_scratch_dir(); }

void test_cmd_eval_nominal_reports_the_known_errors(void**)
{
    const std::string robot_file = dir + "/arm3.yaml";
    rcal::write_file_atomic(robot_file, robot_text("{xyz: [10, 20, 30], rpy: [0, 0, 90]}"));
    const rcal::Robot robot = rcal::load_robot(robot_file);
    const std::string data_file = dir + "/d.csv";
    rcal::save_dataset(data_file, displaced_data(robot, robot.world_T_base, 1000.0), robot);  // 1..20 mm
    const Run text = rcal("eval " + robot_file + " nominal " + data_file);
    assert_int_equal(text.status, 0);
    assert_true(text.err.empty());
    assert_true(text.out.find("position (mm)") != std::string::npos);
    assert_true(text.out.find("10.500") != std::string::npos);  // mean of 1..20
    assert_true(text.out.find("calibration set") != std::string::npos);  // the set column's table
    const Run json = rcal("eval " + robot_file + " nominal " + data_file + " --json");
    assert_int_equal(json.status, 0);
    const nlohmann::json j = nlohmann::json::parse(json.out);  // the whole of stdout is one object
    assert_int_equal(j.at("poses").get<int>(), 20);
    RCAL_ASSERT_NEAR(j["position_mm"]["mean"].get<double>(), 10.5, 1e-7, 0);
    RCAL_ASSERT_NEAR(j["position_mm"]["max"].get<double>(), 20.0, 1e-7, 0);
    RCAL_ASSERT_NEAR(j["position_mm"]["std"].get<double>(), std::sqrt(35.0), 1e-7, 0);  // sample std of 1..20
    assert_false(j.contains("axis_deg"));
}

void test_cmd_eval_uses_the_calibrated_chain_and_checks_the_robot(void**)
{
    const std::string robot_file = dir + "/arm3.yaml";
    rcal::write_file_atomic(robot_file, robot_text("{xyz: [0, 0, 0], rpy: [0, 0, 0]}"));
    const rcal::Robot robot = rcal::load_robot(robot_file);
    // The "real" robot sits 2 mm off in x; a calibration that knows it.
    Eigen::Isometry3d real = Eigen::Isometry3d::Identity();
    real.translation() << 0.002, 0, 0;
    const std::string data_file = dir + "/d.csv";
    rcal::save_dataset(data_file, displaced_data(robot, real, 0.0), robot);
    rcal::Calibration cal;
    cal.robot = robot.name;
    cal.model_hash = rcal::model_hash(robot);
    cal.joints = robot.joint_string();
    cal.task_dim = 3;
    cal.joint_min.assign(robot.joints.size(), -3.0);
    cal.joint_max.assign(robot.joints.size(), 3.0);
    cal.approach = "modinc";
    cal.solver = "simulate";
    cal.created = "2026-01-01T00:00:00Z";
    cal.nominal = rcal::nominal_chain(robot).compile();
    rcal::Robot moved = robot;
    moved.world_T_base = real;
    cal.calibrated = rcal::nominal_chain(moved).compile();
    const std::string cal_file = dir + "/cal.yaml";
    rcal::save_calibration(cal_file, cal);
    Run r = rcal("eval " + robot_file + " " + cal_file + " " + data_file + " --json");
    assert_int_equal(r.status, 0);
    // 12 significant digits in the file: 1e-9 mm at 1 m.
    RCAL_ASSERT_NEAR(nlohmann::json::parse(r.out)["position_mm"]["max"].get<double>(), 0, 1e-8, 0);
    r = rcal("eval " + robot_file + " nominal " + data_file + " --json");
    RCAL_ASSERT_NEAR(nlohmann::json::parse(r.out)["position_mm"]["mean"].get<double>(), 2.0, 1e-9, 0);
    // The same calibration against another robot: exit 2, both named.
    const std::string other = dir + "/other.yaml";
    rcal::write_file_atomic(other, robot_text("{xyz: [0, 0, 1], rpy: [0, 0, 0]}"));
    r = rcal("eval " + other + " " + cal_file + " " + data_file);
    assert_int_equal(r.status, 2);
    assert_true(r.err.rfind("rcal: error: ", 0) == 0);
    assert_true(r.err.find("cal.yaml") != std::string::npos && r.err.find("other.yaml") != std::string::npos);
    assert_true(r.out.empty());
}

void test_cmd_eval_registers_an_auto_base(void**)
{
    const std::string robot_file = dir + "/auto.yaml";
    rcal::write_file_atomic(robot_file, robot_text("auto"));
    const rcal::Robot robot = rcal::load_robot(robot_file);
    Eigen::Isometry3d tracker = Eigen::Isometry3d::Identity();
    tracker.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    tracker.translation() << 1.2, -3.4, 0.5;
    const std::string data_file = dir + "/auto.csv";
    rcal::save_dataset(data_file, displaced_data(robot, tracker, 0.0), robot);
    const Run r = rcal("eval " + robot_file + " nominal " + data_file + " --json");
    assert_int_equal(r.status, 0);
    assert_true(r.err.find("base: auto") != std::string::npos);
    assert_true(r.err.find("15 tool points") != std::string::npos);  // the cal rows
    RCAL_ASSERT_NEAR(nlohmann::json::parse(r.out)["position_mm"]["max"].get<double>(), 0, 1e-6, 0);
}

void test_cmd_eval_bad_input_exits_2_naming_the_place(void**)
{
    const std::string robot_file = dir + "/arm3.yaml";
    rcal::write_file_atomic(robot_file, robot_text("{xyz: [0, 0, 0], rpy: [0, 0, 0]}"));
    const std::string bad = dir + "/bad.csv";
    rcal::write_file_atomic(bad, "q1,q2,q3,x,y,z\n1,2,3,4,5,6\n1,2,3,4,five,6\n");
    Run r = rcal("eval " + robot_file + " nominal " + bad);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("rcal: error: " + bad + ":3: column 'y': 'five' is not a number") != std::string::npos);
    rcal::write_file_atomic(bad, "q1,q2,q3,q4,x,y,z\n1,2,3,4,5,6,7\n");
    r = rcal("eval " + robot_file + " nominal " + bad);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("wrong joint count") != std::string::npos);
    r = rcal("eval " + robot_file + " nominal");
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("usage: rcal eval") != std::string::npos);
    r = rcal("eval --help");
    assert_int_equal(r.status, 0);
    assert_true(r.out.find("nominal") != std::string::npos);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cmd_eval_nominal_reports_the_known_errors),
        cmocka_unit_test(test_cmd_eval_uses_the_calibrated_chain_and_checks_the_robot),
        cmocka_unit_test(test_cmd_eval_registers_an_auto_base),
        cmocka_unit_test(test_cmd_eval_bad_input_exits_2_naming_the_place),
    };
    return cmocka_run_group_tests_name("cmd_eval", tests, setup, teardown);
}
