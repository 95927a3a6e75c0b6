#include "fit/ipopt_adapter.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include "util/format.hpp"

namespace rcal {

namespace {

// Ipopt reads any bound beyond +-1e19 as infinite (nlp_lower/upper_bound_inf).
constexpr double kIpoptInf = 1e20;

class LeastSquaresTnlp : public Ipopt::TNLP {
public:
    LeastSquaresTnlp(const GaussNewton& gn, const IpoptOptions& options, const Clock::time_point t0)
        : gn_(gn), spec_(gn.problem().spec()), options_(options), t0_(t0)
    {
    }

    bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                      IndexStyleEnum& index_style) override
    {
        n = spec_.variable_count;
        m = 0;
        nnz_jac_g = 0;
        nnz_h_lag = static_cast<Ipopt::Index>(gn_.hessian_nonzeros());
        index_style = C_STYLE;
        return true;
    }

    bool get_bounds_info(const Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index /*m*/,
                         Ipopt::Number* /*g_l*/, Ipopt::Number* /*g_u*/) override
    {
        for (Ipopt::Index i = 0; i < n; ++i) {
            x_l[i] = std::max(spec_.lower[i], -kIpoptInf);
            x_u[i] = std::min(spec_.upper[i], kIpoptInf);
        }
        return true;
    }

    bool get_starting_point(const Ipopt::Index n, bool /*init_x*/, Ipopt::Number* x, bool /*init_z*/,
                            Ipopt::Number* /*z_L*/, Ipopt::Number* /*z_U*/, Ipopt::Index /*m*/, bool /*init_lambda*/,
                            Ipopt::Number* /*lambda*/) override
    {
        std::copy(spec_.start.data(), spec_.start.data() + n, x);
        return true;
    }

    // The first trial point of a line search is linearised at once, not only costed:
    // Ipopt asks for the gradient and the Hessian of nearly every such point (full
    // Gauss-Newton steps on a least-squares problem are rarely cut back), and one pass
    // over the blocks that gives cost, gradient and J^T J together costs far less than
    // a cost pass followed by a linearising pass. Once a trial is rejected (two cost
    // requests in a row), the backtracking trials that follow are only costed.
    bool eval_f(const Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/, Ipopt::Number& obj_value) override
    {
        if (same_point(n, x)) {
            obj_value = lin_cost_;
            return true;
        }
        if (!costed_since_linearize_) {
            costed_since_linearize_ = true;
            if (!linearize(n, x)) {
                return false;
            }
            obj_value = lin_cost_;
            return true;
        }
        return guarded([&] {
            ++evaluations_;
            return gn_.cost(x, &obj_value);
        });
    }

    bool eval_grad_f(const Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/, Ipopt::Number* grad_f) override
    {
        if (!linearize(n, x)) {
            return false;
        }
        costed_since_linearize_ = false;
        std::copy(gradient_.begin(), gradient_.end(), grad_f);
        return true;
    }

    bool eval_g(Ipopt::Index /*n*/, const Ipopt::Number* /*x*/, bool /*new_x*/, Ipopt::Index /*m*/,
                Ipopt::Number* /*g*/) override
    {
        return true;
    }

    bool eval_jac_g(Ipopt::Index /*n*/, const Ipopt::Number* /*x*/, bool /*new_x*/, Ipopt::Index /*m*/,
                    Ipopt::Index /*nele_jac*/, Ipopt::Index* /*iRow*/, Ipopt::Index* /*jCol*/,
                    Ipopt::Number* /*values*/) override
    {
        return true;
    }

