#include "fit/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "fit/ipopt_adapter.hpp"
#include "fit/least_squares.hpp"
#include "fit/nlopt_adapter.hpp"
#include "model/identifiability.hpp"
#include "util/enum_names.hpp"
#include "util/errors.hpp"
#include "util/format.hpp"
#include "util/sparse.hpp"

namespace rcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// amoeba's default evaluation cap: Nelder-Mead's cost grows about with the square of
/// the dimension, so kEvaluationsPerSquare * m^2 for m parameters, at least
/// kMinEvaluations (1.25 million for the chapter's 25; its 81-pose dime case converges
/// in 45 000 to 140 000 evaluations, 1.5-5 s, over seeds 1-8 here).
constexpr int kMinEvaluations = 200000;
constexpr int kEvaluationsPerSquare = 2000;
/// SPQR's default rank tolerance (20 (m + n) eps max column norm) for the linear steps.
constexpr double kSpqrDefaultTolerance = -2.0;

}  // namespace

int default_evaluations(const int parameters)
{
    const long long scaled = static_cast<long long>(kEvaluationsPerSquare) * parameters * parameters;
    return static_cast<int>(std::min<long long>(std::max<long long>(scaled, kMinEvaluations), 100000000LL));
}

namespace {

const std::string& param_name(const CalibrationProblem& p, const int j)
{
    return p.model->params[static_cast<size_t>(p.selected[static_cast<size_t>(j)])].name;
}

// Thrown by an objective to stop Nelder-Mead when the progress callback asks to.
struct StopRequested {};

// Tells the progress callback, if any; false when it asks to stop.
bool progress(const FitOptions& o, const Solver s, const int iteration, const double objective,
              const Clock::time_point t0)
{
    if (!o.on_progress) {
        return true;
    }
    Progress p;
    p.solver = s;
    p.iteration = iteration;
    p.objective = objective;
    p.seconds = since(t0);
    return o.on_progress(p);
}

void run_ipopt(const CalibrationProblem& p, const FitOptions& o, FitResult& out)
{
    const size_t K = p.poses.size();
    const int m = p.parameters();
    const int n = p.joints();
    out.reduced = p.eiv && (o.eiv_form == EivForm::Reduced || (o.eiv_form == EivForm::Auto && K > kReducedAbovePoses));
    IpoptOptions io;
    // The bounds are a safety net far from any plausible solution, and the start (0,
    // nominal) is their centre: a small fixed barrier parameter makes the interior
    // point steps plain Gauss-Newton steps from the first iteration (one iteration
    // fewer than the adaptive strategy on the calibrations of bench_fit).
    // One iterative-refinement step less per linear solve: MUMPS's fixed cost per call
    // is most of a small fit's Ipopt time, and Ipopt still refines when the residual of
    // a solve asks for it (residual_ratio_max).
    io.ipopt_options = {{"mu_strategy", "monotone"}, {"mu_init", "1e-6"}, {"min_refinement_steps", "0"}};
    io.extrapolated_tolerance = 1e-10;
    io.max_iterations = o.max_iterations;
    io.threads = o.threads;
    io.verbose = o.verbose;
    if (o.on_progress) {
        io.on_iteration = [&o](const IterationInfo& i) {
            Progress pr;
            pr.solver = Solver::Ipopt;
            pr.iteration = i.iteration;
            pr.objective = i.cost;
            pr.seconds = i.seconds;
            return o.on_progress(pr);
        };
    }
    if (out.reduced) {
        const ReducedProblem rp(p);
        out.report = solve_with_ipopt(rp, io);
        out.x = out.report.x;
        if (out.report.x.size() == m) {
            out.z.resize(static_cast<Eigen::Index>(K) * n);
            for (size_t k = 0; k < K; ++k) {
                std::copy(rp.joint_corrections(k), rp.joint_corrections(k) + n,
                          out.z.data() + static_cast<Eigen::Index>(k) * n);
            }
        }
    } else {
        const FullSpaceProblem fp(p);
        out.report = solve_with_ipopt(fp, io);
        if (out.report.x.size() == fp.spec().variable_count) {
            out.x = out.report.x.head(m);
            if (p.eiv) {
                out.z = out.report.x.tail(fp.spec().variable_count - m);
            }
        }
    }
}

void run_linear(const CalibrationProblem& p, const FitOptions& o, FitResult& out)
{
    const Clock::time_point t0 = Clock::now();
    const FullSpaceProblem fp(p);
    const GaussNewton gn(fp, o.threads);
    const LeastSquaresSpec& s = fp.spec();
    const auto K = static_cast<double>(p.poses.size());
    Eigen::VectorXd v = s.start;
    SparseQr qr;
    Eigen::VectorXd r;
    std::vector<int> rows;
    std::vector<int> cols;
    std::vector<double> vals;
    SolveReport& rep = out.report;
    rep.termination = Termination::MaxIterations;
    rep.message = "linear: E_it still changing after " + std::to_string(o.max_iterations) + " iterations";
    double previous = kNaN;
    for (int it = 0;; ++it) {
        const Clock::time_point te = Clock::now();
        if (!gn.jacobian_triplets(v.data(), r, rows, cols, vals)) {
            rep.termination = Termination::EvaluationError;
            rep.message = "linear: the residuals cannot be evaluated";
            break;
        }
        out.evaluation_seconds += since(te);
        ++rep.evaluations;
        const double E = r.norm() / K;  // E_it of Sec. 3.4, in sigmas
        if (it == 0) {
            rep.initial_cost = 0.5 * r.squaredNorm();
        }
        rep.iterations = it;
        if (!progress(o, Solver::Linear, it, E, t0)) {
            rep.termination = Termination::UserStop;
            rep.message = "linear: stopped by the progress callback";
            break;
        }
        if (it > 0 && std::abs(previous - E) <= 1e-10 * std::max(E, 1e-300)) {
            rep.termination = Termination::Converged;
            rep.message = "linear: E_it stable to 1e-10 after " + std::to_string(it) + " iterations";
            break;
        }
        if (it >= o.max_iterations) {
            break;
        }
        std::vector<Eigen::Triplet<double, long>> t(vals.size());
        for (size_t e = 0; e < vals.size(); ++e) {
            t[e] = Eigen::Triplet<double, long>(rows[e], cols[e], vals[e]);
        }
        SparseMatrix J(r.size(), s.variable_count);
        J.setFromTriplets(t.begin(), t.end());
        // A fill-reducing ordering: with the parameters' dense columns first (a fixed
        // order) the factor of the EIV arrowhead would fill in completely. For a tall
        // matrix of full rank this is the least-squares solution.
        const LeastSquares ls = qr.solve_min_norm(J, -r, kSpqrDefaultTolerance);
        const Eigen::VectorXd dx = ls.x.col(0);
        if (!dx.allFinite()) {
            rep.termination = Termination::Failure;
            rep.message = "linear: the least-squares step is not finite";
            break;
        }
        v += dx;
        previous = E;
    }
    rep.x = v;
    double c = 0.0;
    rep.final_cost = gn.cost(v.data(), &c) ? c : kNaN;
    rep.seconds = since(t0);
    rep.evaluation_seconds = out.evaluation_seconds;
    const int m = p.parameters();
    out.x = v.head(m);
    if (p.eiv) {
        out.z = v.tail(s.variable_count - m);
    }
    for (int j = 0; j < m; ++j) {
        if (out.x[j] < s.lower[j] || out.x[j] > s.upper[j]) {
            out.warnings.push_back("linear: " + param_name(p, j) + " ends beyond its bound (the linear steps ignore bounds)");
        }
    }
}

void run_amoeba(const CalibrationProblem& p, const FitOptions& o, FitResult& out)
{
    const Clock::time_point t0 = Clock::now();
    const int m = p.parameters();
    const size_t K = p.poses.size();
    PoseResiduals res(p);
    int evaluations = 0;
    double last_value = kNaN;
    const ObjectiveFunction f = [&](const Eigen::VectorXd& x) {
        ++evaluations;
        if (evaluations % 2000 == 0 && !progress(o, Solver::Amoeba, evaluations, last_value, t0)) {
            throw StopRequested{};
        }
        if (!res.prepare(x.data())) {
            return kInf;
        }
        double sum = 0.0;
        double r[6];
        for (size_t k = 0; k < K; ++k) {
            if (!res.evaluate(k, nullptr, r, nullptr, nullptr)) {
                return kInf;
            }
            double s2 = 0.0;
            for (int i = 0; i < p.G(); ++i) {
                s2 += r[i] * r[i];
            }
            sum += std::sqrt(s2);
        }
        last_value = sum / static_cast<double>(K);  // E_op, in sigmas
        return last_value;
    };
    LeastSquaresSpec layout(m);
    set_global_layout(p, layout);
    NelderMeadOptions no;
    no.lower = layout.lower;
    no.upper = layout.upper;
    no.xtol_rel = 0.0;
    no.xtol_abs = 1e-9;  // scaled: 1 pm, 1 nrad
    no.ftol_rel = 1e-13;
    const int budget = o.max_evaluations > 0 ? o.max_evaluations : default_evaluations(m);
    Eigen::VectorXd best = layout.start;
    double fbest = kInf;
    SolveReport& rep = out.report;
    try {
        const Clock::time_point te = Clock::now();
        fbest = f(best);
        rep.initial_cost = fbest;
        out.evaluation_seconds += since(te);
        rep.termination = Termination::MaxIterations;
        rep.message = "amoeba: the evaluation cap (" + std::to_string(budget) + ") was reached";
        // Nelder-Mead's simplex collapses long before the minimum in many dimensions;
        // restarting from the best point with a fresh simplex is the usual remedy.
        for (int restart = 0; evaluations < budget; ++restart) {
            no.max_evaluations = budget - evaluations;
            no.initial_step = Eigen::VectorXd::Constant(m, restart == 0 ? 1.0 : 0.1);
            const SolveReport r = minimize_nelder_mead(f, best, no);
            out.evaluation_seconds += r.evaluation_seconds;
            if (r.termination == Termination::Failure) {
                rep.termination = Termination::Failure;
                rep.message = "amoeba: " + r.message;
                break;
            }
            const bool gained = r.final_cost < fbest - 1e-10 * std::abs(fbest);
            if (r.final_cost < fbest) {
                best = r.x;
                fbest = r.final_cost;
            }
            rep.iterations = restart + 1;
            if (!gained && r.termination == Termination::Converged) {
                rep.termination = Termination::Converged;
                rep.message = "amoeba: a restart from the best point gained nothing (" + std::to_string(restart + 1) +
                              " runs)";
                break;
            }
        }
    } catch (const StopRequested&) {
        rep.termination = Termination::UserStop;
        rep.message = "amoeba: stopped by the progress callback";
    }
    rep.evaluations = evaluations;
    rep.final_cost = fbest;
    rep.x = best;
    rep.seconds = since(t0);
    rep.evaluation_seconds = out.evaluation_seconds;
    out.x = best;
    if (p.eiv) {
        out.warnings.push_back("amoeba minimises E_op without errors in variables: the joint corrections are not "
                               "its variables (the analysis fits them at its solution)");
    }
}

void run_kalman(const CalibrationProblem& p, const FitOptions& o, FitResult& out)
{
    const Clock::time_point t0 = Clock::now();
    const int m = p.parameters();
    const int n = p.joints();
    const int G = p.G();
    const size_t K = p.poses.size();
    PoseResiduals res(p);
    LeastSquaresSpec layout(m);
    set_global_layout(p, layout);
    Eigen::VectorXd x = layout.start;
    // P0 from the bounds: every parameter's error is taken as uncertain by its whole
    // bound (one sigma), far larger than any error the data will show.
    const Eigen::MatrixXd P0 = layout.upper.cwiseAbs2().asDiagonal();
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMajor Jx(G, m);
    RowMajor Jz(G, n);
    Eigen::VectorXd r(G);
    SolveReport& rep = out.report;
    rep.termination = Termination::Converged;
    rep.message = "kalman: " + std::to_string(o.kalman_passes) + " pass" + (o.kalman_passes == 1 ? "" : "es") +
                  " over the " + std::to_string(K) + " poses";
    const int passes = std::max(1, o.kalman_passes);
    for (int pass = 0; pass < passes && rep.termination == Termination::Converged; ++pass) {
        Eigen::MatrixXd P = P0;
        for (size_t k = 0; k < K; ++k) {
            const Clock::time_point te = Clock::now();
            const bool ok = res.prepare(x.data()) &&
                            res.evaluate(k, nullptr, r.data(), Jx.data(), p.eiv ? Jz.data() : nullptr);
            out.evaluation_seconds += since(te);
            ++rep.evaluations;
            if (!ok || !x.allFinite()) {
                rep.termination = Termination::EvaluationError;
                rep.message = "kalman: the residuals cannot be evaluated at pose " + std::to_string(k + 1);
                break;
            }
            // Measurement S = F(x) + v in weighted units: innovation r, C = -d r / d x.
            const Eigen::MatrixXd C = -Jx;
            Eigen::MatrixXd R = Eigen::MatrixXd::Identity(G, G);
            if (p.eiv) {
                R += Jz * Jz.transpose();
            }
            const Eigen::MatrixXd PCt = P * C.transpose();
            const Eigen::MatrixXd S = R + C * PCt;
            const Eigen::MatrixXd M = S.llt().solve(PCt.transpose()).transpose();
            x += M * r;
            const Eigen::MatrixXd IMC = Eigen::MatrixXd::Identity(m, m) - M * C;
            P = IMC * P * IMC.transpose() + M * R * M.transpose();
            if ((k + 1) % 1000 == 0 && !progress(o, Solver::Kalman, static_cast<int>(k + 1), r.norm(), t0)) {
                rep.termination = Termination::UserStop;
                rep.message = "kalman: stopped by the progress callback";
                break;
            }
        }
        rep.iterations = pass + 1;
    }
    rep.x = x;
    rep.seconds = since(t0);
    rep.evaluation_seconds = out.evaluation_seconds;
    out.x = x;
}

}  // namespace

