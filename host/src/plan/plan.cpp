#include "plan/plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/errors.hpp"

namespace rcal {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// The greedy start's ridge, relative to the mean diagonal of one candidate's
/// information: small enough not to steer the choice once M has full rank, large
/// enough to keep the first factors positive definite.
constexpr double kRidge = 1e-9;
/// Fedorov's exchange tries the swaps of every chosen pose with this many of the best
/// additions (the full K x N pairs cost a scan per chosen pose).
constexpr size_t kSwapCandidates = 64;
/// The lazy greedy re-evaluates at most this fraction of the candidates one by one in
/// a step before it rescans them all (a vectorised scan costs about as much as N / 2
/// single evaluations).
constexpr double kLazyBudget = 0.5;

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

// The problem whose residual rows at the nominal chain are the information rows: the
// configurations as poses measured exactly where the nominal chain puts the tool.
CalibrationProblem nominal_problem(const PlanModel& m, const std::vector<Eigen::VectorXd>& configurations)
{
    CalibrationProblem p;
    p.model = &m.model;
    p.selected = m.selected;
    p.delta0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.model.params.size()));
    p.sigma = m.sigma;
    p.eiv = m.eiv;
    const rcal_model_t chain = m.model.chain.compile(p.delta0);
    rcal_data_t data;
    rcal_data_init(&data, &chain);
    p.poses.resize(configurations.size());
    const int n = m.model.chain.joint_count();
    for (size_t k = 0; k < configurations.size(); ++k) {
        PoseMeasurement& pm = p.poses[k];
        for (int i = 0; i < n; ++i) {
            pm.q[i] = configurations[k][i];
        }
        if (rcal_compute_fk(&chain, &data, pm.q) != RCAL_OK) {
            throw ComputeError("plan: the forward kinematics fails at candidate " + std::to_string(k + 1));
        }
        pm.measured = data.world_T_tool;
    }
    return p;
}

// log det(I + S) (s > 0) or log det(I - S) (s < 0) of a small symmetric S; -inf when
// I - S is not positive definite.
double log_det_shift(const Small& S, const double s)
{
    Small T = s * S;
    T.diagonal().array() += 1.0;
    const Eigen::LLT<Small> llt(T);
    if (llt.info() != Eigen::Success) {
        return -kInf;
    }
    return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

// trace((I + s S)^-1 Q) for small symmetric S, Q; +inf when I + s S is not positive
// definite.
double trace_shift(const Small& S, const double s, const Small& Q)
{
    Small T = s * S;
    T.diagonal().array() += 1.0;
    const Eigen::LLT<Small> llt(T);
    if (llt.info() != Eigen::Success) {
        return kInf;
    }
    return llt.solve(Q).trace();
}

// The scores of score_all for every block of Gt columns of W, in fixed-size algebra
// (the scan's inner loop): D log det(I + W_k^T W_k); I (BW given) trace((I + W_k^T
// W_k)^-1 W_k^T BW_k).
template <int Gt>
void score_blocks(const Eigen::MatrixXd& W, const Eigen::MatrixXd* BW, Eigen::VectorXd& score)
{
    using Mat = Eigen::Matrix<double, Gt, Gt>;
    for (Eigen::Index k = 0; k < score.size(); ++k) {
        const auto Wk = W.middleCols<Gt>(Gt * k);
        // Coefficient-wise products: the general product's packing costs more than
        // these G x G x p ones.
        Mat S = Wk.transpose().lazyProduct(Wk);
        S.diagonal().array() += 1.0;
        const Eigen::LLT<Mat> llt(S);
        if (BW == nullptr) {
            score[k] = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
        } else {
            const Mat Q = Wk.transpose().lazyProduct(BW->middleCols<Gt>(Gt * k));
            score[k] = llt.solve(Q).trace();
        }
    }
}

// A bound of the lazy greedy: (gain, candidate), the larger gain on top, then the
// smaller index.
using Entry = std::pair<double, size_t>;
struct Lower {
    bool operator()(const Entry& a, const Entry& b) const
    {
        return a.first < b.first || (a.first == b.first && a.second > b.second);
    }
};

double max_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    return (a - b).cwiseAbs().maxCoeff();
}

// The selection state: the chosen blocks, M and its Cholesky factor.
class Design {
public:
    Design(const Eigen::MatrixXd& rows, const int G, const Eigen::MatrixXd& M) : rows_(rows), G_(G), M_(M), llt_(M) {}

