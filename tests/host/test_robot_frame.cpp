// The calibration record's frame (calibration/robot_frame.hpp): a chain moved into
// other link frames keeps its kinematics and comes back to the same links; and, end
// to end, fits by the three error models of one simulated robot with known errors
// (PUMA 560, UR5, SCARA; base given and base: auto) give calibrations that a
// controller accepts and whose corrections agree to 1e-6 deg, whatever the approach.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "calibration/calibration_file.hpp"
#include "calibration/calibration_of.hpp"
#include "calibration/compensation.hpp"
#include "calibration/robot_frame.hpp"
#include "data/simulate.hpp"
#include "fit/identify.hpp"
#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test_truth.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

constexpr double kDeg = M_PI / 180.0;

rcal::Robot robot_file(const std::string& name)
{
    return rcal::load_robot("tests/data/robots/" + name + ".yaml");  // tests run from the repository root
}


double transform_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b)
{
    return (a.matrix() - b.matrix()).norm();
}

Eigen::VectorXd random_q(const rcal::Robot& robot, rcal::Rng& rng, const double fraction = 1.0)
{
    Eigen::VectorXd q(robot.joint_count());
    for (int i = 0; i < robot.joint_count(); ++i) {
        const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
        const double mid = 0.5 * (j.lower + j.upper);
        const double half = 0.5 * (j.upper - j.lower) * fraction;
        q[i] = rng.uniform(mid - half, mid + half);
    }
    return q;
}

// A chain moved into other link frames by random motions that commute with each
// joint's (rotation about its axis, a shift along it; any shift for a prismatic
// joint) has the same kinematics, and in_link_frames_of the nominal brings it back
// to the links it had; the nominal chain itself comes back bit for bit.
void test_robot_frame_link_frames_are_recovered(void**)
{
    for (const char* name : {"puma560", "ur5", "scara", "stanford"}) {
        const rcal::Robot robot = robot_file(name);
        const rcal::Calibration truth = rcal_test::simulated_truth(robot, 7, 0.5e-3, 0.05 * kDeg);
        const rcal_model_t& nominal = truth.nominal;
        const rcal_model_t same = rcal::in_link_frames_of(nominal, nominal);
        assert_memory_equal(&same, &nominal, sizeof(same));
        const rcal_model_t canonical = rcal::in_link_frames_of(truth.calibrated, nominal);

        rcal::Rng rng(3);
        rcal_model_t moved = truth.calibrated;
        std::vector<Eigen::Isometry3d> S(nominal.joint_count + 2, Eigen::Isometry3d::Identity());
        for (uint32_t i = 1; i <= nominal.joint_count; ++i) {
            S[i].linear() = Eigen::AngleAxisd(rng.uniform(-1.0, 1.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
            S[i].translation() = nominal.joint_type[i - 1] == RCAL_JOINT_PRISMATIC
                                     ? Eigen::Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2),
                                                       rng.uniform(-0.2, 0.2))
                                     : Eigen::Vector3d(0, 0, rng.uniform(-0.2, 0.2));
        }
        for (uint32_t i = 0; i <= nominal.joint_count; ++i) {
            moved.link[i] = rcal::to_firmware(S[i].inverse() * rcal::from_firmware(truth.calibrated.link[i]) * S[i + 1]);
        }
        double worst_link = 0.0;
        const rcal_model_t back = rcal::in_link_frames_of(moved, nominal);
        for (uint32_t i = 0; i <= nominal.joint_count; ++i) {
            worst_link = std::max(worst_link, transform_difference(rcal::from_firmware(back.link[i]),
                                                                   rcal::from_firmware(canonical.link[i])));
        }
        double worst_fk = 0.0;
        for (int k = 0; k < 50; ++k) {
            const Eigen::VectorXd q = random_q(robot, rng);
            worst_fk = std::max(worst_fk, transform_difference(rcal_test::chain_pose(back, q), rcal_test::chain_pose(truth.calibrated, q)));
            worst_fk = std::max(worst_fk, transform_difference(rcal_test::chain_pose(moved, q), rcal_test::chain_pose(truth.calibrated, q)));
        }
        std::printf("    %s: links recovered to %.2e, kinematics kept to %.2e\n", name, worst_link, worst_fk);
        assert_true(worst_link < 1e-12);
        assert_true(worst_fk < 1e-12);
        // Each joint frame of the result is the closest to the nominal one: joint
        // frame origins on the calibrated axes nearest the nominal origins.
        Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
        Eigen::Isometry3d Wn = Eigen::Isometry3d::Identity();
        for (uint32_t i = 0; i < nominal.joint_count; ++i) {
            W = W * rcal::from_firmware(canonical.link[i]);
            Wn = Wn * rcal::from_firmware(nominal.link[i]);
            const Eigen::Vector3d d = W.linear().transpose() * (Wn.translation() - W.translation());
            RCAL_ASSERT_NEAR(d.z(), 0.0, 1e-12, 0);
        }
    }
}

struct Case {
    const char* robot;
    bool base_auto;
    const char* measure;  // "pose" or "position"
};

