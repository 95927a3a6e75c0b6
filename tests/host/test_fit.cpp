// The identification against known truth: simulated data whose true poses the tests
// compute with their own FK (rcal_test_fk.hpp: 4x4 products, not the firmware's FK
// that the residuals use, so an error there cannot cancel). For the arms of the
// error-model tests, every approach and G, the fit recovers the true errors within
// 3 std and brings the control-set error to within 5% of the floor (the true robot's
// own error on the same data, by the reference FK); a true robot given as a D&H table
// of its own (no error model involved) is fitted to its floor by every approach; the
// four estimators agree where they minimise the same thing; the full-space and
// reduced EIV forms give the same solution; errors in variables beat the plain fit
// with noisy encoders; dime-style matching data; an unknown measurement frame (base:
// auto); data that cannot resolve the parameters is named; the forward selection adds
// what is missing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calibration/calibration_of.hpp"
#include "data/simulate.hpp"
#include "fit/fit.hpp"
#include "fit/identify.hpp"
#include "fit/statistics.hpp"
#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "util/random.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const double kDeg = 0.017453292519943295;

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer build runs about ten times slower: a representative subset there.
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

rcal::Robot arm(const std::string& name, const int G)
{
    rcal::Robot r = rcal::load_robot("tests/data/robots/" + name + ".yaml");
    r.measure = G == 3 ? rcal::Measure::Position : G == 5 ? rcal::Measure::Axis : rcal::Measure::Pose;
    // The tool point off the last joint axis (as in the error-model tests), so that
    // every G sees every joint.
    const double L = rcal::length_scale(r);
    r.flange_T_tool = r.flange_T_tool * rcal::trans_t(rcal::Axis::X, 0.03 * L) *
                      rcal::trans_t(rcal::Axis::Y, -0.02 * L) * rcal::rot_t(rcal::Axis::X, 0.2);
    return r;
}

struct Case {
    rcal::Robot robot;
    rcal::ErrorModel model;   ///< the truth's model
    Eigen::VectorXd truth;
    rcal_model_t true_chain{};
    rcal::Dataset data;       ///< calibration rows first, then control, marked by the set column
};

// A true robot with errors N(0, 0.5 mm) / N(0, 0.05 deg), cal calibration and ctl
// control poses with the given noise.
void make_case(Case& c, const rcal::Robot& robot, const rcal::Approach a, const int cal, const int ctl,
               const rcal::SimulationOptions& noise, const std::uint64_t seed)
{
    c.robot = robot;
    c.model = rcal::build_error_model(robot, a, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(seed));
    c.truth = rcal::random_errors(c.model, 0.5e-3, 0.05 * kDeg, rng);
    c.true_chain = c.model.chain.compile(c.truth);
    rcal::SimulationOptions so = noise;
    so.poses = cal + ctl;
    so.seed = seed;
    c.data = rcal_test::reference_poses(robot, c.true_chain, so);
    c.data.file = robot.name + ".csv";
    c.data.has_set = true;
    for (int k = 0; k < cal + ctl; ++k) {
        c.data.poses[static_cast<size_t>(k)].set = k < cal ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
    }
}

rcal::SimulationOptions measuring_noise()
{
    rcal::SimulationOptions so;
    so.noise_position = 0.02e-3;
    so.noise_angle = 0.005 * kDeg;
    return so;
}

struct Tally {
    int compared = 0;
    int beyond3 = 0;
    double worst = 0.0;  ///< largest |estimate - truth| / std
};

// Every estimated parameter against the truth, in its std.
void compare_with_truth(const Case& c, const rcal::IdentifyRun& run, Tally& t, const char* what)
{
    for (size_t j = 0; j < run.selected.size(); ++j) {
        const int k = run.selected[j];
        const double sd = run.fit.resolution.std[static_cast<Eigen::Index>(j)];
        const double z = std::abs(run.fit.delta[k] - c.truth[k]) / sd;
        if (!std::isfinite(z)) {
            fail_msg("%s: %s has std %g", what, c.model.params[static_cast<size_t>(k)].name.c_str(), sd);
        }
        ++t.compared;
        t.beyond3 += z > 3.0 ? 1 : 0;
        if (z > t.worst) {
            t.worst = z;
        }
        if (z > 5.0) {
            fail_msg("%s: %s is %.1f std from the truth", what, c.model.params[static_cast<size_t>(k)].name.c_str(), z);
        }
    }
}

