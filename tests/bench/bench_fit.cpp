// The identification benchmarks (issue 4): the chapter's experiment of Sec. 11
// reproduced in simulation, and the speed targets.
//
// The experiment: the 5-DOF measuring robot (tests/data/robots/seed5.yaml), a true
// robot whose errors give a 4.7 mm mean position error before calibration, 81
// dime-style poses (pose matching: the poses exact, the encoders read with 0.018 deg
// of noise), split 40/41, 60/21 and 81/0 as in the chapter; the four estimators side
// by side on all 25 parameters (Table 5), on the reduced set of Eq. 38 (Table 6), and
// with the forward selection from it (Tables 7-8); Table 4 the errors before. The
// accuracy target (control-set mean within 5% of the floor) is measured on 2000
// further dime poses of the same true robot, the floor being the true model's own
// error on them.
//
// Speed: the whole `rcal fit` process at 81 poses (fork/exec of build/bin/rcal, best
// of several); the solve at 10 000 poses on one and two threads; the outlier test
// against the plain fit at 10 000 poses (clean, and with 5% gross errors); 100 000
// poses with errors in variables, full space and reduced; memory (maximum RSS) against
// poses; the time per stage, so the bottleneck is visible.
//   bench_fit            everything
//   bench_fit --quick    the speed part only, without the 100 000-pose full space
//   bench_fit --outliers the outlier test's cost only
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/dataset.hpp"
#include "data/simulate.hpp"
#include "fit/fit.hpp"
#include "fit/identify.hpp"
#include "fit/statistics.hpp"
#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"
#include "util/random.hpp"
#include "util/format.hpp"

extern char** environ;

