// The error models of Sec. 4-10 against independent truth: the Stanford arm's Table 3
// (all three approaches, eliminated terms, external split), the 25 parameters of the
// chapter's measuring robot (Sec. 11.2), Table 2's relation between a joint offset and
// the terms of the next two links, and, for a family of arms, every approach and G:
// exactly N parameters, full rank, nominal kinematics kept, and identification
// columns equal to central finite differences of the host's own chain product;
// golden listings of a few models (tests/data/models/), reviewed by hand.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "rcal_test_ur10.hpp"
#include "util/errors.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kRobots = "tests/data/robots/";
const double kPi = 3.14159265358979323846;

rcal::Robot robot(const std::string& name) { return rcal::load_robot(std::string(kRobots) + name + ".yaml"); }

rcal::Robot measured(rcal::Robot r, const int G)
{
    r.measure = G == 3 ? rcal::Measure::Position : G == 5 ? rcal::Measure::Axis : rcal::Measure::Pose;
    return r;
}

std::set<std::string> names(const rcal::ErrorModel& m, const bool external_only = false)
{
    std::set<std::string> s;
    for (const rcal::Parameter& p : m.params) {
        if (!external_only || p.external) {
            s.insert(p.name);
        }
    }
    return s;
}

std::set<std::string> words(const std::string& text)
{
    std::set<std::string> s;
    size_t at = 0;
    while (at < text.size()) {
        const size_t end = std::min(text.find(' ', at), text.size());
        if (end > at) {
            s.insert(text.substr(at, end - at));
        }
        at = end + 1;
    }
    return s;
}

void expect_set(const std::set<std::string>& got, const std::string& want, const char* what)
{
    if (got != words(want)) {
        std::string g;
        for (const std::string& n : got) {
            g += n + " ";
        }
        fail_msg("%s: got {%s}, want {%s}", what, g.c_str(), want.c_str());
    }
}

const rcal::Elimination* eliminated(const rcal::ErrorModel& m, const std::string& name)
{
    for (const rcal::Elimination& e : m.eliminated) {
        if (e.name == name) {
            return &e;
        }
    }
    return nullptr;
}

const rcal::Parameter& param(const rcal::ErrorModel& m, const std::string& name)
{
    for (const rcal::Parameter& p : m.params) {
        if (p.name == name) {
            return p;
        }
    }
    fail_msg("no parameter %s", name.c_str());
    return m.params.front();
}

// Sec. 10: the modified incremental set keeps every joint offset; dq_i makes one
// B/C term redundant each.
void test_model_stanford_modinc_is_table3(void**)
{
    const rcal::ErrorModel m = rcal::build_error_model(robot("stanford"), rcal::Approach::ModInc);
    assert_int_equal(m.N, 28);
    assert_int_equal(m.params.size(), 28);
    assert_int_equal(m.N_internal, 16);
    assert_true(m.deficient.empty());
    expect_set(names(m),
               "dalpha0 dbeta0 da0 db0 dq1 dalpha1 da1 db1 dq2 dalpha2 dq3 dalpha3 dbeta3 da3 db3 "
               "dq4 dalpha4 da4 dq5 dalpha5 da5 db5 dq6 dbeta6 dalpha6 dc6 db6 da6",
               "modinc parameters");
    assert_int_equal(m.eliminated.size(), 6);
    const char* const pairs[6][2] = {{"dbeta1", "dq1"}, {"dbeta2", "dq2"}, {"db4", "dq3"},
                                     {"dbeta4", "dq4"}, {"dbeta5", "dq5"}, {"dgamma6", "dq6"}};
    for (const auto& pr : pairs) {
        const rcal::Elimination* e = eliminated(m, pr[0]);
        assert_non_null(e);
        assert_int_equal(e->redundant_with.size(), 1);
        assert_string_equal(e->redundant_with[0].c_str(), pr[1]);
        RCAL_ASSERT_NEAR(std::abs(e->coefficients[0]), 1.0, 1e-9, 0);
        assert_string_equal(e->reason.c_str(), "redundant");
    }
    expect_set(names(m, true), "dalpha0 dbeta0 da0 db0 db1 dq1 dq6 dbeta6 dalpha6 dc6 db6 da6", "modinc external");
    for (int j = 0; j < 6; ++j) {
        assert_int_equal(param(m, "dq" + std::to_string(j + 1)).joint_offset, j);
    }
    assert_true(param(m, "dq3").kind == rcal::ParamKind::Translation);
}