// The control-set mean against the floor: the true chain's own error on the same poses,
// by the reference FK.
void expect_near_floor(const Case& c, const rcal::Identification& id, const double within, const char* what)
{
    const double f = rcal_test::reference_mean_mm(c.true_chain, c.data, id.split.control);
    const double got = id.runs[0].after.control.position_mm.mean;
    if (!(got <= (1.0 + within) * f)) {
        fail_msg("%s: control mean %.5f mm, floor %.5f mm (%.1f%% above)", what, got, f, 100.0 * (got / f - 1.0));
    }
}

rcal::Identification run_fit(const Case& c, const rcal::IdentifyOptions& o)
{
    rcal::Identification id = rcal::identify(c.robot, c.data, o);
    const std::string why = rcal::meaningless(id, 0);
    if (!why.empty()) {
        fail_msg("%s: %s", c.robot.name.c_str(), why.c_str());
    }
    return id;
}

void test_fit_recovers_the_truth_every_arm_approach_and_g(void**)
{
    const char* arms[] = {"planar2r", "scara", "puma560", "ur5", "stanford", "mdh7", "gantry", "seed5"};
    Tally t;
    int fits = 0;
    std::uint64_t seed = 100;
    for (const char* name : arms) {
        for (const int G : {3, 5, 6}) {
            for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
                ++seed;
                // Under the sanitizers: every arm once, the approach and G taking turns.
                if (kSanitized && (static_cast<int>(a) + G + static_cast<int>(seed / 9)) % 9 != 0) {
                    continue;
                }
                Case c;
                const rcal::Robot r = arm(name, G);
                const int N = 4 * r.revolute_count() + 2 * r.prismatic_count() + G;
                // 40 residual rows per parameter: the fitted model's prediction error is
                // then about sqrt(1 + 1/40) of the floor, 1.2% above it.
                make_case(c, r, a, 40 * N / G, 300, measuring_noise(), seed);
                rcal::IdentifyOptions o;
                o.approach = a;
                o.sigma.position = 0.02e-3;
                o.sigma.angle = 0.005 * kDeg;
                const rcal::Identification id = run_fit(c, o);
                char what[96];
                std::snprintf(what, sizeof(what), "%s %s G=%d", name, rcal::approach_name(a), G);
                assert_int_equal(id.runs[0].selected.size(), c.model.params.size());
                compare_with_truth(c, id.runs[0], t, what);
                expect_near_floor(c, id, 0.05, what);
                // The reduced chi-square of correctly weighted data is near 1.
                const double chi2 = id.runs[0].fit.resolution.chi2_reduced;
                if (!(chi2 > 0.7 && chi2 < 1.3)) {
                    fail_msg("%s: reduced chi-square %.3f", what, chi2);
                }
                ++fits;
            }
        }
    }
    assert_true(fits >= (kSanitized ? 8 : 72));
    // 3 std: about 0.3% of normal estimates lie beyond; allow 1%.
    print_message("%d fits, %d parameters compared, %d beyond 3 std, worst %.2f std\n", fits, t.compared, t.beyond3,
                  t.worst);
    assert_true(t.beyond3 * 100 <= t.compared);
}