namespace {

using rcal::Clock;
using rcal::since;
constexpr double kDeg = rcal::kRadPerDeg;
const char* const kRobot = "tests/data/robots/seed5.yaml";
const char* const kRcal = "build/bin/rcal";

/// Eq. 38's reduced set in the names of the ModInc model of seed5: the base position
/// and orientation (dX0 dY0 dchi0 dpsi0 = da0 db0 dalpha0 dbeta0), the joint offsets
/// (dtheta_i = dq_i) and the lengths along the joint axes and links (dd1 = db1 along
/// joint 1's axis, da2 = da2 along link 2, dd4 = db4 along joint 4's axis, dd5 = db5
/// along joint 5's axis, dZp = dc5 along the tool axis).
const std::vector<std::string> kEq38 = {"da0", "db0", "dalpha0", "dbeta0", "dq1", "db1", "dq2",
                                        "da2", "dq3", "dq4",     "db4",     "dq5", "db5", "dc5"};

struct Experiment {
    rcal::Robot robot;
    rcal::ErrorModel model;
    Eigen::VectorXd truth;
    rcal_model_t true_chain{};
    rcal::Dataset dime;   ///< the 81 poses
    rcal::Dataset check;  ///< 2000 further poses for the accuracy target
};

rcal::SimulationOptions dime_noise(const int poses, const std::uint64_t seed)
{
    rcal::SimulationOptions so;
    so.poses = poses;
    so.seed = seed;
    so.noise_joint = 0.018 * kDeg;
    return so;
}

// Errors scaled so that the 81 poses' mean position error before calibration is
// 4.70 mm, as in the chapter's Table 4.
Experiment make_experiment()
{
    Experiment e;
    e.robot = rcal::load_robot(kRobot);
    e.model = rcal::build_error_model(e.robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(2001));
    e.truth = rcal::random_errors(e.model, 1e-3, 0.1 * kDeg, rng);
    const rcal_model_t nominal = e.model.chain.compile();
    for (int it = 0; it < 4; ++it) {
        e.true_chain = e.model.chain.compile(e.truth);
        e.dime = rcal::simulate_poses(e.robot, e.true_chain, dime_noise(81, 2001));
        const double mean = rcal::summarize(rcal::compute_pose_errors(nominal, e.dime)).position_mm.mean;
        e.truth *= 4.70 / mean;
    }
    e.true_chain = e.model.chain.compile(e.truth);
    e.dime = rcal::simulate_poses(e.robot, e.true_chain, dime_noise(81, 2001));
    e.dime.file = "dime81.csv";
    e.check = rcal::simulate_poses(e.robot, e.true_chain, dime_noise(2000, 2002));
    return e;
}

std::string names(const rcal::Identification& id, const std::vector<int>& idx)
{
    std::string s;
    for (const int k : idx) {
        s += (s.empty() ? "" : " ") + id.model.params[static_cast<size_t>(k)].name;
    }
    return s.empty() ? "-" : s;
}

struct Row {
    rcal::TableRow table;
    std::string solver;
    int poses = 0;
    double check_mean = 0.0;
    std::string added;
    std::string note;
};

Row run_row(const Experiment& e, const rcal::Solver s, const int cal, const std::vector<std::string>& params,
            const bool select)
{
    rcal::IdentifyOptions o;
    o.mode = rcal::Mode::Matching;
    o.solvers = {s};
    o.params = params;
    o.select.mode = select ? rcal::SelectMode::InSample : rcal::SelectMode::Off;
    if (cal < 81) {
        o.control = std::to_string(81 - cal);
    }
    const rcal::Identification id = rcal::identify(e.robot, e.dime, o);
    const rcal::IdentifyRun& run = id.runs[0];
    Row r;
    r.solver = rcal::solver_name(s);
    r.poses = cal;
    r.table.label = r.solver;
    r.table.seconds = run.seconds;
    r.table.calibration = run.after.calibration;
    r.table.control = run.after.control;
    r.table.complete = run.after.complete;
    r.check_mean = rcal::summarize(rcal::compute_pose_errors(id.model.chain.compile(run.fit.delta), e.check))
                       .position_mm.mean;
    r.added = names(id, run.added);
    const std::string why = rcal::meaningless(id, 0);
    if (!why.empty()) {
        r.note = why.substr(0, 60);
    }
    return r;
}

void print_accuracy(const std::vector<Row>& rows, const double floor)
{
    std::printf("accuracy on 2000 further dime poses (target: mean within 5%% of the floor %.4f mm):\n", floor);
    for (const Row& r : rows) {
        std::printf("  %-7s %2d poses: mean %.4f mm, %+6.1f%% of the floor%s%s\n", r.solver.c_str(), r.poses,
                    r.check_mean, 100.0 * (r.check_mean / floor - 1.0), r.note.empty() ? "" : "  ", r.note.c_str());
    }
}

void chapter_experiment()
{
    const Clock::time_point t0 = Clock::now();
    const Experiment e = make_experiment();
    const double floor = rcal::summarize(rcal::compute_pose_errors(e.true_chain, e.check)).position_mm.mean;
    std::printf("\n== the chapter's experiment (Sec. 11) in simulation: seed5, 81 dime-style poses, encoder noise "
                "0.018 deg, pose matching with errors in variables ==\n");
    std::printf("floor: the true robot's own mean error with the noisy encoders, %.4f mm on 2000 further poses\n", floor);

    std::vector<rcal::TableRow> before;
    for (const int cal : {40, 60, 81}) {
        rcal::IdentifyOptions o;
        o.mode = rcal::Mode::Matching;
        if (cal < 81) {
            o.control = std::to_string(81 - cal);
        }
        o.solvers = {rcal::Solver::Kalman};  // the cheapest; only "before" is used
        const rcal::Identification id = rcal::identify(e.robot, e.dime, o);
        rcal::TableRow r;
        r.label = std::to_string(cal);
        r.calibration = id.before.calibration;
        r.control = id.before.control;
        r.complete = id.before.complete;
        before.push_back(r);
    }
    std::printf("\nTable 4: position errors before calibration (chapter: complete set 4.702 / 1.822 / 8.082 mm)\n%s",
                rcal::format_tables(before).c_str());

    const rcal::Solver solvers[] = {rcal::Solver::Amoeba, rcal::Solver::Kalman, rcal::Solver::Linear,
                                    rcal::Solver::Ipopt};
    struct Variant {
        const char* title;
        std::vector<std::string> params;
        bool select;
    };
    const Variant variants[] = {
        {"Table 5: the estimators on all 25 parameters (chapter, 81 poses: amoeba 0.316, kalman 5.767, linear 0.632 "
         "mm)",
         {},
         false},
        {"Table 6: the reduced set of Eq. 38 (14 parameters: da0 db0 dalpha0 dbeta0 dq1 db1 dq2 da2 dq3 dq4 db4 dq5 "
         "db5 dc5)",
         kEq38,
         false},
        {"Table 7: the reduced set plus forward selection (Sec. 11.3, stop below a 5% gain)", kEq38, true},
    };
    std::vector<std::string> table8;
    for (const Variant& v : variants) {
        std::vector<Row> rows;
        for (const rcal::Solver s : solvers) {
            for (const int cal : {40, 60, 81}) {
                rows.push_back(run_row(e, s, cal, v.params, v.select));
                if (v.select) {
                    char buf[200];
                    std::snprintf(buf, sizeof(buf), "  %-7s %2d poses: %s", rows.back().solver.c_str(), cal,
                                  rows.back().added.c_str());
                    table8.emplace_back(buf);
                }
            }
        }
        std::vector<rcal::TableRow> t;
        for (const Row& r : rows) {
            t.push_back(r.table);
        }
        std::printf("\n%s\n%s", v.title, rcal::format_tables(t).c_str());
        print_accuracy(rows, floor);
    }
    std::printf("\nTable 8: parameters added by the forward selection\n");
    for (const std::string& s : table8) {
        std::printf("%s\n", s.c_str());
    }
    std::printf("(the chapter's experiment in %.1f s)\n", since(t0));
}

// --- the process and its stages --------------------------------------------------

struct Proc {
    double seconds = 0.0;  ///< best wall time
    long rss_kb = 0;       ///< maximum resident set of the best run
    int status = -1;
    std::string out;       ///< stdout of the last run (when captured)
};

// fork/exec of build/bin/rcal with args, stdout to a file (or /dev/null), best of n.
// For the memory figures rcal runs under /usr/bin/time: a child spawned from this
// (large) process carries this process's peak RSS into its own through the exec, a
// child of the small `time` does not.
Proc run_rcal(const std::vector<std::string>& args, const int n, const std::string& out_file = "/dev/null",
              const std::string& rss_file = "")
{
    Proc best;
    best.seconds = 1e9;
    for (int i = 0; i < n; ++i) {
        std::vector<std::string> argv_s = {kRcal};
        if (!rss_file.empty()) {
            argv_s = {"/usr/bin/time", "-f", "%M", "-o", rss_file, kRcal};
        }
        argv_s.insert(argv_s.end(), args.begin(), args.end());
        std::vector<char*> argv;
        for (std::string& a : argv_s) {
            argv.push_back(&a[0]);
        }
        argv.push_back(nullptr);
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
        pid_t pid = 0;
        const Clock::time_point t = Clock::now();
        if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
            std::printf("  cannot run %s: %s\n", kRcal, std::strerror(errno));
            posix_spawn_file_actions_destroy(&fa);
            return best;
        }
        int status = 0;
        rusage ru{};
        wait4(pid, &status, 0, &ru);
        const double s = since(t);
        posix_spawn_file_actions_destroy(&fa);
        best.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        if (s < best.seconds) {
            // The best run's own output and RSS, so its stages add up to its time.
            best.seconds = s;
            best.rss_kb = ru.ru_maxrss;
            if (!rss_file.empty()) {
                std::FILE* f = std::fopen(rss_file.c_str(), "r");
                long kb = 0;
                if (f != nullptr && std::fscanf(f, "%ld", &kb) == 1) {
                    best.rss_kb = kb;
                }
                if (f != nullptr) {
                    std::fclose(f);
                }
            }
            best.out.clear();
            if (out_file != "/dev/null") {
                std::FILE* f = std::fopen(out_file.c_str(), "r");
                if (f != nullptr) {
                    char buf[4096];
                    size_t k = 0;
                    while ((k = std::fread(buf, 1, sizeof(buf), f)) > 0) {
                        best.out.append(buf, k);
                    }
                    std::fclose(f);
                }
            }
        }
    }
    return best;
}

