// rcal fit: identifies the error parameters from measured poses (INTERFACE §3-5):
// Ipopt (default) or the chapter's other estimators, pose measuring or matching, errors
// in variables, parameter choice and forward selection, the chapter's tables, the
// parameters with their std, and what the data cannot resolve (exit 1).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration/calibration_file.hpp"
#include "calibration/calibration_of.hpp"
#include "command.hpp"
#include "data/dataset.hpp"
#include "fit/identify.hpp"
#include "fit/ipopt_adapter.hpp"
#include "fit/statistics.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/io.hpp"

namespace rcal {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kDeg = kRadPerDeg;

const char* const kUsage =
    "rcal fit ROBOT.yaml DATA.csv [--approach edh|inc|modinc] [--solver ipopt|linear|amoeba|kalman|LIST|all]\n"
    "         [--mode measuring|matching] [--eiv|--no-eiv] [--params all|LIST] [--select]\n"
    "         [--control N|FRACTION] [--seed S] [-o CALIB.yaml] [--report DIR] [--json] [--verbose] [...]";

double positive(const Args& args, const std::string& name, const double fallback, const double to_si)
{
    const double v = args.number(name).value_or(fallback);
    if (!(v > 0.0)) {
        throw UsageError("--" + name + " must be > 0, not " + args.value_or(name, ""));
    }
    return v * to_si;
}

std::vector<std::string> split_list(const std::string& text)
{
    std::vector<std::string> out;
    size_t at = 0;
    while (at <= text.size()) {
        const size_t end = std::min(text.find(',', at), text.size());
        const std::string item = text.substr(at, end - at);
        if (item.empty()) {
            throw UsageError("--params: empty name in '" + text + "'");
        }
        out.push_back(item);
        at = end + 1;
    }
    return out;
}

// The robot file's units per SI unit of a parameter, and the unit's name.
double to_file(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? 1.0 / r.units.angle_to_si : 1.0 / r.units.length_to_si;
}
const std::string& unit_of(const Robot& r, const ParamKind k)
{
    return k == ParamKind::Rotation ? r.units.angle : r.units.length;
}

Json block(const Statistics& s, const bool null_if_empty)
{
    if (null_if_empty && s.poses == 0) {
        return nullptr;
    }
    return statistics_json(s);
}

Json sets_json(const SetStatistics& s, const bool null_if_empty = false)
{
    return {{"calibration", block(s.calibration, null_if_empty)},
            {"control", block(s.control, null_if_empty)},
            {"complete", block(s.complete, null_if_empty)}};
}

Json number(const double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// The true parameter values of a --truth file, by name, in robot units.
struct Truth {
    std::vector<std::string> names;
    std::vector<double> values;
    const double* find(const std::string& name) const
    {
        for (size_t i = 0; i < names.size(); ++i) {
            if (names[i] == name) {
                return &values[i];
            }
        }
        return nullptr;
    }
};

Json parameters_json(const Identification& id, const Robot& robot, const size_t r, const Truth* truth)
{
    Json out = Json::array();
    const IdentifyRun& run = id.runs[r];
    for (size_t j = 0; j < run.selected.size(); ++j) {
        const Parameter& p = id.model.params[static_cast<size_t>(run.selected[j])];
        const double f = to_file(robot, p.kind);
        Json e = {{"name", p.name},
                  {"kind", kind_name(p.kind)},
                  {"value", run.fit.delta[run.selected[j]] * f},
                  {"std", number(run.fit.resolution.std[static_cast<Eigen::Index>(j)] * f)},
                  {"unit", unit_of(robot, p.kind)}};
        if (truth != nullptr) {
            const double* t = truth->find(p.name);
            e["truth"] = t != nullptr ? Json(*t) : Json(0.0);
        }
        out.push_back(e);
    }
    return out;
}

std::vector<std::string> names_of(const Identification& id, const std::vector<int>& idx)
{
    std::vector<std::string> out;
    for (const int k : idx) {
        out.push_back(id.model.params[static_cast<size_t>(k)].name);
    }
    return out;
}

std::vector<std::string> selected_names(const Identification& id, const size_t r, const std::vector<int>& positions)
{
    std::vector<std::string> out;
    for (const int j : positions) {
        out.push_back(id.model.params[static_cast<size_t>(id.runs[r].selected[static_cast<size_t>(j)])].name);
    }
    return out;
}

std::vector<std::string> all_warnings(const Identification& id)
{
    std::vector<std::string> w;
    for (size_t r = 0; r < id.runs.size(); ++r) {
        const std::string prefix = id.runs.size() > 1 ? std::string(solver_name(id.runs[r].fit.solver)) + ": " : "";
        for (const std::string& s : id.runs[r].fit.warnings) {
            w.push_back(prefix + s);
        }
        if (r > 0) {
            const std::string why = meaningless(id, r);
            if (!why.empty()) {
                w.push_back(prefix + why);
            }
        }
    }
    if (id.problem.model != nullptr && id.model.G < 6 && !id.model.deficient.empty()) {
        std::string s = "this geometry cannot identify";
        for (const std::string& d : id.model.deficient) {
            s += " " + d;
        }
        w.push_back(s + " (not in the model; see rcal model)");
    }
    return w;
}

std::string run_label(const Identification& id, const size_t r, const bool select)
{
    return std::string(solver_name(id.runs[r].fit.solver)) + (select ? "+select" : "");
}

double rms_joint_correction_deg(const Identification& id, const size_t r)
{
    const Eigen::VectorXd& z = id.runs[r].fit.z;
    const int n = id.model.chain.joint_count();
    double sum = 0.0;
    int count = 0;
    for (Eigen::Index i = 0; i < z.size(); ++i) {
        const int joint = static_cast<int>(i % n);
        if (id.model.chain.joint_types[static_cast<size_t>(joint)] == JointType::Revolute) {
            const double dq = z[i] * id.problem.joint_sigma(joint);
            sum += dq * dq;
            ++count;
        }
    }
    return count > 0 ? std::sqrt(sum / count) / kDeg : 0.0;
}

Json stages_json(const StageTimes& s, const double load, const double output)
{
    return {{"load", load},          {"registration", s.registration}, {"model", s.model},
            {"assembly", s.assembly}, {"solve", s.solve},              {"analysis", s.analysis},
            {"statistics", s.statistics}, {"output", output}};
}

// The report renderer: $RCAL_REPORT_SCRIPT, else tools/report.py of the source tree
// the executable was built in (build/bin/rcal -> tools/report.py), else the installed
// <prefix>/share/rcal/report.py next to <prefix>/bin/rcal.
std::string report_script()
{
    if (const char* env = std::getenv("RCAL_REPORT_SCRIPT")) {
        return env;
    }
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n <= 0) {
        return "";
    }
    exe[n] = '\0';
    std::string dir = exe;
    dir = dir.substr(0, dir.rfind('/'));
    for (const std::string& c : {dir + "/../../tools/report.py", dir + "/../share/rcal/report.py"}) {
        if (access(c.c_str(), R_OK) == 0) {
            return c;
        }
    }
    return "";
}

void make_directory(const std::string& dir)
{
    std::string at;
    size_t pos = 0;
    while (pos != std::string::npos) {
        pos = dir.find('/', pos + 1);
        at = dir.substr(0, pos);
        if (at.empty() || mkdir(at.c_str(), 0777) == 0 || errno == EEXIST) {
            continue;
        }
        throw InputError("--report " + dir + ": cannot create " + at + ": " + std::strerror(errno));
    }
    struct stat st {};
    if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        throw InputError("--report " + dir + ": not a directory");
    }
}