void test_model_stanford_inc_is_table3(void**)
{
    const rcal::ErrorModel m = rcal::build_error_model(robot("stanford"), rcal::Approach::Inc);
    assert_int_equal(m.params.size(), 28);
    assert_true(m.eliminated.empty());
    expect_set(names(m),
               "dalpha0 dbeta0 da0 db0 dalpha1 dbeta1 da1 db1 dalpha2 dbeta2 dalpha3 dbeta3 da3 db3 "
               "dalpha4 dbeta4 da4 db4 dalpha5 dbeta5 da5 db5 dgamma6 dbeta6 dalpha6 dc6 db6 da6",
               "inc parameters");
    expect_set(names(m, true), "dalpha0 dbeta0 da0 db0 db1 dbeta1 dgamma6 dbeta6 dalpha6 dc6 db6 da6",
               "inc external");
}

// Table 3's ED&H column: a Hayati base, D&H links, PR after the prismatic joint, R6;
// h3 and h4 dropped, the nominal values of the table.
void test_model_stanford_edh_is_table3(void**)
{
    const rcal::ErrorModel m = rcal::build_error_model(robot("stanford"), rcal::Approach::EDH);
    assert_int_equal(m.params.size(), 28);
    expect_set(names(m),
               "theta0 l0 phi0 beta0 theta1 h1 l1 phi1 theta2 h2 l2 phi2 l3 phi3 beta3 theta4 l4 phi4 "
               "theta5 h5 l5 phi5 gamma6 beta6 alpha6 c6 b6 a6",
               "edh parameters");
    assert_int_equal(m.eliminated.size(), 2);
    assert_non_null(eliminated(m, "h3"));
    assert_non_null(eliminated(m, "h4"));
    assert_string_equal(eliminated(m, "h3")->redundant_with[0].c_str(), "h2");
    assert_string_equal(eliminated(m, "h4")->redundant_with[0].c_str(), "l3");
    const struct {
        const char* name;
        double value;
    } nominal[] = {{"theta0", 0},        {"l0", 0.2},         {"phi0", 0},    {"beta0", 0},         {"theta1", 0},
                   {"h1", 0.4},          {"l1", 0},           {"phi1", kPi / 2}, {"theta2", 0},     {"h2", 0.15},
                   {"l2", 0},            {"phi2", kPi / 2},   {"l3", 0.3},    {"phi3", 0},          {"beta3", 0},
                   {"theta4", 0},        {"l4", 0},           {"phi4", -kPi / 2}, {"theta5", 0},    {"h5", 0},
                   {"l5", 0},            {"phi5", kPi / 2},   {"gamma6", 0},  {"beta6", 0},         {"alpha6", 0},
                   {"c6", 0.1},          {"b6", 0},           {"a6", 0}};
    for (const auto& nv : nominal) {
        RCAL_ASSERT_NEAR(param(m, nv.name).nominal, nv.value, 1e-12, 0);
    }
    expect_set(names(m, true), "theta0 l0 phi0 beta0 h1 theta1 gamma6 beta6 alpha6 c6 b6 a6", "edh external");
    // Eq. 20: the joint variables ride on theta (R), l of the PR link (P) and gamma6.
    const char* const offsets[6] = {"theta1", "theta2", "l3", "theta4", "theta5", "gamma6"};
    for (int j = 0; j < 6; ++j) {
        assert_int_equal(param(m, offsets[j]).joint_offset, j);
    }
}

// Sec. 11.2: 5 revolute joints, point and tool axis measured: 25 parameters; the
// ED&H base of Eq. 33 and the Hayati link between the parallel axes 2 and 3.
void test_model_seed5_has_25_parameters_with_g5(void**)
{
    const rcal::Robot r = robot("seed5");
    assert_int_equal(r.G(), 5);
    for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
        const rcal::ErrorModel m = rcal::build_error_model(r, a);
        assert_int_equal(m.N, 25);
        assert_int_equal(m.params.size(), 25);
        assert_int_equal(m.identifiability.rank, 25);
        assert_int_equal(m.N_internal, 14);
    }
    const rcal::ErrorModel e = rcal::build_error_model(r, rcal::Approach::EDH);
    const std::set<std::string> n = names(e);
    for (const char* want : {"X0", "Y0", "chi0", "psi0", "theta2", "l2", "phi2", "beta2"}) {
        assert_true(n.count(want) == 1);
    }
    assert_true(n.count("h2") == 0);
    RCAL_ASSERT_NEAR(param(e, "l2").nominal, 0.32, 1e-12, 0);
    RCAL_ASSERT_NEAR(param(e, "theta2").nominal, kPi / 2, 1e-12, 0);
    // The rotation about the tool axis is what G = 5 does not see.
    assert_int_equal(e.eliminated.size(), 1);
    assert_string_equal(e.eliminated[0].name.c_str(), "beta5");
    assert_string_equal(e.eliminated[0].reason.c_str(), "not seen with G = 5");
}