    bool ok() const { return llt_.info() == Eigen::Success; }

    // The change each candidate would bring: D the gain in log det, I the drop in
    // trace(M^-1 A). W = L^-1 R (all candidates at once), S_c = W_c^T W_c.
    void score_all(const Criterion c, const Eigen::MatrixXd& A, Eigen::VectorXd& score) const
    {
        const Eigen::Index N = rows_.cols() / G_;
        // L^-1 explicitly (p^3 / 3), then one matrix product: far faster than a
        // triangular solve with N G right-hand sides.
        const Eigen::MatrixXd Linv = llt_.matrixL().solve(Eigen::MatrixXd::Identity(M_.rows(), M_.cols()));
        W_.noalias() = Linv.triangularView<Eigen::Lower>() * rows_;
        if (c == Criterion::I) {
            const Eigen::MatrixXd B = b_matrix(A);
            trace_ = B.trace();
            BW_.noalias() = B * W_;
        }
        score.resize(N);
        const Eigen::MatrixXd* BW = c == Criterion::I ? &BW_ : nullptr;
        switch (G_) {
        case 3: score_blocks<3>(W_, BW, score); break;
        case 5: score_blocks<5>(W_, BW, score); break;
        default: score_blocks<6>(W_, BW, score); break;
        }
    }

    // The change of swapping chosen block i for candidate j (Fedorov's exchange), from
    // the last score_all: M' = M + B S B^T with B = [J_j^T J_i^T], S = diag(I, -I), so
    // with W = L^-1 B and X = S + W^T W: D gains log det(S X) = log det(I + S W^T W); I
    // drops by trace(X^-1 W^T (L^-1 A L^-T) W) (Woodbury). -inf where M' would not be
    // positive definite.
    double swap_gain(const Criterion c, const size_t i, const size_t j) const
    {
        using Pair = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
        const Eigen::Index G = G_;
        const auto Wj = W_.middleCols(G * static_cast<Eigen::Index>(j), G);
        const auto Wi = W_.middleCols(G * static_cast<Eigen::Index>(i), G);
        Pair X(2 * G, 2 * G);  // S + W^T W = S T with T = I + S W^T W, det S = (-1)^G
        X.topLeftCorner(G, G).noalias() = Wj.transpose().lazyProduct(Wj);
        X.topRightCorner(G, G).noalias() = Wj.transpose().lazyProduct(Wi);
        X.bottomLeftCorner(G, G) = X.topRightCorner(G, G).transpose();
        X.bottomRightCorner(G, G).noalias() = Wi.transpose().lazyProduct(Wi);
        X.topLeftCorner(G, G).diagonal().array() += 1.0;
        X.bottomRightCorner(G, G).diagonal().array() -= 1.0;
        const Eigen::PartialPivLU<Pair> lu(X);
        const double det = (G % 2 == 0 ? 1.0 : -1.0) * lu.determinant();  // det T
        if (!(det > 0.0)) {
            return -kInf;
        }
        if (c == Criterion::D) {
            return std::log(det);
        }
        const auto Bj = BW_.middleCols(G * static_cast<Eigen::Index>(j), G);
        const auto Bi = BW_.middleCols(G * static_cast<Eigen::Index>(i), G);
        Pair Q(2 * G, 2 * G);
        Q.topLeftCorner(G, G).noalias() = Wj.transpose().lazyProduct(Bj);
        Q.topRightCorner(G, G).noalias() = Wj.transpose().lazyProduct(Bi);
        Q.bottomLeftCorner(G, G).noalias() = Wi.transpose().lazyProduct(Bj);
        Q.bottomRightCorner(G, G).noalias() = Wi.transpose().lazyProduct(Bi);
        return lu.solve(Q).trace();
    }

    // trace(M^-1 A) at the last score_all with criterion I.
    double i_value() const { return trace_; }

    // log det(I + W_k^T W_k): the D gain of adding block k.
    double gain(const size_t k) const
    {
        Wk_ = rows_.middleCols(G_ * static_cast<Eigen::Index>(k), G_);
        llt_.matrixL().solveInPlace(Wk_);
        const Small S = Wk_.transpose().lazyProduct(Wk_);
        return log_det_shift(S, 1.0);
    }