// The stages the process reports, and "start": the rest of the whole time (process
// start of rcal and of rcal-fit, which rcal execs, dynamic linking, exit).
std::string stages_text(const nlohmann::json& j, const double whole)
{
    const nlohmann::json& s = j.at("stages");
    double sum = 0.0;
    for (const auto& kv : s.items()) {
        sum += kv.value().get<double>();
    }
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "start %.2f, load %.2f, registration %.2f, model %.2f, assembly %.2f, solve %.2f, analysis %.2f, "
                  "statistics %.2f, outliers %.2f, output %.2f ms",
                  1e3 * (whole - sum), 1e3 * s["load"].get<double>(), 1e3 * s["registration"].get<double>(),
                  1e3 * s["model"].get<double>(), 1e3 * s["assembly"].get<double>(), 1e3 * s["solve"].get<double>(),
                  1e3 * s["analysis"].get<double>(), 1e3 * s["statistics"].get<double>(),
                  1e3 * s.value("outliers", 0.0), 1e3 * s.value("output", 0.0));
    return buf;
}

std::string make_data(const std::string& dir, const std::string& name, const int poses, const bool dime)
{
    const rcal::Robot robot = rcal::load_robot(kRobot);
    const rcal::ErrorModel m = rcal::build_error_model(robot, rcal::Approach::ModInc, rcal::ModelDetail::Parameters);
    rcal::Rng rng(rcal::error_seed(77));
    const rcal_model_t truth = m.chain.compile(rcal::random_errors(m, 1e-3, 0.1 * kDeg, rng));
    rcal::SimulationOptions so = dime_noise(poses, 77);
    if (!dime) {
        so.noise_joint = 0.0;
        so.noise_position = 0.05e-3;
        so.noise_angle = 0.01 * kDeg;
    }
    const std::string path = dir + "/" + name;
    rcal::save_dataset(path, rcal::simulate_poses(robot, truth, so), robot);
    return path;
}