// Table 2 (Sec. 9): with consecutive axes i, i+1 at distance l_i and twist 90 deg,
// j5 - j9 - l_i j12 = 0: db_{i+1} = (dq_i - dbeta_i) / l_i.
void test_model_table2_relation(void**)
{
    const rcal::Robot r = rcal::parse_robot(R"(name: table2
units: {length: m, angle: deg}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0, d: 0, a: 0.3, alpha: 90}
  - {type: R, theta: 0, d: 0, a: 0.25, alpha: -90}
  - {type: R, theta: 0, d: 0, a: 0, alpha: 0}
tool: {xyz: [0.05, 0.02, 0.1], rpy: [0, 0, 0]}
measure: pose
)",
                                            "table2.yaml");
    const rcal::ErrorModel m = rcal::build_error_model(r, rcal::Approach::ModInc);
    assert_int_equal(m.params.size(), 18);
    const rcal::Elimination* e = eliminated(m, "db2");
    assert_non_null(e);
    assert_int_equal(e->redundant_with.size(), 2);
    for (size_t k = 0; k < 2; ++k) {
        const std::string& n = e->redundant_with[k];
        assert_true(n == "dq1" || n == "dbeta1");
        RCAL_ASSERT_NEAR(e->coefficients[k], (n == "dq1" ? 1.0 : -1.0) / 0.3, 1e-9, 0);
    }
}

// Random parameter errors: rotations and translations of a few percent.
Eigen::VectorXd random_delta(const rcal::ErrorModel& m, const double L, rcal::Rng& rng)
{
    Eigen::VectorXd d(static_cast<Eigen::Index>(m.params.size()));
    for (size_t k = 0; k < m.params.size(); ++k) {
        const double s = m.params[k].kind == rcal::ParamKind::Rotation ? 0.03 : 0.03 * L;
        d[static_cast<Eigen::Index>(k)] = (2.0 * rng.uniform() - 1.0) * s;
    }
    return d;
}

// Central differences of chain.fk (the plain product of factors, independent of the
// firmware and of the parameter frames) against the identification rows.
void check_columns_by_finite_differences(const rcal::Robot& r, const rcal::ErrorModel& m, rcal::Rng& rng)
{
    const double L = rcal::length_scale(r);
    const Eigen::Index n = static_cast<Eigen::Index>(m.params.size());
    const Eigen::VectorXd delta = random_delta(m, L, rng);
    const rcal::ParamFrames f = rcal::model_frames(m, delta);
    rcal_data_t data;
    rcal_data_init(&data, &f.model);
    std::vector<double> rows(static_cast<size_t>(m.G * n));
    const double h = 1e-6;
    for (const Eigen::VectorXd& q : rcal::sample_configurations(r, 2, rng.next())) {
        rcal_real_t qr[RCAL_MAX_JOINTS];
        for (Eigen::Index i = 0; i < q.size(); ++i) {
            qr[i] = q[i];
        }
        assert_int_equal(rcal_compute_fk(&f.model, &data, qr), RCAL_OK);
        rcal::identification_rows(m, f, data, rows.data());
        const Eigen::Isometry3d T = m.chain.fk(q, delta);
        for (Eigen::Index k = 0; k < n; ++k) {
            Eigen::VectorXd dp = delta;
            Eigen::VectorXd dm = delta;
            dp[k] += h;
            dm[k] -= h;
            const Eigen::Isometry3d Tp = m.chain.fk(q, dp);
            const Eigen::Isometry3d Tm = m.chain.fk(q, dm);
            const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
            const Eigen::Vector3d w = rcal::rotation_log(Tp.linear() * Tm.linear().transpose()) / (2 * h);
            double want[6] = {v.x(), v.y(), v.z(), w.x(), w.y(), w.z()};
            if (m.G == 5) {
                want[3] = w.dot(T.linear().col(0));
                want[4] = w.dot(T.linear().col(1));
            }
            for (int row = 0; row < m.G; ++row) {
                const double tol = row < 3 ? 1e-7 * L : 1e-7;
                const double got = rows[static_cast<size_t>(row * n + k)];
                if (!(std::abs(got - want[row]) <= tol)) {
                    fail_msg("%s %s G=%d: column %s row %d: %.12g, finite differences %.12g", r.name.c_str(),
                             rcal::approach_name(m.approach), m.G, m.params[static_cast<size_t>(k)].name.c_str(), row,
                             got, want[row]);
                }
            }
        }
    }
}

