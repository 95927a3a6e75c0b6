// A URDF as the chain of a robot description (INTERFACE §1, "urdf"). The truth is the
// URDF itself, read by ROS's own parser (urdfdom) and multiplied out here, origin then
// the joint's motion about its axis, for a UR10 (Universal Robots' published
// parameters), a Franka Panda (axes every way, a fixed flange) and a chain with a
// prismatic joint; the same arm as a D&H table gives the same kinematics, model counts
// and fitted control error; malformed files are refused naming file, line and element.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_kinematics.h"
#include "rcal_test_cli.hpp"
#include "rcal_test_urdf.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const std::string kRobots = "tests/data/robots/";
const std::string& dir = rcal_test::scratch_dir();

int setup(void**) { return rcal_test::make_scratch_dir("urdf"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

using rcal_test::urdfdom_fk;

Eigen::VectorXd random_q(const rcal::Robot& r, rcal::Rng& rng)
{
    Eigen::VectorXd q(r.joint_count());
    for (int i = 0; i < r.joint_count(); ++i) {
        const rcal::JointDesc& j = r.joints[static_cast<size_t>(i)];
        q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
    }
    return q;
}

void expect_same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const double tol)
{
    const double dp = (a.translation() - b.translation()).norm();
    const double dr = (a.linear() - b.linear()).norm();
    if (!(dp <= tol && dr <= tol)) {
        fail_msg("poses differ by %.3g m, %.3g (rotation)", dp, dr);
    }
}

// rcal's chain (the host's product and the firmware's compiled FK) against urdfdom's
// reading of the file, with the description's base and tool around it.
void check_against_urdfdom(const std::string& yaml)
{
    const rcal::Robot r = rcal::load_robot(kRobots + yaml);
    const rcal::Chain chain = rcal::nominal_chain(r);
    const rcal_model_t model = chain.compile();
    rcal_data_t data;
    rcal_data_init(&data, &model);
    rcal::Rng rng(0x5eed);
    for (int k = 0; k < 20; ++k) {
        const Eigen::VectorXd q = random_q(r, rng);
        const Eigen::Isometry3d truth =
            r.world_T_base * urdfdom_fk(r.urdf.path, r.urdf.base_link, r.urdf.tip_link, q) * r.flange_T_tool;
        expect_same_pose(chain.fk(q), truth, 1e-12);
        rcal_real_t qf[RCAL_MAX_JOINTS];
        for (int i = 0; i < r.joint_count(); ++i) {
            qf[i] = q[i];
        }
        assert_int_equal(rcal_compute_fk(&model, &data, qf), RCAL_OK);
        expect_same_pose(rcal::from_firmware(data.world_T_tool), truth, 1e-12);
    }
}

void test_urdf_ur10_fk_is_the_urdf(void**) { check_against_urdfdom("ur10_urdf.yaml"); }
void test_urdf_panda_fk_is_the_urdf(void**) { check_against_urdfdom("panda_urdf.yaml"); }
void test_urdf_prismatic_chain_fk_is_the_urdf(void**) { check_against_urdfdom("rpr_urdf.yaml"); }

void test_urdf_chain_reads_types_limits_and_fixed_joints(void**)
{
    const rcal::Robot rpr = rcal::load_robot(kRobots + "rpr_urdf.yaml");
    assert_string_equal(rpr.joint_string().c_str(), "RPR");
    assert_true(rpr.base_auto);
    assert_string_equal(rpr.joints[1].name.c_str(), "slide");
    RCAL_ASSERT_NEAR(rpr.joints[0].lower, -M_PI, 1e-15, 0);  // continuous: +-180 deg
    RCAL_ASSERT_NEAR(rpr.joints[0].upper, M_PI, 1e-15, 0);
    RCAL_ASSERT_NEAR(rpr.joints[1].lower, 0.1, 1e-15, 0);  // <limit>, SI
    RCAL_ASSERT_NEAR(rpr.joints[1].upper, 0.6, 1e-15, 0);
    RCAL_ASSERT_NEAR(rpr.joints[1].axis.norm(), 1.0, 1e-15, 0);
    RCAL_ASSERT_NEAR(rpr.joints[1].axis.z() / rpr.joints[1].axis.x(), 0.1, 1e-15, 0);
    RCAL_ASSERT_NEAR(rpr.last_T_tip.translation().z(), 0.08, 1e-15, 0);  // the fixed flange
    // The Panda to its flange: the fixed panda_joint8 folds into the tip; the fingers'
    // mimic joint is off the path and ignored.
    const rcal::Robot panda = rcal::load_robot(kRobots + "panda_urdf.yaml");
    assert_int_equal(panda.joint_count(), 7);
    RCAL_ASSERT_NEAR(panda.joints[3].upper, -0.0698, 1e-15, 0);
    // limits: in the YAML override the URDF's, in the file's units.
    const std::string text = rcal::read_file(kRobots + "rpr_urdf.yaml") + "limits: [[-90, 90], [200, 300], [-10, 10]]\n";
    const rcal::Robot lim = rcal::parse_robot(text, kRobots + "rpr_lim.yaml");
    RCAL_ASSERT_NEAR(lim.joints[0].upper, M_PI / 2, 1e-15, 0);
    RCAL_ASSERT_NEAR(lim.joints[1].lower, 0.2, 1e-15, 0);
}

// The same arm as a D&H table: same kinematics, same model counts for every approach.
void check_same_as_dh(const std::string& urdf_yaml, const std::string& dh_yaml)
{
    const rcal::Robot u = rcal::load_robot(kRobots + urdf_yaml);
    const rcal::Robot d = rcal::load_robot(kRobots + dh_yaml);
    rcal::Rng rng(7);
    for (int k = 0; k < 20; ++k) {
        const Eigen::VectorXd q = random_q(d, rng);
        expect_same_pose(rcal::nominal_chain(u).fk(q), rcal::nominal_chain(d).fk(q), 1e-12);
    }
    for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
        const rcal::ErrorModel mu = rcal::build_error_model(u, a);
        const rcal::ErrorModel md = rcal::build_error_model(d, a);
        assert_int_equal(mu.N, md.N);
        assert_int_equal(mu.params.size(), md.params.size());
        assert_int_equal(mu.N_internal, md.N_internal);
        assert_int_equal(mu.eliminated.size(), md.eliminated.size());
    }
    // The hash covers the geometry as written: a URDF and a D&H table differ.
    assert_true(rcal::model_hash(u) != rcal::model_hash(d));
}

