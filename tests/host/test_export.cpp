// `rcal export --urdf` (INTERFACE §3): the exported URDF, read back by rcal and by ROS's
// own parser (urdfdom, multiplied out here), gives the calibrated chain's poses for the
// same joint readings to 1e-9 m / 1e-9 rad, joint offsets included; everything else of
// the file is kept; a nominal calibration gives back the file's own origins; the
// registration is a fixed joint from a world link; a D&H robot gets a generated URDF.
// `--dh`: the D&H table with Hayati's beta, read back, gives the calibrated chain's
// poses to 1e-9 for every kind of chain, the real UR10's included.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_fk.hpp"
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

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const double tol,
                      const std::string& what = "")
{
    const double dp = (a.translation() - b.translation()).norm();
    const double dr = rcal::rotation_log(a.linear().transpose() * b.linear()).norm();
    if (!(dp <= tol && dr <= tol)) {
        fail_msg("%s: poses differ by %.3g m, %.3g rad", what.c_str(), dp, dr);
    }
}

// Joint readings uniform within the robot's limits.
Eigen::VectorXd random_q(const rcal::Robot& robot, rcal::Rng& rng)
{
    Eigen::VectorXd q(robot.joint_count());
    for (int i = 0; i < robot.joint_count(); ++i) {
        const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
        q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
    }
    return q;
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
        const Eigen::VectorXd q = random_q(robot, rng);
        const Eigen::Isometry3d want = rcal_test::chain_pose(cal.calibrated, q);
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
                     rcal_test::chain_pose(rcal::measurement_chain(fitted), q), 1e-9, "from world");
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

// --dh: the table read back, multiplied out by the tests' own D&H product of its
// numbers (rcal_test::dh_fk, Ry(beta) included), and by rcal, against the calibrated
// chain multiplied out here; the rows with beta are exactly the links whose
// calibrated axes are parallel to the next (Hayati, Eq. 16).
void check_dh_table(const rcal::Robot& robot, const rcal::Calibration& c, const std::string& table_file,
                    const std::vector<int>& hayati_rows)
{
    const rcal::Robot table = rcal::load_robot(table_file);
    assert_true(table.convention == rcal::Convention::DH);
    assert_int_equal(table.joint_count(), robot.joint_count());
    assert_true(table.joint_string() == robot.joint_string());
    const std::string text = rcal::read_file(table_file);
    size_t rows_with_beta = 0;
    for (size_t at = text.find("beta:"); at != std::string::npos; at = text.find("beta:", at + 1)) {
        ++rows_with_beta;
    }
    assert_int_equal(rows_with_beta, hayati_rows.size());
    for (const int row : hayati_rows) {
        if (table.joints[static_cast<size_t>(row)].beta == 0.0) {
            fail_msg("%s: row %d has no beta", table_file.c_str(), row + 1);
        }
    }
    const rcal_test::DhRobot numbers = rcal_test::dh_of(table);
    const rcal::Chain chain = rcal::nominal_chain(table);
    rcal::Rng rng(5);
    double moved = 0.0;
    for (int k = 0; k < 20; ++k) {
        const Eigen::VectorXd q = random_q(robot, rng);
        const Eigen::Isometry3d want = rcal_test::chain_pose(c.calibrated, q);
        expect_same_pose(rcal_test::isometry_of(rcal_test::dh_fk(numbers, q)), want, 1e-9,
                         table_file + " (D&H product)");
        expect_same_pose(chain.fk(q), want, 1e-9, table_file + " read by rcal");
        moved = std::max(moved, (rcal::nominal_chain(robot).fk(q).translation() - want.translation()).norm());
    }
    assert_true(moved > 1e-4);  // the calibration is not the nominal robot
}

void test_export_dh_table_of_every_chain(void**)
{
    struct Case {
        const char* robot;
        std::vector<int> hayati;  // 0-based rows whose axis is parallel to the next one
    };
    const Case cases[] = {
        {"puma560", {1}},           // axes 2 and 3
        {"ur5", {1, 2}},            // axes 2, 3 and 4
        {"ur10_dh", {1, 2}},        //
        {"ur10_urdf", {1, 2}},      // the same arm from its URDF
        {"stanford", {2}},          // the prismatic joint 3 and axis 4 (a PR link)
        {"panda_urdf", {}},         // axes every way, none consecutive parallel
        {"rpr_urdf", {}},           // a prismatic joint between two revolute ones
    };
    for (const Case& cs : cases) {
        const std::string robot_file = kRobots + cs.robot + ".yaml";
        const std::string cal = truth_of(robot_file, std::string("dh-") + cs.robot);
        const std::string out = dir + "/" + cs.robot + "-dh.yaml";
        const rcal_test::Run r = rcal_test::run_rcal("export " + robot_file + " " + cal + " --dh " + out);
        assert_int_equal(r.status, 0);
        check_dh_table(rcal::load_robot(robot_file), rcal::load_calibration(cal), out, cs.hayati);
        // The user is told which rows are Hayati's and how to fit the table again.
        std::string rows;
        for (const int row : cs.hayati) {
            rows += (rows.empty() ? "" : ", ") + std::to_string(row + 1);
        }
        const std::string note = "Hayati rows (beta; an axis parallel to the next joint's): " + rows + "\n";
        assert_true(cs.hayati.empty() ? r.out.find("Hayati") == std::string::npos
                                      : r.out.find(note) != std::string::npos &&
                                            r.out.find("--approach edh") != std::string::npos);
    }
}