// A true robot given as a D&H table of its own: every D&H number, the base and the
// tool off by N(0, 0.5 mm) / N(0, 0.05 deg), its poses by the reference D&H product
// (no error model, no compiled chain, no firmware). Each approach's model is complete,
// so it represents that robot: the fit reaches the floor, the measurement noise alone
// as the same product sees it.
void test_fit_reaches_the_floor_of_a_true_dh_table(void**)
{
    int fits = 0;
    std::uint64_t seed = 600;
    for (const char* name : {"puma560", "mdh7", "gantry", "seed5"}) {
        for (const int G : {3, 6}) {
            ++seed;
            const rcal::Robot nominal = arm(name, G);
            rcal_test::DhRobot truth = rcal_test::dh_of(nominal);
            rcal::Rng rng(seed);
            const double e = 0.5e-3;
            const double w = 0.05 * kDeg;
            const auto rigid = [&rng, e, w]() {
                return rcal_test::ref_xyz_rpy(Eigen::Vector3d(e * rng.normal(), e * rng.normal(), e * rng.normal()),
                                              Eigen::Vector3d(w * rng.normal(), w * rng.normal(), w * rng.normal()));
            };
            truth.base = truth.base * rigid();
            for (rcal_test::DhJoint& j : truth.joints) {
                j.theta += w * rng.normal();
                j.d += e * rng.normal();
                j.a += e * rng.normal();
                j.alpha += w * rng.normal();
            }
            truth.tool = truth.tool * rigid();
            const auto fk = [&truth](const Eigen::VectorXd& q) { return rcal_test::dh_fk(truth, q); };
            const int N = 4 * nominal.revolute_count() + 2 * nominal.prismatic_count() + G;
            const int cal = 40 * N / G;
            rcal::SimulationOptions so = measuring_noise();
            so.poses = cal + 300;
            so.seed = seed;
            Case c;
            c.robot = nominal;
            c.data = rcal_test::reference_poses(nominal, fk, so);
            c.data.file = nominal.name + ".csv";
            c.data.has_set = true;
            for (int k = 0; k < so.poses; ++k) {
                c.data.poses[static_cast<size_t>(k)].set =
                    k < cal ? rcal::PoseSet::Calibration : rcal::PoseSet::Control;
            }
            for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
                if (kSanitized && (static_cast<int>(a) + G + static_cast<int>(seed)) % 3 != 0) {
                    continue;
                }
                rcal::IdentifyOptions o;
                o.approach = a;
                o.sigma.position = 0.02e-3;
                o.sigma.angle = 0.005 * kDeg;
                // Wider than the 5 deg default: Modified Incremental represents this PUMA
                // 560 (tool tilted 0.2 rad off the flange axis, G = 6) with dq6 = 6.0 deg
                // and dgamma6 = -5.9 deg (rotations about nearly parallel axes; the linear
                // solver, unbounded, finds them and reaches the floor), so at the default
                // bound Ipopt stops on it at 5x the floor (reduced chi-square 13).
                o.bound_angle = 20.0 * kDeg;
                const rcal::Identification id = run_fit(c, o);
                const double floor = rcal_test::reference_mean_mm(fk, c.data, id.split.control);
                const double before = id.before.control.position_mm.mean;
                const double got = id.runs[0].after.control.position_mm.mean;
                if (!(got <= 1.05 * floor && before > 20.0 * floor)) {
                    fail_msg("%s %s G=%d: control mean %.5f mm (nominal %.4f mm), floor %.5f mm", name,
                             rcal::approach_name(a), G, got, before, floor);
                }
                ++fits;
            }
        }
    }
    assert_true(fits >= (kSanitized ? 6 : 24));
}

// The estimators on one data set: linear (the same least squares) meets ipopt's
// minimum, kalman comes within a fraction of a std, amoeba (another criterion, E_op)
// within 3 std; all near the floor. Amoeba on a small arm: Nelder-Mead needs
// thousands of evaluations per parameter.
void check_solvers(const rcal::Robot& robot, const std::vector<rcal::Solver>& solvers, const int cal)
{
    Case c;
    make_case(c, robot, rcal::Approach::ModInc, cal, 40, measuring_noise(), 7);
    rcal::IdentifyOptions o;
    o.solvers = solvers;
    o.sigma.position = 0.02e-3;
    o.sigma.angle = 0.005 * kDeg;
    const rcal::Identification id = run_fit(c, o);
    const Eigen::VectorXd& ref = id.runs[0].fit.x;
    const Eigen::VectorXd& sd = id.runs[0].fit.resolution.std;
    for (size_t r = 1; r < id.runs.size(); ++r) {
        assert_true(rcal::meaningless(id, r).empty());
        const rcal::FitResult& f = id.runs[r].fit;
        double worst = 0.0;
        for (Eigen::Index j = 0; j < ref.size(); ++j) {
            worst = std::max(worst, std::abs(f.x[j] - ref[j]) * id.problem_of(r).unit(static_cast<int>(j)) / sd[j]);
        }
        const double allowed = f.solver == rcal::Solver::Linear ? 1e-4 : f.solver == rcal::Solver::Kalman ? 0.2 : 3.0;
        if (!(worst <= allowed)) {
            fail_msg("%s: %.3g std from ipopt's solution (allowed %g)", rcal::solver_name(f.solver), worst, allowed);
        }
        const double fl = rcal_test::reference_mean_mm(c.true_chain, c.data, id.split.control);
        assert_true(id.runs[r].after.control.position_mm.mean <= 1.1 * fl);
    }
}

