// The calibration residuals against independent truth: the analytic Jacobians (with
// respect to the parameters and the joint corrections, G = 3, 5, 6, away from the
// solution, where the rotation terms' exact derivatives matter) against central
// differences of the residuals themselves; the reduced form's cost, gradient and
// J^T J against the full space with its joint corrections at their inner minimum;
// exact data giving zero residuals at the true errors. The data's true poses come from
// the tests' own FK (rcal_test_fk.hpp), not from the firmware FK the residuals use.
#include <cmath>
#include <string>
#include <vector>

#include "data/simulate.hpp"
#include "fit/calibration_problem.hpp"
#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const double kDeg = 0.017453292519943295;

rcal::Robot robot(const std::string& name, const int G = 0)
{
    rcal::Robot r = rcal::load_robot("tests/data/robots/" + name + ".yaml");
    if (G != 0) {
        r.measure = G == 3 ? rcal::Measure::Position : G == 5 ? rcal::Measure::Axis : rcal::Measure::Pose;
    }
    // The tool point off the last axis, so every joint moves it whatever G.
    r.flange_T_tool = r.flange_T_tool * rcal::trans_t(rcal::Axis::X, 0.04) * rcal::rot_t(rcal::Axis::X, 0.3);
    return r;
}

struct Fixture {
    rcal::Robot robot;
    rcal::ErrorModel model;
    rcal::Dataset data;
    Eigen::VectorXd truth;
    rcal::CalibrationProblem problem;
};

// Data of a true robot with errors of 1 mm / 0.2 deg; measured poses disturbed by
// 0.5 mm / 0.3 deg so that residuals and rotation terms are far from zero.
void make_fixture(Fixture& f, const std::string& name, const int G, const int poses, const bool eiv,
                  const double noise_position = 0.5e-3, const double noise_angle = 0.3 * kDeg)
{
    f.robot = robot(name, G);
    f.model = rcal::build_error_model(f.robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(17);
    f.truth = rcal::random_errors(f.model, 1e-3, 0.2 * kDeg, rng);
    rcal::SimulationOptions so;
    so.poses = poses;
    so.seed = 5;
    so.noise_position = noise_position;
    so.noise_angle = noise_angle;
    so.noise_joint = eiv ? 0.05 * kDeg : 0.0;
    f.data = rcal_test::reference_poses(f.robot, f.model.chain.compile(f.truth), so);
    std::vector<size_t> all(static_cast<size_t>(poses));
    for (size_t k = 0; k < all.size(); ++k) {
        all[k] = k;
    }
    rcal::CalibrationProblem& p = f.problem;
    p.model = &f.model;
    p.poses = rcal::pose_measurements(f.data, all);
    for (size_t k = 0; k < f.model.params.size(); ++k) {
        p.selected.push_back(static_cast<int>(k));
    }
    p.delta0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.model.params.size()));
    p.eiv = eiv;
}