struct Arm {
    const char* file;
    int internal_extra;  ///< internal parameters beyond Eq. 13 (base and tool motions overlap)
};

// Each arm with its tool point moved off the last joint axis, so every G sees every
// joint (the on-axis case is test_model_deficient_geometry_is_reported).
void test_model_family_every_approach_and_g(void**)
{
    const Arm arms[] = {{"planar2r", 1}, {"scara", 1},  {"puma560", 0}, {"ur5", 0}, {"ur10", 0},
                        {"stanford", 0}, {"mdh7", 0},   {"gantry", 3},  {"seed5", 0}};
    rcal::Rng rng(42);
    int checked = 0;
    for (const Arm& arm : arms) {
        rcal::Robot base;
        if (std::string(arm.file) == "ur10") {
            const std::string dir = rcal_test::ur10_dir();
            if (dir.empty()) {
                fail_msg("%s", rcal_test::ur10_absent_message().c_str());
            }
            base = rcal::load_robot(dir + "/robot.yaml");
        } else {
            base = robot(arm.file);
        }
        const double L = rcal::length_scale(base);
        base.flange_T_tool = base.flange_T_tool * rcal::trans_t(rcal::Axis::X, 0.03 * L) *
                             rcal::trans_t(rcal::Axis::Y, -0.02 * L) * rcal::rot_t(rcal::Axis::X, 0.2);
        const rcal::Chain nominal = rcal::nominal_chain(base);
        for (const int G : {3, 5, 6}) {
            const rcal::Robot r = measured(base, G);
            for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
                const rcal::ErrorModel m = rcal::build_error_model(r, a);
                const int N = 4 * r.revolute_count() + 2 * r.prismatic_count() + G;
                if (static_cast<int>(m.params.size()) != N || m.N != N || !m.deficient.empty() ||
                    m.identifiability.rank != N) {
                    fail_msg("%s %s G=%d: %zu parameters, rank %d, want %d", r.name.c_str(), rcal::approach_name(a), G,
                             m.params.size(), m.identifiability.rank, N);
                }
                assert_int_equal(m.N_internal, m.N_internal_eq13() + arm.internal_extra);
                for (size_t k = 0; k < m.params.size(); ++k) {
                    assert_int_equal(m.chain.factors[static_cast<size_t>(m.params[k].factor)].param,
                                     static_cast<int>(k));
                }
                for (const Eigen::VectorXd& q : rcal::sample_configurations(r, 2, 9)) {
                    const Eigen::Isometry3d want = nominal.fk(q);
                    const Eigen::Isometry3d got = m.chain.fk(q);
                    RCAL_ASSERT_NEAR((got.translation() - want.translation()).norm(), 0, 1e-12 * L, 0);
                    RCAL_ASSERT_NEAR((got.linear() - want.linear()).norm(), 0, 1e-12, 0);
                }
                check_columns_by_finite_differences(r, m, rng);
                ++checked;
            }
        }
    }
    assert_true(checked >= 8 * 9);
}

// A tool mounted square to the flange puts Eq. 19's R(z) R(y) R(x) at gimbal lock; the
// gripper then switches to R(z) R(x) R(y) and stays complete.
void test_model_edh_tool_square_to_flange(void**)
{
    rcal::Robot r = robot("puma560");
    r.flange_T_tool = rcal::trans_t(rcal::Axis::X, 0.05) * rcal::rot_t(rcal::Axis::Y, kPi / 2);
    const rcal::ErrorModel m = rcal::build_error_model(r, rcal::Approach::EDH);
    assert_int_equal(m.params.size(), 30);
    assert_true(m.deficient.empty());
    RCAL_ASSERT_NEAR(param(m, "beta6").nominal, kPi / 2, 1e-12, 0);
    const auto& f = m.chain.factors;
    assert_true(f[static_cast<size_t>(param(m, "alpha6").factor)].axis == rcal::Axis::X);
    assert_true(param(m, "alpha6").factor < param(m, "beta6").factor);
    rcal::Rng rng(5);
    check_columns_by_finite_differences(r, m, rng);
}