// Runs /usr/bin/python3 SCRIPT DIR with its stdout on our stderr (stdout may be JSON).
void render_report(const std::string& dir)
{
    const std::string script = report_script();
    if (script.empty() || access(script.c_str(), R_OK) != 0) {
        throw ComputeError("--report: " + dir + "/report.json is written, but the renderer report.py was not found "
                           "(set RCAL_REPORT_SCRIPT, or install rcal with make install)");
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) {
        throw ComputeError("--report: cannot start the renderer: " + std::string(std::strerror(errno)));
    }
    if (pid == 0) {
        dup2(2, 1);
        execl("/usr/bin/python3", "python3", script.c_str(), dir.c_str(), static_cast<char*>(nullptr));
        std::fprintf(stderr, "rcal: error: --report: cannot run /usr/bin/python3: %s\n", std::strerror(errno));
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw ComputeError("--report: " + script + " failed (exit " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); " + dir +
                           "/report.json is written. It needs Debian's python3-matplotlib and python3-numpy.");
    }
}

Json report_json(const Identification& id, const Dataset& data, const Robot& robot, const Truth* truth,
                 const std::vector<std::string>& warnings)
{
    Json runs = Json::array();
    for (const IdentifyRun& run : id.runs) {
        runs.push_back({{"solver", solver_name(run.fit.solver)},
                        {"seconds", run.seconds},
                        {"iterations", run.fit.report.iterations},
                        {"before", sets_json(id.before, true)},
                        {"after", sets_json(run.after, true)}});
    }
    std::vector<char> control(data.poses.size(), 0);
    for (const size_t k : id.split.control) {
        control[k] = 1;
    }
    Json poses = Json::array();
    for (size_t k = 0; k < data.poses.size(); ++k) {
        const Pose& p = data.poses[k];
        poses.push_back({{"id", p.id.empty() ? std::to_string(k + 1) : p.id},
                         {"set", control[k] ? "ctl" : "cal"},
                         {"xyz_mm", {p.position.x() * 1e3, p.position.y() * 1e3, p.position.z() * 1e3}},
                         {"before_mm", id.before_errors.position[k] * 1e3},
                         {"after_mm", id.runs[0].after_errors.position[k] * 1e3}});
    }
    return {{"robot", robot.name},
            {"approach", approach_name(id.model.approach)},
            {"mode", mode_name(id.mode)},
            {"G", id.model.G},
            {"primary", 0},
            {"runs", runs},
            {"poses", poses},
            {"parameters", parameters_json(id, robot, 0, truth)},
            {"warnings", warnings}};
}

