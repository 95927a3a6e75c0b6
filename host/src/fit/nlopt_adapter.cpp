#include "fit/nlopt_adapter.hpp"

#include <nlopt.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>

#include "util/format.hpp"

namespace rcal {

namespace {

struct Context {
    const ObjectiveFunction* f = nullptr;
    nlopt_opt opt = nullptr;
    Eigen::VectorXd x;
    int evaluations = 0;
    double seconds = 0.0;
    std::exception_ptr error;
};

double objective(const unsigned n, const double* x, double* /*gradient*/, void* data)
{
    auto* ctx = static_cast<Context*>(data);
    const Clock::time_point t = Clock::now();
    ++ctx->evaluations;
    double v = std::numeric_limits<double>::infinity();
    try {
        ctx->x = Eigen::Map<const Eigen::VectorXd>(x, static_cast<Eigen::Index>(n));
        v = (*ctx->f)(ctx->x);
    } catch (...) {
        ctx->error = std::current_exception();
        nlopt_force_stop(ctx->opt);
    }
    ctx->seconds += since(t);
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
}

bool fail(std::string* why, const std::string& what)
{
    if (why != nullptr) {
        *why = what;
    }
    return false;
}

void map_result(const nlopt_result r, SolveReport& report)
{
    report.message = std::string("NLopt Nelder-Mead: ") + nlopt_result_to_string(r);
    switch (r) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
        report.termination = Termination::Converged;
        return;
    case NLOPT_MAXEVAL_REACHED:
        report.termination = Termination::MaxIterations;
        return;
    case NLOPT_MAXTIME_REACHED:
        report.termination = Termination::MaxTime;
        return;
    case NLOPT_ROUNDOFF_LIMITED:
        report.termination = Termination::Acceptable;
        return;
    case NLOPT_FORCED_STOP:
        report.termination = Termination::UserStop;
        return;
    case NLOPT_FAILURE:
    case NLOPT_INVALID_ARGS:
    case NLOPT_OUT_OF_MEMORY:
    case NLOPT_NUM_FAILURES:
    case NLOPT_NUM_RESULTS:
        report.termination = Termination::Failure;
        return;
    }
    report.termination = Termination::Failure;
}

}  // namespace

bool NelderMeadOptions::validate(const Eigen::Index n, std::string* why) const
{
    if (n < 1) {
        return fail(why, "no variables");
    }
    for (const Eigen::VectorXd* v : {&lower, &upper, &initial_step}) {
        if (v->size() != 0 && v->size() != n) {
            return fail(why, "bounds and initial_step need 0 or " + std::to_string(n) + " entries");
        }
        if (v->hasNaN()) {
            return fail(why, "bounds and initial_step must not be NaN");
        }
    }
    if (initial_step.size() != 0 && (!initial_step.allFinite() || (initial_step.array() == 0.0).any())) {
        return fail(why, "initial_step entries must be finite and non-zero");
    }
    if (lower.size() != 0 && upper.size() != 0 && (lower.array() > upper.array()).any()) {
        return fail(why, "a lower bound exceeds its upper bound");
    }
    if (!(xtol_rel >= 0) || !(xtol_abs >= 0) || !(ftol_rel >= 0) || !(ftol_abs >= 0) || max_evaluations < 0 ||
        !(max_seconds >= 0)) {
        return fail(why, "tolerances and limits must be >= 0");
    }
    return true;
}

SolveReport minimize_nelder_mead(const ObjectiveFunction& f, const Eigen::VectorXd& start,
                                 const NelderMeadOptions& options)
{
    const Clock::time_point t0 = Clock::now();
    SolveReport report;
    const Eigen::Index n = start.size();
    std::string why;
    if (!options.validate(n, &why)) {
        report.termination = Termination::Failure;
        report.message = "invalid options: " + why;
        return report;
    }
    if (!start.allFinite() || (options.lower.size() != 0 && (start.array() < options.lower.array()).any()) ||
        (options.upper.size() != 0 && (start.array() > options.upper.array()).any())) {
        report.termination = Termination::Failure;
        report.message = "the start point is not finite or lies outside the bounds";
        return report;
    }
    const std::unique_ptr<nlopt_opt_s, void (*)(nlopt_opt)> opt(
        nlopt_create(NLOPT_LN_NELDERMEAD, static_cast<unsigned>(n)), nlopt_destroy);
    if (!opt) {
        report.termination = Termination::Failure;
        report.message = "NLopt could not create the optimiser";
        return report;
    }
    Context ctx;
    ctx.f = &f;
    ctx.opt = opt.get();
    nlopt_set_min_objective(opt.get(), objective, &ctx);
    if (options.lower.size() != 0) {
        nlopt_set_lower_bounds(opt.get(), options.lower.data());
    }
    if (options.upper.size() != 0) {
        nlopt_set_upper_bounds(opt.get(), options.upper.data());
    }
    if (options.initial_step.size() != 0) {
        nlopt_set_initial_step(opt.get(), options.initial_step.data());
    }
    nlopt_set_xtol_rel(opt.get(), options.xtol_rel);
    nlopt_set_xtol_abs1(opt.get(), options.xtol_abs);
    nlopt_set_ftol_rel(opt.get(), options.ftol_rel);
    nlopt_set_ftol_abs(opt.get(), options.ftol_abs);
    nlopt_set_maxeval(opt.get(), options.max_evaluations);
    nlopt_set_maxtime(opt.get(), options.max_seconds);

    report.initial_cost = f(start);
    Eigen::VectorXd x = start;
    double fx = report.initial_cost;
    const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &fx);
    if (ctx.error) {
        std::rethrow_exception(ctx.error);
    }
    map_result(r, report);
    report.evaluations = ctx.evaluations + 1;
    report.iterations = ctx.evaluations;
    report.evaluation_seconds = ctx.seconds;
    if (r > 0 || r == NLOPT_ROUNDOFF_LIMITED || r == NLOPT_FORCED_STOP) {
        report.x = x;
        report.final_cost = fx;
    }
    report.seconds = since(t0);
    return report;
}

}  // namespace rcal