// The outlier test's cost against the plain fit at 10 000 poses (issue 16's target).
// Best of this many: enough to see through a busy machine.
constexpr int kOutlierReps = 10;

void outlier_speed(const rcal::Robot& robot, const rcal::Dataset& data10k)
{
    std::printf("\n== speed: the outlier test at 10 000 poses (in process, whole identify(), best of %d; "
                "target: --outliers auto <= 3x off) ==\n",
                kOutlierReps);
    {
        // The clean data, and the same with 5% of the poses 5-50 mm off.
        rcal::Dataset dirty = data10k;
        rcal::Rng pick(4242);
        for (size_t k = 0; k < dirty.poses.size(); k += 20) {
            const Eigen::Vector3d u = Eigen::Vector3d(pick.normal(), pick.normal(), pick.normal()).normalized();
            dirty.poses[k].position += pick.uniform(5e-3, 50e-3) * u;
        }
        const rcal::Dataset* const sets[] = {&data10k, &dirty};
        for (const rcal::Dataset* d : sets) {
            double seconds[2] = {1e9, 1e9};
            size_t removed = 0;
            int rounds = 0;
            int linearisations = 0;
            double ls = 0.0;
            double test = 0.0;
            for (int rep = 0; rep < kOutlierReps; ++rep) {
                for (const rcal::OutlierMode mode : {rcal::OutlierMode::Off, rcal::OutlierMode::Auto}) {
                    rcal::IdentifyOptions o;
                    o.outliers.mode = mode;
                    const Clock::time_point t = Clock::now();
                    const rcal::Identification id = rcal::identify(robot, *d, o);
                    const double took = since(t);
                    double& best = seconds[mode == rcal::OutlierMode::Auto ? 1 : 0];
                    if (mode == rcal::OutlierMode::Auto && took < best) {
                        removed = id.outliers.removed.size();
                        rounds = id.outliers.detection.rounds;
                        linearisations = id.outliers.detection.linearisations;
                        test = id.outliers.detection.seconds;
                        ls = id.outliers.seconds - test;
                    }
                    best = std::min(best, took);
                }
            }
            std::printf("  %s: off %.1f ms, auto %.1f ms (%.2fx; %zu poses removed): the least-squares fit %.1f ms, "
                        "the test %.1f ms (%d IRLS rounds, %d linearisations), the fit without them %.1f ms\n",
                        d == &data10k ? "clean data     " : "5% gross errors", 1e3 * seconds[0], 1e3 * seconds[1],
                        seconds[1] / seconds[0], removed, 1e3 * ls, 1e3 * test, rounds, linearisations,
                        1e3 * (seconds[1] - ls - test));
        }
    }
}