namespace {

const EnumName<Solver> kSolvers[] = {
    {Solver::Ipopt, "ipopt"}, {Solver::Linear, "linear"}, {Solver::Amoeba, "amoeba"}, {Solver::Kalman, "kalman"}};

}  // namespace

Solver parse_solver(const std::string& text)
{
    if (const auto s = enum_value(kSolvers, text)) {
        return *s;
    }
    throw UsageError("unknown solver '" + text + "' (ipopt, linear, amoeba, kalman, a comma list of them, or all)");
}

const char* solver_name(const Solver s) { return enum_name(kSolvers, s); }

std::vector<Solver> parse_solver_list(const std::string& text)
{
    if (text == "all") {
        return {Solver::Ipopt, Solver::Linear, Solver::Amoeba, Solver::Kalman};
    }
    std::vector<Solver> out;
    size_t at = 0;
    while (true) {
        const size_t end = std::min(text.find(',', at), text.size());
        const Solver s = parse_solver(text.substr(at, end - at));
        if (std::find(out.begin(), out.end(), s) != out.end()) {
            throw UsageError("solver '" + std::string(solver_name(s)) + "' listed twice");
        }
        out.push_back(s);
        if (end == text.size()) {
            break;
        }
        at = end + 1;
    }
    return out;
}