void check_jacobians(const std::string& name, const int G)
{
    Fixture f;
    make_fixture(f, name, G, 4, true);
    const rcal::CalibrationProblem& p = f.problem;
    const int m = p.parameters();
    const int n = p.joints();
    rcal::Rng rng(3);
    Eigen::VectorXd x(m);
    for (int j = 0; j < m; ++j) {
        x[j] = rng.uniform(-2.0, 2.0);  // 2 mm / 2 mrad
    }
    rcal::PoseResiduals res(p);
    rcal::PoseResiduals moved(p);
    const double h = 1e-5;
    for (size_t k = 0; k < p.poses.size(); ++k) {
        double z[RCAL_MAX_JOINTS];
        for (int i = 0; i < n; ++i) {
            z[i] = rng.uniform(-3.0, 3.0);  // 3 sigma of the joints
        }
        std::vector<double> r(static_cast<size_t>(G));
        std::vector<double> Jx(static_cast<size_t>(G * m));
        std::vector<double> Jz(static_cast<size_t>(G * n));
        assert_true(res.prepare(x.data()));
        assert_true(res.evaluate(k, z, r.data(), Jx.data(), Jz.data()));
        double scale = 0.0;
        for (const double v : Jx) {
            scale = std::max(scale, std::abs(v));
        }
        std::vector<double> rp(static_cast<size_t>(G));
        std::vector<double> rm(static_cast<size_t>(G));
        for (int j = 0; j < m + n; ++j) {
            Eigen::VectorXd xp = x;
            Eigen::VectorXd xm = x;
            double zp[RCAL_MAX_JOINTS];
            double zm[RCAL_MAX_JOINTS];
            std::copy(z, z + n, zp);
            std::copy(z, z + n, zm);
            if (j < m) {
                xp[j] += h;
                xm[j] -= h;
            } else {
                zp[j - m] += h;
                zm[j - m] -= h;
            }
            assert_true(moved.prepare(xp.data()));
            assert_true(moved.evaluate(k, zp, rp.data(), nullptr, nullptr));
            assert_true(moved.prepare(xm.data()));
            assert_true(moved.evaluate(k, zm, rm.data(), nullptr, nullptr));
            for (int i = 0; i < G; ++i) {
                const double want = (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
                const double got = j < m ? Jx[static_cast<size_t>(i * m + j)] : Jz[static_cast<size_t>(i * n + j - m)];
                if (!(std::abs(got - want) <= 1e-6 * scale)) {
                    fail_msg("%s G=%d pose %zu row %d column %d: %.10g, central differences %.10g", name.c_str(), G, k,
                             i, j, got, want);
                }
            }
        }
    }
}

void test_problem_jacobians_equal_central_differences(void**)
{
    for (const int G : {3, 5, 6}) {
        check_jacobians("puma560", G);
    }
    check_jacobians("seed5", 5);
    check_jacobians("gantry", 6);
    check_jacobians("scara", 3);
}

void test_problem_exact_data_has_zero_residuals_at_the_truth(void**)
{
    for (const int G : {3, 5, 6}) {
        Fixture f;
        make_fixture(f, "ur5", G, 5, false, 0.0, 0.0);
        rcal::PoseResiduals res(f.problem);
        const Eigen::VectorXd x = f.problem.scaled(f.truth);
        assert_true(res.prepare(x.data()));
        for (size_t k = 0; k < f.problem.poses.size(); ++k) {
            double r[6];
            assert_true(res.evaluate(k, nullptr, r, nullptr, nullptr));
            for (int i = 0; i < G; ++i) {
                RCAL_ASSERT_NEAR(r[i], 0.0, 1e-6, 0);  // in sigmas: 50 pm
            }
        }
    }
}

// The reduced block's cost and gradient are those of the full space with the joint
// corrections at their inner minimum, and its J^T J is the full Hessian's Schur
// complement on the parameters.
void test_problem_reduced_block_is_the_schur_complement(void**)
{
    for (const int G : {3, 5, 6}) {
        Fixture f;
        make_fixture(f, "puma560", G, 3, true);
        const rcal::CalibrationProblem& p = f.problem;
        const int m = p.parameters();
        const int n = p.joints();
        rcal::PoseResiduals res(p);
        const Eigen::VectorXd x = Eigen::VectorXd::Constant(m, 0.3);
        assert_true(res.prepare(x.data()));
        for (size_t k = 0; k < p.poses.size(); ++k) {
            double z[RCAL_MAX_JOINTS] = {};
            Eigen::VectorXd rh(G);
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jh(G, m);
            assert_true(rcal::reduced_pose(res, k, z, rh.data(), Jh.data()));
            Eigen::VectorXd r(G);
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jx(G, m);
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jz(G, n);
            assert_true(res.evaluate(k, z, r.data(), Jx.data(), Jz.data()));
            const Eigen::Map<const Eigen::VectorXd> zv(z, n);
            // Stationary in z (to about the inner solve's last step), the cost exact there,
            // the gradient to first order in the stationarity.
            const double stationarity = (Jz.transpose() * r + zv).cwiseAbs().maxCoeff();
            RCAL_ASSERT_NEAR(stationarity, 0, 1e-7, 0);
            RCAL_ASSERT_NEAR(rh.squaredNorm(), r.squaredNorm() + zv.squaredNorm(), 0, 1e-14);
            const Eigen::VectorXd g = Jx.transpose() * r;
            RCAL_ASSERT_NEAR((Jh.transpose() * rh - g).cwiseAbs().maxCoeff(), 0, 1e-6 * g.cwiseAbs().maxCoeff(), 0);
            Eigen::MatrixXd A = Jz.transpose() * Jz;
            A.diagonal().array() += 1.0;
            const Eigen::MatrixXd schur =
                Jx.transpose() * Jx - Jx.transpose() * Jz * A.ldlt().solve(Jz.transpose() * Jx);
            const Eigen::MatrixXd got = Jh.transpose() * Jh;
            RCAL_ASSERT_NEAR((got - schur).cwiseAbs().maxCoeff(), 0, 1e-8 * schur.cwiseAbs().maxCoeff(), 0);
        }
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_problem_jacobians_equal_central_differences),
        cmocka_unit_test(test_problem_exact_data_has_zero_residuals_at_the_truth),
        cmocka_unit_test(test_problem_reduced_block_is_the_schur_complement),
    };
    return cmocka_run_group_tests_name("calibration_problem", tests, nullptr, nullptr);
}