    // The loss of removing block k (chosen): D the drop in log det, I the rise of the
    // trace; +inf when removing it makes M singular.
    double removal_loss(const Criterion c, const Eigen::MatrixXd& B, const size_t k) const
    {
        Eigen::MatrixXd Wk = rows_.middleCols(G_ * static_cast<Eigen::Index>(k), G_);
        llt_.matrixL().solveInPlace(Wk);
        const Small S = Wk.transpose() * Wk;
        if (c == Criterion::D) {
            return -log_det_shift(S, -1.0);
        }
        const Small Q = Wk.transpose() * (B * Wk);
        return trace_shift(S, -1.0, Q);
    }

    // L^-1 A L^-T, with which the I criterion's changes are G x G products.
    Eigen::MatrixXd b_matrix(const Eigen::MatrixXd& A) const
    {
        Eigen::MatrixXd B = A;
        llt_.matrixL().solveInPlace(B);
        Eigen::MatrixXd Bt = B.transpose();
        llt_.matrixL().solveInPlace(Bt);
        return Bt;
    }

    // Rank-one updates of the factor with the G rows of block k (sign +1 adds, -1
    // removes); a removal that fails refactors M itself.
    void update(const size_t k, const double sign)
    {
        const auto R = rows_.middleCols(G_ * static_cast<Eigen::Index>(k), G_);
        M_.noalias() += sign * R * R.transpose();
        bool fine = true;
        for (int g = 0; g < G_ && fine; ++g) {
            llt_.rankUpdate(R.col(g), sign);
            fine = llt_.info() == Eigen::Success;
        }
        if (!fine || sign < 0) {
            // Downdates lose accuracy where a pose carried much of the information:
            // refactor (p^3 / 3 flops, small beside a scan).
            llt_.compute(M_);
        }
    }

    const Eigen::MatrixXd& M() const { return M_; }

private:
    const Eigen::MatrixXd& rows_;
    int G_;
    Eigen::MatrixXd M_;
    Eigen::LLT<Eigen::MatrixXd> llt_;
    mutable Eigen::MatrixXd W_;
    mutable Eigen::MatrixXd BW_;
    mutable Eigen::MatrixXd Wk_;  // gain()'s
    mutable double trace_ = 0.0;
};

}  // namespace

Criterion parse_criterion(const std::string& text)
{
    if (text == "D" || text == "d") {
        return Criterion::D;
    }
    if (text == "I" || text == "i") {
        return Criterion::I;
    }
    throw UsageError("--criterion must be D or I, not '" + text + "'");
}

const char* criterion_name(const Criterion c) { return c == Criterion::D ? "D" : "I"; }

Eigen::MatrixXd information_rows(const PlanModel& m, const std::vector<Eigen::VectorXd>& configurations)
{
    const CalibrationProblem p = nominal_problem(m, configurations);
    PoseResiduals residuals(p);
    const int G = m.G();
    const int n = p.joints();
    const Eigen::Index np = m.parameters();
    const Eigen::VectorXd x = Eigen::VectorXd::Zero(np);
    if (!residuals.prepare(x.data())) {
        throw ComputeError("plan: the nominal chain does not compile");
    }
    Eigen::MatrixXd out(np, G * static_cast<Eigen::Index>(configurations.size()));
    std::vector<double> J(static_cast<size_t>(G * np));
    double r[6];
    for (size_t k = 0; k < configurations.size(); ++k) {
        double z[RCAL_MAX_JOINTS] = {};
        (void)n;
        if (!reduced_pose(residuals, k, z, r, J.data())) {
            throw ComputeError("plan: the forward kinematics fails at candidate " + std::to_string(k + 1));
        }
        for (int g = 0; g < G; ++g) {
            for (Eigen::Index j = 0; j < np; ++j) {
                out(j, G * static_cast<Eigen::Index>(k) + g) = J[static_cast<size_t>(g * np + j)];
            }
        }
    }
    return out;
}

