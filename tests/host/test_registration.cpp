// Closed-form rigid registration: random points moved by a known rigid transform (with
// and without noise) give it back; degenerate sets are refused; a robot's base is
// recovered from its tool points.
#include <cmath>
#include <string>

#include "data/dataset.hpp"
#include "data/registration.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

Eigen::Isometry3d known_transform()
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rcal::rpy_to_matrix(Eigen::Vector3d(0.4, -1.1, 2.9));  // large angles, not near identity
    T.translation() << 1.5, -3.58, -1.22;
    return T;
}

Eigen::Matrix3Xd random_points(rcal::Rng& rng, const Eigen::Index k, const double flat = 1.0)
{
    Eigen::Matrix3Xd p(3, k);
    for (Eigen::Index i = 0; i < k; ++i) {
        p.col(i) << rng.uniform(-1, 1), rng.uniform(-1, 1), flat * rng.uniform(-1, 1);
    }
    return p;
}

double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b)
{
    return rcal::rotation_log(a * b.transpose()).norm();
}

void test_registration_exact_points_give_the_transform_back(void**)
{
    rcal::Rng rng(3);
    const Eigen::Isometry3d T = known_transform();
    for (const double flat : {1.0, 0.0}) {  // a cloud, and coplanar points
        const Eigen::Matrix3Xd from = random_points(rng, 10, flat);
        const Eigen::Matrix3Xd to = T * from;
        const rcal::RigidRegistration r = rcal::register_points(from, to);
        RCAL_ASSERT_NEAR(rotation_angle_between(r.to_T_from.linear(), T.linear()), 0, 1e-12, 0);
        RCAL_ASSERT_NEAR((r.to_T_from.translation() - T.translation()).norm(), 0, 1e-12, 0);
        RCAL_ASSERT_NEAR(r.to_T_from.linear().determinant(), 1.0, 1e-12, 0);
        RCAL_ASSERT_NEAR(r.rms, 0, 1e-12, 0);
    }
}

void test_registration_noisy_points_give_it_within_the_noise(void**)
{
    rcal::Rng rng(5);
    const Eigen::Isometry3d T = known_transform();
    const Eigen::Index k = 400;
    const double sigma = 1e-3;
    const Eigen::Matrix3Xd from = random_points(rng, k);
    Eigen::Matrix3Xd to = T * from;
    for (Eigen::Index i = 0; i < k; ++i) {
        to.col(i) += sigma * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    }
    const rcal::RigidRegistration r = rcal::register_points(from, to);
    // Translation and rotation errors scale as sigma / sqrt(k) = 5e-5; allow 4x.
    RCAL_ASSERT_NEAR((r.to_T_from.translation() - T.translation()).norm(), 0, 2e-4, 0);
    RCAL_ASSERT_NEAR(rotation_angle_between(r.to_T_from.linear(), T.linear()), 0, 2e-4, 0);
    // The residual rms is the noise: sqrt(3) sigma per point, less the 6 fitted dof.
    RCAL_ASSERT_NEAR(r.rms, std::sqrt(3.0) * sigma, 0.1 * sigma, 0);
}

void test_registration_never_returns_a_reflection(void**)
{
    // Mirrored points: the best reflection would fit exactly; the best rotation may not.
    rcal::Rng rng(11);
    const Eigen::Matrix3Xd from = random_points(rng, 20);
    Eigen::Matrix3Xd to = from;
    to.row(2) *= -1.0;
    const rcal::RigidRegistration r = rcal::register_points(from, to);
    RCAL_ASSERT_NEAR(r.to_T_from.linear().determinant(), 1.0, 1e-12, 0);
    assert_true(r.rms > 0.1);
}

