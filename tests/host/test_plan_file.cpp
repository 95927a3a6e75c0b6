// rcal fit --plan POSES.csv (issue 15, "Done when") against independent truth.
//   - match_plan: a data pose within 0.1 deg (revolute) / 0.1 mm (prismatic) of a
//     planned pose in every joint measures it, one just beyond does not; each data pose
//     counts once; order does not matter (the Stanford arm: RRPRR).
//   - End to end on seed5: `rcal plan` writes 24 poses; the test "measures" them with
//     its own forward kinematics of a true chain with random errors (plus noise of the
//     sigmas), dropping 3, moving one beyond the tolerance, moving others within it,
//     shuffling the rows, adding 3 unplanned poses and a set column. The fit with
//     --plan must name exactly the planned poses missing, map every other one to the
//     data row the test made from it with its set, count the unplanned rows, read the
//     plan's predicted error back from the file as `plan --json` printed it, place the
//     planned poses where the tests' own FK of the nominal chain puts them (and within
//     a few mm of the measured points), and carry the same in the table, --json and
//     report.json / index.html / workspace.png.
//   - The plan's curve (--curve) read back from the file as `plan --json` printed it.
//   - Bad plan files (a non-number, an unknown column, a broken prediction or curve
//     comment, a plan for another robot, no rows, a joint out of its limits) exit 2 naming file:line and the field, with no output
//     on stdout, no calibration file and no report directory.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/dataset.hpp"
#include "fit/identify.hpp"
#include "model/chain.hpp"
#include "model/identifiability.hpp"
#include "model/robot.hpp"
#include "plan/campaign.hpp"
#include "plan/plan_file.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_fk.hpp"
#include "util/csv.hpp"
#include "util/io.hpp"
#include "util/random.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

using rcal_test::Run;