// G = 3 with the tool point on the last joint axis: that joint cannot move the point,
// so its axis direction and offset are lost. The model says so, by name.
void test_model_deficient_geometry_is_reported(void**)
{
    const rcal::Robot r = robot("scara_on_axis");
    for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
        const rcal::ErrorModel m = rcal::build_error_model(r, a);
        assert_int_equal(m.N, 17);
        assert_int_equal(m.params.size(), 15);
        assert_int_equal(m.identifiability.rank, 15);
        // Exactly the deficit, except one name per kept candidate that stands in for no
        // dropped one in particular (then it is named as kept in replaced).
        size_t unassigned = 0;
        for (const auto& sub : m.replaced) {
            unassigned += sub.first.empty() ? 1U : 0U;
            assert_true(names(m).count(sub.second) == 1);
        }
        assert_int_equal(m.deficient.size(), 2 + unassigned);
        for (const std::string& d : m.deficient) {
            assert_true(names(m).count(d) == 0);
            const rcal::Elimination* e = eliminated(m, d);
            assert_non_null(e);
            assert_string_equal(e->reason.c_str(), "not identifiable in this geometry");
        }
    }
    const std::set<std::string> edh = words("phi3 beta3 gamma4");
    const rcal::ErrorModel e = rcal::build_error_model(r, rcal::Approach::EDH);
    assert_true(std::set<std::string>(e.deficient.begin(), e.deficient.end()) == edh);
    const rcal::ErrorModel mi = rcal::build_error_model(r, rcal::Approach::ModInc);
    assert_true(std::count(mi.deficient.begin(), mi.deficient.end(), "dq4") == 1);
    // The same arm with its point off the axis is complete (test above); and the PUMA
    // with its point on joint 6's axis loses two as well.
    const rcal::ErrorModel p = rcal::build_error_model(measured(robot("puma560"), 3), rcal::Approach::Inc);
    assert_int_equal(p.params.size(), 25);
    assert_false(p.deficient.empty());
}

// What a fit builds (ModelDetail::Parameters) is the same set as `rcal model`.
void test_model_fit_detail_keeps_the_same_set(void**)
{
    for (const char* name : {"seed5", "puma560", "gantry", "scara_on_axis"}) {
        const rcal::Robot r = robot(name);
        for (const rcal::Approach a : {rcal::Approach::EDH, rcal::Approach::Inc, rcal::Approach::ModInc}) {
            const rcal::ErrorModel full = rcal::build_error_model(r, a);
            const rcal::ErrorModel lean = rcal::build_error_model(r, a, rcal::ModelDetail::Parameters);
            assert_true(names(full) == names(lean));
            assert_true(full.deficient == lean.deficient);
            assert_int_equal(full.chain.factors.size(), lean.chain.factors.size());
            for (size_t k = 0; k < full.chain.factors.size(); ++k) {
                assert_int_equal(full.chain.factors[k].param, lean.chain.factors[k].param);
            }
            assert_int_equal(full.eliminated.size(), lean.eliminated.size());
            assert_int_equal(lean.N_internal, 0);
        }
    }
}

// A model as a reviewable text: counts, every kept parameter (name, kind, frame,
// class, nominal value to 6 digits), every eliminated candidate with what it is
// redundant with and why, rank and condition number (3 digits): what must not change
// from run to run, machine to machine, or between the optimised and the sanitizer build.
std::string model_listing(const std::string& name, const rcal::ErrorModel& m)
{
    std::string out;
    char line[256];
    std::snprintf(line, sizeof(line), "# rcal model %s.yaml --approach %s (G = %d)\n", name.c_str(),
                  rcal::approach_name(m.approach), m.G);
    out += line;
    std::snprintf(line, sizeof(line), "N = 4R + 2P + G = 4*%d + 2*%d + %d = %d; kept %zu; internal %d (Eq. 13: %d)\n",
                  m.R, m.P, m.G, m.N, m.params.size(), m.N_internal, m.N_internal_eq13());
    out += line;
    std::snprintf(line, sizeof(line), "rank %d over %d configurations, condition %.3g\n", m.identifiability.rank,
                  m.identifiability.configurations, m.identifiability.condition);
    out += line;
    for (size_t k = 0; k < m.params.size(); ++k) {
        const rcal::Parameter& p = m.params[k];
        // + 0.0: no "-0" for a nominal value that is zero.
        std::snprintf(line, sizeof(line), "%3zu %-8s %-11s %-8s %-8s %.6g\n", k + 1, p.name.c_str(),
                      rcal::kind_name(p.kind), p.frame.c_str(), p.external ? "external" : "internal", p.nominal + 0.0);
        out += line;
    }
    for (const rcal::Elimination& e : m.eliminated) {
        std::string with;
        for (const std::string& w : e.redundant_with) {
            with += (with.empty() ? "" : " ") + w;
        }
        std::snprintf(line, sizeof(line), "eliminated %-8s %-11s %s [%s]\n", e.name.c_str(), rcal::kind_name(e.kind),
                      e.reason.c_str(), with.c_str());
        out += line;
    }
    return out;
}

