// rcal plan against independent truth.
//   - The planned poses beat the best of 100 random sets of the same size on the
//     criterion (D: log det; I: the mean predicted position variance), on PUMA 560
//     (G = 6), SCARA (G = 6) and seed5 (G = 5).
//   - The predicted parameter std (the information matrix of the planned poses) agrees
//     within 20% with the spread of the estimates over 200 simulated campaigns at those
//     poses: the truth a random error drawn per campaign, the measurements made with
//     the tests' own forward kinematics (rcal_test_fk.hpp) plus noise of the sigmas,
//     each campaign fitted by the iterative linearisation.
//   - The predicted position error (that covariance carried to the tool point over the
//     working volume) agrees within 25% with the mean distance of the fitted chain from
//     the true one at those noise-free configurations, over the same campaigns.
//   - The selection's exchanges never lower the criterion; the tour is a permutation
//     no longer than the order chosen.
//   - The command: --box and --candidates are respected (checked with the tests' D&H
//     FK), the candidates' ids reach the output, --min-joint-distance holds on the
//     written poses (a distance the unconstrained plan breaks), the output is whole or
//     absent, bad options and candidate files exit 2 with file:line.
//   - --existing: planning the next K given the measured poses beats planning K alone
//     on the combined log det (from the union's rows), and plans none of them again.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <nlohmann/json.hpp>

#include "fit/identify.hpp"
#include "fit/prediction.hpp"
#include "model/robot.hpp"
#include "plan/campaign.hpp"
#include "plan/plan.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_fk.hpp"
#include "util/csv.hpp"
#include "util/io.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

using rcal_test::Run;