    bool eval_h(const Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/, const Ipopt::Number obj_factor,
                Ipopt::Index /*m*/, const Ipopt::Number* /*lambda*/, bool /*new_lambda*/, Ipopt::Index /*nele_hess*/,
                Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override
    {
        if (values == nullptr) {
            gn_.hessian_structure(iRow, jCol);
            return true;
        }
        if (!linearize(n, x)) {
            return false;
        }
        const size_t nnz = hessian_.size();
        for (size_t e = 0; e < nnz; ++e) {
            values[e] = obj_factor * hessian_[e];
        }
        return true;
    }

    bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, const Ipopt::Index iter, const Ipopt::Number obj_value,
                               Ipopt::Number /*inf_pr*/, const Ipopt::Number inf_du, Ipopt::Number /*mu*/,
                               const Ipopt::Number d_norm, Ipopt::Number /*regularization_size*/,
                               Ipopt::Number /*alpha_du*/, Ipopt::Number /*alpha_pr*/, Ipopt::Index /*ls_trials*/,
                               const Ipopt::IpoptData* /*ip_data*/, Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override
    {
        iterations_ = iter;
        if (error_) {
            return false;
        }
        const double decrease = previous_cost_ - obj_value;
        const double previous_decrease = previous_decrease_;
        previous_cost_ = obj_value;
        previous_decrease_ = iter > 0 ? decrease : -1.0;
        if (iter > 0 && options_.cost_tolerance > 0.0 && inf_du <= options_.acceptable_tolerance &&
            decrease >= 0.0 && decrease <= options_.cost_tolerance * std::abs(obj_value)) {
            cost_converged_ = true;
            return false;
        }
        if (iter > 1 && options_.extrapolated_tolerance > 0.0 && previous_decrease > 0.0 && decrease >= 0.0 &&
            decrease <= 1e-3 * previous_decrease &&
            decrease * decrease <= options_.extrapolated_tolerance * std::abs(obj_value) * previous_decrease) {
            cost_converged_ = true;
            extrapolated_ = true;
            return false;
        }
        const double elapsed = since(t0_);
        if (options_.max_seconds > 0.0 && elapsed > options_.max_seconds) {
            timed_out_ = true;
            return false;
        }
        if (options_.on_iteration) {
            IterationInfo info;
            info.iteration = iter;
            info.cost = obj_value;
            info.dual_infeasibility = inf_du;
            info.step = d_norm;
            info.seconds = elapsed;
            if (!options_.on_iteration(info)) {
                return false;
            }
        }
        return true;
    }

    void finalize_solution(const Ipopt::SolverReturn /*status*/, const Ipopt::Index n, const Ipopt::Number* x,
                           const Ipopt::Number* /*z_L*/, const Ipopt::Number* /*z_U*/, Ipopt::Index /*m*/,
                           const Ipopt::Number* /*g*/, const Ipopt::Number* /*lambda*/, const Ipopt::Number obj_value,
                           const Ipopt::IpoptData* /*ip_data*/, Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override
    {
        x_.assign(x, x + n);
        final_cost_ = obj_value;
    }

    /// The cost at x: the linearisation's when x is its point, else a cost pass (the
    /// first call linearises x, so that Ipopt's first requests reuse it).
    bool cost_at(const Ipopt::Index n, const Ipopt::Number* x, double* cost)
    {
        if (!same_point(n, x)) {
            if (lin_valid_ || evaluations_ > 0) {
                return guarded([&] {
                    ++evaluations_;
                    return gn_.cost(x, cost);
                });
            }
            if (!linearize(n, x)) {
                return false;
            }
        }
        *cost = lin_cost_;
        return true;
    }

    /// J^T J (+ prior) at x, dense, when x is the point of the last linearisation and
    /// the problem has no locals; else an empty matrix.
    Eigen::MatrixXd normal_at(const Ipopt::Index n, const Ipopt::Number* x) const
    {
        if (!same_point(n, x) || spec_.variable_count != spec_.global_count) {
            return Eigen::MatrixXd();
        }
        return gn_.dense_hessian(hessian_.data());
    }

    const std::vector<double>& x() const { return x_; }
    double final_cost() const { return final_cost_; }
    int iterations() const { return iterations_; }
    int evaluations() const { return evaluations_; }
    bool timed_out() const { return timed_out_; }
    bool cost_converged() const { return cost_converged_; }
    bool extrapolated() const { return extrapolated_; }
    double evaluation_seconds() const { return evaluation_seconds_; }
    const std::exception_ptr& error() const { return error_; }

private:
    bool same_point(const Ipopt::Index n, const Ipopt::Number* x) const
    {
        return lin_valid_ && std::equal(x, x + n, lin_x_.begin());
    }

    // Runs an evaluation, timing it; an exception from the problem is kept (and
    // rethrown after Ipopt returns) instead of unwinding through Ipopt.
    template <typename Fn>
    bool guarded(Fn&& fn)
    {
        if (error_) {
            return false;
        }
        const Clock::time_point t = Clock::now();
        bool ok = false;
        try {
            ok = fn();
        } catch (...) {
            error_ = std::current_exception();
        }
        evaluation_seconds_ += since(t);
        return ok;
    }

    bool linearize(const Ipopt::Index n, const Ipopt::Number* x)
    {
        if (same_point(n, x)) {
            return true;
        }
        gradient_.resize(static_cast<size_t>(n));
        hessian_.resize(gn_.hessian_nonzeros());
        lin_valid_ = false;
        const bool ok = guarded([&] {
            ++evaluations_;
            return gn_.linearize(x, &lin_cost_, gradient_.data(), hessian_.data());
        });
        if (ok) {
            lin_x_.assign(x, x + n);
            lin_valid_ = true;
        }
        return ok;
    }

    const GaussNewton& gn_;
    const LeastSquaresSpec& spec_;
    const IpoptOptions& options_;
    const Clock::time_point t0_;
    std::vector<double> lin_x_;
    bool lin_valid_ = false;
    bool costed_since_linearize_ = false;  ///< eval_f already linearised a trial point since the last gradient
    double lin_cost_ = 0.0;
    std::vector<double> gradient_;
    std::vector<double> hessian_;
    std::vector<double> x_;
    double final_cost_ = 0.0;
    int iterations_ = 0;
    int evaluations_ = 0;
    bool timed_out_ = false;
    bool cost_converged_ = false;
    bool extrapolated_ = false;
    double previous_cost_ = 0.0;
    double previous_decrease_ = -1.0;  ///< cost decrease of the last iteration (-1: none yet)
    double evaluation_seconds_ = 0.0;
    std::exception_ptr error_;
};

void map_status(const Ipopt::ApplicationReturnStatus status, const LeastSquaresTnlp& tnlp, SolveReport& report)
{
    using S = Ipopt::ApplicationReturnStatus;
    switch (status) {
    case S::Solve_Succeeded:
        report.termination = Termination::Converged;
        report.message = "Ipopt: optimal solution found";
        return;
    case S::Solved_To_Acceptable_Level:
        report.termination = Termination::Acceptable;
        report.message = "Ipopt: solved to the acceptable tolerance only";
        return;
    case S::Search_Direction_Becomes_Too_Small:
        // For least squares a vanishing step means no further progress is possible
        // in double precision: the minimum is reached as well as it can be.
        report.termination = Termination::Acceptable;
        report.message = "Ipopt: search direction became too small (converged to working precision)";
        return;
    case S::Maximum_Iterations_Exceeded:
        report.termination = Termination::MaxIterations;
        report.message = "Ipopt: maximum number of iterations exceeded";
        return;
    case S::Maximum_CpuTime_Exceeded:
        report.termination = Termination::MaxTime;
        report.message = "Ipopt: maximum CPU time exceeded";
        return;
    case S::User_Requested_Stop:
        if (tnlp.cost_converged()) {
            report.termination = Termination::Converged;
            report.message = tnlp.extrapolated()
                                 ? "converged: the next step would change the cost by less than the extrapolated "
                                   "tolerance"
                                 : "converged: the last iteration changed the cost by less than the cost tolerance";
        } else if (tnlp.timed_out()) {
            report.termination = Termination::MaxTime;
            report.message = "Ipopt: stopped at the time limit";
        } else {
            report.termination = Termination::UserStop;
            report.message = "Ipopt: stopped by the iteration callback";
        }
        return;
    case S::Invalid_Number_Detected:
        report.termination = Termination::EvaluationError;
        report.message = "Ipopt: the problem returned a non-finite value";
        return;
    case S::Diverging_Iterates:
        report.termination = Termination::Failure;
        report.message = "Ipopt: iterates diverging";
        return;
    case S::Restoration_Failed:
        report.termination = Termination::Failure;
        report.message = "Ipopt: restoration phase failed";
        return;
    case S::Error_In_Step_Computation:
        report.termination = Termination::Failure;
        report.message = "Ipopt: error in the step computation (singular KKT system?)";
        return;
    case S::Not_Enough_Degrees_Of_Freedom:
        report.termination = Termination::Failure;
        report.message = "Ipopt: not enough degrees of freedom (every variable fixed?)";
        return;
    case S::Insufficient_Memory:
        report.termination = Termination::Failure;
        report.message = "Ipopt: insufficient memory";
        return;
    default:
        report.termination = Termination::Failure;
        report.message = "Ipopt: failed with status " + std::to_string(static_cast<int>(status));
        return;
    }
}

}  // namespace

std::string format_progress(const IterationInfo& info)
{
    char buf[160];
    std::snprintf(buf, sizeof(buf), "ipopt  iter %3d  cost %.6e  inf_du %.1e  step %.1e  %.3f s", info.iteration,
                  info.cost, info.dual_infeasibility, info.step, info.seconds);
    return buf;
}

namespace {

// Sets an Ipopt option from text, by its registered type.
bool set_option(Ipopt::IpoptApplication& app, const std::string& name, const std::string& value)
{
    const Ipopt::SmartPtr<const Ipopt::RegisteredOption> reg = app.RegOptions()->GetOption(name);
    if (Ipopt::IsNull(reg)) {
        return false;
    }
    char* end = nullptr;
    switch (reg->Type()) {
    case Ipopt::OT_Number: {
        const double v = std::strtod(value.c_str(), &end);
        return !value.empty() && *end == '\0' && app.Options()->SetNumericValue(name, v);
    }
    case Ipopt::OT_Integer: {
        const long v = std::strtol(value.c_str(), &end, 10);
        return !value.empty() && *end == '\0' && v >= INT_MIN && v <= INT_MAX &&
               app.Options()->SetIntegerValue(name, static_cast<Ipopt::Index>(v));
    }
    case Ipopt::OT_String:
        return app.Options()->SetStringValue(name, value);
    case Ipopt::OT_Unknown:
        return false;
    }
    return false;
}

}  // namespace

bool IpoptOptions::validate(std::string* why) const
{
    std::string what;
    if (max_iterations < 0) {
        what = "max_iterations must be >= 0";
    } else if (!(tolerance > 0.0) || !(acceptable_tolerance > 0.0) || !(cost_tolerance >= 0.0) ||
               !(extrapolated_tolerance >= 0.0)) {
        what = "tolerances must be > 0 (cost_tolerance and extrapolated_tolerance >= 0)";
    } else if (!(max_seconds >= 0.0)) {
        what = "max_seconds must be >= 0";
    } else if (threads < 0) {
        what = "threads must be >= 0";
    }
    if (what.empty()) {
        return true;
    }
    if (why != nullptr) {
        *why = what;
    }
    return false;
}

SolveReport solve_with_ipopt(const LeastSquaresProblem& problem, const IpoptOptions& options)
{
    const Clock::time_point t0 = Clock::now();
    SolveReport report;
    std::string why;
    if (!problem.spec().validate(&why) || !options.validate(&why)) {
        report.termination = Termination::Failure;
        report.message = "invalid problem or options: " + why;
        return report;
    }
    const GaussNewton gn(problem, options.threads);
    // The start is linearised here, once: Ipopt's first evaluations reuse it.
    Ipopt::SmartPtr<LeastSquaresTnlp> tnlp = new LeastSquaresTnlp(gn, options, t0);
    double initial = 0.0;
    if (!tnlp->cost_at(problem.spec().variable_count, problem.spec().start.data(), &initial)) {
        if (tnlp->error()) {
            std::rethrow_exception(tnlp->error());
        }
        report.termination = Termination::EvaluationError;
        report.message = "the problem cannot be evaluated at the start point";
        report.seconds = since(t0);
        return report;
    }
    report.initial_cost = initial;

    // No console journal: Ipopt writes nothing unless verbose, and never to stdout.
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
    Ipopt::SmartPtr<Ipopt::OptionsList> opts = app->Options();
    opts->SetStringValue("sb", "yes");
    opts->SetIntegerValue("print_level", 0);
    opts->SetStringValue("hessian_approximation", "exact");
    opts->SetStringValue("mu_strategy", "adaptive");
    opts->SetNumericValue("tol", options.tolerance);
    opts->SetNumericValue("acceptable_tol", options.acceptable_tolerance);
    opts->SetIntegerValue("max_iter", options.max_iterations);
    // QAMD ordering: it keeps the arrowhead's dense global rows for last. MUMPS's
    // automatic choice (METIS here) fails for lack of memory on 100 000 poses with
    // errors in variables, where QAMD solves; smaller problems time the same.
    opts->SetIntegerValue("mumps_pivot_order", 6);
    if (options.verbose) {
        opts->SetStringValue("sb", "no");
        app->Jnlst()->AddFileJournal("rcal-stderr", "stderr", Ipopt::J_ITERSUMMARY);
    }
    for (const auto& nv : options.ipopt_options) {
        if (!set_option(*app, nv.first, nv.second)) {
            report.termination = Termination::Failure;
            report.message = "unknown Ipopt option '" + nv.first + "' or bad value '" + nv.second + "'";
            report.seconds = since(t0);
            return report;
        }
    }
    // "" skips reading an ipopt.opt from the working directory.
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {
        report.termination = Termination::Failure;
        report.message = "Ipopt failed to initialise";
        report.seconds = since(t0);
        return report;
    }
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
    if (tnlp->error()) {
        std::rethrow_exception(tnlp->error());
    }
    map_status(status, *tnlp, report);
    report.iterations = tnlp->iterations();
    report.evaluations = tnlp->evaluations();
    report.evaluation_seconds = tnlp->evaluation_seconds();
    if (!tnlp->x().empty()) {
        report.x = Eigen::Map<const Eigen::VectorXd>(tnlp->x().data(), static_cast<Eigen::Index>(tnlp->x().size()));
        // Ipopt's objective belongs to its last iterate before the final projection
        // onto the bounds; the cost of the x we return is what callers compare.
        if (!tnlp->cost_at(static_cast<Ipopt::Index>(report.x.size()), report.x.data(), &report.final_cost)) {
            report.final_cost = tnlp->final_cost();
        }
        report.normal_at_x = tnlp->normal_at(static_cast<Ipopt::Index>(report.x.size()), report.x.data());
    }
    report.seconds = since(t0);
    return report;
}

}  // namespace rcal