// The models against golden listings committed from a reviewed run
// (tests/data/models/, see its README: each count checked by hand), for both build
// types that run the tests; and two runs in one process give the same model.
// RCAL_TEST_WRITE_MODELS=1 rewrites the listings instead (then review the diff).
void test_model_same_answer_every_run(void**)
{
    const rcal::Robot r = robot("mdh7");
    const rcal::ErrorModel a = rcal::build_error_model(r, rcal::Approach::ModInc);
    const rcal::ErrorModel b = rcal::build_error_model(r, rcal::Approach::ModInc);
    assert_int_equal(a.params.size(), b.params.size());
    for (size_t k = 0; k < a.params.size(); ++k) {
        assert_string_equal(a.params[k].name.c_str(), b.params[k].name.c_str());
        assert_int_equal(a.params[k].external, b.params[k].external);
    }
    assert_true(a.identifiability.condition == b.identifiability.condition);

    const bool write = std::getenv("RCAL_TEST_WRITE_MODELS") != nullptr;
    const std::pair<const char*, rcal::Approach> golden[] = {
        {"mdh7", rcal::Approach::EDH},   {"mdh7", rcal::Approach::Inc},    {"mdh7", rcal::Approach::ModInc},
        {"seed5", rcal::Approach::ModInc}, {"gantry", rcal::Approach::EDH}, {"scara", rcal::Approach::Inc},
    };
    for (const auto& [name, approach] : golden) {
        const std::string got = model_listing(name, rcal::build_error_model(robot(name), approach));
        const std::string path =
            std::string("tests/data/models/") + name + "." + rcal::approach_name(approach) + ".txt";
        if (write) {
            std::ofstream(path) << got;
            continue;
        }
        std::ifstream in(path);
        if (!in) {
            fail_msg("%s: missing (RCAL_TEST_WRITE_MODELS=1 writes it; review it before committing)", path.c_str());
        }
        const std::string want((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (got != want) {
            fail_msg("%s differs from this build's model:\n--- want\n%s--- got\n%s", path.c_str(), want.c_str(),
                     got.c_str());
        }
    }
    assert_false(write);  // a run that rewrote the listings has checked nothing
}

void test_model_bad_description_names_file_and_line(void**)
{
    const std::string path = std::string(kRobots) + "bad_joint_key.yaml";
    try {
        (void)rcal::load_robot(path);
    } catch (const rcal::InputError& e) {
        const std::string msg = e.what();
        assert_true(msg.rfind(path + ":9:", 0) == 0);
        assert_true(msg.find("offset") != std::string::npos);
        return;
    }
    fail_msg("%s loaded without error", path.c_str());
}

void test_model_parse_approach(void**)
{
    assert_true(rcal::parse_approach("edh") == rcal::Approach::EDH);
    assert_true(rcal::parse_approach("inc") == rcal::Approach::Inc);
    assert_true(rcal::parse_approach("modinc") == rcal::Approach::ModInc);
    bool threw = false;
    try {
        (void)rcal::parse_approach("dh");
    } catch (const rcal::UsageError&) {
        threw = true;
    }
    assert_true(threw);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_stanford_modinc_is_table3),
        cmocka_unit_test(test_model_stanford_inc_is_table3),
        cmocka_unit_test(test_model_stanford_edh_is_table3),
        cmocka_unit_test(test_model_seed5_has_25_parameters_with_g5),
        cmocka_unit_test(test_model_table2_relation),
        cmocka_unit_test(test_model_family_every_approach_and_g),
        cmocka_unit_test(test_model_edh_tool_square_to_flange),
        cmocka_unit_test(test_model_deficient_geometry_is_reported),
        cmocka_unit_test(test_model_fit_detail_keeps_the_same_set),
        cmocka_unit_test(test_model_same_answer_every_run),
        cmocka_unit_test(test_model_bad_description_names_file_and_line),
        cmocka_unit_test(test_model_parse_approach),
    };
    return cmocka_run_group_tests_name("error_model", tests, nullptr, nullptr);
}