std::string format_progress(const Progress& p)
{
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%-7s iter %6d  objective %.6e  %.3f s", solver_name(p.solver), p.iteration,
                  p.objective, p.seconds);
    return buf;
}

namespace {

// J^T J at x and the cost there by a linearisation of the reduced problem; the best
// z into *z_out if not null.
Eigen::MatrixXd reduced_normal(const CalibrationProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                               const int threads, Eigen::VectorXd* z_out, double* cost_out)
{
    const int m = p.parameters();
    const ReducedProblem rp(p);
    rp.set_joint_corrections(z);
    const GaussNewton gn(rp, threads);
    std::vector<double> hv(gn.hessian_nonzeros());
    std::vector<double> grad(static_cast<size_t>(m));
    double cost = 0.0;
    if (x.size() != m || !gn.linearize(x.data(), &cost, grad.data(), hv.data())) {
        throw ComputeError("the residuals cannot be evaluated at the solution");
    }
    if (z_out != nullptr) {
        z_out->resize(0);
        if (p.eiv) {
            const int n = p.joints();
            z_out->resize(static_cast<Eigen::Index>(p.poses.size()) * n);
            for (size_t k = 0; k < p.poses.size(); ++k) {
                std::copy(rp.joint_corrections(k), rp.joint_corrections(k) + n,
                          z_out->data() + static_cast<Eigen::Index>(k) * n);
            }
        }
    }
    *cost_out = cost;
    return gn.dense_hessian(hv.data());
}

}  // namespace