void test_registration_refuses_degenerate_sets(void**)
{
    Eigen::Matrix3Xd line(3, 5);
    for (int i = 0; i < 5; ++i) {
        line.col(i) << i, 2.0 * i, -i;
    }
    for (const Eigen::Matrix3Xd& from : {line, Eigen::Matrix3Xd(Eigen::Matrix3Xd::Random(3, 2))}) {
        try {
            (void)rcal::register_points(from, from);
            fail_msg("no error for a degenerate set");
        } catch (const rcal::ComputeError& e) {
            assert_true(std::string(e.what()).find("registration") != std::string::npos);
        }
    }
}

void test_registration_recovers_a_robot_base(void**)
{
    const rcal::Robot robot = rcal::parse_robot(R"(name: r3
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 300, a: 50, alpha: 90}
  - {type: R, theta: 0, d: 0, a: 400, alpha: 0}
  - {type: R, theta: 0, d: 0, a: 300, alpha: -90}
tool: {xyz: [0, 0, 100], rpy: [0, 0, 0]}
measure: position
)",
                                                "r3.yaml");
    const rcal::Chain chain = rcal::nominal_chain(robot);
    const Eigen::Isometry3d base = known_transform();
    rcal::Dataset d;
    d.G = 3;
    d.joint_count = 3;
    rcal::Rng rng(9);
    for (int k = 0; k < 30; ++k) {
        rcal::Pose p;
        p.q.resize(3);
        p.q << rng.uniform(-2, 2), rng.uniform(-1, 1), rng.uniform(-1, 1);
        p.position = (base * chain.fk(Eigen::VectorXd(p.q))).translation();  // the host's own product, not the firmware
        d.poses.push_back(p);
    }
    rcal::RigidRegistration r;
    const rcal_model_t registered = rcal::register_base(chain.compile(), d, {}, &r);
    const Eigen::Isometry3d got = rcal::from_firmware(registered.link[0]);
    RCAL_ASSERT_NEAR(rotation_angle_between(got.linear(), base.linear()), 0, 1e-12, 0);
    RCAL_ASSERT_NEAR((got.translation() - base.translation()).norm(), 0, 1e-12, 0);
    RCAL_ASSERT_NEAR(r.rms, 0, 1e-12, 0);
    // On a subset too.
    (void)rcal::register_base(chain.compile(), d, {0, 5, 9, 20}, &r);
    RCAL_ASSERT_NEAR(r.rms, 0, 1e-12, 0);

    // The robot a fit works with: registered when its base is auto or far off (beyond
    // the threshold), as described otherwise.
    rcal::BaseRegistration info;
    rcal::Robot far = robot;
    rcal::Robot fitted = rcal::register_robot_base(far, d, {}, rcal::kRegisterAboveMeanError, &info);
    assert_true(info.registered);
    assert_true(info.reason.find("> 20 mm") != std::string::npos);
    RCAL_ASSERT_NEAR((fitted.world_T_base.translation() - base.translation()).norm(), 0, 1e-12, 0);
    far.base_auto = true;
    fitted = rcal::register_robot_base(far, d, {}, rcal::kRegisterAboveMeanError, &info);
    assert_true(info.registered && info.reason == "base: auto" && !fitted.base_auto);
    assert_true(std::isnan(info.nominal_mean));
    rcal::Robot close = robot;
    close.world_T_base = base * rcal::trans_t(rcal::Axis::X, 0.01);  // 10 mm off
    fitted = rcal::register_robot_base(close, d, {}, rcal::kRegisterAboveMeanError, &info);
    assert_false(info.registered);
    RCAL_ASSERT_NEAR(info.nominal_mean, 0.01, 1e-9, 0);
    RCAL_ASSERT_NEAR((fitted.world_T_base.translation() - close.world_T_base.translation()).norm(), 0, 0, 0);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_registration_exact_points_give_the_transform_back),
        cmocka_unit_test(test_registration_noisy_points_give_it_within_the_noise),
        cmocka_unit_test(test_registration_never_returns_a_reflection),
        cmocka_unit_test(test_registration_refuses_degenerate_sets),
        cmocka_unit_test(test_registration_recovers_a_robot_base),
    };
    return cmocka_run_group_tests_name("registration", tests, nullptr, nullptr);
}
