// The shapes of an identification's result (INTERFACE §4): `rcal fit`'s text (the
// chapter's tables, the solvers, the parameters with their std, the outliers removed,
// the forward selection, the warnings), its --json object, the failure context a
// meaningless fit exits with, and the report.json the renderer (tools/report.py)
// draws. The command only parses, calls identify() and prints these.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/dataset.hpp"
#include "fit/identify.hpp"
#include "model/robot.hpp"

namespace rcal {

/// The true parameter values of a --truth file (simulated data), by name, in the
/// robot file's units.
struct Truth {
    std::vector<std::string> names;
    std::vector<double> values;
    /// The value of name, or null when the truth does not list it (then 0).
    const double* find(const std::string& name) const;
};

/// Wall times the command measures around identify() [s].
struct OutputTimes {
    double load = 0.0;
    double output = 0.0;
};

/// The progress lines of `rcal fit` on stderr: once a run has taken a second, a line
/// per iteration (Ipopt's own log replaces its lines with verbose), at most one a
/// second for amoeba's evaluations.
std::function<bool(const Progress&)> progress_on_stderr(bool verbose);

/// Every warning of id: each run's (prefixed by its solver when there are several),
/// why a secondary run is meaningless, what the geometry cannot identify.
std::vector<std::string> fit_warnings(const Identification& id);

/// The text `rcal fit` prints. truth may be null.
std::string format_fit(const Identification& id, const Robot& robot, const Dataset& data,
                       const std::vector<std::string>& warnings, const Truth* truth);

/// The forward selection of run r (INTERFACE §4 "selection"): the rule and the curve
/// (criterion against the number of parameters); null when no selection ran.
nlohmann::ordered_json selection_json(const Identification& id, size_t r);

/// The --json object of INTERFACE §4. truth may be null.
nlohmann::ordered_json fit_json(const Identification& id, const Robot& robot,
                                const std::vector<std::string>& warnings, const Truth* truth,
                                const OutputTimes& times);

/// What is known about a fit that failed before identify() returned (the --json
/// object main() prints with "error").
nlohmann::ordered_json failure_json(const IdentifyOptions& options, const Robot& robot);
/// The same for an identification whose primary run is not meaningful.
nlohmann::ordered_json failure_json(const IdentifyOptions& options, const Robot& robot, const Identification& id);

/// identify(), with what a failure leaves known for --json: a ComputeError from it, or
/// a primary run that is not meaningful (meaningless()), is thrown again as a
/// ComputeError whose context is failure_json (plus the error's own context).
Identification identify_or_explain(const Robot& robot, const Dataset& data, const IdentifyOptions& options);

/// The --verbose line of the time per stage [ms], from load to output, and the total.
std::string format_stage_times(const StageTimes& stages, const OutputTimes& times, double total_seconds);

/// --report DIR: creates DIR, writes DIR/report.json (report, as report_json builds
/// it, with what a later stage adds: fit --plan's "plan") and renders it
/// (tools/report.py: index.html and the PNGs).
void write_fit_report(const std::string& dir, const nlohmann::ordered_json& report);

/// report.json for tools/report.py: runs, per-pose errors before / after (the removed
/// outliers with set "out"), parameters, outliers, warnings. truth may be null.
nlohmann::ordered_json report_json(const Identification& id, const Dataset& data, const Robot& robot,
                                   const Truth* truth, const std::vector<std::string>& warnings);

}  // namespace rcal
