// rcal fit: identifies the error parameters from measured poses (INTERFACE §3-5). It
// parses the options into IdentifyOptions (whose defaults are the only ones), calls
// identify() and prints the shapes of fit/fit_report.hpp.
#include <chrono>
#include <climits>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "calibration/calibration_of.hpp"
#include "command.hpp"
#include "fit_help.hpp"
#include "model_options.hpp"
#include "data/dataset.hpp"
#include "fit/fit_report.hpp"
#include "fit/identify.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "plan/plan_file.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/io.hpp"
#include "util/report_dir.hpp"

namespace rcal {
namespace {

const char* const kUsage =
    "rcal fit ROBOT.yaml DATA.csv [--approach edh|inc|modinc] [--solver ipopt|linear|amoeba|kalman|LIST|all]\n"
    "         [--mode measuring|matching] [--eiv|--no-eiv] [--params all|LIST] [--select [cv]]\n"
    "         [--outliers auto|off|LIST] [--control N|FRACTION] [--seed S] [-o CALIB.yaml] [--report DIR]\n"
    "         [--json] [--verbose] [...]";

// "0.01,0.001": SI lengths (and lengths per metre) in mm, as the tracker options take them.
std::string mm_list(const std::vector<double>& si)
{
    std::string s;
    for (const double v : si) {
        s += (s.empty() ? "" : ",") + fmt("%g", v * 1e3);
    }
    return s;
}

std::vector<OptionSpec> option_specs()
{
    const IdentifyOptions d;
    std::vector<OptionSpec> specs = model_option_specs();
    const std::vector<OptionSpec> own = {
        {"solver", true, "ipopt (default) | linear | amoeba | kalman, a comma list, or all"},
        {"eiv-form", true, "auto (default: full up to " + std::to_string(kReducedAbovePoses) +
                               " poses, reduced above) | full | reduced"},
        {"select", false, "forward selection from --params on the mean position error (Sec. 11.3): bare or "
                          "in-sample, stop under a " + fmt("%g", d.select.min_gain * 100.0) +
                              "% gain; cv, stop when the held-out error stops falling",
         {"in-sample", "cv"}},
        {"folds", true, "k of --select cv's k-fold cross-validation, dealt by --seed " +
                            by_default(d.select.folds, 1.0)},
        {"outliers", true, "auto (default): find gross errors and fit without them | off | a comma list of pose ids"},
        {"outlier-share", true, "the largest share of calibration poses --outliers auto removes " +
                                    by_default(d.outliers.max_share, 1.0) + "; more: exit 1"},
        {"control", true, "N | FRACTION of the poses for control (default " + d.control.value_or("0") +
                              "; not with a set column)"},
        {"seed", true, "seed of the --control split and of --select cv's folds (default " + std::to_string(d.seed) +
                           ")"},
        {"instrument", true, "isotropic (default: --sigma-position for every point) | laser-tracker"},
        {"tracker-at", true, "X,Y,Z: the laser tracker in the data's frame, mm (default " +
                                 mm_list({d.tracker.at.x(), d.tracker.at.y(), d.tracker.at.z()}) +
                                 ": the data are its own)"},
        {"sigma-radial", true, "A,B: the tracker's noise along the beam, A mm + B mm per m (default " +
                                   mm_list({d.tracker.radial_a, d.tracker.radial_b}) + ")"},
        {"sigma-angular", true, "A,B: its noise across the beam, A mm + B mm per m (default " +
                                    mm_list({d.tracker.angular_a, d.tracker.angular_b}) + ")"},
        {"bound-length", true, "bound on every translation error, mm " + by_default(d.bound_length, 1e-3)},
        {"bound-angle", true, "bound on every rotation error, deg " + by_default(d.bound_angle, kRadPerDeg)},
        {"kalman-passes", true, "passes of the Kalman filter over the poses " + by_default(d.fit.kalman_passes, 1.0)},
        {"max-evaluations", true, "amoeba's evaluation cap over its restarts (default 2000 m^2 for m parameters, "
                                  "at least 200000: 1250000 for 25)"},
        {"threads", true, "threads for the Jacobian assembly (default: every core)"},
        {"truth", true, "a calibration file with the true errors (simulated data): compared, and in the report"},
        {"plan", true, "POSES.csv of rcal plan: the planned poses measured, the plan's prediction beside the fit's"},
        {"o", true, "write the calibration file (only for a meaningful fit)"},
        {"report", true, "create DIR with report.json and render it (tools/report.py: index.html + PNGs)"},
        {"json", false, "print one JSON object (INTERFACE §4) instead of the tables"},
        {"verbose", false, "Ipopt's log and the time per stage on stderr"},
    };
    specs.insert(specs.end(), own.begin(), own.end());
    return specs;
}

IdentifyOptions identify_options(const Args& args)
{
    IdentifyOptions o;
    parse_model_options(args, o);
    if (const auto s = args.value("solver")) {
        o.solvers = parse_solver_list(*s);
    }
    if (const auto f = args.value("eiv-form")) {
        o.fit.eiv_form = parse_eiv_form(*f);
    }
    if (args.flag("select")) {
        o.select.mode = parse_select_mode(args.value_or("select", "").empty() ? "in-sample" : *args.value("select"));
    }
    if (const auto k = args.integer("folds")) {
        if (o.select.mode != SelectMode::CrossValidated || *k < 2 || *k > INT_MAX) {
            throw UsageError("--folds goes with --select cv and must be >= 2");
        }
        o.select.folds = static_cast<int>(*k);
    }
    if (const auto text = args.value("outliers")) {
        const double share = o.outliers.max_share;
        o.outliers = parse_outlier_policy(*text);
        o.outliers.max_share = share;
    }
    if (const auto share = args.number("outlier-share")) {
        if (!(*share >= 0.0 && *share < 1.0)) {
            throw UsageError("--outlier-share must be in [0, 1), not " + args.value_or("outlier-share", ""));
        }
        o.outliers.max_share = *share;
    }
    o.control = args.value("control");
    const long seed = args.integer("seed").value_or(static_cast<long>(o.seed));
    if (seed < 0) {
        throw UsageError("--seed must be >= 0");
    }
    o.seed = static_cast<std::uint64_t>(seed);
    if (const auto i = args.value("instrument")) {
        o.instrument = parse_instrument(*i);
    }
    parse_tracker_options(o.instrument, o.tracker, args.value("tracker-at"), args.value("sigma-radial"),
                          args.value("sigma-angular"));
    o.bound_length = positive(args, "bound-length", o.bound_length, 1e-3);
    o.bound_angle = positive(args, "bound-angle", o.bound_angle, kRadPerDeg);
    const long passes = args.integer("kalman-passes").value_or(o.fit.kalman_passes);
    const long evaluations = args.integer("max-evaluations").value_or(o.fit.max_evaluations);
    const long threads = args.integer("threads").value_or(o.fit.threads);
    if (passes < 1 || passes > 1000 || evaluations < 0 || evaluations > INT_MAX || threads < 0 || threads > 256) {
        throw UsageError("--kalman-passes must be 1..1000, --max-evaluations >= 0, --threads 0..256");
    }
    o.fit.kalman_passes = static_cast<int>(passes);
    o.fit.max_evaluations = static_cast<int>(evaluations);
    o.fit.threads = static_cast<int>(threads);
    o.fit.verbose = args.flag("verbose");
    o.fit.on_progress = progress_on_stderr(o.fit.verbose);
    return o;
}

int run(const std::vector<std::string>& argv)
{
    const Clock::time_point t_start = Clock::now();
    const std::vector<OptionSpec> specs = option_specs();
    const Args args("fit", specs, argv);
    if (args.help()) {
        std::cout << format_help(kUsage, fit_summary(), specs);
        return 0;
    }
    args.expect_positional(2, 2, kUsage);
    const IdentifyOptions o = identify_options(args);
    const Robot robot = load_robot(args.positional()[0]);
    const Dataset data = load_dataset(args.positional()[1], robot);
    const auto truth_file = args.value("truth");
    const Truth truth = truth_file ? load_truth(*truth_file, robot, o.approach) : Truth{};
    const Truth* truth_ptr = truth_file ? &truth : nullptr;
    const auto plan_file = args.value("plan");  // read before the fit: a bad file exits 2, nothing done
    const auto plan = plan_file ? std::optional<PlanFile>(load_plan_file(*plan_file, robot)) : std::nullopt;
    OutputTimes times;
    times.load = since(t_start);

    // With --json a failure still prints one object (main() adds "error"): what is known.
    const Identification id = identify_or_explain(robot, data, o);
    const Clock::time_point t_out = Clock::now();
    const std::vector<std::string> warnings = fit_warnings(id);
    const auto vs_plan = plan ? std::optional<PlanComparison>(compare_with_plan(robot, *plan, id, data)) : std::nullopt;
    const auto with_plan = [&](nlohmann::ordered_json j) {  // report.json and --json carry "plan"
        if (vs_plan) {
            j["plan"] = plan_comparison_json(*vs_plan);
        }
        return j;
    };
    if (const auto file = args.value("o")) {
        save_calibration(*file, calibration_of(id, robot, 0));
    }
    if (const auto dir = args.value("report")) {
        // Before the output: a failure must not follow a JSON object.
        write_fit_report(*dir, with_plan(report_json(id, data, robot, truth_ptr, warnings)));
        std::fprintf(stderr, "rcal: report written to %s/index.html\n", dir->c_str());
    }
    times.output = since(t_out);
    if (args.flag("json")) {
        std::cout << with_plan(fit_json(id, robot, warnings, truth_ptr, times)).dump(2) << "\n";
    } else {
        std::cout << format_fit(id, robot, data, warnings, truth_ptr)
                  << (vs_plan ? format_plan_comparison(*vs_plan) : "");
    }
    if (o.fit.verbose) {
        std::cerr << format_stage_times(id.stages, times, since(t_start));
    }
    return 0;
}

const RegisterCommand reg("fit", run);

}  // namespace
}  // namespace rcal