// Fits one simulated robot with known errors (simulated_truth: every link off by up to
// 0.5 mm and 0.05 deg; with base: auto, seen from a tracker 1-2 m away) by edh, inc
// and modinc, and corrects the same targets with each calibration.
void fits_agree(const Case& c)
{
    rcal::Robot robot = robot_file(c.robot);
    if (std::string(c.measure) == "position") {
        robot.measure = rcal::Measure::Position;
        robot.flange_T_tool.translation() += Eigen::Vector3d(0.03, 0.02, 0.0);  // off the last axis
    }
    const rcal::Calibration truth = rcal_test::simulated_truth(robot, 17, 0.5e-3, 0.05 * kDeg);
    rcal_model_t truth_in_G = truth.calibrated;
    rcal::Robot described = robot;
    if (c.base_auto) {
        const Eigen::Isometry3d G_T_robot = Eigen::Translation3d(1.2, -1.1, 0.8) *
                                            Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.1, -0.2, 1.0).normalized());
        truth_in_G.link[0] = rcal::to_firmware(G_T_robot * rcal::from_firmware(truth.calibrated.link[0]));
        described.base_auto = true;
    }
    rcal::SimulationOptions so;
    so.poses = 80;
    so.seed = 5;
    so.noise_position = 0.01e-3;
    so.noise_angle = 0.001 * kDeg;
    // The true poses by the tests' own FK, not the firmware's.
    const rcal::Dataset data = rcal_test::reference_poses(described, truth_in_G, so);

    rcal::Rng rng(23);
    std::vector<Eigen::VectorXd> targets;
    for (int k = 0; k < 100; ++k) {
        targets.push_back(rcal::joints_from_si(robot, random_q(robot, rng, 0.8)));
    }
    std::vector<std::vector<Eigen::VectorXd>> commands;
    std::vector<rcal::Calibration> cals;
    for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
        rcal::IdentifyOptions o;
        o.approach = a;
        o.sigma.position = so.noise_position;
        o.sigma.angle = so.noise_angle;
        const rcal::Identification id = rcal::identify(described, data, o);
        assert_true(id.registration.registered == c.base_auto);
        assert_string_equal(rcal::meaningless(id).c_str(), "");
        const rcal::Calibration cal =
            rcal::parse_calibration(rcal::format_calibration(rcal::calibration_of(id, described)), "c.yaml");
        // Accepted by the controller's own check (rcal_calibration_validate): the
        // chains compare link by link in the same frames.
        const rcal_calibration_t record = rcal::calibration_record(cal, described, "c.yaml");
        static rcal_correction_data_t work;
        rcal_correction_data_init(&work, &record.nominal);
        std::vector<Eigen::VectorXd> q_c;
        for (const Eigen::VectorXd& q_d : targets) {
            q_c.push_back(rcal::compensate(record, described, q_d, work).q);
        }
        commands.push_back(q_c);
        cals.push_back(cal);
    }
    double worst = 0.0;
    double worst_link = 0.0;
    for (size_t a = 1; a < commands.size(); ++a) {
        for (size_t k = 0; k < targets.size(); ++k) {
            worst = std::max(worst, (commands[a][k] - commands[0][k]).cwiseAbs().maxCoeff());
        }
        for (uint32_t i = 0; i <= cals[0].calibrated.joint_count; ++i) {
            worst_link = std::max(worst_link, transform_difference(rcal::from_firmware(cals[a].calibrated.link[i]),
                                                                   rcal::from_firmware(cals[0].calibrated.link[i])));
        }
    }
    // The measured chain: registration * robot-frame chain is the truth seen from G.
    double worst_truth = 0.0;
    for (int k = 0; k < 20; ++k) {
        const Eigen::VectorXd q = random_q(robot, rng);
        worst_truth = std::max(worst_truth, (rcal_test::chain_pose(rcal::measurement_chain(cals[0]), q).translation() -
                                             rcal_test::chain_pose(truth_in_G, q).translation())
                                                .norm());
    }
    std::printf("    %s, %s, %s data: commands of edh/inc/modinc agree to %.2e deg, links to %.2e; "
                "measured chain within %.4f mm of the truth\n",
                c.robot, c.base_auto ? "base: auto" : "base given", c.measure, worst, worst_link, worst_truth * 1e3);
    assert_true(worst < 1e-6);
    assert_true(worst_truth < 0.05e-3);
}

void test_robot_frame_puma560_fits_agree_across_approaches(void**)
{
    fits_agree({"puma560", false, "pose"});
    fits_agree({"puma560", true, "pose"});
    fits_agree({"puma560", false, "position"});
    fits_agree({"puma560", true, "position"});
}

void test_robot_frame_ur5_fits_agree_across_approaches(void**)
{
    fits_agree({"ur5", false, "pose"});
    fits_agree({"ur5", true, "pose"});
}

void test_robot_frame_scara_fits_agree_across_approaches(void**)
{
    fits_agree({"scara", false, "pose"});
    fits_agree({"scara", true, "pose"});
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_robot_frame_link_frames_are_recovered),
        cmocka_unit_test(test_robot_frame_puma560_fits_agree_across_approaches),
        cmocka_unit_test(test_robot_frame_ur5_fits_agree_across_approaches),
        cmocka_unit_test(test_robot_frame_scara_fits_agree_across_approaches),
    };
    return cmocka_run_group_tests_name("robot_frame", tests, nullptr, nullptr);
}
