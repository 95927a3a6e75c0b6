// `rcal export --urdf` (INTERFACE §3): the exported URDF, read back by rcal and by ROS's
// own parser (urdfdom, multiplied out here), gives the calibrated chain's poses for the
// same joint readings to 1e-9 m / 1e-9 rad, joint offsets included; everything else of
// the file is kept; a nominal calibration gives back the file's own origins; the
// registration is a fixed joint from a world link; a D&H robot gets a generated URDF.
#include <cmath>
#include <cstdio>
#include <string>


#include "calibration/calibration_file.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_urdf.hpp"
#include "util/io.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const std::string kRobots = "tests/data/robots/";
const std::string& dir = rcal_test::scratch_dir();

int setup(void**) { return rcal_test::make_scratch_dir("export"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

void run_ok(const std::string& args)
{
    const rcal_test::Run r = rcal_test::run_rcal(args);
    if (r.status != 0) {
        fail_msg("rcal %s: exit %d: %s", args.c_str(), r.status, r.err.c_str());
    }
}

using rcal_test::urdfdom_fk;

// The calibrated chain's pose, L0 M1(q1) L1 ... Mn(qn) Ln, multiplied out here.
Eigen::Isometry3d chain_fk(const rcal_model_t& m, const Eigen::VectorXd& q)
{
    Eigen::Isometry3d T = rcal::from_firmware(m.link[0]);
    for (uint32_t i = 0; i < m.joint_count; ++i) {
        Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
        if (m.joint_type[i] == RCAL_JOINT_REVOLUTE) {
            M.linear() = Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
        } else {
            M.translation().z() = q[i];
        }
        T = T * M * rcal::from_firmware(m.link[i + 1]);
    }
    return T;
}

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const double tol,
                      const std::string& what = "")
{
    const double dp = (a.translation() - b.translation()).norm();
    const double dr = rcal::rotation_log(a.linear().transpose() * b.linear()).norm();
    if (!(dp <= tol && dr <= tol)) {
        fail_msg("%s: poses differ by %.3g m, %.3g rad", what.c_str(), dp, dr);
    }
}

// A robot YAML for the exported URDF, with the original's base (or auto) and tool.
std::string reimport(const std::string& urdf, const std::string& base_link, const std::string& tip_link,
                     const std::string& base, const std::string& tool, const std::string& units)
{
    const std::string path = dir + "/reimport.yaml";
    rcal::write_file_atomic(path, "name: back\nunits: " + units + "\nurdf: {file: " + urdf + ", base_link: " +
                                      base_link + ", tip_link: " + tip_link + "}\nbase: " + base + "\ntool: " + tool +
                                      "\nmeasure: pose\n");
    return path;
}

// The exported URDF against the calibration: rcal's reading and urdfdom's.
void check_export(const rcal::Robot& robot, const std::string& cal_file, const std::string& urdf,
                  const std::string& base_link, const std::string& tip_link, const std::string& base,
                  const std::string& tool)
{
    const rcal::Calibration cal = rcal::load_calibration(cal_file);
    const std::string units = "{length: " + robot.units.length + ", angle: " + robot.units.angle + "}";
    const rcal::Robot back = rcal::load_robot(reimport(urdf, base_link, tip_link, base, tool, units));
    const rcal::Chain chain = rcal::nominal_chain(back);
    rcal::Rng rng(11);
    double moved = 0.0;
    for (int k = 0; k < 12; ++k) {
        Eigen::VectorXd q(robot.joint_count());
        for (int i = 0; i < robot.joint_count(); ++i) {
            const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
        }
        const Eigen::Isometry3d want = chain_fk(cal.calibrated, q);
        expect_same_pose(chain.fk(q), want, 1e-9, urdf + " read by rcal");
        expect_same_pose(back.world_T_base * urdfdom_fk(urdf, base_link, tip_link, q) * back.flange_T_tool, want,
                         1e-9, urdf + " read by urdfdom");
        moved = std::max(moved, (rcal::nominal_chain(robot).fk(q).translation() - want.translation()).norm());
    }
    // The calibration is not the nominal robot (else the test would prove little).
    assert_true(moved > 1e-4);
}

std::string truth_of(const std::string& robot, const std::string& name)
{
    const std::string cal = dir + "/" + name + "-truth.yaml";
    run_ok("simulate " + robot + " -n 5 --seed 9 --error-length 1 --error-angle 0.1 -o " + dir + "/" + name +
           ".csv --truth-out " + cal);
    return cal;
}

void test_export_ur10_urdf_reproduces_the_calibrated_chain(void**)
{
    const std::string robot = kRobots + "ur10_urdf.yaml";
    const std::string cal = truth_of(robot, "ur10");
    const std::string out = dir + "/ur10-cal.urdf";
    run_ok("export " + robot + " " + cal + " --urdf " + out);
    check_export(rcal::load_robot(robot), cal, out, "base_link", "tool0", "{xyz: [0, 0, 0], rpy: [0, 0, 0]}",
                 "{xyz: [0, 0, 0], rpy: [0, 0, 0]}");
    // Everything else of the file is kept: comments, meshes, inertias, the transmission.
    const std::string text = rcal::read_file(out);
    for (const char* kept : {"the flange, then the tool frame", "package://ur_description/meshes/ur10/visual/base.dae",
                             "ixx=\"0.0314743\"", "transmission_interface/SimpleTransmission",
                             "effort=\"330\"", "<axis xyz=\"0 1 0\"/>"}) {
        if (text.find(kept) == std::string::npos) {
            fail_msg("the exported URDF lost '%s'", kept);
        }
    }
    const urdf::ModelInterfaceSharedPtr a = urdf::parseURDFFile(kRobots + "ur10.urdf");
    const urdf::ModelInterfaceSharedPtr b = urdf::parseURDFFile(out);
    assert_int_equal(a->joints_.size(), b->joints_.size());
    assert_int_equal(a->links_.size(), b->links_.size());
}

// With no errors, the exported origins are the file's own: the calibrated child frames
// are put where the nominal ones are, not where an error model's frames happen to be.
void test_export_nominal_gives_back_the_origins(void**)
{
    for (const char* approach : {"edh", "modinc"}) {
        const std::string robot = kRobots + "panda_urdf.yaml";
        const std::string cal = dir + "/panda-nominal.yaml";
        run_ok("simulate " + robot + " -n 5 --error-length 0 --error-angle 0 --approach " + approach + " -o " + dir +
               "/p.csv --truth-out " + cal);
        const std::string out = dir + "/panda-nominal.urdf";
        run_ok("export " + robot + " " + cal + " --urdf " + out);
        const urdf::ModelInterfaceSharedPtr a = urdf::parseURDFFile(kRobots + "panda.urdf");
        const urdf::ModelInterfaceSharedPtr b = urdf::parseURDFFile(out);
        for (const auto& kv : a->joints_) {
            expect_same_pose(rcal_test::from_urdf_pose(kv.second->parent_to_joint_origin_transform),
                             rcal_test::from_urdf_pose(b->getJoint(kv.first)->parent_to_joint_origin_transform), 1e-12);
        }
    }
}

// The Panda (axes every way, the fixed flange joint8 rewritten) and the prismatic
// chain fitted with base: auto, exported with its registration: from 'world' the URDF
// gives the calibrated chain in the measurement frame.
void test_export_panda_and_registered_prismatic_chain(void**)
{
    const std::string panda = kRobots + "panda_urdf.yaml";
    const std::string pcal = truth_of(panda, "panda");
    run_ok("export " + panda + " " + pcal + " --urdf " + dir + "/panda-cal.urdf");
    check_export(rcal::load_robot(panda), pcal, dir + "/panda-cal.urdf", "panda_link0", "panda_link8",
                 "{xyz: [0, 0, 0], rpy: [0, 0, 0]}", "{xyz: [0, 0, 0], rpy: [0, 0, 0]}");

    const std::string rpr = kRobots + "rpr_urdf.yaml";
    const std::string truth = truth_of(rpr, "rpr-truth");
    run_ok("simulate " + rpr + " -n 60 --seed 4 --truth-in " + truth + " --noise-position 0 -o " + dir + "/rpr.csv");
    const std::string cal = dir + "/rpr-cal.yaml";
    run_ok("fit " + rpr + " " + dir + "/rpr.csv -o " + cal);
    const std::string out = dir + "/rpr-cal.urdf";
    run_ok("export " + rpr + " " + cal + " --urdf " + out + " --with-registration");
    const std::string tool = "{xyz: [0, 0, 50], rpy: [0, 0, 0]}";
    check_export(rcal::load_robot(rpr), cal, out, "base", "flange", "auto", tool);
    const rcal::Calibration fitted = rcal::load_calibration(cal);
    assert_true(rcal::from_firmware(fitted.registration).translation().norm() > 1e-3);  // registered
    const rcal::Robot robot = rcal::load_robot(rpr);
    const Eigen::VectorXd q = Eigen::Vector3d(0.3, 0.4, -0.5);
    expect_same_pose(urdfdom_fk(out, "world", "flange", q) * robot.flange_T_tool,
                     chain_fk(rcal::measurement_chain(fitted), q), 1e-9, "from world");
}

// A D&H robot: a URDF generated from the calibrated chain.
void test_export_dh_robot_generates_a_urdf(void**)
{
    for (const char* name : {"ur10_dh", "stanford"}) {
        const std::string robot_file = kRobots + name + ".yaml";
        const rcal::Robot robot = rcal::load_robot(robot_file);
        const std::string cal = truth_of(robot_file, name);
        const std::string out = dir + "/" + name + ".urdf";
        run_ok("export " + robot_file + " " + cal + " --urdf " + out);
        const auto frame = [&](const Eigen::Isometry3d& T) {
            const Eigen::Vector3d p = T.translation() / robot.units.length_to_si;
            const Eigen::Vector3d r = rcal::matrix_to_rpy(T.linear()) / robot.units.angle_to_si;
            char buf[300];
            std::snprintf(buf, sizeof(buf), "{xyz: [%.17g, %.17g, %.17g], rpy: [%.17g, %.17g, %.17g]}", p.x(),
                          p.y(), p.z(), r.x(), r.y(), r.z());
            return std::string(buf);
        };
        check_export(robot, cal, out, "base_link", "flange", robot.base_auto ? "auto" : frame(robot.world_T_base),
                     frame(robot.flange_T_tool));
    }
}

// tip_link the child of the last movable joint: the calibrated tip is a new link.
void test_export_tip_without_fixed_joint_adds_one(void**)
{
    const std::string robot_file = dir + "/ur10_wrist.yaml";
    rcal::write_file_atomic(robot_file, "name: w\nunits: {length: mm, angle: deg}\nurdf: {file: " +
                                            std::string(getenv("PWD") ? getenv("PWD") : ".") + "/" + kRobots +
                                            "ur10.urdf, base_link: base_link, tip_link: wrist_3_link}\n"
                                            "base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
                                            "tool: {xyz: [0, 80, 0], rpy: [-90, 0, 0]}\nmeasure: pose\n");
    const std::string cal = truth_of(robot_file, "wrist");
    const std::string out = dir + "/wrist.urdf";
    const rcal_test::Run r = rcal_test::run_rcal("export " + robot_file + " " + cal + " --urdf " + out);
    assert_int_equal(r.status, 0);
    assert_true(r.out.find("rcal_tip") != std::string::npos);
    check_export(rcal::load_robot(robot_file), cal, out, "base_link", "rcal_tip", "{xyz: [0, 0, 0], rpy: [0, 0, 0]}",
                 "{xyz: [0, 80, 0], rpy: [-90, 0, 0]}");
}

void test_export_bad_usage_exits_2_and_writes_nothing(void**)
{
    const std::string robot = kRobots + "ur10_urdf.yaml";
    const std::string other = truth_of(kRobots + "ur10_dh.yaml", "other");
    const std::string out = dir + "/never.urdf";
    assert_int_equal(rcal_test::run_rcal("export " + robot + " " + other + " --urdf " + out).status, 2);
    assert_int_equal(rcal_test::run_rcal("export " + robot + " " + other).status, 2);
    assert_true(std::fopen(out.c_str(), "r") == nullptr);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_export_ur10_urdf_reproduces_the_calibrated_chain),
        cmocka_unit_test(test_export_nominal_gives_back_the_origins),
        cmocka_unit_test(test_export_panda_and_registered_prismatic_chain),
        cmocka_unit_test(test_export_dh_robot_generates_a_urdf),
        cmocka_unit_test(test_export_tip_without_fixed_joint_adds_one),
        cmocka_unit_test(test_export_bad_usage_exits_2_and_writes_nothing),
    };
    return cmocka_run_group_tests_name("export", tests, setup, teardown);
}