void print_text(const Identification& id, const Robot& robot, const Dataset& data, const bool select,
                const std::vector<std::string>& warnings, const Truth* truth)
{
    std::ostream& out = std::cout;
    const IdentifyRun& primary = id.runs[0];
    const FitResult& f = primary.fit;
    out << "rcal fit: " << robot.name << " (" << robot.joint_string() << ", G = " << id.model.G << "), "
        << approach_name(id.model.approach) << " model: " << id.initial.size() << " of " << id.model.params.size()
        << " parameters" << (select ? " + forward selection" : "") << "; mode " << mode_name(id.mode)
        << (id.eiv ? std::string(", errors in variables (") + (f.reduced ? "reduced" : "full space") + ")" : "")
        << "\n";
    out << "poses: " << id.split.calibration.size() << " calibration, " << id.split.control.size() << " control, of "
        << data.poses.size() << " in " << data.file << "\n";
    if (id.registration.registered) {
        const Eigen::Vector3d p = id.robot.world_T_base.translation() / robot.units.length_to_si;
        const Eigen::Vector3d rpy = matrix_to_rpy(id.robot.world_T_base.linear()) / robot.units.angle_to_si;
        char buf[320];
        std::snprintf(buf, sizeof(buf),
                      "registered the measurement frame first (%s), Horn/Kabsch on %zu tool points: base xyz [%.3f, "
                      "%.3f, %.3f] %s, rpy [%.4f, %.4f, %.4f] %s, rms %.3f mm\n",
                      id.registration.reason.c_str(), id.split.calibration.size(), p.x(), p.y(), p.z(),
                      robot.units.length.c_str(), rpy.x(), rpy.y(), rpy.z(), robot.units.angle.c_str(),
                      id.registration.registration.rms * 1e3);
        out << buf;
    }
    std::vector<TableRow> rows;
    TableRow before;
    before.label = "nominal";
    before.calibration = id.before.calibration;
    before.control = id.before.control;
    before.complete = id.before.complete;
    rows.push_back(before);
    for (size_t r = 0; r < id.runs.size(); ++r) {
        TableRow row;
        row.label = run_label(id, r, select) + (meaningless(id, r).empty() ? "" : " (!)");
        row.seconds = id.runs[r].seconds;
        row.calibration = id.runs[r].after.calibration;
        row.control = id.runs[r].after.control;
        row.complete = id.runs[r].after.complete;
        rows.push_back(row);
    }
    out << "\n" << format_tables(rows);
    for (size_t r = 0; r < id.runs.size(); ++r) {
        const FitResult& fr = id.runs[r].fit;
        out << solver_name(fr.solver) << ": " << fr.report.message << "; " << fr.report.iterations << " iterations, "
            << fr.report.evaluations << " evaluations" << (id.runs[r].fits > 1 ? ", " + std::to_string(id.runs[r].fits) + " fits" : "")
            << "\n";
    }
    const Resolution& res = f.resolution;
    out << "\nparameters (" << solver_name(f.solver) << "): std from the covariance at the solution, scaled by the "
        << "reduced chi-square " << fmt("%.3g", res.chi2_reduced) << " (chi2 " << fmt("%.4g", res.chi2) << " / "
        << res.dof << " dof); condition number " << fmt("%.3g", res.condition) << "\n";
    char head[160];
    std::snprintf(head, sizeof(head), "  %3s  %-10s %-12s %14s %12s  %-4s%s\n", "#", "parameter", "kind", "value", "std",
                  "unit", truth != nullptr ? "        truth   (est-truth)/std" : "");
    out << head;
    for (size_t j = 0; j < primary.selected.size(); ++j) {
        const Parameter& p = id.model.params[static_cast<size_t>(primary.selected[j])];
        const double fv = to_file(robot, p.kind);
        const double v = f.delta[primary.selected[j]] * fv;
        const double sd = res.std[static_cast<Eigen::Index>(j)] * fv;
        const bool added = std::find(primary.added.begin(), primary.added.end(), primary.selected[j]) != primary.added.end();
        char line[200];
        std::snprintf(line, sizeof(line), "  %3zu  %-10s %-12s %14.6f %12.6f  %-4s", j + 1, p.name.c_str(),
                      kind_name(p.kind), v, sd, unit_of(robot, p.kind).c_str());
        out << line;
        if (truth != nullptr) {
            const double* t = truth->find(p.name);
            const double tv = t != nullptr ? *t : 0.0;
            std::snprintf(line, sizeof(line), " %12.6f %10.2f", tv, (v - tv) / sd);
            out << line;
        }
        out << (added ? "  (added)" : "") << "\n";
    }
    if (res.chi2_reduced > 4.0) {
        out << "the residuals are " << fmt("%.3g", std::sqrt(res.chi2_reduced))
            << " times the stated noise: errors the model does not describe (compliance, temperature, the "
               "measurement) or too small sigmas; the std above include that factor\n";
    }
    if (id.eiv) {
        out << "joint corrections (errors in variables): rms " << fmt("%.4f", rms_joint_correction_deg(id, 0))
            << " deg over the revolute joints, sigma " << fmt("%.4f", id.problem.sigma.joint / kDeg) << " deg\n";
    }
    if (select) {
        for (size_t r = 0; r < id.runs.size(); ++r) {
            const IdentifyRun& run = id.runs[r];
            out << "\nforward selection (" << solver_name(run.fit.solver) << ", Sec. 11.3; residual = weighted rms, "
                << "stop below a 5% gain):\n";
            for (const SelectionStep& s : run.steps) {
                if (s.added < 0) {
                    out << "  no further candidate can be resolved by the data\n";
                    continue;
                }
                out << "  " << (s.accepted ? "added   " : "stopped ") << id.model.params[static_cast<size_t>(s.added)].name
                    << ": residual " << fmt("%.4f", s.before) << " -> " << fmt("%.4f", s.after) << " ("
                    << fmt("%.1f", -100.0 * s.gain) << "%)\n";
            }
            if (run.added.empty()) {
                out << "  nothing added\n";
            }
        }
    }
    if (!warnings.empty()) {
        out << "\nwarnings:\n";
        for (const std::string& w : warnings) {
            out << "  " << w << "\n";
        }
    }
}

