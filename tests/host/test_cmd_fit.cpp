// `rcal simulate` and `rcal fit` end to end (INTERFACE §3-5), running build/bin/rcal:
// simulate is deterministic and writes its truth; fit's --json is one object with the
// INTERFACE keys, its calibration file is what eval measures; several solvers make a
// table; bad usage exits 2, a meaningless fit exits 1 naming the reason and writes no
// file; --report writes report.json and runs the renderer.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "data/dataset.hpp"
#include "model/robot.hpp"
#include "rcal_test_cli.hpp"
#include "util/io.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kSeed5 = "tests/data/robots/seed5.yaml";
using rcal_test::Run;
const std::string& dir = rcal_test::scratch_dir();

Run rcal(const std::string& args, const std::string& env = "") { return rcal_test::run_rcal(args, env); }

bool exists(const std::string& path)
{
    struct stat st {};
    return stat(path.c_str(), &st) == 0;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

int setup(void**) { return rcal_test::make_scratch_dir("fit"); }

int teardown(void**) { return rcal_test::remove_scratch_dir(); }

// 120 measured poses of seed5 with known errors, and its truth.
void seed5_data(const std::string& name, const int poses, const std::string& extra = "")
{
    const Run r = rcal("simulate " + std::string(kSeed5) + " -n " + std::to_string(poses) + " --seed 3 -o " + dir + "/" +
                       name + ".csv --truth-out " + dir + "/" + name + "-truth.yaml " + extra);
    if (r.status != 0) {
        fail_msg("simulate: %s", r.err.c_str());
    }
}

void test_cmd_simulate_is_deterministic_and_writes_the_truth(void**)
{
    seed5_data("a", 30);
    const std::string a = rcal::read_file(dir + "/a.csv");
    assert_int_equal(rcal("simulate " + std::string(kSeed5) + " -n 30 --seed 3 -o " + dir + "/b.csv").status, 0);
    assert_true(a == rcal::read_file(dir + "/b.csv"));
    assert_int_equal(rcal("simulate " + std::string(kSeed5) + " -n 30 --seed 4 -o " + dir + "/c.csv").status, 0);
    assert_false(a == rcal::read_file(dir + "/c.csv"));
    const rcal::Robot robot = rcal::load_robot(kSeed5);
    const rcal::Dataset d = rcal::load_dataset(dir + "/a.csv", robot);
    assert_int_equal(d.poses.size(), 30);
    assert_true(d.has_id && !d.has_set);
    const rcal::Calibration truth = rcal::load_calibration(dir + "/a-truth.yaml");
    assert_string_equal(truth.solver.c_str(), "simulate");
    assert_string_equal(truth.approach.c_str(), "modinc");
    assert_int_equal(truth.parameters.size(), 25);
    for (const rcal::CalibrationParameter& p : truth.parameters) {
        assert_true(p.std == 0.0);
    }
    rcal::check_calibration_matches(truth, robot, "truth");
    // The truth file as truth: the same poses (the seed), the same robot.
    assert_int_equal(rcal("simulate " + std::string(kSeed5) + " -n 30 --seed 3 --truth-in " + dir +
                          "/a-truth.yaml -o " + dir + "/d.csv")
                         .status,
                     0);
    const rcal::Dataset e = rcal::load_dataset(dir + "/d.csv", robot);
    RCAL_ASSERT_NEAR((e.poses[7].position - d.poses[7].position).norm(), 0, 1e-9, 0);
    // Bad usage: exit 2.
    Run r = rcal("simulate " + std::string(kSeed5) + " -o " + dir + "/x.csv");
    assert_int_equal(r.status, 2);
    assert_true(contains(r.err, "-n K"));
    r = rcal("simulate " + std::string(kSeed5) + " -n 5 --noise-joint -1 -o " + dir + "/x.csv");
    assert_int_equal(r.status, 2);
    assert_false(exists(dir + "/x.csv"));
}

void check_stats_block(const nlohmann::json& b, const bool with_axis)
{
    assert_true(b.contains("poses") && b.contains("position_mm"));
    for (const char* k : {"mean", "std", "max", "rms"}) {
        assert_true(b["position_mm"].contains(k));
    }
    assert_true(b.contains("axis_deg") == with_axis);
    assert_false(b.contains("orientation_deg"));
}

void test_cmd_fit_json_is_the_interface_and_eval_agrees(void**)
{
    seed5_data("m", 120);
    const std::string data = dir + "/m.csv";
    const std::string calib = dir + "/m-fit.yaml";
    const Run r = rcal("fit " + std::string(kSeed5) + " " + data + " --control 20 --json -o " + calib);
    if (r.status != 0) {
        fail_msg("fit: %s", r.err.c_str());
    }
    assert_true(r.err.empty());
    const nlohmann::json j = nlohmann::json::parse(r.out);  // the whole of stdout is one object
    assert_string_equal(j.at("solver").get<std::string>().c_str(), "ipopt");
    assert_string_equal(j.at("approach").get<std::string>().c_str(), "modinc");
    assert_string_equal(j.at("mode").get<std::string>().c_str(), "measuring");
    assert_true(j.at("seconds").get<double>() > 0.0);
    assert_true(j.at("iterations").get<int>() > 0);
    assert_int_equal(j.at("parameters").size(), 25);
    for (const auto& p : j["parameters"]) {
        for (const char* k : {"name", "value", "std", "unit"}) {
            assert_true(p.contains(k));
        }
        assert_true(p["std"].get<double>() > 0.0);
    }
    for (const char* when : {"before", "after"}) {
        for (const char* set : {"calibration", "control", "complete"}) {
            check_stats_block(j.at(when).at(set), true);
        }
    }
    assert_int_equal(j["after"]["calibration"]["poses"].get<int>(), 100);
    assert_int_equal(j["after"]["control"]["poses"].get<int>(), 20);
    assert_true(j.at("selected").is_array() && j["selected"].empty());
    assert_true(j["after"]["complete"]["position_mm"]["mean"].get<double>() <
                0.1 * j["before"]["complete"]["position_mm"]["mean"].get<double>());
    // The calibration file: eval on the same data gives fit's "after".
    const Run e = rcal("eval " + std::string(kSeed5) + " " + calib + " " + data + " --json");
    assert_int_equal(e.status, 0);
    const nlohmann::json ej = nlohmann::json::parse(e.out);
    RCAL_ASSERT_NEAR(ej["position_mm"]["mean"].get<double>(), j["after"]["complete"]["position_mm"]["mean"].get<double>(),
                     1e-9, 0);
    const rcal::Calibration cal = rcal::load_calibration(calib);
    assert_string_equal(cal.solver.c_str(), "ipopt");
    assert_int_equal(cal.parameters.size(), 25);
    // The text form: the chapter's table and the parameters.
    const Run t = rcal("fit " + std::string(kSeed5) + " " + data + " --control 20 --truth " + dir + "/m-truth.yaml");
    assert_int_equal(t.status, 0);
    for (const char* part : {"calibration set", "control set", "complete set", "nominal", "ipopt", "dq1",
                             "reduced chi-square", "(est-truth)/std"}) {
        if (!contains(t.out, part)) {
            fail_msg("the text output has no '%s':\n%s", part, t.out.c_str());
        }
    }
}

void test_cmd_fit_several_solvers_make_a_table(void**)
{
    seed5_data("s", 80);
    const std::string args = "fit " + std::string(kSeed5) + " " + dir + "/s.csv --control 0.25 --solver ipopt,linear,kalman";
    const Run t = rcal(args);
    assert_int_equal(t.status, 0);
    for (const char* part : {"ipopt ", "linear ", "kalman "}) {
        assert_true(contains(t.out, part));
    }
    const Run j = rcal(args + " --json");
    assert_int_equal(j.status, 0);
    const nlohmann::json o = nlohmann::json::parse(j.out);
    assert_string_equal(o["solver"].get<std::string>().c_str(), "ipopt");
    assert_int_equal(o.at("runs").size(), 2);
    assert_string_equal(o["runs"][0]["solver"].get<std::string>().c_str(), "linear");
    assert_string_equal(o["runs"][1]["solver"].get<std::string>().c_str(), "kalman");
    // Forward selection from the base and the joint offsets.
    const Run s = rcal("fit " + std::string(kSeed5) + " " + dir +
                       "/s.csv --params dalpha0,dbeta0,da0,db0,dq1,dq2,dq3,dq4,dq5 --select --json");
    assert_int_equal(s.status, 0);
    const nlohmann::json so = nlohmann::json::parse(s.out);
    assert_false(so.at("selected").empty());
    assert_int_equal(so["parameters"].size(), 9 + so["selected"].size());
}

void test_cmd_fit_bad_usage_exits_2(void**)
{
    seed5_data("u", 40);
    const std::string fit = "fit " + std::string(kSeed5) + " " + dir + "/u.csv ";
    Run r = rcal(fit + "--params dq1,dq9");
    assert_int_equal(r.status, 2);
    assert_true(contains(r.err, "rcal: error: --params: unknown parameter 'dq9'"));
    assert_true(contains(r.err, "dalpha0, dbeta0, da0"));  // the valid names
    assert_true(r.out.empty());
    for (const char* bad : {"--solver newton", "--solver ipopt,ipopt", "--mode guessing", "--sigma-position -1",
                            "--approach dh", "--eiv --no-eiv", "--eiv-form half", "--control 40"}) {
        r = rcal(fit + bad);
        if (r.status != 2 || !contains(r.err, "rcal: error: ")) {
            fail_msg("%s: exit %d, %s", bad, r.status, r.err.c_str());
        }
    }
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/missing.csv");
    assert_int_equal(r.status, 2);
}

void test_cmd_fit_meaningless_exits_1_and_writes_nothing(void**)
{
    seed5_data("few", 4);  // 20 residual rows for 25 parameters
    const std::string calib = dir + "/none.yaml";
    Run r = rcal("fit " + std::string(kSeed5) + " " + dir + "/few.csv -o " + calib);
    assert_int_equal(r.status, 1);
    assert_true(contains(r.err, "rcal: error: the data cannot identify the chosen parameters: 4 calibration poses "
                                "give 20 residual rows (G = 5 each) for 25 parameters (dalpha0, "));
    assert_true(r.out.empty());
    assert_false(exists(calib));
    // As many rows as parameters: no redundancy, so no std (which a file would claim
    // as exact zeros): exit 1, nothing written.
    seed5_data("exact", 5);
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/exact.csv -o " + calib);
    assert_int_equal(r.status, 1);
    assert_true(contains(r.err, "give 25 residual rows (G = 5 each) for 25 parameters"));
    assert_true(contains(r.err, "no redundancy"));
    assert_false(exists(calib));
    // --json: still one object on stdout, with the error and what is known.
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/exact.csv --json --solver linear");
    assert_int_equal(r.status, 1);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_true(j.is_object());
    assert_true(j["error"].get<std::string>().find("no redundancy") != std::string::npos);
    assert_string_equal(j["solver"].get<std::string>().c_str(), "linear");
    assert_string_equal(j["approach"].get<std::string>().c_str(), "modinc");
    // Joint 1 locked: parameters named.
    seed5_data("locked", 60);
    const rcal::Robot robot = rcal::load_robot(kSeed5);
    rcal::Dataset d = rcal::load_dataset(dir + "/locked.csv", robot);
    for (rcal::Pose& p : d.poses) {
        p.q[0] = 0.0;
    }
    rcal::save_dataset(dir + "/locked.csv", d, robot);
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/locked.csv -o " + calib);
    assert_int_equal(r.status, 1);
    assert_true(contains(r.err, "cannot resolve"));
    assert_true(contains(r.err, "joint 1 moves over 0"));
    assert_false(exists(calib));
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/locked.csv --json");
    assert_int_equal(r.status, 1);
    const nlohmann::json k = nlohmann::json::parse(r.out);
    assert_true(k["error"].get<std::string>().find("cannot resolve") != std::string::npos);
    assert_string_equal(k["termination"].get<std::string>().c_str(), "converged");
    assert_int_equal(k["poses"]["calibration"].get<int>(), 60);
    assert_true(k["before"]["calibration"]["position_mm"]["mean"].get<double>() > 0.1);
    // A smaller set the same data can resolve.
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/locked.csv --params dq2,dq3,dq4,dq5,da2,dc5 -o " + calib);
    assert_int_equal(r.status, 0);
    assert_true(exists(calib));
}

void test_cmd_fit_report_writes_json_and_runs_the_renderer(void**)
{
    seed5_data("r", 60);
    const std::string fake = dir + "/fake_report.py";
    rcal::write_file_atomic(fake,
                            "import json, os, sys\n"
                            "d = sys.argv[1]\n"
                            "r = json.load(open(os.path.join(d, 'report.json')))\n"
                            "need = ['robot', 'approach', 'mode', 'G', 'primary', 'runs', 'poses', 'parameters', "
                            "'warnings']\n"
                            "assert all(k in r for k in need), r.keys()\n"
                            "p = r['poses'][0]\n"
                            "assert all(k in p for k in ['id', 'set', 'xyz_mm', 'before_mm', 'after_mm'])\n"
                            "assert 'truth' in r['parameters'][0]\n"
                            "open(os.path.join(d, 'index.html'), 'w').write('ok %d' % len(r['poses']))\n"
                            "print('rendered')\n");
    const std::string out = dir + "/report";
    const std::string calib = dir + "/r-fit.yaml";
    Run r = rcal("fit " + std::string(kSeed5) + " " + dir + "/r.csv --control 10 --json --truth " + dir +
                     "/r-truth.yaml --report " + out + " -o " + calib,
                 "RCAL_REPORT_SCRIPT=" + fake);
    if (r.status != 0) {
        fail_msg("fit --report: %s", r.err.c_str());
    }
    assert_true(nlohmann::json::parse(r.out).is_object());  // the renderer's print went to stderr
    assert_true(contains(r.err, "rendered"));
    assert_true(rcal::read_file(out + "/index.html") == "ok 60");
    const nlohmann::json rep = nlohmann::json::parse(rcal::read_file(out + "/report.json"));
    assert_int_equal(rep["G"].get<int>(), 5);
    assert_int_equal(rep["runs"].size(), 1);
    // No renderer: exit 1 after the calibration is written.
    rcal::write_file_atomic(calib, "");
    r = rcal("fit " + std::string(kSeed5) + " " + dir + "/r.csv --report " + out + " -o " + calib,
             "RCAL_REPORT_SCRIPT=" + dir + "/missing.py");
    assert_int_equal(r.status, 1);
    assert_true(contains(r.err, "report.json is written"));
    assert_int_equal(rcal::load_calibration(calib).parameters.size(), 25);
}

// Gross errors in the data (issue 16): named by id and line in the table, --json and
// report.json, left out of the fit; too many exit 1 naming them and write nothing;
// --outliers LIST and off.
void test_cmd_fit_outliers_are_named_and_left_out(void**)
{
    seed5_data("o", 120);
    const rcal::Robot robot = rcal::load_robot(kSeed5);
    rcal::Dataset d = rcal::load_dataset(dir + "/o.csv", robot);
    const std::vector<size_t> bad = {6, 40, 77};  // 2.5% of the poses, 8-30 mm off
    for (size_t i = 0; i < bad.size(); ++i) {
        d.poses[bad[i]].position += Eigen::Vector3d(0.008 + 0.011 * static_cast<double>(i), -0.004, 0.002);
    }
    rcal::save_dataset(dir + "/o.csv", d, robot);
    const rcal::Dataset saved = rcal::load_dataset(dir + "/o.csv", robot);  // its line numbers
    const std::string base = "fit " + std::string(kSeed5) + " " + dir + "/o.csv";
    Run r = rcal(base + " --json --report " + dir + "/o-report");  // the real renderer
    if (r.status != 0) {
        fail_msg("fit: %s", r.err.c_str());
    }
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const nlohmann::json& o = j.at("outlier_test");
    assert_string_equal(o.at("mode").get<std::string>().c_str(), "auto");
    assert_true(o.at("tested").get<bool>());
    assert_int_equal(o.at("tested_poses").get<int>(), 120);
    assert_int_equal(j.at("outliers").size(), 3);
    std::vector<std::string> ids;
    for (const auto& p : j["outliers"]) {
        ids.push_back(p.at("id").get<std::string>());
        const size_t k = std::stoul(ids.back()) - 1;
        assert_int_equal(p.at("line").get<int>(), saved.poses[k].line);
        assert_true(p.at("position_mm").get<double>() > 5.0);  // its error, not fitted away
        assert_true(p.at("standardised").get<double>() > o.at("threshold").get<double>());
    }
    std::sort(ids.begin(), ids.end());
    assert_true((ids == std::vector<std::string>{"41", "7", "78"}));
    assert_int_equal(j["poses"]["calibration"].get<int>(), 117);
    assert_true(j["after"]["calibration"]["position_mm"]["max"].get<double>() < 0.5);
    const nlohmann::json rep = nlohmann::json::parse(rcal::read_file(dir + "/o-report/report.json"));
    int out = 0;
    for (const auto& p : rep.at("poses")) {
        out += p.at("set").get<std::string>() == "out" ? 1 : 0;
    }
    assert_int_equal(out, 3);
    assert_int_equal(rep.at("outliers").size(), 3);
    assert_true(rep.at("outlier_test").at("tested").get<bool>());
    assert_true(contains(rcal::read_file(dir + "/o-report/index.html"), "<h2>Outliers</h2>"));
    // The table names them.
    r = rcal(base);
    assert_int_equal(r.status, 0);
    for (const char* part : {"117 calibration (3 more removed as outliers)", "removed 3 of 120 calibration poses",
                             "standardised", "chi2_5(0.999)"}) {
        if (!contains(r.out, part)) {
            fail_msg("the text output has no '%s':\n%s", part, r.out.c_str());
        }
    }
    // More than the share allowed: exit 1 naming them, no file, one JSON object.
    const std::string calib = dir + "/o-fit.yaml";
    r = rcal(base + " --outlier-share 0.02 -o " + calib + " --json");
    assert_int_equal(r.status, 1);
    assert_false(exists(calib));
    const nlohmann::json f = nlohmann::json::parse(r.out);
    assert_true(contains(f.at("error").get<std::string>(), "3 of the 120 calibration poses look like gross errors"));
    assert_true(contains(f["error"].get<std::string>(), "41 (line "));
    assert_int_equal(f.at("outliers").size(), 3);
    assert_true(f.at("outlier_test").at("threshold").get<double>() > 20.0);
    // LIST removes what it names, off fits everything (and bends to the bad poses).
    r = rcal(base + " --outliers 7,41,78 --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json l = nlohmann::json::parse(r.out);
    assert_string_equal(l["outlier_test"]["mode"].get<std::string>().c_str(), "list");
    assert_int_equal(l["outliers"].size(), 3);
    RCAL_ASSERT_NEAR(l["after"]["calibration"]["position_mm"]["mean"].get<double>(),
                     j["after"]["calibration"]["position_mm"]["mean"].get<double>(), 1e-9, 1e-6);
    r = rcal(base + " --outliers off --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json n = nlohmann::json::parse(r.out);
    assert_true(n["outliers"].is_array() && n["outliers"].empty());
    assert_true(n["after"]["calibration"]["position_mm"]["mean"].get<double>() >
                3.0 * j["after"]["calibration"]["position_mm"]["mean"].get<double>());
    r = rcal(base + " --outliers 7,,8");
    assert_int_equal(r.status, 2);
    r = rcal(base + " --outlier-share 1.5");
    assert_int_equal(r.status, 2);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cmd_simulate_is_deterministic_and_writes_the_truth),
        cmocka_unit_test(test_cmd_fit_json_is_the_interface_and_eval_agrees),
        cmocka_unit_test(test_cmd_fit_several_solvers_make_a_table),
        cmocka_unit_test(test_cmd_fit_bad_usage_exits_2),
        cmocka_unit_test(test_cmd_fit_meaningless_exits_1_and_writes_nothing),
        cmocka_unit_test(test_cmd_fit_report_writes_json_and_runs_the_renderer),
        cmocka_unit_test(test_cmd_fit_outliers_are_named_and_left_out),
    };
    return cmocka_run_group_tests_name("cmd_fit", tests, setup, teardown);
}