// The real UR10 (tests/data/ur10-leica), fitted from its tracker data: the D&H table
// with beta is its calibrated chain, has the MCPC counts of a 6R arm in every
// approach, and fitted again from the same data reaches the same control error.
// (Not with modinc: at axes parallel to within a fraction of a degree, not exactly,
// its elimination keeps an ill-conditioned set, a table without beta alike.)
void test_export_dh_of_the_real_ur10(void**)
{
    const std::string ur10 = "tests/data/ur10-leica";
    const std::string robot = ur10 + "/robot.yaml";
    const std::string cal = dir + "/leica.cal.yaml";
    run_ok("fit " + robot + " " + ur10 + "/cal.csv -o " + cal);
    const std::string table = dir + "/leica-dh.yaml";
    run_ok("export " + robot + " " + cal + " --dh " + table);
    check_dh_table(rcal::load_robot(robot), rcal::load_calibration(cal), table, {1, 2});
    for (const char* approach : {"edh", "inc", "modinc"}) {
        const rcal_test::Run m = rcal_test::run_rcal("model " + table + " --approach " + approach + " --json");
        assert_int_equal(m.status, 0);
        assert_int_equal(nlohmann::json::parse(m.out)["N"].get<int>(), 4 * 6 + 6);
    }
    const auto control_mm = [&](const std::string& r, const std::string& c) {
        const rcal_test::Run e = rcal_test::run_rcal("eval " + r + " " + c + " " + ur10 + "/ctl.csv --json");
        assert_int_equal(e.status, 0);
        return nlohmann::json::parse(e.out)["position_mm"]["mean"].get<double>();
    };
    const double first = control_mm(robot, cal);
    const double as_is = control_mm(table, "nominal");
    std::printf("    UR10 on ctl.csv: fitted (%s) %.9f mm; its D&H table as it stands %.9f mm\n",
                rcal::load_calibration(cal).approach.c_str(), first, as_is);
    RCAL_ASSERT_NEAR(as_is, first, 1e-6, 0);
    // Fitted again from the table (ED&H: its Hayati links are Eq. 16's; Incremental).
    for (const char* approach : {"edh", "inc"}) {
        const std::string again = dir + "/leica-dh." + approach + ".cal.yaml";
        run_ok("fit " + table + " " + ur10 + "/cal.csv --approach " + approach + " -o " + again);
        const double second = control_mm(table, again);
        std::printf("    the table fitted again (%s): %.9f mm\n", approach, second);
        RCAL_ASSERT_NEAR(second, first, 1e-6, 0);
    }
}

// The robot's encoder noise goes over to the exported table (the same sensors).
void test_export_dh_keeps_the_encoder_noise(void**)
{
    const std::string robot_file = dir + "/stanford-noise.yaml";
    rcal::write_file_atomic(robot_file, rcal::read_file(kRobots + "stanford.yaml") +
                                            "encoder_noise: {revolute: 0.004, prismatic: 0.002}\n");
    const rcal::Robot robot = rcal::load_robot(robot_file);
    const std::string out = dir + "/stanford-noise-dh.yaml";
    run_ok("export " + robot_file + " " + truth_of(robot_file, "dh-noise") + " --dh " + out);
    const rcal::Robot table = rcal::load_robot(out);
    RCAL_ASSERT_NEAR(table.encoder_noise.revolute, 0.004 * M_PI / 180.0, 1e-18, 0);
    RCAL_ASSERT_NEAR(table.encoder_noise.prismatic, robot.encoder_noise.prismatic, 1e-18, 0);
    assert_true(robot.encoder_noise.prismatic > 0.0);
}

void test_export_bad_usage_exits_2_and_writes_nothing(void**)
{
    const std::string robot = kRobots + "ur10_urdf.yaml";
    const std::string other = truth_of(kRobots + "ur10_dh.yaml", "other");
    const std::string out = dir + "/never.urdf";
    assert_int_equal(rcal_test::run_rcal("export " + robot + " " + other + " --urdf " + out).status, 2);
    assert_int_equal(rcal_test::run_rcal("export " + robot + " " + other).status, 2);
    assert_int_equal(rcal_test::run_rcal("export " + robot + " " + other + " --urdf " + out + " --dh " + out).status, 2);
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
        cmocka_unit_test(test_export_dh_table_of_every_chain),
        cmocka_unit_test(test_export_dh_of_the_real_ur10),
        cmocka_unit_test(test_export_dh_keeps_the_encoder_noise),
        cmocka_unit_test(test_export_bad_usage_exits_2_and_writes_nothing),
    };
    return cmocka_run_group_tests_name("export", tests, setup, teardown);
}
