// rcal plan: chooses the poses to measure (INTERFACE §3-4). Parses the options into
// a PlanRequest (the model options through model_options.hpp, with the fit's
// defaults), calls plan_campaign() and prints the shapes of plan/plan_report.hpp.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "data/dataset.hpp"
#include "model/robot.hpp"
#include "model_options.hpp"
#include "plan/campaign.hpp"
#include "plan/plan_report.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/io.hpp"
#include "util/report_dir.hpp"

namespace rcal {
namespace {

const char* const kUsage =
    "rcal plan ROBOT.yaml -n K -o POSES.csv [--criterion D|I] [--candidates N|FILE.csv] [--existing DATA.csv]\n"
    "          [--box XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX] [--min-joint-distance D] [--seed S] [--curve K1,K2,...]\n"
    "          [--report DIR] [--json]\n"
    "          [--approach ...] [--params ...] [--mode ...] [--eiv|--no-eiv] [--sigma-... ...]";

std::vector<OptionSpec> option_specs()
{
    const PlanRequest d;
    std::vector<OptionSpec> specs = {
        {"n", true, "number of poses K to plan (required)"},
        {"o", true, "write the planned poses (q1..qn, id) to this CSV (required)"},
        {"criterion", true, "D (default): log det of the information matrix | I: mean predicted position variance"},
        {"candidates", true, "N random configurations within the joint limits (default " +
                                 std::to_string(d.random_candidates) + "), or a CSV of q1..qn (robot units)"},
        {"existing", true, "a data file of poses already measured: plan the next K given them"},
        {"box", true, "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX: keep the poses whose tool point is in this box "
                      "(measurement frame, robot length unit; needs a known base)"},
        {"min-joint-distance", true, "no two poses closer than this in every joint (robot units; default " +
                                         fmt("%g", d.min_joint_distance) + ")"},
        {"seed", true, "seed of the random candidates and working volume (default " + std::to_string(d.seed) + ")"},
        {"curve", true, "K1,K2,...: the predicted position error of a plan of each pose count"},
        {"report", true, "create DIR with report.json and render it (tools/report.py: index.html + PNGs)"},
        {"json", false, "print one JSON object (INTERFACE §4) instead of the table"},
    };
    const std::vector<OptionSpec> model = model_option_specs();
    specs.insert(specs.end(), model.begin(), model.end());
    return specs;
}

Box parse_box(const std::string& text, const Robot& robot)
{
    const std::vector<std::string> items = split_comma_list(text, "--box");
    double v[6];
    bool ok = items.size() == 6;
    for (size_t k = 0; ok && k < 6; ++k) {
        ok = parse_decimal(items[k], &v[k]);
    }
    if (!ok) {
        throw UsageError("--box needs six numbers XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX, not '" + text + "'");
    }
    Box b;
    for (int i = 0; i < 3; ++i) {
        b.lo[i] = v[i] * robot.units.length_to_si;
        b.hi[i] = v[3 + i] * robot.units.length_to_si;
        if (!(b.lo[i] < b.hi[i])) {
            throw UsageError("--box: the minimum " + std::string(1, static_cast<char>('x' + i)) +
                             " must be below the maximum, in '" + text + "'");
        }
    }
    return b;
}

int run(const std::vector<std::string>& argv)
{
    const std::vector<OptionSpec> specs = option_specs();
    const Args args("plan", specs, argv);
    if (args.help()) {
        std::cout << format_help(
            kUsage,
            "Chooses K joint configurations to measure before any data exists, so that a fit of\n"
            "them (with the same model options) identifies the parameters best, and predicts\n"
            "the parameter std a fit of them will show.\n"
            "\n"
            "Each pose adds its weighted identification rows (the fit's residual rows at the\n"
            "nominal chain: Eq. 26-31 divided by the sigmas; with errors in variables the joint\n"
            "corrections eliminated) to the information matrix M of the parameters; M^-1 is the\n"
            "fit's covariance. D maximises log det M; I minimises the mean predicted position\n"
            "variance over the working volume (random configurations within the limits and the\n"
            "box, or the given candidates). Greedy D-optimal selection with rank-one updates of\n"
            "M's Cholesky factor, then exchanges on the criterion (DETMAX: add the best\n"
            "candidate, remove the pose that costs least, until that is the one added; then\n"
            "Fedorov's: the best swap of a pose for one of the 64 best additions).\n"
            "Printed: log det M, the condition number of the unit-column weighted Jacobian,\n"
            "Borm & Menq's O1 (geometric mean of its singular values / sqrt(K)), and the\n"
            "predicted std of every parameter, and the predicted position error after\n"
            "calibration over the working volume (mean and 95th percentile of E|e|, the\n"
            "covariance carried to the tool point; --curve per pose count). The poses are\n"
            "written in the order of a short joint-space tour (nearest neighbour, then 2-opt).\n"
            "Deterministic per --seed.",
            specs);
        return 0;
    }
    args.expect_positional(1, 1, kUsage);
    const auto out_file = args.value("o");
    const auto n = args.integer("n");
    if (!n || !out_file) {
        throw UsageError("-n K and -o POSES.csv are required\nusage: " + std::string(kUsage));
    }
    if (*n < 1 || *n > 100000) {
        throw UsageError("-n must be 1..100000, not " + args.value_or("n", ""));
    }
    const Robot robot = load_robot(args.positional()[0]);
    PlanRequest request;
    parse_model_options(args, request.fit);
    request.poses = static_cast<int>(*n);
    request.criterion = parse_criterion(args.value_or("criterion", criterion_name(request.criterion)));
    const long seed = args.integer("seed").value_or(static_cast<long>(request.seed));
    if (seed < 0) {
        throw UsageError("--seed must be >= 0");
    }
    request.seed = static_cast<std::uint64_t>(seed);
    if (const auto c = args.value("candidates")) {
        double count = 0.0;
        if (parse_decimal(*c, &count)) {
            if (!(count >= 1.0 && count <= 1e6 && count == std::floor(count))) {
                throw UsageError("--candidates N must be a whole number 1..1000000, not " + *c);
            }
            request.random_candidates = static_cast<int>(count);
        } else {
            request.candidates = load_candidates(*c, robot, &request.candidate_ids);
        }
    }
    if (const auto b = args.value("box")) {
        request.box = parse_box(*b, robot);
    }
    if (const auto d = args.number("min-joint-distance")) {
        if (!(*d >= 0.0)) {
            throw UsageError("--min-joint-distance must be >= 0");
        }
        request.min_joint_distance = *d;
    }
    Dataset existing;
    if (const auto e = args.value("existing")) {
        existing = load_dataset(*e, robot);
        request.existing = &existing;
    }
    std::vector<int> counts;
    if (const auto c = args.value("curve")) {
        for (const std::string& item : split_comma_list(*c, "--curve")) {
            double k = 0.0;
            if (!parse_decimal(item, &k) || !(k >= 1.0 && k <= 100000.0 && k == std::floor(k))) {
                throw UsageError("--curve: '" + item + "' is no pose count (a whole number 1..100000)");
            }
            counts.push_back(static_cast<int>(k));
        }
    }
    const Plan plan = plan_campaign(robot, request);
    const std::vector<CurvePoint> curve = predicted_curve(robot, request, counts);
    write_file_atomic(*out_file, format_plan_csv(robot, request, plan, curve));
    if (const auto dir = args.value("report")) {
        write_plan_report(*dir, robot, request, plan, curve);
        std::fprintf(stderr, "rcal: report written to %s/index.html\n", dir->c_str());
    }
    if (args.flag("json")) {
        std::cout << plan_json(robot, request, plan, curve).dump(2) << "\n";
    } else {
        std::cout << format_plan(robot, request, plan, curve);
        std::cout << "written: " << *out_file << "\n";
    }
    return 0;
}

const RegisterCommand reg("plan", run);

}  // namespace
}  // namespace rcal