int setup(void**) { return rcal_test::make_scratch_dir("plan"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

std::string robot_file(const std::string& name) { return "tests/data/robots/" + name + ".yaml"; }

// log det of the information of K random configurations within the limits (the
// criterion of one random campaign), best (D: largest; I: smallest) of `sets`.
double best_random(const rcal::Robot& robot, const rcal::PlanModel& pm, const int K, const int sets,
                   const rcal::Criterion c, const Eigen::MatrixXd& A)
{
    double best = c == rcal::Criterion::D ? -INFINITY : INFINITY;
    for (int s = 0; s < sets; ++s) {
        const std::vector<Eigen::VectorXd> qs = rcal::sample_configurations(robot, K, 1000 + static_cast<std::uint64_t>(s));
        const Eigen::MatrixXd R = rcal::information_rows(pm, qs);
        const Eigen::MatrixXd M = R * R.transpose();
        const rcal::DesignFigures f = rcal::design_figures(pm, M, A, K);
        best = c == rcal::Criterion::D ? std::max(best, f.log_det) : std::min(best, f.i_value);
    }
    return best;
}

void check_beats_random(const std::string& name, const int K, const rcal::Criterion c)
{
    const rcal::Robot robot = rcal::load_robot(robot_file(name));
    rcal::PlanRequest req;
    req.poses = K;
    req.criterion = c;
    req.random_candidates = 2000;
    const rcal::Plan plan = rcal::plan_campaign(robot, req);
    const Eigen::MatrixXd P = rcal::position_rows(plan.model, plan.working);
    const Eigen::MatrixXd A = P.transpose() * P / static_cast<double>(plan.working.size());
    const double random = best_random(robot, plan.model, K, 100, c, A);
    const double planned = c == rcal::Criterion::D ? plan.figures.log_det : plan.figures.i_value;
    std::printf("  %s K = %d %s: planned %.6g, best of 100 random %.6g\n", name.c_str(), K, rcal::criterion_name(c),
                planned, random);
    if (c == rcal::Criterion::D ? !(planned > random) : !(planned < random)) {
        fail_msg("%s: the plan (%.6g) does not beat the best of 100 random sets (%.6g)", name.c_str(), planned, random);
    }
}

void test_plan_beats_the_best_of_100_random_sets(void**)
{
    check_beats_random("puma560", 30, rcal::Criterion::D);
    check_beats_random("puma560", 30, rcal::Criterion::I);
    check_beats_random("scara", 12, rcal::Criterion::D);
    check_beats_random("scara", 12, rcal::Criterion::I);
    check_beats_random("seed5", 20, rcal::Criterion::D);
    check_beats_random("seed5", 20, rcal::Criterion::I);
}

void check_std_against_campaigns(const std::string& name, const int K, const int campaigns)
{
    const rcal::Robot robot = rcal::load_robot(robot_file(name));
    rcal::PlanRequest req;
    req.poses = K;
    req.random_candidates = 1000;
    const rcal::Plan plan = rcal::plan_campaign(robot, req);
    const rcal::ErrorModel& model = plan.model.model;
    const auto p = static_cast<Eigen::Index>(model.params.size());
    rcal::IdentifyOptions o;
    o.solvers = {rcal::Solver::Linear};
    o.outliers.mode = rcal::OutlierMode::Off;
    rcal::Rng rng(77);
    Eigen::MatrixXd estimates(campaigns, p);
    Eigen::MatrixXd truths(campaigns, p);
    double control_error = 0.0;  // mean over campaigns of the mean |p_fit - p_true| over the working volume
    for (int c = 0; c < campaigns; ++c) {
        Eigen::VectorXd delta(p);
        for (Eigen::Index j = 0; j < p; ++j) {
            delta[j] = (model.params[static_cast<size_t>(j)].kind == rcal::ParamKind::Rotation ? 0.05 * M_PI / 180.0
                                                                                                : 0.5e-3) *
                       rng.normal();
        }
        const rcal_model_t truth = model.chain.compile(delta);
        rcal::Dataset data;
        data.G = robot.G();
        data.joint_count = robot.joint_count();
        for (const Eigen::VectorXd& q : plan.poses) {
            data.poses.push_back(rcal_test::measured_pose(truth, q, o.sigma.position, o.sigma.angle, rng));
        }
        const rcal::Identification id = rcal::identify(robot, data, o);
        assert_true(id.runs[0].fit.report.success());
        const rcal_model_t fitted = model.chain.compile(id.runs[0].fit.delta);
        double e = 0.0;
        for (const Eigen::VectorXd& q : plan.working) {
            const rcal_test::Mat4 A = rcal_test::chain_fk(fitted, q);
            const rcal_test::Mat4 B = rcal_test::chain_fk(truth, q);
            e += std::sqrt(std::pow(A.m[0][3] - B.m[0][3], 2) + std::pow(A.m[1][3] - B.m[1][3], 2) +
                           std::pow(A.m[2][3] - B.m[2][3], 2));
        }
        control_error += e / static_cast<double>(plan.working.size()) / campaigns;
        estimates.row(c) = id.runs[0].fit.delta.transpose();
        truths.row(c) = delta.transpose();
    }
    const Eigen::MatrixXd err = estimates - truths;
    double worst = 1.0;
    std::string worst_name = "none";
    for (Eigen::Index j = 0; j < p; ++j) {
        const double mean = err.col(j).mean();
        const double spread = std::sqrt((err.col(j).array() - mean).square().sum() / (campaigns - 1));
        const double ratio = plan.figures.param_std[j] / spread;
        if (std::abs(ratio - 1.0) > std::abs(worst - 1.0)) {
            worst = ratio;
            worst_name = model.params[static_cast<size_t>(j)].name;
        }
    }
    std::printf("  %s: %d campaigns of %d planned poses: predicted std / spread worst %.3f (%s)\n", name.c_str(),
                campaigns, K, worst, worst_name.c_str());
    const double predicted = plan.predicted.mean;
    std::printf("  %s: predicted mean position error %.5f mm, measured on the noise-free working volume %.5f mm "
                "(%.3f x)\n",
                name.c_str(), predicted * 1e3, control_error * 1e3, predicted / control_error);
    if (std::abs(predicted / control_error - 1.0) > 0.25) {
        fail_msg("%s: predicted position error %.5f mm, measured %.5f mm", name.c_str(), predicted * 1e3,
                 control_error * 1e3);
    }
    if (std::abs(worst - 1.0) > 0.2) {
        fail_msg("%s: predicted std of %s is %.3f x the spread over %d campaigns", name.c_str(), worst_name.c_str(),
                 worst, campaigns);
    }
}

void test_plan_predicted_std_matches_200_campaigns(void**)
{
    check_std_against_campaigns("puma560", 30, 200);
    check_std_against_campaigns("seed5", 20, 200);
}

void test_plan_exchanges_never_lower_the_criterion_and_tour_is_a_permutation(void**)
{
    const rcal::Robot robot = rcal::load_robot(robot_file("puma560"));
    for (const rcal::Criterion c : {rcal::Criterion::D, rcal::Criterion::I}) {
        rcal::PlanRequest req;
        req.poses = 25;
        req.criterion = c;
        req.random_candidates = 1500;
        req.exchanges_per_pose = 0;
        const rcal::Plan greedy = rcal::plan_campaign(robot, req);
        req.exchanges_per_pose = 10;
        const rcal::Plan refined = rcal::plan_campaign(robot, req);
        const double g = c == rcal::Criterion::D ? greedy.figures.log_det : -greedy.figures.i_value;
        const double r = c == rcal::Criterion::D ? refined.figures.log_det : -refined.figures.i_value;
        std::printf("  puma560 %s: greedy %.6g, with %d exchanges %.6g\n", rcal::criterion_name(c), g,
                    refined.selection.exchanges, r);
        assert_true(r >= g - 1e-9 * std::abs(g));
        std::set<size_t> seen(refined.candidate_index.begin(), refined.candidate_index.end());
        assert_int_equal(seen.size(), 25);
        assert_true(refined.tour_length <= refined.tour_length_unordered + 1e-12);
    }
}

std::string scratch(const std::string& file) { return rcal_test::scratch_dir() + "/" + file; }

void test_cmd_plan_box_is_respected(void**)
{
    // PUMA's base is at z = 672 mm; a 0.5 m cube in front of it.
    const std::string out = scratch("box.csv");
    Run r = rcal_test::run_rcal("plan " + robot_file("puma560") + " -n 20 -o " + out +
                                " --candidates 800 --box 200,-250,400,700,250,900 --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_int_equal(j["poses"].get<int>(), 20);
    const rcal::Robot robot = rcal::load_robot(robot_file("puma560"));
    const rcal_test::DhRobot dh = rcal_test::dh_of(robot);
    const rcal::CsvTable t = rcal::CsvTable::load(out);
    assert_int_equal(t.rows(), 20);
    for (size_t row = 0; row < t.rows(); ++row) {
        Eigen::VectorXd q(6);
        for (int i = 0; i < 6; ++i) {
            q[i] = t.number(row, t.require("q" + std::to_string(i + 1))) * M_PI / 180.0;
        }
        const rcal_test::Mat4 T = rcal_test::dh_fk(dh, q);
        const double lo[3] = {0.2, -0.25, 0.4};
        const double hi[3] = {0.7, 0.25, 0.9};
        for (int i = 0; i < 3; ++i) {
            if (!(T.m[i][3] >= lo[i] - 1e-9 && T.m[i][3] <= hi[i] + 1e-9)) {
                fail_msg("row %zu: tool coordinate %d = %.4f m is outside the box", row + 1, i, T.m[i][3]);
            }
        }
    }
}

void test_cmd_plan_candidates_file_is_respected(void**)
{
    const rcal::Robot robot = rcal::load_robot(robot_file("seed5"));
    const std::vector<Eigen::VectorXd> qs = rcal::sample_configurations(robot, 60, 4242);
    std::string text = "id,q1,q2,q3,q4,q5\n";
    std::map<std::string, std::string> rows;  // joint values -> the candidate's id
    for (size_t k = 0; k < qs.size(); ++k) {
        std::string row;
        for (int i = 0; i < 5; ++i) {
            row += (i ? "," : "") + rcal::format_csv_number(qs[k][i] * 180.0 / M_PI, 12);
        }
        rows[row] = "c" + std::to_string(k);
        text += "c" + std::to_string(k) + "," + row + "\n";
    }
    const std::string cand = scratch("cand.csv");
    rcal::write_file_atomic(cand, text);
    const std::string out = scratch("cand_out.csv");
    Run r = rcal_test::run_rcal("plan " + robot_file("seed5") + " -n 15 -o " + out + " --candidates " + cand);
    if (r.status != 0) {
        fail_msg("exit %d: %s", r.status, r.err.c_str());
    }
    const rcal::CsvTable t = rcal::CsvTable::load(out);
    assert_int_equal(t.rows(), 15);
    for (size_t row = 0; row < t.rows(); ++row) {
        std::string got;
        for (int i = 0; i < 5; ++i) {
            got += (i ? "," : "") + t.text(row, t.require("q" + std::to_string(i + 1)));
        }
        if (rows.count(got) == 0) {
            fail_msg("planned row %zu (%s) is none of the candidates", row + 1, got.c_str());
        }
        // The candidate's own id, carried to the output.
        if (t.text(row, t.require("id")) != rows[got]) {
            fail_msg("planned row %zu has id '%s', its candidate '%s'", row + 1, t.text(row, t.require("id")).c_str(),
                     rows[got].c_str());
        }
    }
}

// The planned poses of a CSV written by rcal plan, in its units.
std::vector<Eigen::VectorXd> planned_rows(const std::string& path, const int joints)
{
    const rcal::CsvTable t = rcal::CsvTable::load(path);
    std::vector<Eigen::VectorXd> out;
    for (size_t row = 0; row < t.rows(); ++row) {
        Eigen::VectorXd q(joints);
        for (int i = 0; i < joints; ++i) {
            q[i] = t.number(row, t.require("q" + std::to_string(i + 1)));
        }
        out.push_back(q);
    }
    return out;
}

// The smallest, over pairs, of the largest joint difference.
double closest_pair(const std::vector<Eigen::VectorXd>& qs)
{
    double closest = INFINITY;
    for (size_t a = 0; a < qs.size(); ++a) {
        for (size_t b = a + 1; b < qs.size(); ++b) {
            closest = std::min(closest, (qs[a] - qs[b]).cwiseAbs().maxCoeff());
        }
    }
    return closest;
}

void test_cmd_plan_min_joint_distance_is_respected(void**)
{
    // The unconstrained plan's closest pair sets D = 1.25 x its distance (so the
    // constraint binds); with --min-joint-distance D no two poses of the written file
    // are closer than D in every joint.
    const std::string free_out = scratch("spread_free.csv");
    const std::string out = scratch("spread.csv");
    const std::string base = "plan " + robot_file("seed5") + " -n 20 --candidates 1500 -o ";
    Run r = rcal_test::run_rcal(base + free_out);
    assert_int_equal(r.status, 0);
    const double free_closest = closest_pair(planned_rows(free_out, 5));
    const double D = std::ceil(1.25 * free_closest);
    r = rcal_test::run_rcal(base + out + " --min-joint-distance " + std::to_string(static_cast<int>(D)));
    if (r.status != 0) {
        fail_msg("exit %d: %s", r.status, r.err.c_str());
    }
    const std::vector<Eigen::VectorXd> spread = planned_rows(out, 5);
    assert_int_equal(spread.size(), 20);
    const double closest = closest_pair(spread);
    std::printf("  seed5, 20 poses: closest pair %.3f deg unconstrained, %.3f deg with --min-joint-distance %g\n",
                free_closest, closest, D);
    assert_true(closest >= D - 1e-6);
}

// log det of the information of the configurations (one factorisation).
double log_det_of(const rcal::PlanModel& pm, const std::vector<Eigen::VectorXd>& qs)
{
    const Eigen::MatrixXd R = rcal::information_rows(pm, qs);
    const Eigen::LLT<Eigen::MatrixXd> llt(R * R.transpose());
    assert_true(llt.info() == Eigen::Success);
    return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

void test_plan_existing_poses_count_and_are_not_planned_again(void**)
{
    // The existing poses are the first 12 of a 24-pose D-optimal plan from the same
    // candidates (among the best candidates). Planning the next 12 given them beats
    // planning 12 alone on the combined campaign's log det (computed here from the
    // union's rows), plans none of them again, and leaves exactly those 12 candidates
    // out.
    const rcal::Robot robot = rcal::load_robot(robot_file("puma560"));
    rcal::PlanRequest req;
    req.candidates = rcal::sample_configurations(robot, 1500, 777);
    req.poses = 24;
    const rcal::Plan first = rcal::plan_campaign(robot, req);
    rcal::Dataset existing;
    existing.G = robot.G();
    existing.joint_count = robot.joint_count();
    std::vector<Eigen::VectorXd> measured;
    for (size_t k = 0; k < 12; ++k) {
        rcal::Pose p;
        p.q = first.poses[k];
        existing.poses.push_back(p);
        measured.push_back(p.q);
    }
    req.poses = 12;
    const rcal::Plan alone = rcal::plan_campaign(robot, req);
    req.existing = &existing;
    const rcal::Plan next = rcal::plan_campaign(robot, req);
    assert_int_equal(next.existing, 12);
    assert_int_equal(next.already_measured, 12);
    for (const Eigen::VectorXd& q : next.poses) {
        for (const Eigen::VectorXd& e : measured) {
            if ((q - e).cwiseAbs().maxCoeff() < 1e-9) {
                fail_msg("an existing pose was planned again");
            }
        }
    }
    std::vector<Eigen::VectorXd> with_next = measured;
    with_next.insert(with_next.end(), next.poses.begin(), next.poses.end());
    std::vector<Eigen::VectorXd> with_alone = measured;
    with_alone.insert(with_alone.end(), alone.poses.begin(), alone.poses.end());
    const double d_next = log_det_of(next.model, with_next);
    const double d_alone = log_det_of(next.model, with_alone);
    std::printf("  puma560, 12 existing + 12: log det %.4f planned given them, %.4f planned alone\n", d_next,
                d_alone);
    assert_true(d_next > d_alone);
    // The plan's own figure is the combined one.
    assert_true(std::abs(next.figures.log_det - d_next) < 1e-6 * std::abs(d_next));
}

void test_cmd_plan_curve_json_and_report(void**)
{
    // More planned poses, less predicted error; the report renders both figures.
    const std::string out = scratch("curve.csv");
    const std::string dir = scratch("report");
    Run r = rcal_test::run_rcal("plan " + robot_file("seed5") + " -n 20 -o " + out +
                                " --candidates 500 --curve 10,20,40 --json --report " + dir);
    if (r.status != 0) {
        fail_msg("exit %d: %s", r.status, r.err.c_str());
    }
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_int_equal(j["curve"].size(), 3);
    const double m10 = j["curve"][0]["position_mm"]["mean"].get<double>();
    const double m20 = j["curve"][1]["position_mm"]["mean"].get<double>();
    const double m40 = j["curve"][2]["position_mm"]["mean"].get<double>();
    assert_true(m10 > m20 && m20 > m40 && m40 > 0.0);
    // The plan itself is the curve's K = 20 point.
    assert_true(std::abs(j["predicted"]["position_mm"]["mean"].get<double>() - m20) < 1e-12);
    assert_true(j["predicted"]["position_mm"]["p95"].get<double>() >= m20);
    for (const char* f : {"/index.html", "/plan_workspace.png", "/plan_curve.png", "/report.json"}) {
        FILE* fp = std::fopen((dir + f).c_str(), "r");
        if (fp == nullptr) {
            fail_msg("the report has no %s", f);
        }
        std::fclose(fp);
    }
}

void expect_usage_error(const std::string& args, const std::string& message, const std::string& out)
{
    Run r = rcal_test::run_rcal(args);
    if (r.status != 2 || r.err.find(message) == std::string::npos) {
        fail_msg("rcal %s: exit %d, stderr '%s' (wanted exit 2 and '%s')", args.c_str(), r.status, r.err.c_str(),
                 message.c_str());
    }
    FILE* f = std::fopen(out.c_str(), "r");
    if (f != nullptr) {
        std::fclose(f);
        fail_msg("rcal %s: left an output file %s", args.c_str(), out.c_str());
    }
}

void test_cmd_plan_bad_input_exits_2_with_file_and_line(void**)
{
    const std::string out = scratch("bad_out.csv");
    const std::string seed5 = robot_file("seed5");
    const std::string bad = scratch("bad_cand.csv");
    rcal::write_file_atomic(bad, "q1,q2,q3,q4,q5\n0,0,0,0,0\n10,20,nan_value,0,0\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad, bad + ":3: column 'q3'", out);
    rcal::write_file_atomic(bad, "q1,q2,q3,q4,q5\n0,0,0,0,0\n0,95,0,0,0\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad, bad + ":3: column 'q2'", out);
    rcal::write_file_atomic(bad, "q1,q2,q3,q4\n0,0,0,0\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad, bad + ":1: missing column 'q5'",
                       out);
    rcal::write_file_atomic(bad, "q1,q2,q3,q4,q5,x\n0,0,0,0,0,1\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad, bad + ":1: unknown column 'x'",
                       out);
    rcal::write_file_atomic(bad, "id,q1,q2,q3,q4,q5\na,0,0,0,0,0\nb,1,0,0,0,0\na,2,0,0,0,0\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad,
                       bad + ":4: column 'id': 'a' again (first on line 2)", out);
    rcal::write_file_atomic(bad, "id,q1,q2,q3,q4,q5\na,0,0,0,0,0\n,1,0,0,0,0\n");
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --candidates " + bad, bad + ":3: column 'id': empty",
                       out);
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --criterion E", "--criterion must be D or I", out);
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --box 1,2,3", "--box needs six numbers", out);
    expect_usage_error("plan " + seed5 + " -n 3 -o " + out + " --box 0,0,0,0,1,1", "--box: the minimum x", out);
    expect_usage_error("plan " + seed5 + " -n 2 -o " + out, "cannot identify", out);
    expect_usage_error("plan " + seed5 + " -n 30 -o " + out + " --candidates 20", "only 20 candidates", out);
    expect_usage_error("plan " + seed5 + " -n 30 -o " + out + " --params dq1,nothing", "unknown parameter 'nothing'",
                       out);
    expect_usage_error("plan " + seed5 + " -o " + out, "-n K and -o POSES.csv are required", out);
    expect_usage_error("plan " + seed5 + " -n 10 -o " + out + " --curve 10,x", "--curve: 'x' is no pose count", out);
    expect_usage_error("plan tests/data/robots/ur10_leica_urdf.yaml -n 40 -o " + out + " --box 0,0,0,1,1,1",
                       "base: auto", out);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan_beats_the_best_of_100_random_sets),
        cmocka_unit_test(test_plan_predicted_std_matches_200_campaigns),
        cmocka_unit_test(test_plan_exchanges_never_lower_the_criterion_and_tour_is_a_permutation),
        cmocka_unit_test(test_cmd_plan_box_is_respected),
        cmocka_unit_test(test_cmd_plan_candidates_file_is_respected),
        cmocka_unit_test(test_cmd_plan_min_joint_distance_is_respected),
        cmocka_unit_test(test_plan_existing_poses_count_and_are_not_planned_again),
        cmocka_unit_test(test_cmd_plan_curve_json_and_report),
        cmocka_unit_test(test_cmd_plan_bad_input_exits_2_with_file_and_line),
    };
    return cmocka_run_group_tests_name("plan", tests, setup, teardown);
}