void test_urdf_ur10_is_the_dh_ur10(void**) { check_same_as_dh("ur10_urdf.yaml", "ur10_dh.yaml"); }
void test_urdf_panda_is_the_craig_panda(void**) { check_same_as_dh("panda_urdf.yaml", "panda_mdh.yaml"); }

double control_mean(const std::string& robot, const std::string& data)
{
    const rcal_test::Run r =
        rcal_test::run_rcal("fit " + kRobots + robot + " " + data + " --control 0.25 --json -o " + dir + "/" + robot);
    if (r.status != 0) {
        fail_msg("fit %s: %s", robot.c_str(), r.err.c_str());
    }
    return nlohmann::json::parse(r.out)["after"]["control"]["position_mm"]["mean"].get<double>();
}

// Every command on a URDF robot, and the fit of the same data by the D&H and the URDF
// description of the UR10 reaches the same control error (both models are complete).
void test_urdf_commands_fit_like_the_dh_robot(void**)
{
    const std::string data = dir + "/ur10.csv";
    rcal_test::Run r = rcal_test::run_rcal("simulate " + kRobots + "ur10_dh.yaml -n 80 --seed 5 -o " + data);
    assert_int_equal(r.status, 0);
    const double dh = control_mean("ur10_dh.yaml", data);
    const double ur = control_mean("ur10_urdf.yaml", data);
    RCAL_ASSERT_NEAR(ur, dh, 1e-6, 0);
    assert_true(dh < 0.2);  // the simulated noise level, from ~2 mm before
    r = rcal_test::run_rcal("eval " + kRobots + "ur10_urdf.yaml " + dir + "/ur10_urdf.yaml " + data + " --json");
    assert_int_equal(r.status, 0);
    // A calibration of the D&H robot is not one of the URDF robot (different hash).
    r = rcal_test::run_rcal("eval " + kRobots + "ur10_urdf.yaml " + dir + "/ur10_dh.yaml " + data);
    assert_int_equal(r.status, 2);
    // The prismatic chain: simulate (base: auto), fit, compensate, model, fk.
    const std::string rpr = kRobots + "rpr_urdf.yaml";
    assert_int_equal(rcal_test::run_rcal("simulate " + rpr + " -n 60 --seed 2 -o " + dir + "/rpr.csv").status, 0);
    assert_int_equal(
        rcal_test::run_rcal("fit " + rpr + " " + dir + "/rpr.csv -o " + dir + "/rpr-cal.yaml --json").status, 0);
    rcal::write_file_atomic(dir + "/targets.csv", "q1,q2,q3\n10,300,20\n-40,450,-30\n");
    assert_int_equal(rcal_test::run_rcal("compensate " + rpr + " " + dir + "/rpr-cal.yaml " + dir +
                                         "/targets.csv -o " + dir + "/corrected.csv")
                         .status,
                     0);
    assert_int_equal(rcal_test::run_rcal("model " + rpr + " --approach edh --json").status, 0);
    assert_int_equal(rcal_test::run_rcal("fk " + rpr + " 10 300 20").status, 0);
    // rcal-controller runs its loop for the URDF robot (in-process LCM only).
    rcal::write_file_atomic(dir + "/k.key", "00112233445566778899aabbccddeeff\n");
    const std::string cmd = "env -u RCAL_KEY_FILE LCM_DEFAULT_URL=memq:// build/bin/rcal-controller " + rpr + " --key " +
                            dir + "/k.key --duration 0.3 --priority 0 --no-mlock --truth " + dir +
                            "/rpr-cal.yaml >" + dir + "/ctl.out 2>" + dir + "/ctl.err";
    assert_int_equal(std::system(("chmod 600 " + dir + "/k.key && " + cmd).c_str()), 0);
    assert_true(rcal::read_file(dir + "/ctl.out").find("rcal-controller summary: rpr") != std::string::npos);
}

