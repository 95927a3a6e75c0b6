// The model options `rcal fit` and `rcal plan` share (what is estimated, with which
// weights): one list, one parser, the defaults of IdentifyOptions (fit/identify.hpp),
// so a plan is made for exactly the fit that will follow it.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "fit/identify.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

// "(default 0.05)": a default of IdentifyOptions in the option's unit (value / to_si).
inline std::string by_default(const double si, const double to_si)
{
    char buf[48];
    std::snprintf(buf, sizeof(buf), "(default %.6g)", si / to_si);
    return buf;
}

// --name's value in its unit, > 0, in SI; the default when not given.
inline double positive(const Args& args, const std::string& name, const double default_si, const double to_si)
{
    const auto v = args.number(name);
    if (!v) {
        return default_si;
    }
    if (!(*v > 0.0)) {
        throw UsageError("--" + name + " must be > 0, not " + args.value_or(name, ""));
    }
    return *v * to_si;
}

/// --approach, --mode, --eiv, --no-eiv, --params and the four sigmas.
inline std::vector<OptionSpec> model_option_specs()
{
    const IdentifyOptions d;
    return {
        {"approach", true, std::string("edh | inc | modinc (default ") + approach_name(d.approach) + ")"},
        {"mode", true, std::string("measuring | matching (default ") + mode_name(d.mode) + ")"},
        {"eiv", false, "errors in variables: also estimate each pose's joint corrections (default with --mode "
                        "matching, --sigma-joint / --sigma-joint-length given, or the robot's encoder_noise)"},
        {"no-eiv", false, "no errors in variables (the default in measuring mode without a known encoder noise)"},
        {"params", true, "all (default) | a comma list of parameter names of the approach"},
        {"sigma-position", true, "noise of a measured coordinate, mm " + by_default(d.sigma.position, 1e-3)},
        {"sigma-angle", true, "noise of a measured axis / orientation component, deg " +
                                  by_default(d.sigma.angle, kRadPerDeg)},
        {"sigma-joint", true, "noise of a revolute joint reading, deg " + by_default(d.sigma.joint, kRadPerDeg) +
                                  ", or the robot's encoder_noise.revolute"},
        {"sigma-joint-length", true, "noise of a prismatic joint reading, mm " +
                                         by_default(d.sigma.joint_length, 1e-3) + ", or the robot's encoder_noise.prismatic"},
    };
}

/// Reads the options of model_option_specs into o (left as it is where not given).
inline void parse_model_options(const Args& args, IdentifyOptions& o)
{
    o.approach = parse_approach(args.value_or("approach", approach_name(o.approach)));
    if (const auto m = args.value("mode")) {
        o.mode = parse_mode(*m);
    }
    if (args.flag("eiv") && args.flag("no-eiv")) {
        throw UsageError("--eiv and --no-eiv contradict each other");
    }
    if (args.flag("eiv") || args.flag("no-eiv")) {
        o.eiv = args.flag("eiv");
    }
    const std::string params = args.value_or("params", "all");
    if (params != "all") {
        o.params = split_comma_list(params, "--params");
    }
    o.sigma.position = positive(args, "sigma-position", o.sigma.position, 1e-3);
    o.sigma.angle = positive(args, "sigma-angle", o.sigma.angle, kRadPerDeg);
    o.sigma.joint = positive(args, "sigma-joint", o.sigma.joint, kRadPerDeg);
    o.sigma.joint_length = positive(args, "sigma-joint-length", o.sigma.joint_length, 1e-3);
    o.sigma_joint_stated = o.sigma_joint_stated || args.value("sigma-joint");
    o.sigma_joint_length_stated = o.sigma_joint_length_stated || args.value("sigma-joint-length");
}

}  // namespace rcal