Resolution analyze(const CalibrationProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& z, const int threads,
                   Eigen::VectorXd* z_out, const Eigen::MatrixXd* normal, double cost)
{
    const int m = p.parameters();
    const bool given = normal != nullptr && !p.eiv && normal->rows() == m && normal->cols() == m && x.size() == m;
    if (given && z_out != nullptr) {
        z_out->resize(0);
    }
    const Eigen::MatrixXd N = given ? *normal : reduced_normal(p, x, z, threads, z_out, &cost);
    Resolution res;
    res.rows = p.rows();
    res.dof = res.rows - m;
    res.chi2 = 2.0 * cost;
    res.chi2_reduced = res.dof > 0 ? res.chi2 / res.dof : kNaN;
    res.std = Eigen::VectorXd::Constant(m, kNaN);
    res.covariance = Eigen::MatrixXd::Constant(m, m, kNaN);
    res.independence = Eigen::VectorXd::Zero(m);

    // Unit columns; a column without effect (all but zero) is unresolved outright.
    const Eigen::VectorXd D = N.diagonal().cwiseMax(0.0).cwiseSqrt();
    const double Dmax = D.maxCoeff();
    std::vector<int> live;
    for (int j = 0; j < m; ++j) {
        if (D[j] > 1e-12 * Dmax && D[j] > 0.0) {
            live.push_back(j);
        }
    }
    const auto L = static_cast<Eigen::Index>(live.size());
    Eigen::MatrixXd Nn(L, L);
    for (Eigen::Index a = 0; a < L; ++a) {
        for (Eigen::Index b = 0; b < L; ++b) {
            Nn(a, b) = N(live[static_cast<size_t>(a)], live[static_cast<size_t>(b)]) /
                       (D[live[static_cast<size_t>(a)]] * D[live[static_cast<size_t>(b)]]);
        }
    }
    std::vector<bool> dead(static_cast<size_t>(m), true);
    res.condition = kInf;
    if (L > 0) {
        // Nn = V diag(l) V^T, so R = diag(sqrt l) V^T has the unit columns' Gram
        // matrix: a fixed-order QR of R decides exactly as one of the whole Jacobian
        // would (distances between columns are all it sees), at m x m cost.
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Nn);
        const Eigen::VectorXd l = es.eigenvalues().cwiseMax(0.0);
        if (static_cast<Eigen::Index>(live.size()) == m && l[0] > 0.0) {
            res.condition = std::sqrt(l[L - 1] / l[0]);
        }
        const Eigen::MatrixXd R = l.cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
        const FixedOrderQr rr = fixed_order_qr(R, kRankTolerance, true);
        std::vector<Eigen::Index> kept;
        std::vector<Eigen::Index> dropped;
        for (Eigen::Index a = 0; a < L; ++a) {
            (rr.dead[static_cast<size_t>(a)] ? dropped : kept).push_back(a);
            dead[static_cast<size_t>(live[static_cast<size_t>(a)])] = rr.dead[static_cast<size_t>(a)];
        }
        const auto nk = static_cast<Eigen::Index>(kept.size());
        // Degrees of freedom of the resolved parameters only: an unresolved column lies
        // in the span of the kept ones and fits nothing of its own.
        res.dof = res.rows - static_cast<int>(nk);
        res.chi2_reduced = res.dof > 0 ? res.chi2 / res.dof : kNaN;
        Eigen::MatrixXd Nk(nk, nk);
        for (Eigen::Index a = 0; a < nk; ++a) {
            for (Eigen::Index b = 0; b < nk; ++b) {
                Nk(a, b) = Nn(kept[static_cast<size_t>(a)], kept[static_cast<size_t>(b)]);
            }
        }
        const Eigen::LLT<Eigen::MatrixXd> llt(Nk);
        const Eigen::MatrixXd C = llt.solve(Eigen::MatrixXd::Identity(nk, nk));
        for (Eigen::Index a = 0; a < nk; ++a) {
            const int ja = live[static_cast<size_t>(kept[static_cast<size_t>(a)])];
            for (Eigen::Index b = 0; b < nk; ++b) {
                const int jb = live[static_cast<size_t>(kept[static_cast<size_t>(b)])];
                res.covariance(ja, jb) = res.chi2_reduced * C(a, b) / (D[ja] * D[jb]) * p.unit(ja) * p.unit(jb);
            }
        }
        for (Eigen::Index a = 0; a < nk; ++a) {
            const int j = live[static_cast<size_t>(kept[static_cast<size_t>(a)])];
            res.independence[j] = 1.0 / std::sqrt(C(a, a));
            res.std[j] = std::sqrt(res.chi2_reduced * C(a, a)) / D[j] * p.unit(j);
            if (res.independence[j] < kPoorlyResolved) {
                res.poor.push_back(j);
            }
        }
        for (const Eigen::Index a : dropped) {
            // Its unit column as a combination of the kept ones (the least squares of
            // R's columns, whose Gram matrix is Nn: Nk c = Nn(kept, a)).
            const Eigen::VectorXd& c = rr.coefficients[static_cast<size_t>(a)];
            std::vector<Eigen::Index> order(static_cast<size_t>(nk));
            std::iota(order.begin(), order.end(), Eigen::Index{0});
            std::sort(order.begin(), order.end(),
                      [&c](const Eigen::Index u, const Eigen::Index v) { return std::abs(c[u]) > std::abs(c[v]); });
            std::vector<int> partners;
            for (const Eigen::Index i : order) {
                if (partners.size() < 4 && std::abs(c[i]) > 0.05) {
                    partners.push_back(live[static_cast<size_t>(kept[static_cast<size_t>(i)])]);
                }
            }
            res.unresolved.push_back(live[static_cast<size_t>(a)]);
            res.partners.push_back(partners);
        }
    }
    for (int j = 0; j < m; ++j) {
        if (dead[static_cast<size_t>(j)] &&
            std::find(res.unresolved.begin(), res.unresolved.end(), j) == res.unresolved.end()) {
            res.unresolved.push_back(j);
            res.partners.emplace_back();
        }
    }
    // In parameter order, partners along.
    std::vector<size_t> idx(res.unresolved.size());
    std::iota(idx.begin(), idx.end(), size_t{0});
    std::sort(idx.begin(), idx.end(), [&res](const size_t a, const size_t b) { return res.unresolved[a] < res.unresolved[b]; });
    Resolution sorted = res;
    for (size_t i = 0; i < idx.size(); ++i) {
        sorted.unresolved[i] = res.unresolved[idx[i]];
        sorted.partners[i] = res.partners[idx[i]];
    }
    std::sort(sorted.poor.begin(), sorted.poor.end());
    return sorted;
}

