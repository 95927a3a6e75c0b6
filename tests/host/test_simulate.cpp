// Simulated measurements: the same seed gives the same data, the joints stay within
// their limits, exact data is the true chain's FK, and the noise has the stated size
// (sample standard deviations of many draws). Against the tests' own FK
// (rcal_test_fk.hpp, plain 4x4 products): the compiled nominal chain is the D&H
// table's product, and simulate_poses is the reference generator, pose for pose.
#include <cmath>
#include <string>

#include "data/simulate.hpp"
#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const double kDeg = 0.017453292519943295;

rcal::Robot robot(const std::string& name) { return rcal::load_robot("tests/data/robots/" + name + ".yaml"); }

void test_simulate_same_seed_same_data_within_limits(void**)
{
    const rcal::Robot r = robot("seed5");
    const rcal::ErrorModel m = rcal::build_error_model(r, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(9));
    const rcal_model_t truth = m.chain.compile(rcal::random_errors(m, 1e-3, 0.1 * kDeg, rng));
    rcal::SimulationOptions so;
    so.poses = 50;
    so.seed = 9;
    so.noise_joint = 0.01 * kDeg;
    const rcal::Dataset a = rcal::simulate_poses(r, truth, so);
    const rcal::Dataset b = rcal::simulate_poses(r, truth, so);
    so.seed = 10;
    const rcal::Dataset c = rcal::simulate_poses(r, truth, so);
    assert_int_equal(a.poses.size(), 50);
    assert_true(a.has_id && !a.has_set && a.G == 5);
    for (size_t k = 0; k < a.poses.size(); ++k) {
        assert_true(a.poses[k].q == b.poses[k].q && a.poses[k].position == b.poses[k].position);
        assert_string_equal(a.poses[k].id.c_str(), std::to_string(k + 1).c_str());
        for (int i = 0; i < r.joint_count(); ++i) {
            const rcal::JointDesc& j = r.joints[static_cast<size_t>(i)];
            assert_true(a.poses[k].q[i] >= j.lower - 1e-3 && a.poses[k].q[i] <= j.upper + 1e-3);
        }
        RCAL_ASSERT_NEAR(a.poses[k].axis.norm(), 1.0, 1e-12, 0);
    }
    assert_false(a.poses[3].q == c.poses[3].q);
    // The errors' stream does not depend on the poses' seed use.
    assert_true(rcal::error_seed(9) != 9);
}

void test_simulate_exact_data_is_the_true_fk(void**)
{
    const rcal::Robot r = robot("puma560");
    const rcal::Chain nominal = rcal::nominal_chain(r);
    rcal::SimulationOptions so;
    so.poses = 20;
    const rcal::Dataset d = rcal::simulate_poses(r, nominal.compile(), so);
    for (const rcal::Pose& p : d.poses) {
        // The host's own chain product, independent of the firmware.
        const Eigen::Isometry3d T = nominal.fk(Eigen::VectorXd(p.q));
        RCAL_ASSERT_NEAR((T.translation() - p.position).norm(), 0, 1e-12, 0);
        RCAL_ASSERT_NEAR((T.linear() - p.rotation).norm(), 0, 1e-12, 0);
    }
}