void test_fit_the_four_solvers_agree(void**)
{
    check_solvers(arm("seed5", 5), {rcal::Solver::Ipopt, rcal::Solver::Linear, rcal::Solver::Kalman}, 80);
    check_solvers(arm("planar2r", 3), {rcal::Solver::Ipopt, rcal::Solver::Amoeba}, 40);
}

// Dime-style pose matching (known poses, encoder noise 0.018 deg) with errors in
// variables: truth recovered, control set at the floor; and the full-space and
// reduced forms reach the same minimum.
void test_fit_matching_mode_full_and_reduced_agree(void**)
{
    Case c;
    rcal::SimulationOptions dime;
    dime.noise_joint = 0.018 * kDeg;
    make_case(c, rcal::load_robot("tests/data/robots/seed5.yaml"), rcal::Approach::ModInc, 150, 40, dime, 11);
    rcal::IdentifyOptions o;
    o.mode = rcal::Mode::Matching;
    o.fit.eiv_form = rcal::EivForm::Full;
    const rcal::Identification full = run_fit(c, o);
    assert_true(full.eiv && !full.runs[0].fit.reduced);
    o.fit.eiv_form = rcal::EivForm::Reduced;
    const rcal::Identification reduced = run_fit(c, o);
    assert_true(reduced.runs[0].fit.reduced);
    Tally t;
    compare_with_truth(c, full.runs[0], t, "matching full");
    expect_near_floor(c, full, 0.05, "matching full");
    const Eigen::VectorXd& sd = full.runs[0].fit.resolution.std;
    for (Eigen::Index j = 0; j < sd.size(); ++j) {
        const double d = std::abs(full.runs[0].fit.delta[j] - reduced.runs[0].fit.delta[j]);
        if (!(d <= 1e-3 * sd[j])) {
            fail_msg("parameter %ld: full and reduced differ by %.3g std", static_cast<long>(j), d / sd[j]);
        }
        RCAL_ASSERT_NEAR(full.runs[0].fit.resolution.std[j], reduced.runs[0].fit.resolution.std[j], 0,
                         1e-6);
    }
    RCAL_ASSERT_NEAR(full.runs[0].fit.resolution.chi2, reduced.runs[0].fit.resolution.chi2, 0, 1e-9);
}

// Noisy encoders and a precise tracker: the plain fit puts the joint noise into the
// pose residuals unweighted; errors in variables weighs it properly. Measured by the
// calibrated models' accuracy on noise-free poses (true joints, true poses).
void test_fit_errors_in_variables_beat_the_plain_fit(void**)
{
    Case c;
    rcal::SimulationOptions so;
    so.noise_joint = 0.05 * kDeg;
    so.noise_position = 0.005e-3;
    so.noise_angle = 0.002 * kDeg;
    make_case(c, arm("puma560", 6), rcal::Approach::ModInc, 120, 1, so, 21);
    rcal::SimulationOptions exact;
    exact.poses = 200;
    exact.seed = 99;
    const rcal::Dataset check = rcal_test::reference_poses(c.robot, c.true_chain, exact);
    double error[2] = {0, 0};
    for (const bool eiv : {false, true}) {
        rcal::IdentifyOptions o;
        o.eiv = eiv;
        o.sigma.position = 0.005e-3;
        o.sigma.angle = 0.002 * kDeg;
        o.sigma.joint = 0.05 * kDeg;
        const rcal::Identification id = run_fit(c, o);
        const rcal::PoseErrors e = rcal::compute_pose_errors(id.model.chain.compile(id.runs[0].fit.delta), check);
        error[eiv ? 1 : 0] = rcal::summarize(e).position_mm.mean;
    }
    print_message("accuracy on exact poses: plain %.5f mm, errors in variables %.5f mm\n", error[0], error[1]);
    assert_true(error[1] < 0.7 * error[0]);
}