void process_benchmarks(const std::string& dir, const bool quick)
{
    std::printf("\n== speed: the whole rcal fit process (fork/exec %s, best of 30; seed5, G = 5, 25 parameters) ==\n",
                kRcal);
    const std::string m81 = make_data(dir, "m81.csv", 81, false);
    const std::string d81 = make_data(dir, "d81.csv", 81, true);
    const Proc version = run_rcal({"--version"}, 30);
    std::printf("  rcal --version (process start: no solver, no LCM):      %6.2f ms (target <= 2 ms)\n",
                1e3 * version.seconds);
    const Proc model = run_rcal({"model", kRobot}, 30);
    std::printf("  rcal model seed5 (start and the redundancy elimination): %6.2f ms\n", 1e3 * model.seconds);
    const Proc fit_version = run_rcal({"fit", "--help"}, 30);
    std::printf("  rcal fit --help (rcal, exec of rcal-fit: Ipopt, MUMPS, SuiteSparse): %6.2f ms\n",
                1e3 * fit_version.seconds);
    struct Case {
        const char* what;
        std::vector<std::string> args;
    };
    const Case cases[] = {
        {"measuring, --json", {"fit", kRobot, m81, "--json"}},
        {"measuring, text tables", {"fit", kRobot, m81}},
        {"measuring, -o CALIB.yaml (fsync)", {"fit", kRobot, m81, "--json", "-o", dir + "/c.yaml"}},
        {"matching + EIV (full space), --json", {"fit", kRobot, d81, "--mode", "matching", "--json"}},
        {"matching + EIV (reduced), --json", {"fit", kRobot, d81, "--mode", "matching", "--eiv-form", "reduced", "--json"}},
    };
    for (const Case& c : cases) {
        const Proc p = run_rcal(c.args, 30, dir + "/out.json");
        std::printf("  81 poses, %-38s %6.2f ms (target <= 6 ms), exit %d\n", c.what, 1e3 * p.seconds, p.status);
        if (p.status == 0 && p.out.find('{') == 0) {
            std::printf("      stages: %s\n", stages_text(nlohmann::json::parse(p.out), p.seconds).c_str());
        }
    }
    const std::string m10k = make_data(dir, "m10k.csv", 10000, false);
    {
        const Proc p = run_rcal({"fit", kRobot, m10k, "--json"}, 5, dir + "/out.json");
        std::printf("  10 000 poses, measuring, --json (best of 5)        %6.2f ms (target <= 70 ms), exit %d\n",
                    1e3 * p.seconds, p.status);
        if (p.status == 0 && p.out.find('{') == 0) {
            std::printf("      stages: %s\n", stages_text(nlohmann::json::parse(p.out), p.seconds).c_str());
        }
    }

    std::printf("\n== speed: the solve at 10 000 poses (in process, measuring, best of 5) ==\n");
    const rcal::Robot robot = rcal::load_robot(kRobot);
    const rcal::Dataset data10k = rcal::load_dataset(m10k, robot);
    for (const int threads : {1, 2}) {
        double best = 1e9;
        rcal::StageTimes st;
        int iterations = 0;
        for (int rep = 0; rep < 5; ++rep) {
            rcal::IdentifyOptions o;
            o.fit.threads = threads;
            const rcal::Identification id = rcal::identify(robot, data10k, o);
            const double solve = id.runs[0].fit.report.seconds;
            if (solve < best) {
                best = solve;
                st = id.stages;
                iterations = id.runs[0].fit.report.iterations;
            }
        }
        std::printf("  %d thread%s: Ipopt solve %.1f ms (target <= 40 ms), %d iterations; stages: model %.2f, assembly "
                    "%.2f, Ipopt/MUMPS %.2f, analysis %.2f ms\n",
                    threads, threads == 1 ? " " : "s", 1e3 * best, iterations, 1e3 * st.model, 1e3 * st.assembly,
                    1e3 * st.solve, 1e3 * st.analysis);
    }

    outlier_speed(robot, data10k);

    std::printf("\n== speed: errors in variables, full space against reduced (in process, dime data) ==\n");
    for (const int poses : {1000, 10000, 100000}) {
        const std::string f = make_data(dir, "d" + std::to_string(poses) + ".csv", poses, true);
        const rcal::Dataset data = rcal::load_dataset(f, robot);
        rcal::FitResult results[2];
        int k = 0;
        for (const rcal::EivForm form : {rcal::EivForm::Full, rcal::EivForm::Reduced}) {
            if (form == rcal::EivForm::Full && poses == 100000 && quick) {
                ++k;
                continue;
            }
            rcal::IdentifyOptions o;
            o.mode = rcal::Mode::Matching;
            o.fit.eiv_form = form;
            o.fit.threads = 2;
            const rcal::Identification id = rcal::identify(robot, data, o);
            const rcal::FitResult& r = id.runs[0].fit;
            std::printf("  %6d poses, %-7s: %8.3f s (%s%s), %d iterations, %d evaluations; assembly %.3f s, "
                        "Ipopt/MUMPS %.3f s, analysis %.3f s\n",
                        poses, rcal::eiv_form_name(form), r.report.seconds, termination_name(r.report.termination),
                        poses == 100000 ? ", target <= 5 s" : "", r.report.iterations, r.report.evaluations,
                        id.stages.assembly, id.stages.solve, id.stages.analysis);
            results[k++] = r;
        }
        if (results[0].x.size() > 0 && results[1].x.size() > 0) {
            double worst = 0.0;
            for (Eigen::Index j = 0; j < results[0].delta.size(); ++j) {
                worst = std::max(worst, std::abs(results[0].delta[j] - results[1].delta[j]) /
                                            results[0].resolution.std[j]);
            }
            std::printf("          full and reduced agree to %.2g std\n", worst);
        }
    }

    std::printf("\n== memory: maximum RSS of the rcal fit process against poses ==\n");
    const std::string m1k = make_data(dir, "m1k.csv", 1000, false);
    const std::string m100k = make_data(dir, "m100k.csv", 100000, false);
    struct Mem {
        const char* what;
        std::vector<std::string> args;
    };
    const std::vector<Mem> mems = {
        {"81 poses, measuring", {"fit", kRobot, m81, "--json"}},
        {"1000 poses, measuring", {"fit", kRobot, m1k, "--json"}},
        {"10000 poses, measuring", {"fit", kRobot, m10k, "--json"}},
        {"100000 poses, measuring", {"fit", kRobot, m100k, "--json"}},
        {"10000 poses, EIV reduced", {"fit", kRobot, dir + "/d10000.csv", "--mode", "matching", "--json"}},
        {"10000 poses, EIV full", {"fit", kRobot, dir + "/d10000.csv", "--mode", "matching", "--eiv-form", "full", "--json"}},
        {"100000 poses, EIV reduced", {"fit", kRobot, dir + "/d100000.csv", "--mode", "matching", "--json"}},
    };
    for (const Mem& m : mems) {
        const Proc p = run_rcal(m.args, 1, dir + "/out.json", dir + "/rss.txt");
        std::printf("  %-28s RSS %7.1f MB, %8.3f s, exit %d\n", m.what, static_cast<double>(p.rss_kb) / 1024.0, p.seconds, p.status);
        if (p.status == 0 && p.out.find('{') == 0) {
            std::printf("      stages: %s\n", stages_text(nlohmann::json::parse(p.out), p.seconds).c_str());
        }
    }
}

}  // namespace

int main(int argc, char** argv)
{
    const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
    const bool outliers_only = argc > 1 && std::string(argv[1]) == "--outliers";
    char tmpl[] = "/tmp/rcal-bench-fit-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) {
        std::perror("mkdtemp");
        return 1;
    }
    const std::string dir = tmpl;
    if (outliers_only) {
        const rcal::Robot robot = rcal::load_robot(kRobot);
        outlier_speed(robot, rcal::load_dataset(make_data(dir, "m10k.csv", 10000, false), robot));
    } else {
        if (!quick) {
            chapter_experiment();
        }
        process_benchmarks(dir, quick);
    }
    const std::string rm = "rm -rf '" + dir + "'";
    return std::system(rm.c_str()) == 0 ? 0 : 1;
}