Eigen::MatrixXd position_rows(const PlanModel& m, const std::vector<Eigen::VectorXd>& configurations)
{
    const CalibrationProblem p = nominal_problem(m, configurations);
    PoseResiduals residuals(p);
    const int G = m.G();
    const Eigen::Index np = m.parameters();
    const Eigen::VectorXd x = Eigen::VectorXd::Zero(np);
    if (!residuals.prepare(x.data())) {
        throw ComputeError("plan: the nominal chain does not compile");
    }
    Eigen::MatrixXd out(3 * static_cast<Eigen::Index>(configurations.size()), np);
    std::vector<double> J(static_cast<size_t>(G * np));
    double r[6];
    for (size_t k = 0; k < configurations.size(); ++k) {
        if (!residuals.evaluate(k, nullptr, r, J.data(), nullptr)) {
            throw ComputeError("plan: the forward kinematics fails at validation configuration " +
                               std::to_string(k + 1));
        }
        // The residual is (measured - predicted) / sigma_position: the tool point moves
        // by -sigma_position J per unit of x.
        for (int i = 0; i < 3; ++i) {
            for (Eigen::Index j = 0; j < np; ++j) {
                out(3 * static_cast<Eigen::Index>(k) + i, j) = -m.sigma.position * J[static_cast<size_t>(i * np + j)];
            }
        }
    }
    return out;
}

std::vector<Eigen::Vector3d> tool_points(const Robot& robot, const std::vector<Eigen::VectorXd>& configurations)
{
    const rcal_model_t chain = nominal_chain(robot).compile();
    rcal_data_t data;
    rcal_data_init(&data, &chain);
    std::vector<Eigen::Vector3d> out;
    out.reserve(configurations.size());
    for (const Eigen::VectorXd& q : configurations) {
        rcal_real_t qa[RCAL_MAX_JOINTS] = {};
        for (Eigen::Index i = 0; i < q.size(); ++i) {
            qa[i] = q[i];
        }
        if (rcal_compute_fk(&chain, &data, qa) != RCAL_OK) {
            throw ComputeError("plan: the forward kinematics fails");
        }
        out.emplace_back(data.world_T_tool.p[0], data.world_T_tool.p[1], data.world_T_tool.p[2]);
    }
    return out;
}

Eigen::MatrixXd information_of(const Eigen::MatrixXd& rows, const int G, const std::vector<size_t>& blocks,
                               const Eigen::MatrixXd& M0)
{
    Eigen::MatrixXd M = M0;
    for (const size_t k : blocks) {
        const auto R = rows.middleCols(G * static_cast<Eigen::Index>(k), G);
        M.noalias() += R * R.transpose();
    }
    return M;
}