int setup(void**) { return rcal_test::make_scratch_dir("plan-file"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

std::string robot_file(const std::string& name) { return "tests/data/robots/" + name + ".yaml"; }
std::string scratch(const std::string& file) { return rcal_test::scratch_dir() + "/" + file; }

bool exists(const std::string& path) { return std::ifstream(path).good(); }

void test_match_plan_tolerance_per_joint_type(void**)
{
    const rcal::Robot robot = rcal::load_robot(robot_file("stanford"));
    const int n = robot.joint_count();
    const std::vector<Eigen::VectorXd> qs = rcal::sample_configurations(robot, 6, 5);
    rcal::PlanFile plan;
    plan.poses = qs;
    // Data: pose 0 moved 0.09 (in tolerances) on every joint -> matches; pose 1 moved
    // 1.1 tolerances on its first prismatic joint -> missing; pose 2 moved 1.1 on its
    // first revolute joint -> missing; poses 3-5 exact, in reverse order; pose 3 twice
    // (the second copy is unplanned).
    const int prismatic = 2;  // stanford: RRPRR
    const int revolute = 0;
    assert_true(robot.joints[prismatic].type == rcal::JointType::Prismatic &&
                robot.joints[revolute].type == rcal::JointType::Revolute);
    const auto tol = [&](const int i) {
        return robot.joints[static_cast<size_t>(i)].type == rcal::JointType::Prismatic ? 1e-4 : 0.1 * M_PI / 180.0;
    };
    rcal::Dataset data;
    data.G = robot.G();
    data.joint_count = n;
    const auto add = [&](Eigen::VectorXd q) {
        rcal::Pose p;
        p.q = q;
        data.poses.push_back(p);
    };
    Eigen::VectorXd q0 = qs[0];
    for (int i = 0; i < n; ++i) {
        q0[i] += (i % 2 == 0 ? 0.9 : -0.9) * tol(i);
    }
    add(q0);
    Eigen::VectorXd q1 = qs[1];
    q1[prismatic] += 1.1 * tol(prismatic);
    add(q1);
    Eigen::VectorXd q2 = qs[2];
    q2[revolute] -= 1.1 * tol(revolute);
    add(q2);
    add(qs[5]);
    add(qs[4]);
    add(qs[3]);
    add(qs[3]);
    const rcal::PlanMatch m = rcal::match_plan(robot, plan, data);
    const std::vector<long> expected = {0, -1, -1, 5, 4, 3};
    for (size_t k = 0; k < expected.size(); ++k) {
        if (m.measured_at[k] != expected[k]) {
            fail_msg("planned pose %zu: matched data pose %ld, expected %ld", k, m.measured_at[k], expected[k]);
        }
    }
    assert_int_equal(m.measured, 4);
    assert_int_equal(m.unplanned, 3);
}

struct Campaign {
    std::string poses_file;
    std::string data_file;
    double planned_mean_mm = 0.0;  ///< `plan --json`'s predicted mean
    double planned_p95_mm = 0.0;
    nlohmann::json curve;  ///< `plan --json`'s curve
    std::vector<std::string> plan_ids;          ///< in file order
    std::vector<Eigen::VectorXd> planned;       ///< [rad], file order
    std::map<std::string, std::string> truth;   ///< plan id -> data id ("" = missing)
    std::map<std::string, std::string> set_of;  ///< data id -> "cal" | "ctl"
    std::map<std::string, Eigen::Vector3d> position;  ///< data id -> measured point [m]
};

Campaign make_campaign()
{
    Campaign c;
    c.poses_file = scratch("poses.csv");
    Run r = rcal_test::run_rcal("plan " + robot_file("seed5") + " -n 24 --candidates 800 --curve 12,24,48 -o " +
                                c.poses_file + " --json");
    if (r.status != 0) {
        fail_msg("plan: exit %d: %s", r.status, r.err.c_str());
    }
    const nlohmann::json pj = nlohmann::json::parse(r.out);
    c.planned_mean_mm = pj["predicted"]["position_mm"]["mean"].get<double>();
    c.planned_p95_mm = pj["predicted"]["position_mm"]["p95"].get<double>();
    c.curve = pj["curve"];
    const rcal::CsvTable t = rcal::CsvTable::load(c.poses_file);
    for (size_t row = 0; row < t.rows(); ++row) {
        Eigen::VectorXd q(5);
        for (int i = 0; i < 5; ++i) {
            q[i] = t.number(row, t.require("q" + std::to_string(i + 1))) * M_PI / 180.0;
        }
        c.planned.push_back(q);
        c.plan_ids.push_back(t.text(row, t.require("id")));
    }
    assert_int_equal(c.planned.size(), 24);

    const rcal::Robot robot = rcal::load_robot(robot_file("seed5"));
    const rcal::PlanModel pm = rcal::plan_model(robot, rcal::IdentifyOptions());
    rcal::Rng rng(99);
    Eigen::VectorXd delta(static_cast<Eigen::Index>(pm.model.params.size()));
    for (Eigen::Index j = 0; j < delta.size(); ++j) {
        delta[j] = (pm.model.params[static_cast<size_t>(j)].kind == rcal::ParamKind::Rotation ? 0.05 * M_PI / 180.0
                                                                                               : 0.5e-3) *
                   rng.normal();
    }
    const rcal_model_t truth = pm.model.chain.compile(delta);
    rcal::Dataset data;
    data.G = robot.G();
    data.joint_count = robot.joint_count();
    data.has_id = true;
    data.has_set = true;
    const std::set<size_t> dropped = {2, 11, 19};
    const size_t beyond = 7;                         // moved 0.15 deg on joint 3: not the planned pose
    const std::set<size_t> within = {0, 5, 13, 23};  // moved 0.06 deg on every joint: still the planned pose
    for (size_t k = 0; k < c.planned.size(); ++k) {
        const std::string& pid = c.plan_ids[k];
        if (dropped.count(k) != 0) {
            c.truth[pid] = "";
            continue;
        }
        Eigen::VectorXd q = c.planned[k];
        if (k == beyond) {
            q[2] += 0.15 * M_PI / 180.0;
        }
        if (within.count(k) != 0) {
            for (int i = 0; i < 5; ++i) {
                q[i] += (i % 2 == 0 ? 0.06 : -0.06) * M_PI / 180.0;
            }
        }
        rcal::Pose p = rcal_test::measured_pose(truth, q, pm.sigma.position, pm.sigma.angle, rng);
        p.id = "m" + std::to_string(k);
        p.set = k % 4 == 3 ? rcal::PoseSet::Control : rcal::PoseSet::Calibration;
        c.truth[pid] = k == beyond ? "" : p.id;
        data.poses.push_back(p);
    }
    const std::vector<Eigen::VectorXd> extra = rcal::sample_configurations(robot, 3, 31);
    for (size_t k = 0; k < extra.size(); ++k) {
        rcal::Pose p = rcal_test::measured_pose(truth, extra[k], pm.sigma.position, pm.sigma.angle, rng);
        p.id = "x" + std::to_string(k);
        p.set = rcal::PoseSet::Control;
        data.poses.push_back(p);
    }
    // The rows in another order than the plan's tour.
    std::vector<rcal::Pose> shuffled;
    for (size_t k = 0; k < data.poses.size(); ++k) {
        shuffled.push_back(data.poses[(k * 7) % data.poses.size()]);  // 7 is prime to 24
    }
    data.poses = shuffled;
    for (const rcal::Pose& p : data.poses) {
        c.set_of[p.id] = p.set == rcal::PoseSet::Control ? "ctl" : "cal";
        c.position[p.id] = p.position;
    }
    c.data_file = scratch("measured.csv");
    rcal::save_dataset(c.data_file, data, robot);
    return c;
}

void test_cmd_fit_plan_matches_the_measured_poses_and_reads_the_prediction(void**)
{
    const Campaign c = make_campaign();
    const rcal::Robot robot = rcal::load_robot(robot_file("seed5"));
    const std::string fit =
        "fit " + robot_file("seed5") + " " + c.data_file + " --solver linear --outliers off --plan " + c.poses_file;
    Run r = rcal_test::run_rcal(fit + " --json");
    if (r.status != 0) {
        fail_msg("fit --plan: exit %d: %s", r.status, r.err.c_str());
    }
    const nlohmann::json all = nlohmann::json::parse(r.out);
    const nlohmann::json& j = all["plan"];
    size_t expect_measured = 0;
    size_t expect_cal = 0;
    std::set<std::string> expect_missing;
    for (const auto& [pid, did] : c.truth) {
        if (did.empty()) {
            expect_missing.insert(pid);
        } else {
            ++expect_measured;
            expect_cal += c.set_of.at(did) == "cal" ? 1U : 0U;
        }
    }
    assert_int_equal(j["planned"].get<int>(), 24);
    assert_int_equal(j["measured"].get<size_t>(), expect_measured);
    assert_int_equal(expect_measured, 20);
    assert_int_equal(j["calibrating"].get<size_t>(), expect_cal);
    assert_int_equal(j["unplanned"].get<int>(), 21 + 3 - 20);
    std::set<std::string> missing;
    for (const auto& m : j["missing"]) {
        missing.insert(m.get<std::string>());
    }
    assert_true(missing == expect_missing);
    // Every planned pose: the data row made from it, its set, and where it lies.
    const rcal_model_t nominal = rcal::nominal_chain(robot).compile();
    assert_int_equal(j["poses"].size(), 24);
    for (size_t k = 0; k < 24; ++k) {
        const nlohmann::json& p = j["poses"][k];
        const std::string pid = p["id"].get<std::string>();
        assert_true(pid == c.plan_ids[k]);
        const std::string& did = c.truth.at(pid);
        if (did.empty()) {
            assert_true(p["measured_as"].is_null() && p["set"].is_null());
        } else {
            if (p["measured_as"].get<std::string>() != did || p["set"].get<std::string>() != c.set_of.at(did)) {
                fail_msg("planned pose %s: measured as %s (%s), expected %s (%s)", pid.c_str(),
                         p["measured_as"].dump().c_str(), p["set"].dump().c_str(), did.c_str(),
                         c.set_of.at(did).c_str());
            }
        }
        const rcal_test::Mat4 T = rcal_test::chain_fk(nominal, c.planned[k]);
        const Eigen::Vector3d xyz(p["xyz_mm"][0].get<double>(), p["xyz_mm"][1].get<double>(),
                                  p["xyz_mm"][2].get<double>());
        const Eigen::Vector3d fk(T.m[0][3] * 1e3, T.m[1][3] * 1e3, T.m[2][3] * 1e3);
        if ((xyz - fk).norm() > 1e-6) {
            fail_msg("planned pose %s at %s, the nominal FK puts it %.9g mm away", pid.c_str(),
                     p["xyz_mm"].dump().c_str(),
                     (xyz - fk).norm());
        }
        if (!did.empty() && (xyz - c.position.at(did) * 1e3).norm() > 5.0) {
            fail_msg("planned pose %s: %.3f mm from its measured point", pid.c_str(),
                     (xyz - c.position.at(did) * 1e3).norm());
        }
    }
    // The plan's prediction read back: the file rounds to 0.1 um.
    const nlohmann::json& pos = j["position_mm"];
    assert_true(std::abs(pos["planned"]["mean"].get<double>() - c.planned_mean_mm) <= 0.5e-4 + 1e-12);
    assert_true(std::abs(pos["planned"]["p95"].get<double>() - c.planned_p95_mm) <= 0.5e-4 + 1e-12);
    assert_int_equal(j["curve"].size(), 3);
    for (size_t k = 0; k < 3; ++k) {
        const nlohmann::json& got = j["curve"][k];
        const nlohmann::json& want = c.curve[k];
        assert_int_equal(got["poses"].get<int>(), want["poses"].get<int>());
        for (const char* key : {"mean", "p95"}) {
            assert_true(std::abs(got["position_mm"][key].get<double>() - want["position_mm"][key].get<double>()) <=
                        0.5e-4 + 1e-12);
        }
    }
    // The fit's figures beside it are the fit's own (its "predicted" and control error).
    const nlohmann::json& run = all;  // the primary run is the object itself
    assert_true(std::abs(pos["fit_total"]["mean"].get<double>() -
                         run["predicted"]["position_mm"]["mean"].get<double>()) < 1e-9);
    assert_true(std::abs(pos["fit_parameters"]["mean"].get<double>() -
                         run["predicted"]["parameters_mm"]["mean"].get<double>()) < 1e-9);
    assert_true(std::abs(pos["measured"]["mean"].get<double>() -
                         run["after"]["control"]["position_mm"]["mean"].get<double>()) < 1e-9);
    assert_true(pos["measured"]["p95"].get<double>() <= run["after"]["control"]["position_mm"]["max"].get<double>());

    // The table and the report say the same.
    const std::string dir = scratch("report");
    r = rcal_test::run_rcal(fit + " --report " + dir);
    assert_int_equal(r.status, 0);
    char head[160];
    std::snprintf(head, sizeof(head), "24 planned poses, 20 measured (missing:");
    char planned_row[160];
    std::snprintf(planned_row, sizeof(planned_row), "plan: predicted, the parameters' share");
    if (r.out.find(head) == std::string::npos || r.out.find(planned_row) == std::string::npos ||
        r.out.find("fit: measured control error") == std::string::npos ||
        r.out.find(std::to_string(expect_cal) + " of them in the calibration set; 4 data poses at no planned pose") ==
            std::string::npos) {
        fail_msg("fit --plan printed:\n%s", r.out.c_str());
    }
    const nlohmann::json rep = nlohmann::json::parse(rcal::read_file(dir + "/report.json"));
    assert_true(rep["plan"]["poses"].size() == 24 && rep["plan"]["measured"].get<int>() == 20);
    const std::string page = rcal::read_file(dir + "/index.html");
    if (page.find("24 planned poses, 20 measured") == std::string::npos ||
        page.find("and the planned poses") == std::string::npos) {
        fail_msg("the report's page has no plan section");
    }
    assert_true(exists(dir + "/workspace.png") && exists(dir + "/plan_curve.png"));
}

void expect_bad_plan(const std::string& name, const std::string& text, const std::string& message)
{
    const std::string file = scratch(name);
    rcal::write_file_atomic(file, text);
    const std::string cal = scratch(name + ".cal.yaml");
    const std::string dir = scratch(name + ".report");
    const std::string data = scratch("bad_data.csv");
    if (!exists(data)) {
        const std::string simulate = "simulate " + robot_file("seed5") + " -n 30 --seed 3 -o " + data;
        assert_int_equal(rcal_test::run_rcal(simulate).status, 0);
    }
    Run r = rcal_test::run_rcal("fit " + robot_file("seed5") + " " + data + " --plan " + file + " -o " + cal +
                                " --report " + dir);
    if (r.status != 2 || r.err.find(message) == std::string::npos || !r.out.empty() || exists(cal) ||
        exists(dir + "/report.json")) {
        fail_msg("%s: exit %d, stderr '%s' (expected '%s'), stdout '%s'", name.c_str(), r.status, r.err.c_str(),
                 message.c_str(), r.out.c_str());
    }
}

void test_cmd_fit_bad_plan_files_exit_2_with_file_and_line(void**)
{
    const std::string good_head =
        "# rcal plan: 2 poses for seed5 (RRRRR): edh model\n"
        "# predicted position error after calibration: mean 0.0400 mm, p95 0.0700 mm\n";
    const std::string rows = "q1,q2,q3,q4,q5,id\n10,20,30,40,50,a\n-10,-20,-30,-40,-50,b\n";
    expect_bad_plan("nan.csv", good_head + "q1,q2,q3,q4,q5,id\n10,20,30,40,50,a\n-10,-20,x,-40,-50,b\n",
                    "nan.csv:5: column 'q3'");
    expect_bad_plan("column.csv", good_head + "q1,q2,q3,q4,q5,x\n10,20,30,40,50,1\n",
                    "column.csv:3: unknown column 'x' (a planned-poses file has q1..q5");
    expect_bad_plan("comment.csv",
                    "# rcal plan: 2 poses for seed5 (RRRRR): edh model\n"
                    "# predicted position error after calibration: mean 0.04 um\n" + rows,
                    "comment.csv:2: comment 'predicted position error after calibration:'");
    expect_bad_plan("robot.csv", "# rcal plan: 2 poses for puma560 (RRRRRR): edh model\n" + rows,
                    "robot.csv:1: comment 'rcal plan': the poses were planned for robot 'puma560', not 'seed5'");
    expect_bad_plan("curve.csv",
                    good_head + "# predicted position error against the pose count (poses mean p95, mm): 10 0.06; "
                                "20 0.04 0.05\n" + rows,
                    "curve.csv:3: comment 'predicted position error against the pose count'");
    expect_bad_plan("empty.csv", good_head + "q1,q2,q3,q4,q5,id\n", "empty.csv:3: no rows");
    expect_bad_plan("limits.csv", good_head + "q1,q2,q3,q4,q5,id\n10,200,30,40,50,a\n", "limits.csv:4: column 'q2'");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_match_plan_tolerance_per_joint_type),
        cmocka_unit_test(test_cmd_fit_plan_matches_the_measured_poses_and_reads_the_prediction),
        cmocka_unit_test(test_cmd_fit_bad_plan_files_exit_2_with_file_and_line),
    };
    return cmocka_run_group_tests_name("plan_file", tests, setup, teardown);
}