int run(const std::vector<std::string>& argv)
{
    const Clock::time_point t_start = Clock::now();
    const std::vector<OptionSpec> specs = {
        {"approach", true, "edh | inc | modinc (default modinc)"},
        {"solver", true, "ipopt (default) | linear | amoeba | kalman, a comma list, or all"},
        {"mode", true, "measuring (default) | matching"},
        {"eiv", false, "errors in variables: also estimate each pose's joint corrections"},
        {"no-eiv", false, "no errors in variables (the default in measuring mode)"},
        {"eiv-form", true, "auto (default: full up to 250 poses, reduced above) | full | reduced"},
        {"params", true, "all (default) | a comma list of parameter names of the approach"},
        {"select", false, "forward selection from --params (Sec. 11.3)"},
        {"control", true, "N | FRACTION of the poses for control (default 0; not with a set column)"},
        {"seed", true, "seed of the --control split (default 1)"},
        {"sigma-position", true, "noise of a measured coordinate, mm (default 0.05)"},
        {"sigma-angle", true, "noise of a measured axis / orientation component, deg (default 0.01)"},
        {"sigma-joint", true, "noise of a revolute joint reading, deg (default 0.018)"},
        {"sigma-joint-length", true, "noise of a prismatic joint reading, mm (default 0.01)"},
        {"bound-length", true, "bound on every translation error, mm (default 50)"},
        {"bound-angle", true, "bound on every rotation error, deg (default 5)"},
        {"kalman-passes", true, "passes of the Kalman filter over the poses (default 1)"},
        {"max-evaluations", true, "amoeba's evaluation cap over its restarts (default 2000 m^2 for m parameters, "
                                  "at least 200000: 1250000 for 25)"},
        {"threads", true, "threads for the Jacobian assembly (default: every core)"},
        {"truth", true, "a calibration file with the true errors (simulated data): compared, and in the report"},
        {"o", true, "write the calibration file (only for a meaningful fit)"},
        {"report", true, "create DIR with report.json and render it (tools/report.py: index.html + PNGs)"},
        {"json", false, "print one JSON object (INTERFACE §4) instead of the tables"},
        {"verbose", false, "Ipopt's log and the time per stage on stderr"},
    };
    const Args args("fit", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Identifies the error parameters (rcal model) from measured poses and prints, like\n"
            "the chapter's Tables 4-7, the position (and axis / orientation) errors before and\n"
            "after on the calibration, control and complete sets, the time, and the parameters\n"
            "with their standard deviations.\n"
            "\n"
            "Residuals: per pose the measured minus the predicted tool point (G = 3), plus the\n"
            "tool axis (G = 5: the rotation taking the predicted axis onto the measured one,\n"
            "about the tool's x and y) or orientation (G = 6: log(R_meas R_pred^T)), each\n"
            "divided by its sigma; predictions by the firmware's FK. Jacobians are analytic\n"
            "(Eq. 26-31). Every parameter is bounded (--bound-length, --bound-angle).\n"
            "\n"
            "Modes (Sec. 3): measuring = joints exact, poses measured with noise; matching =\n"
            "known poses (a dime), joints read with noise. Matching turns on errors in\n"
            "variables (EIV, --no-eiv turns it off; --eiv turns it on when measuring): each\n"
            "pose also gets joint corrections dq with the prior N(0, sigma-joint), and the\n"
            "poses are weighted by the tight pose sigmas. With EIV Ipopt solves the full space\n"
            "(the arrowhead of joint corrections and parameters) up to 250 poses and the\n"
            "reduced form above (the corrections eliminated per pose inside each evaluation,\n"
            "the same minimum); --eiv-form chooses.\n"
            "\n"
            "Solvers (Sec. 3.4): ipopt (Gauss-Newton Hessian, exact gradient); linear = the\n"
            "iterative linearisation of Eq. 10, SuiteSparseQR steps until E_it is stable;\n"
            "amoeba = Nelder-Mead (NLopt) on E_op, restarted until a restart gains nothing,\n"
            "no EIV; kalman = the extended Kalman filter with P0 from the bounds, one pass\n"
            "over the poses in file order (--kalman-passes). A list runs each: the table\n"
            "compares them (Table 5), the first is written (-o) and is the JSON's; the\n"
            "others are under \"runs\".\n"
            "\n"
            "Honesty: std from the covariance at the solution, scaled by the reduced\n"
            "chi-square; the condition number of the column-scaled Jacobian; parameters whose\n"
            "column lies within 1e-4 of the span of the ones before it (a rank-revealing QR)\n"
            "cannot be resolved: exit 1 naming them, and no calibration file. Parameters whose\n"
            "std is over 100 times what it would be alone are warned about. A solver that does\n"
            "not converge also exits 1.\n"
            "\n"
            "The measurement frame is registered first (Horn/Kabsch on the tool points) with\n"
            "base: auto or when the nominal mean error exceeds 20 mm; the calibration file's\n"
            "chains stay in the robot's frame, and its registration carries the measured one.\n"
            "--select: start from --params, add the parameter that lowers the weighted rms\n"
            "residual most, stop when the gain is under 5%.",
            specs);
        return 0;
    }
    args.expect_positional(2, 2, kUsage);
    IdentifyOptions o;
    o.approach = parse_approach(args.value_or("approach", "modinc"));
    o.solvers = parse_solver_list(args.value_or("solver", "ipopt"));
    o.mode = parse_mode(args.value_or("mode", "measuring"));
    if (args.flag("eiv") && args.flag("no-eiv")) {
        throw UsageError("--eiv and --no-eiv contradict each other");
    }
    if (args.flag("eiv")) {
        o.eiv = true;
    } else if (args.flag("no-eiv")) {
        o.eiv = false;
    }
    o.fit.eiv_form = parse_eiv_form(args.value_or("eiv-form", "auto"));
    const std::string params = args.value_or("params", "all");
    if (params != "all") {
        o.params = split_list(params);
    }
    o.select = args.flag("select");
    o.control = args.value("control");
    const long seed = args.integer("seed").value_or(1);
    if (seed < 0) {
        throw UsageError("--seed must be >= 0");
    }
    o.seed = static_cast<std::uint64_t>(seed);
    o.sigma.position = positive(args, "sigma-position", 0.05, 1e-3);
    o.sigma.angle = positive(args, "sigma-angle", 0.01, kDeg);
    o.sigma.joint = positive(args, "sigma-joint", 0.018, kDeg);
    o.sigma.joint_length = positive(args, "sigma-joint-length", 0.01, 1e-3);
    o.bound_length = positive(args, "bound-length", 50.0, 1e-3);
    o.bound_angle = positive(args, "bound-angle", 5.0, kDeg);
    const long passes = args.integer("kalman-passes").value_or(1);
    const long evaluations = args.integer("max-evaluations").value_or(0);
    const long threads = args.integer("threads").value_or(0);
    if (passes < 1 || passes > 1000 || evaluations < 0 || evaluations > INT_MAX || threads < 0 || threads > 256) {
        throw UsageError("--kalman-passes must be 1..1000, --max-evaluations >= 0, --threads 0..256");
    }
    o.fit.kalman_passes = static_cast<int>(passes);
    o.fit.max_evaluations = static_cast<int>(evaluations);
    o.fit.threads = static_cast<int>(threads);
    const bool verbose = args.flag("verbose");
    const bool json = args.flag("json");
    o.fit.verbose = verbose;
    // Once a run has taken a second: a line per iteration on stderr (Ipopt's own log
    // replaces it with --verbose), at most one a second for amoeba's evaluations.
    auto last_line = std::make_shared<double>(-1.0);
    o.fit.on_progress = [verbose, last_line](const Progress& p) {
        if (p.seconds < *last_line) {
            *last_line = -1.0;  // a new run
        }
        const bool per_iteration = p.solver == Solver::Ipopt || p.solver == Solver::Linear;
        if (p.seconds > 1.0 && !(verbose && p.solver == Solver::Ipopt) &&
            (per_iteration || p.seconds >= *last_line + 1.0)) {
            std::cerr << format_progress(p) << "\n";
            *last_line = p.seconds;
        }
        return true;
    };

    const Robot robot = load_robot(args.positional()[0]);
    const Dataset data = load_dataset(args.positional()[1], robot);
    Truth truth;
    const auto truth_file = args.value("truth");
    if (truth_file) {
        const Calibration t = load_calibration(*truth_file);
        check_calibration_matches(t, robot, *truth_file);
        if (t.approach != approach_name(o.approach)) {
            throw UsageError("--truth " + *truth_file + " holds " + t.approach + " parameters; fit with --approach " +
                             t.approach + " to compare them");
        }
        for (const CalibrationParameter& p : t.parameters) {
            truth.names.push_back(p.name);
            truth.values.push_back(p.value);
        }
    }
    const double t_load = since(t_start);

    // With --json a failure still prints one object (main() adds "error"): what is known.
    Json failure = {{"solver", solver_name(o.solvers[0])},
                    {"approach", approach_name(o.approach)},
                    {"mode", mode_name(o.mode)},
                    {"robot", robot.name}};
    const Identification id = [&]() {
        try {
            return identify(robot, data, o);
        } catch (const ComputeError& e) {
            throw ComputeError(e.what(), failure.dump());
        }
    }();
    const std::string why = meaningless(id, 0);
    if (!why.empty()) {
        const FitResult& f = id.runs[0].fit;
        failure["seconds"] = id.runs[0].seconds;
        failure["iterations"] = f.report.iterations;
        failure["evaluations"] = f.report.evaluations;
        failure["termination"] = termination_name(f.report.termination);
        failure["message"] = f.report.message;
        failure["G"] = id.model.G;
        failure["eiv"] = id.eiv;
        failure["dof"] = f.resolution.dof;
        failure["condition"] = number(f.resolution.condition);
        failure["poses"] = {{"calibration", id.split.calibration.size()}, {"control", id.split.control.size()}};
        failure["before"] = sets_json(id.before);
        throw ComputeError(why, failure.dump());
    }
    const Clock::time_point t_out = Clock::now();
    const std::vector<std::string> warnings = all_warnings(id);
    if (const auto file = args.value("o")) {
        save_calibration(*file, calibration_of(id, robot, 0));
    }
    const Truth* truth_ptr = truth_file ? &truth : nullptr;
    const auto report_dir = args.value("report");
    if (report_dir) {
        make_directory(*report_dir);
        write_file_atomic(*report_dir + "/report.json", report_json(id, data, robot, truth_ptr, warnings).dump(1) + "\n");
    }
    if (report_dir) {
        render_report(*report_dir);  // before the output: a failure must not follow a JSON object
        std::fprintf(stderr, "rcal: report written to %s/index.html\n", report_dir->c_str());
    }
    const double t_output = since(t_out);
    if (json) {
        const IdentifyRun& primary = id.runs[0];
        const FitResult& f = primary.fit;
        Json runs = Json::array();
        for (size_t r = 1; r < id.runs.size(); ++r) {
            const IdentifyRun& run = id.runs[r];
            runs.push_back({{"solver", solver_name(run.fit.solver)},
                            {"seconds", run.seconds},
                            {"iterations", run.fit.report.iterations},
                            {"termination", termination_name(run.fit.report.termination)},
                            {"message", run.fit.report.message},
                            {"meaningful", meaningless(id, r).empty()},
                            {"parameters", parameters_json(id, robot, r, truth_ptr)},
                            {"after", sets_json(run.after)},
                            {"selected", names_of(id, run.added)}});
        }
        const Json j = {
            {"solver", solver_name(f.solver)},
            {"approach", approach_name(id.model.approach)},
            {"mode", mode_name(id.mode)},
            {"seconds", primary.seconds},
            {"iterations", f.report.iterations},
            {"parameters", parameters_json(id, robot, 0, truth_ptr)},
            {"before", sets_json(id.before)},
            {"after", sets_json(primary.after)},
            {"selected", names_of(id, primary.added)},
            {"robot", robot.name},
            {"G", id.model.G},
            {"eiv", id.eiv},
            {"eiv_form", id.eiv ? (f.reduced ? "reduced" : "full") : "none"},
            {"termination", termination_name(f.report.termination)},
            {"message", f.report.message},
            {"evaluations", f.report.evaluations},
            {"fits", primary.fits},
            {"chi2", number(f.resolution.chi2)},
            {"dof", f.resolution.dof},
            {"chi2_reduced", number(f.resolution.chi2_reduced)},
            {"condition", number(f.resolution.condition)},
            {"poorly_resolved", selected_names(id, 0, f.resolution.poor)},
            {"registration",
             {{"registered", id.registration.registered},
              {"reason", id.registration.reason},
              {"rms_mm", id.registration.registered ? Json(id.registration.registration.rms * 1e3) : Json(nullptr)}}},
            {"poses", {{"calibration", id.split.calibration.size()}, {"control", id.split.control.size()}}},
            {"warnings", warnings},
            {"stages", stages_json(id.stages, t_load, t_output)},
            {"runs", runs}};
        std::cout << j.dump(2) << "\n";
    } else {
        print_text(id, robot, data, o.select, warnings, truth_ptr);
    }
    if (verbose) {
        const StageTimes& s = id.stages;
        std::fprintf(stderr,
                     "rcal fit: stages [ms]: load %.2f, registration %.2f, model %.2f, assembly %.2f, solve %.2f, "
                     "analysis %.2f, statistics %.2f, output %.2f; total %.2f\n",
                     t_load * 1e3, s.registration * 1e3, s.model * 1e3, s.assembly * 1e3, s.solve * 1e3,
                     s.analysis * 1e3, s.statistics * 1e3, t_output * 1e3, since(t_start) * 1e3);
    }
    return 0;
}

const RegisterCommand reg("fit", run);

}  // namespace
}  // namespace rcal