Selection select_poses(const Eigen::MatrixXd& rows, const int G, const Eigen::MatrixXd& M0, const Eigen::MatrixXd& A,
                       const SelectOptions& options, const std::vector<Eigen::VectorXd>& joints)
{
    const Eigen::Index p = rows.rows();
    const size_t N = static_cast<size_t>(rows.cols() / G);
    const size_t K = static_cast<size_t>(options.poses);
    if (K == 0 || K > N) {
        throw ComputeError("plan: " + std::to_string(K) + " poses from " + std::to_string(N) + " candidates");
    }
    // The ridge: a tiny prior on every parameter so the greedy start has a factor.
    const double scale = rows.squaredNorm() / static_cast<double>(N * static_cast<size_t>(p));
    Eigen::MatrixXd start = M0;
    start.diagonal().array() += kRidge * std::max(scale, 1e-300);
    Design design(rows, G, start);
    if (!design.ok()) {
        throw ComputeError("plan: the information of the existing poses is not positive semi-definite");
    }
    std::vector<bool> taken(N, false);
    std::vector<size_t> chosen;
    const bool spread = options.min_distance > 0.0;
    auto allowed = [&](const size_t c) {
        if (taken[c]) {
            return false;
        }
        if (spread) {
            for (const size_t s : chosen) {
                if (max_difference(joints[c], joints[s]) < options.min_distance) {
                    return false;
                }
            }
        }
        return true;
    };
    // Allowed in place of chosen[a].
    auto allowed_without = [&](const size_t c, const size_t a) {
        for (size_t s = 0; s < chosen.size(); ++s) {
            if (s != a && max_difference(joints[c], joints[chosen[s]]) < options.min_distance) {
                return false;
            }
        }
        return true;
    };
    Eigen::VectorXd score;
    auto best_allowed = [&](const Criterion c) {
        design.score_all(c, A, score);
        size_t best = N;
        for (size_t k = 0; k < N; ++k) {
            if (allowed(k) && (best == N || score[static_cast<Eigen::Index>(k)] > score[static_cast<Eigen::Index>(best)])) {
                best = k;
            }
        }
        return best;
    };

    // Greedy D-optimal: the start of both criteria (I needs a full-rank M to mean
    // anything). Lazy (Minoux): log det is submodular, so a candidate's gain only
    // shrinks as poses are added, and last step's gains bound this step's; the best
    // bound is re-evaluated (one G-column solve) until it stays on top. The same
    // choices as a full scan per step. While M is still rank-deficient (the first
    // p / G poses, from the ridge) each pose lowers most bounds a lot, and a step
    // would re-evaluate thousands of them one by one: past kLazyBudget of N
    // re-evaluations in a step, one vectorised scan refreshes them all instead.
    std::priority_queue<Entry, std::vector<Entry>, Lower> bounds;
    std::vector<size_t> fresh(N, 0);  // the pose count at which each bound was computed
    const auto rescan = [&]() {
        design.score_all(Criterion::D, A, score);
        std::vector<Entry> all;
        all.reserve(N);
        for (size_t k = 0; k < N; ++k) {
            if (allowed(k)) {
                all.emplace_back(score[static_cast<Eigen::Index>(k)], k);
                fresh[k] = chosen.size();
            }
        }
        bounds = std::priority_queue<Entry, std::vector<Entry>, Lower>(Lower(), std::move(all));
    };
    rescan();
    const size_t budget = std::max<size_t>(64, static_cast<size_t>(kLazyBudget * static_cast<double>(N)));
    while (chosen.size() < K) {
        size_t best = N;
        size_t evaluated = 0;
        while (!bounds.empty()) {
            const Entry top = bounds.top();
            bounds.pop();
            if (!allowed(top.second)) {
                continue;  // chosen, or too close to a chosen pose: for the rest of the greedy too
            }
            if (fresh[top.second] == chosen.size()) {
                best = top.second;
                break;
            }
            if (++evaluated > budget) {
                rescan();
                continue;
            }
            fresh[top.second] = chosen.size();
            bounds.push({design.gain(top.second), top.second});
        }
        if (best == N) {
            throw ComputeError("plan: only " + std::to_string(chosen.size()) + " of the " + std::to_string(N) +
                               " candidates keep the minimum joint distance from each other; " + std::to_string(K) +
                               " poses asked for (lower --min-joint-distance or --poses, or give more candidates)");
        }
        chosen.push_back(best);
        taken[best] = true;
        design.update(best, 1.0);
    }

    // Exchanges: add the best candidate, remove the cheapest pose (DETMAX, excursion 1).
    Selection out;
    out.converged = options.max_exchanges <= 0;
    for (int step = 0; step < options.max_exchanges; ++step) {
        const size_t add = best_allowed(options.criterion);
        if (add == N) {
            out.converged = true;
            break;
        }
        chosen.push_back(add);
        taken[add] = true;
        design.update(add, 1.0);
        const Eigen::MatrixXd B = options.criterion == Criterion::I ? design.b_matrix(A) : Eigen::MatrixXd();
        size_t worst = chosen.size() - 1;  // the one just added, unless another costs less
        double worst_loss = design.removal_loss(options.criterion, B, add);
        for (size_t i = 0; i + 1 < chosen.size(); ++i) {
            const double loss = design.removal_loss(options.criterion, B, chosen[i]);
            // Strictly less, with a margin against rounding: no cycling.
            if (loss < worst_loss - 1e-12 * (1.0 + std::abs(worst_loss))) {
                worst_loss = loss;
                worst = i;
            }
        }
        const size_t removed = chosen[worst];
        chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(worst));
        taken[removed] = false;
        design.update(removed, -1.0);
        if (removed == add) {
            out.converged = true;
            break;
        }
        ++out.exchanges;
    }
    // Fedorov's exchange on the best candidates: the swap (chosen i, candidate j) that
    // improves the criterion most, until none of the kSwapCandidates best additions
    // improves it.
    for (int step = out.exchanges; step < options.max_exchanges; ++step) {
        design.score_all(options.criterion, A, score);
        std::vector<size_t> top;
        for (size_t k = 0; k < N; ++k) {
            if (!taken[k]) {
                top.push_back(k);
            }
        }
        const size_t T = std::min(top.size(), kSwapCandidates);
        std::partial_sort(top.begin(), top.begin() + static_cast<std::ptrdiff_t>(T), top.end(),
                          [&](const size_t a, const size_t b) {
                              return score[static_cast<Eigen::Index>(a)] > score[static_cast<Eigen::Index>(b)];
                          });
        top.resize(T);
        const double scale_now = options.criterion == Criterion::D ? 1.0 : design.i_value();
        double best_gain = 1e-9 * scale_now;
        size_t best_i = K;
        size_t best_j = N;
        for (size_t a = 0; a < chosen.size(); ++a) {
            for (const size_t j : top) {
                if (spread && !allowed_without(j, a)) {
                    continue;
                }
                const double g = design.swap_gain(options.criterion, chosen[a], j);
                if (g > best_gain) {
                    best_gain = g;
                    best_i = a;
                    best_j = j;
                }
            }
        }
        if (best_j == N) {
            out.converged = true;
            break;
        }
        const size_t removed = chosen[best_i];
        design.update(best_j, 1.0);
        design.update(removed, -1.0);
        chosen[best_i] = best_j;
        taken[best_j] = true;
        taken[removed] = false;
        ++out.exchanges;
        out.converged = false;
    }
    out.chosen = chosen;
    return out;
}