void test_urdf_hash_covers_the_geometry_only(void**)
{
    const std::string text = rcal::read_file(kRobots + "rpr.urdf");
    const std::string yaml = "name: rpr\nunits: {length: mm, angle: deg}\n"
                             "urdf: {file: x.urdf, base_link: base, tip_link: flange}\n"
                             "base: auto\ntool: {xyz: [0, 0, 50], rpy: [0, 0, 0]}\nmeasure: pose\n";
    const auto hash_of = [&](const std::string& urdf) {
        rcal::write_file_atomic(dir + "/x.urdf", urdf);
        return rcal::model_hash(rcal::parse_robot(yaml, dir + "/r.yaml"));
    };
    const std::uint64_t h = hash_of(text);
    assert_true(h == rcal::model_hash(rcal::load_robot(kRobots + "rpr_urdf.yaml")));
    std::string visual = text;
    visual.replace(visual.find("<link name=\"boom\"/>"), 19,
                   "<link name=\"boom\"><visual><geometry><box size=\"1 1 1\"/></geometry></visual></link>");
    assert_true(hash_of(visual) == h);
    std::string moved = text;
    moved.replace(moved.find("0.3 0.02 -0.05"), 14, "0.3 0.02 -0.06");
    assert_true(hash_of(moved) != h);
}

// A malformed URDF gives InputError "bad.urdf:LINE: <element ...>: what".
void expect_urdf_error(const std::string& urdf, const int line, const std::string& element, const std::string& what,
                       const std::string& tip = "c")
{
    rcal::write_file_atomic(dir + "/bad.urdf", urdf);
    const std::string yaml = "name: bad\nunits: {length: mm, angle: deg}\n"
                             "urdf: {file: bad.urdf, base_link: a, tip_link: " +
                             tip + "}\nbase: auto\ntool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\nmeasure: position\n";
    try {
        (void)rcal::parse_robot(yaml, dir + "/bad.yaml");
    } catch (const rcal::InputError& e) {
        const std::string msg = e.what();
        const std::string prefix = dir + "/bad.urdf:" + std::to_string(line) + ": " + element;
        if (msg.rfind(prefix, 0) != 0 || msg.find(what) == std::string::npos) {
            fail_msg("message '%s' lacks '%s' or '%s'", msg.c_str(), prefix.c_str(), what.c_str());
        }
        return;
    }
    fail_msg("no error for a URDF that should fail with '%s'", what.c_str());
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& extra = "")
{
    return "  <joint name=\"" + name + "\" type=\"" + type + "\">\n    <parent link=\"" + parent +
           "\"/>\n    <child link=\"" + child + "\"/>\n" + extra + "  </joint>\n";
}

const std::string kLimit = "    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n";