void test_simulate_noise_has_the_stated_size(void**)
{
    for (const char* name : {"seed5", "puma560"}) {
        const rcal::Robot r = robot(name);
        const rcal::Chain nominal = rcal::nominal_chain(r);
        rcal::SimulationOptions so;
        so.poses = 4000;
        so.seed = 3;
        const rcal::Dataset exact = rcal::simulate_poses(r, nominal.compile(), so);
        so.noise_joint = 0.02 * kDeg;
        so.noise_position = 0.1e-3;
        so.noise_angle = 0.05 * kDeg;
        const rcal::Dataset noisy = rcal::simulate_poses(r, nominal.compile(), so);
        double sq = 0;
        double sp = 0;
        double sa = 0;
        double na = 0;
        for (size_t k = 0; k < exact.poses.size(); ++k) {
            sq += (noisy.poses[k].q - exact.poses[k].q).squaredNorm();
            sp += (noisy.poses[k].position - exact.poses[k].position).squaredNorm();
            if (r.G() == 5) {
                const double angle = std::acos(std::min(1.0, noisy.poses[k].axis.dot(exact.poses[k].axis)));
                sa += angle * angle;  // two perpendicular components
                na += 2;
            } else {
                sa += rcal::rotation_log(noisy.poses[k].rotation * exact.poses[k].rotation.transpose()).squaredNorm();
                na += 3;
            }
        }
        const double K = static_cast<double>(exact.poses.size());
        RCAL_ASSERT_NEAR(std::sqrt(sq / (K * r.joint_count())), 0.02 * kDeg, 0, 0.03);
        RCAL_ASSERT_NEAR(std::sqrt(sp / (3 * K)), 0.1e-3, 0, 0.03);
        RCAL_ASSERT_NEAR(std::sqrt(sa / na), 0.05 * kDeg, 0, 0.03);
    }
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

// The compiled nominal chain (model code) against the D&H numbers of the description
// multiplied out in the test, for both conventions and prismatic joints; then
// simulate_poses (the firmware FK of a true chain with errors, and the noise) against
// the reference generator drawing the same numbers.
void test_simulate_matches_the_reference_fk(void**)
{
    int compared = 0;
    for (const char* name : {"puma560", "mdh7", "gantry", "seed5", "stanford", "scara"}) {
        const rcal::Robot r = robot(name);
        const rcal_test::DhRobot dh = rcal_test::dh_of(r);
        const rcal_model_t nominal = rcal::nominal_chain(r).compile();
        rcal::SimulationOptions so;
        so.poses = 30;
        so.seed = 17;
        for (const rcal::Pose& p : rcal::simulate_poses(r, nominal, so).poses) {
            const rcal_test::Mat4 want = rcal_test::dh_fk(dh, p.q);
            const rcal_test::Mat4 got = rcal_test::chain_fk(nominal, p.q);
            if (!((want.position() - got.position()).norm() < 1e-12 &&
                  max_abs(want.rotation() - got.rotation()) < 1e-12)) {
                fail_msg("%s: the compiled nominal chain is not the D&H product (%.3g m)", name,
                         (want.position() - got.position()).norm());
            }
            ++compared;
        }
        for (const int G : {3, 5, 6}) {
            rcal::Robot rg = r;
            rg.measure = G == 3 ? rcal::Measure::Position : G == 5 ? rcal::Measure::Axis : rcal::Measure::Pose;
            const rcal::ErrorModel m =
                rcal::build_error_model(rg, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
            rcal::Rng rng(rcal::error_seed(5));
            const rcal_model_t truth = m.chain.compile(rcal::random_errors(m, 1e-3, 0.1 * kDeg, rng));
            so.noise_joint = 0.01 * kDeg;
            so.noise_joint_length = 0.01e-3;
            so.noise_position = 0.05e-3;
            so.noise_angle = 0.01 * kDeg;
            const rcal::Dataset a = rcal::simulate_poses(rg, truth, so);
            const rcal::Dataset b = rcal_test::reference_poses(rg, truth, so);
            assert_int_equal(a.poses.size(), b.poses.size());
            assert_int_equal(a.G, b.G);
            for (size_t k = 0; k < a.poses.size(); ++k) {
                const rcal::Pose& x = a.poses[k];
                const rcal::Pose& y = b.poses[k];
                assert_true(x.q == y.q);
                if (!((x.position - y.position).norm() < 1e-12 && (x.axis - y.axis).norm() < 1e-12 &&
                      max_abs(x.rotation - y.rotation) < 1e-12)) {
                    fail_msg("%s G=%d pose %zu: simulate_poses is %.3g m / %.3g from the reference FK", name, G,
                             k + 1, (x.position - y.position).norm(), max_abs(x.rotation - y.rotation));
                }
                assert_string_equal(x.id.c_str(), y.id.c_str());
                ++compared;
            }
        }
    }
    assert_int_equal(compared, 6 * 30 * 4);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_simulate_same_seed_same_data_within_limits),
        cmocka_unit_test(test_simulate_exact_data_is_the_true_fk),
        cmocka_unit_test(test_simulate_noise_has_the_stated_size),
        cmocka_unit_test(test_simulate_matches_the_reference_fk),
    };
    return cmocka_run_group_tests_name("simulate", tests, nullptr, nullptr);
}