DesignFigures design_figures(const PlanModel& pm, const Eigen::MatrixXd& M, const Eigen::MatrixXd& A, const int poses)
{
    DesignFigures f;
    const Eigen::Index p = M.rows();
    const Eigen::VectorXd d = M.diagonal();
    f.param_std = Eigen::VectorXd::Constant(p, kInf);
    f.condition = kInf;
    f.log_det = -kInf;
    f.i_value = kInf;
    if ((d.array() <= 0.0).any()) {
        f.singular = true;
        return f;
    }
    // The correlation form: the information of the unit-column Jacobian.
    const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd C = s.asDiagonal() * M * s.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C, Eigen::EigenvaluesOnly);
    const Eigen::VectorXd ev = eig.eigenvalues();
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    if (llt.info() != Eigen::Success || !(ev[0] > 1e-14 * ev[p - 1])) {
        f.singular = true;
        return f;
    }
    f.condition = std::sqrt(ev[p - 1] / ev[0]);
    f.o1 = std::exp(0.5 * ev.array().log().mean()) / std::sqrt(static_cast<double>(std::max(poses, 1)));
    f.log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    f.covariance = llt.solve(Eigen::MatrixXd::Identity(p, p));
    f.i_value = (f.covariance * A).trace();
    CalibrationProblem units;
    units.model = &pm.model;
    units.selected = pm.selected;
    for (Eigen::Index j = 0; j < p; ++j) {
        f.param_std[j] = std::sqrt(f.covariance(j, j)) * units.unit(static_cast<int>(j));
    }
    return f;
}

std::vector<size_t> short_tour(const std::vector<Eigen::VectorXd>& points)
{
    const size_t n = points.size();
    std::vector<size_t> tour;
    if (n == 0) {
        return tour;
    }
    auto dist = [&](const size_t a, const size_t b) { return (points[a] - points[b]).norm(); };
    std::vector<bool> used(n, false);
    tour.push_back(0);
    used[0] = true;
    while (tour.size() < n) {
        const size_t last = tour.back();
        size_t best = n;
        for (size_t k = 0; k < n; ++k) {
            if (!used[k] && (best == n || dist(last, k) < dist(last, best))) {
                best = k;
            }
        }
        tour.push_back(best);
        used[best] = true;
    }
    // 2-opt on the open path: reverse tour[i..j] when that shortens it; bounded passes.
    for (int pass = 0; pass < 100; ++pass) {
        bool improved = false;
        for (size_t i = 1; i + 1 < n; ++i) {
            for (size_t j = i + 1; j < n; ++j) {
                const double before = dist(tour[i - 1], tour[i]) + (j + 1 < n ? dist(tour[j], tour[j + 1]) : 0.0);
                const double after = dist(tour[i - 1], tour[j]) + (j + 1 < n ? dist(tour[i], tour[j + 1]) : 0.0);
                if (after < before - 1e-12) {
                    std::reverse(tour.begin() + static_cast<std::ptrdiff_t>(i),
                                 tour.begin() + static_cast<std::ptrdiff_t>(j) + 1);
                    improved = true;
                }
            }
        }
        if (!improved) {
            break;
        }
    }
    return tour;
}

}  // namespace rcal