FitResult fit(const CalibrationProblem& problem, const FitOptions& options)
{
    std::string why;
    if (!problem.validate(&why)) {
        throw ComputeError("calibration problem: " + why);
    }
    const Clock::time_point t0 = Clock::now();
    FitResult out;
    out.solver = options.solver;
    out.eiv = problem.eiv;
    switch (options.solver) {
    case Solver::Ipopt:
        run_ipopt(problem, options, out);
        out.evaluation_seconds = out.report.evaluation_seconds;
        break;
    case Solver::Linear:
        run_linear(problem, options, out);
        break;
    case Solver::Amoeba:
        run_amoeba(problem, options, out);
        break;
    case Solver::Kalman:
        run_kalman(problem, options, out);
        break;
    }
    const int m = problem.parameters();
    if (out.x.size() != m || !out.x.allFinite()) {
        if (out.report.success()) {
            out.report.termination = Termination::Failure;
            out.report.message = std::string(solver_name(options.solver)) + ": no finite solution";
        }
        out.x = problem.scaled(problem.delta0);
    }
    out.delta = problem.delta(out.x);
    const Clock::time_point ta = Clock::now();
    try {
        // Ipopt's last linearisation (only Ipopt fills it), where it is at the
        // solution; analyze takes it without errors in variables.
        const bool reuse = out.report.x.size() == m && out.report.x == out.x;
        out.resolution = analyze(problem, out.x, out.z, options.threads, &out.z,
                                 reuse ? &out.report.normal_at_x : nullptr, out.report.final_cost);
        out.residual = std::sqrt(out.resolution.chi2 / out.resolution.rows);
    } catch (const ComputeError& e) {
        out.report.termination = Termination::Failure;
        out.report.message = std::string(solver_name(options.solver)) + ": " + e.what();
        out.resolution.unresolved.clear();
        out.residual = kNaN;
    }
    out.analysis_seconds = since(ta);
    if (options.solver != Solver::Ipopt && options.solver != Solver::Linear) {
        out.report.final_cost = 0.5 * out.resolution.chi2;
    }
    for (const int j : out.resolution.poor) {
        const double d = out.resolution.independence[j];
        out.warnings.push_back(param_name(problem, j) + " is poorly resolved by these poses: independence " +
                               fmt("%.2g", d) + ", its std is " + fmt("%.0f", 1.0 / d) +
                               " times what it would be alone");
    }
    if (out.resolution.dof == 0) {
        out.warnings.push_back("as many residual rows as parameters: no redundancy, the std are unknown");
    }
    for (int j = 0; j < m; ++j) {
        const bool angle =
            problem.model->params[static_cast<size_t>(problem.selected[static_cast<size_t>(j)])].kind ==
            ParamKind::Rotation;
        const double bound = angle ? problem.bound_angle : problem.bound_length;  // SI
        if (std::abs(out.x[j]) * problem.unit(j) >= kNearBound * bound) {
            out.at_bound.push_back(j);
            out.warnings.push_back(param_name(problem, j) + " ends at its bound (" +
                                   fmt("%.4g", bound / (angle ? kRadPerDeg : 1e-3)) + (angle ? " deg" : " mm") +
                                   "): the bound holds it, so its std is unreliable; widen --bound-length / "
                                   "--bound-angle, or check the model and the data");
        }
    }
    out.seconds = since(t0);
    return out;
}

bool FitResult::at_its_bound(const int j) const
{
    return std::find(at_bound.begin(), at_bound.end(), j) != at_bound.end();
}

}  // namespace rcal