void test_urdf_malformed_files_name_file_line_and_element(void**)
{
    const std::string head = "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n";  // lines 1-2
    const std::string links = "  <link name=\"a\"/>\n  <link name=\"b\"/>\n  <link name=\"c\"/>\n";  // 3-5
    // Missing link: j2's child is not declared (j1 is lines 6-10, j2 11-15, j3 16-20).
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "b", kLimit) + joint("j2", "revolute", "b", "x", kLimit) +
                          "</robot>\n",
                      11, "<joint name=\"j2\">", "link 'x' is not a <link>");
    // A cycle: a -> b -> c -> a.
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "b", kLimit) + joint("j2", "revolute", "b", "c", kLimit) +
                          joint("j3", "revolute", "c", "a", kLimit) + "</robot>\n",
                      16, "<joint name=\"j3\">", "cycle");
    // A mimic joint on the path.
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "b", kLimit) +
                          joint("j2", "revolute", "b", "c", kLimit + "    <mimic joint=\"j1\"/>\n") + "</robot>\n",
                      15, "<mimic>", "joint 'j2' mimics joint 'j1'");
    // Floating and planar joints are refused by name.
    expect_urdf_error(head + links + joint("j1", "floating", "a", "b") + joint("j2", "revolute", "b", "c", kLimit) +
                          "</robot>\n",
                      6, "<joint name=\"j1\">", "floating joint");
    // No path from base to tip: c hangs from b, a is a separate root.
    expect_urdf_error(head + links + joint("j2", "revolute", "b", "c", kLimit) + "</robot>\n", 2, "<robot name=\"bad\">",
                      "no path of joints from base_link 'a' down to tip_link 'c'");
    // A tip_link that is not in the file.
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "b", kLimit) + "</robot>\n", 2, "<robot name=\"bad\">",
                      "no <link name=\"nowhere\">", "nowhere");
    // Bad numbers: in an origin, in an axis, in a limit.
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "c", "    <origin xyz=\"0 0 1,5\"/>\n" + kLimit) +
                          "</robot>\n",
                      9, "<origin>", "xyz=\"0 0 1,5\" must be 3 finite plain decimal numbers");
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "c", "    <axis xyz=\"0 0 nan\"/>\n" + kLimit) +
                          "</robot>\n",
                      9, "<axis>", "must be 3 finite");
    expect_urdf_error(head + links +
                          joint("j1", "revolute", "a", "c", "    <limit lower=\"-1\" upper=\"${pi}\" effort=\"1\"/>\n") +
                          "</robot>\n",
                      9, "<limit>", "upper=\"${pi}\" is not a finite plain decimal number");
    expect_urdf_error(head + links + joint("j1", "revolute", "a", "c") + "</robot>\n", 6, "<joint name=\"j1\">",
                      "needs <limit");
    // Not XML at all.
    expect_urdf_error(head + links + "  <joint name=\"j1\" type=\"revolute\">\n</robot>\n", 6, "not valid XML",
                      "name=joint");
}

// The command line: exit 2 and the URDF's file and element on stderr, no output file.
void test_urdf_errors_exit_2(void**)
{
    rcal::write_file_atomic(dir + "/m.urdf", "<robot name=\"m\">\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n"
                                             "  <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/>"
                                             "<child link=\"b\"/><limit lower=\"-1\" upper=\"1\"/>"
                                             "<mimic joint=\"k\"/></joint>\n</robot>\n");
    rcal::write_file_atomic(dir + "/m.yaml", "name: m\nunits: {length: mm, angle: deg}\n"
                                             "urdf: {file: m.urdf, base_link: a, tip_link: b}\nbase: auto\n"
                                             "tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\nmeasure: position\n");
    const rcal_test::Run r = rcal_test::run_rcal("simulate " + dir + "/m.yaml -n 5 -o " + dir + "/m.csv");
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("m.urdf:4: <mimic>: joint 'j' mimics joint 'k'") != std::string::npos);
    assert_true(std::fopen((dir + "/m.csv").c_str(), "r") == nullptr);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_urdf_ur10_fk_is_the_urdf),
        cmocka_unit_test(test_urdf_panda_fk_is_the_urdf),
        cmocka_unit_test(test_urdf_prismatic_chain_fk_is_the_urdf),
        cmocka_unit_test(test_urdf_chain_reads_types_limits_and_fixed_joints),
        cmocka_unit_test(test_urdf_ur10_is_the_dh_ur10),
        cmocka_unit_test(test_urdf_panda_is_the_craig_panda),
        cmocka_unit_test(test_urdf_commands_fit_like_the_dh_robot),
        cmocka_unit_test(test_urdf_hash_covers_the_geometry_only),
        cmocka_unit_test(test_urdf_malformed_files_name_file_line_and_element),
        cmocka_unit_test(test_urdf_errors_exit_2),
    };
    return cmocka_run_group_tests_name("urdf", tests, setup, teardown);
}