// A tracker placed anywhere (base: auto): registered in closed form, then fitted, the
// calibration's nominal chain in the registered frame.
void test_fit_registers_an_unknown_measurement_frame(void**)
{
    rcal::Robot tracked = rcal::load_robot("tests/data/robots/puma560.yaml");
    tracked.world_T_base.linear() = rcal::rotation_exp(Eigen::Vector3d(0.4, -1.1, 2.0));
    tracked.world_T_base.translation() << 2.5, -1.2, 0.7;
    Case c;
    make_case(c, tracked, rcal::Approach::ModInc, 150, 40, measuring_noise(), 31);
    rcal::Robot described = c.robot;
    described.base_auto = true;
    described.world_T_base = Eigen::Isometry3d::Identity();
    Case fitted = c;
    fitted.robot = described;
    rcal::IdentifyOptions o;
    o.sigma.position = 0.02e-3;
    o.sigma.angle = 0.005 * kDeg;
    const rcal::Identification id = run_fit(fitted, o);
    assert_true(id.registration.registered);
    assert_string_equal(id.registration.reason.c_str(), "base: auto");
    expect_near_floor(c, id, 0.05, "base auto");
    // The registered nominal frame is within the errors' size of the true one.
    RCAL_ASSERT_NEAR((id.robot.world_T_base.translation() - tracked.world_T_base.translation()).norm(), 0, 0.01, 0);
    const rcal::Calibration cal = rcal::calibration_of(id, described);
    // The record's chains are the described robot's frame; its registration puts the
    // robot within the errors' size of where the fit's registration put it.
    const rcal_model_t own_nominal = rcal::nominal_chain(described).compile();
    assert_memory_equal(&cal.nominal, &own_nominal, sizeof(cal.nominal));
    const Eigen::Isometry3d nominal0 = rcal::from_firmware(cal.registration) * rcal::from_firmware(cal.nominal.link[0]);
    RCAL_ASSERT_NEAR((nominal0.translation() - id.robot.world_T_base.translation()).norm(), 0, 0.01, 0);
    // A base only roughly right (200 mm off) is registered too, with the reason.
    rcal::Robot rough = c.robot;
    rough.world_T_base.translation() += Eigen::Vector3d(0.2, 0, 0);
    fitted.robot = rough;
    const rcal::Identification id2 = run_fit(fitted, o);
    assert_true(id2.registration.registered);
    assert_true(id2.registration.reason.find("> 20 mm") != std::string::npos);
    expect_near_floor(c, id2, 0.05, "rough base");
}

// Joint 1 never moves: the base and link 1 become one rigid transform, and two of
// their parameters cannot be resolved. The analysis names them; the others are fine.
void test_fit_names_what_the_data_cannot_resolve(void**)
{
    Case c;
    make_case(c, arm("puma560", 6), rcal::Approach::ModInc, 100, 0, measuring_noise(), 41);
    for (rcal::Pose& p : c.data.poses) {
        p.q[0] = 0.3;
    }
    rcal::IdentifyOptions o;
    const rcal::Identification id = rcal::identify(c.robot, c.data, o);
    const std::string why = rcal::meaningless(id, 0);
    assert_false(why.empty());
    const rcal::Resolution& res = id.runs[0].fit.resolution;
    // Before joint 2 the base, joint 1 and link 1 are now one rigid transform whose
    // rotation about joint 2's axis is dq2; joints 2 and 3 are parallel, so a
    // translation along them is one more: 4 of the model's 30.
    assert_int_equal(res.unresolved.size(), 4);
    assert_true(why.find("cannot resolve") != std::string::npos);
    assert_true(why.find("joint 1 moves over 0") != std::string::npos);
    for (const int j : res.unresolved) {
        assert_true(why.find(c.model.params[static_cast<size_t>(id.runs[0].selected[static_cast<size_t>(j)])].name) !=
                    std::string::npos);
        assert_false(std::isfinite(res.std[j]));
    }
    assert_false(std::isfinite(res.condition));
    // Too few poses for the parameters: refused before any solve.
    Case few;
    make_case(few, arm("puma560", 6), rcal::Approach::ModInc, 4, 0, measuring_noise(), 42);
    bool threw = false;
    try {
        (void)rcal::identify(few.robot, few.data, o);
    } catch (const rcal::ComputeError& e) {
        threw = std::string(e.what()).find("24 residual rows") != std::string::npos;
    }
    assert_true(threw);
}

// Forward selection (Sec. 11.3): a truth with errors only on the base, the joint
// offsets and one link length; started from the base and the offsets, the selection
// adds that length and stops.
void test_fit_forward_selection_adds_what_is_missing(void**)
{
    Case c;
    make_case(c, rcal::load_robot("tests/data/robots/seed5.yaml"), rcal::Approach::ModInc, 100, 20, measuring_noise(), 51);
    std::vector<std::string> start;
    for (size_t k = 0; k < c.model.params.size(); ++k) {
        const rcal::Parameter& p = c.model.params[k];
        const bool base_or_offset = p.frame == "base" || p.joint_offset >= 0;
        if (base_or_offset) {
            start.push_back(p.name);
        } else if (p.name != "da2") {
            c.truth[static_cast<Eigen::Index>(k)] = 0.0;
        }
    }
    const int da2 = static_cast<int>(std::find_if(c.model.params.begin(), c.model.params.end(),
                                                  [](const rcal::Parameter& p) { return p.name == "da2"; }) -
                                     c.model.params.begin());
    c.truth[da2] = 2e-3;
    c.true_chain = c.model.chain.compile(c.truth);
    rcal::SimulationOptions so = measuring_noise();
    so.poses = 120;
    so.seed = 52;
    const rcal::Dataset fresh = rcal_test::reference_poses(c.robot, c.true_chain, so);
    for (size_t k = 0; k < fresh.poses.size(); ++k) {
        const rcal::PoseSet set = c.data.poses[k].set;
        c.data.poses[k] = fresh.poses[k];
        c.data.poses[k].set = set;
    }
    rcal::IdentifyOptions o;
    o.params = start;
    o.select.mode = rcal::SelectMode::InSample;
    o.sigma.position = 0.02e-3;
    o.sigma.angle = 0.005 * kDeg;
    const rcal::Identification id = run_fit(c, o);
    const rcal::IdentifyRun& run = id.runs[0];
    assert_int_equal(run.added.size(), 1);
    assert_int_equal(run.added[0], da2);
    // The curve: the starting set, da2 (kept), the best next one (under 5%, not kept).
    assert_true(run.steps.size() == 3 && run.steps[1].accepted && !run.steps[2].accepted);
    assert_int_equal(run.steps[1].added, da2);
    expect_near_floor(c, id, 0.05, "selection");
}

// The analysis of an Ipopt fit without errors in variables takes Ipopt's own last
// linearisation at the solution: the same standard deviations, covariance and chi2 as
// an analysis that linearises the reduced problem itself.
void test_fit_analysis_from_ipopts_last_linearisation(void**)
{
    for (const int G : {3, 6}) {
        Case c;
        make_case(c, arm("puma560", G), rcal::Approach::ModInc, 60, 10, measuring_noise(), 11);
        rcal::IdentifyOptions o;
        o.sigma.position = 0.02e-3;
        o.sigma.angle = 0.005 * kDeg;
        const rcal::Identification id = run_fit(c, o);
        const rcal::FitResult& f = id.runs[0].fit;
        assert_int_equal(f.report.normal_at_x.rows(), f.x.size());  // the path is taken
        const rcal::Resolution own = rcal::analyze(id.problem_of(0), f.x, f.z, 1);
        const rcal::Resolution& got = f.resolution;
        RCAL_ASSERT_NEAR(got.chi2, own.chi2, 0, 1e-12);
        RCAL_ASSERT_VEC_NEAR(got.std.data(), own.std.data(), static_cast<size_t>(own.std.size()), 0, 1e-10);
        RCAL_ASSERT_NEAR((got.covariance - own.covariance).cwiseAbs().maxCoeff(), 0,
                         1e-10 * own.covariance.cwiseAbs().maxCoeff(), 0);
        assert_true(got.unresolved == own.unresolved);
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_recovers_the_truth_every_arm_approach_and_g),
        cmocka_unit_test(test_fit_reaches_the_floor_of_a_true_dh_table),
        cmocka_unit_test(test_fit_the_four_solvers_agree),
        cmocka_unit_test(test_fit_matching_mode_full_and_reduced_agree),
        cmocka_unit_test(test_fit_errors_in_variables_beat_the_plain_fit),
        cmocka_unit_test(test_fit_registers_an_unknown_measurement_frame),
        cmocka_unit_test(test_fit_names_what_the_data_cannot_resolve),
        cmocka_unit_test(test_fit_forward_selection_adds_what_is_missing),
        cmocka_unit_test(test_fit_analysis_from_ipopts_last_linearisation),
    };
    return cmocka_run_group_tests_name("fit", tests, nullptr, nullptr);
}
