#include "fit/least_squares.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "util/parallel.hpp"

namespace rcal {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Blocks per chunk of work. Each chunk keeps its own partial sums, merged in chunk
// order, so the result is bit-for-bit the same whatever the thread count.
constexpr size_t kChunkBlocks = 256;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool fail(std::string* why, const std::string& what)
{
    if (why != nullptr) {
        *why = what;
    }
    return false;
}

bool has_prior(const LeastSquaresSpec& s, const Eigen::Index v)
{
    return s.prior_sigma.size() > 0 && std::isfinite(s.prior_sigma[v]);
}

}  // namespace

LeastSquaresSpec::LeastSquaresSpec(const int global_count_)
    : global_count(global_count_), variable_count(global_count_), residual_begin{0}, global_begin{0},
      local_begin{global_count_}, start(Eigen::VectorXd::Zero(global_count_)),
      lower(Eigen::VectorXd::Constant(global_count_, -kInf)), upper(Eigen::VectorXd::Constant(global_count_, kInf))
{
}

int LeastSquaresSpec::add_block(const int rows, const std::vector<int>& block_globals, const int locals)
{
    const int first = variable_count;
    residual_begin.push_back(residual_begin.back() + rows);
    globals.insert(globals.end(), block_globals.begin(), block_globals.end());
    global_begin.push_back(static_cast<int>(globals.size()));
    variable_count += locals;
    local_begin.push_back(variable_count);
    start.conservativeResize(variable_count);
    lower.conservativeResize(variable_count);
    upper.conservativeResize(variable_count);
    start.tail(locals).setZero();
    lower.tail(locals).setConstant(-kInf);
    upper.tail(locals).setConstant(kInf);
    if (prior_sigma.size() > 0) {
        prior_mean.conservativeResize(variable_count);
        prior_sigma.conservativeResize(variable_count);
        prior_mean.tail(locals).setZero();
        prior_sigma.tail(locals).setConstant(kInf);
    }
    return first;
}

void LeastSquaresSpec::set_prior(const int v, const double mean, const double sigma)
{
    if (prior_sigma.size() != variable_count) {
        prior_mean = Eigen::VectorXd::Zero(variable_count);
        prior_sigma = Eigen::VectorXd::Constant(variable_count, kInf);
    }
    prior_mean[v] = mean;
    prior_sigma[v] = sigma;
}

bool LeastSquaresSpec::validate(std::string* why) const
{
    if (global_count < 0 || variable_count < global_count) {
        return fail(why, "variable counts are negative or fewer than the globals");
    }
    if (variable_count == 0) {
        return fail(why, "the problem has no variables");
    }
    const size_t B = residual_begin.size() - 1;
    if (residual_begin.empty() || global_begin.size() != B + 1 || local_begin.size() != B + 1 ||
        residual_begin[0] != 0 || global_begin[0] != 0 || local_begin[0] != global_count ||
        local_begin[B] != variable_count || static_cast<size_t>(global_begin[B]) != globals.size()) {
        return fail(why, "block tables are inconsistent (sizes or first/last entries)");
    }
    for (size_t b = 0; b < B; ++b) {
        if (block_rows(b) < 1 || block_global_count(b) < 0 || block_local_count(b) < 0 || block_width(b) < 1) {
            return fail(why, "block " + std::to_string(b) + " has no rows, no columns, or negative counts");
        }
        const int* g = block_globals(b);
        for (int j = 0; j < block_global_count(b); ++j) {
            if (g[j] < 0 || g[j] >= global_count || (j > 0 && g[j] <= g[j - 1])) {
                return fail(why, "block " + std::to_string(b) + ": globals out of range or not increasing");
            }
        }
    }
    const Eigen::Index n = variable_count;
    if (start.size() != n || lower.size() != n || upper.size() != n) {
        return fail(why, "start, lower and upper need " + std::to_string(n) + " entries each");
    }
    for (Eigen::Index v = 0; v < n; ++v) {
        if (!std::isfinite(start[v]) || std::isnan(lower[v]) || std::isnan(upper[v]) || lower[v] > upper[v]) {
            return fail(why, "variable " + std::to_string(v) + ": start not finite, or bounds NaN or crossed");
        }
    }
    if (prior_sigma.size() != 0 || prior_mean.size() != 0) {
        if (prior_sigma.size() != n || prior_mean.size() != n) {
            return fail(why, "prior_mean and prior_sigma need " + std::to_string(n) + " entries each");
        }
        for (Eigen::Index v = 0; v < n; ++v) {
            if (!(prior_sigma[v] > 0.0) || (std::isfinite(prior_sigma[v]) && !std::isfinite(prior_mean[v]))) {
                return fail(why, "variable " + std::to_string(v) + ": prior sigma must be > 0 with a finite mean");
            }
        }
    }
    return true;
}

// Per-thread scratch: one block's residuals and Jacobian, the products of a block,
// and the chunk's stacked global rows with their global x global sums.
struct GaussNewton::Chunk {
    Eigen::VectorXd r;
    RowMajor J;
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    RowMajor stack;             ///< rows of J over every global (zeros elsewhere), stacked over the chunk's blocks (row-major: a block's rows copy in whole)
    Eigen::VectorXd stack_r;    ///< their residuals
    Eigen::MatrixXd gg;         ///< global x global sums of the chunk (lower triangle)
    Eigen::VectorXd gg_grad;    ///< global gradient sums of the chunk
};

GaussNewton::GaussNewton(const LeastSquaresProblem& problem, const int threads) : problem_(problem)
{
    const LeastSquaresSpec& s = problem.spec();
    threads_ = thread_count(threads);
    const size_t B = s.block_count();
    chunk_count_ = (B + kChunkBlocks - 1) / kChunkBlocks;
    has_prior_ = s.prior_sigma.size() > 0;
    // Stack the chunk's rows over all globals when blocks see most of them (every
    // pose sees every parameter in a calibration); few globals per block of many are
    // cheaper block by block.
    stacked_ = s.global_count > 0;
    for (size_t b = 0; b < B && stacked_; ++b) {
        stacked_ = 2 * s.block_global_count(b) >= s.global_count;
    }

    const auto N = static_cast<size_t>(s.global_count);
    std::vector<char> coupled(N * N, 0);
    const int* prev = nullptr;
    int prev_k = -1;
    for (size_t b = 0; b < B; ++b) {
        max_rows_ = std::max(max_rows_, s.block_rows(b));
        max_width_ = std::max(max_width_, s.block_width(b));
        const int* g = s.block_globals(b);
        const int k = s.block_global_count(b);
        // Consecutive blocks usually share their global list (every pose sees every
        // parameter): mark its pairs once.
        if (prev != nullptr && k == prev_k && std::equal(g, g + k, prev)) {
            continue;
        }
        for (int a = 0; a < k; ++a) {
            for (int c = 0; c <= a; ++c) {
                coupled[static_cast<size_t>(g[a]) * N + static_cast<size_t>(g[c])] = 1;
            }
        }
        prev = g;
        prev_k = k;
    }
    for (size_t v = 0; v < N; ++v) {
        if (has_prior(s, static_cast<Eigen::Index>(v))) {
            coupled[v * N + v] = 1;
        }
    }
    gg_index_.assign(N * N, -1);
    for (size_t i = 0; i < N; ++i) {
        for (size_t j = 0; j <= i; ++j) {
            if (coupled[i * N + j] != 0) {
                gg_index_[i * N + j] = static_cast<int>(gg_entries_.size());
                gg_entries_.emplace_back(static_cast<int>(i), static_cast<int>(j));
            }
        }
    }
    size_t nnz = gg_entries_.size();
    block_offset_.resize(B + 1);
    for (size_t b = 0; b < B; ++b) {
        block_offset_[b] = nnz;
        const auto k = static_cast<size_t>(s.block_global_count(b));
        const auto L = static_cast<size_t>(s.block_local_count(b));
        nnz += L * k + L * (L + 1) / 2;
    }
    block_offset_[B] = nnz;
    if (nnz >= static_cast<size_t>(std::numeric_limits<int>::max())) {
        throw std::length_error("the Gauss-Newton Hessian has " + std::to_string(nnz) +
                                " entries, more than a sparse solver's 32-bit index allows");
    }
    hessian_nnz_ = nnz;
}

void GaussNewton::hessian_structure(int* rows, int* cols) const
{
    const LeastSquaresSpec& s = problem_.spec();
    size_t e = 0;
    for (const auto& rc : gg_entries_) {
        rows[e] = rc.first;
        cols[e] = rc.second;
        ++e;
    }
    for (size_t b = 0; b < s.block_count(); ++b) {
        const int* g = s.block_globals(b);
        const int k = s.block_global_count(b);
        const int L = s.block_local_count(b);
        const int l0 = s.local_begin[b];
        for (int i = 0; i < L; ++i) {
            for (int j = 0; j < k; ++j) {
                rows[e] = l0 + i;
                cols[e] = g[j];
                ++e;
            }
        }
        for (int i = 0; i < L; ++i) {
            for (int j = 0; j <= i; ++j) {
                rows[e] = l0 + i;
                cols[e] = l0 + j;
                ++e;
            }
        }
    }
}

Eigen::MatrixXd GaussNewton::dense_hessian(const double* hessian_values) const
{
    std::vector<int> rows(hessian_nnz_);
    std::vector<int> cols(hessian_nnz_);
    hessian_structure(rows.data(), cols.data());
    const int n = problem_.spec().variable_count;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    for (size_t e = 0; e < hessian_nnz_; ++e) {
        H(rows[e], cols[e]) = hessian_values[e];
        H(cols[e], rows[e]) = hessian_values[e];
    }
    return H;
}

template <typename Fn>
void GaussNewton::for_each_chunk(Fn&& fn) const
{
    // One scratch per worker, sized on its first chunk.
    std::vector<Chunk> scratch(static_cast<size_t>(worker_count(chunk_count_, threads_)));
    parallel_for(chunk_count_, threads_, [&](const size_t c, const int w) {
        Chunk& mine = scratch[static_cast<size_t>(w)];
        if (mine.r.size() == 0) {
            mine.r.resize(max_rows_);
            mine.J.resize(max_rows_, max_width_);
            mine.H.resize(max_width_, max_width_);
            mine.g.resize(max_width_);
            if (stacked_) {
                mine.stack.resize(static_cast<Eigen::Index>(kChunkBlocks) * max_rows_, problem_.spec().global_count);
                mine.stack_r.resize(mine.stack.rows());
            }
            mine.gg.resize(problem_.spec().global_count, problem_.spec().global_count);
            mine.gg_grad.resize(problem_.spec().global_count);
        }
        fn(c, mine);
    });
}

bool GaussNewton::cost(const double* x, double* cost) const
{
    const LeastSquaresSpec& s = problem_.spec();
    const size_t B = s.block_count();
    if (!problem_.prepare(x)) {
        return false;
    }
    std::vector<double> partial(chunk_count_, 0.0);
    std::atomic<bool> ok{true};
    for_each_chunk([&](const size_t c, Chunk& w) {
        double sum = 0.0;
        for (size_t b = c * kChunkBlocks; b < std::min(B, (c + 1) * kChunkBlocks) && ok; ++b) {
            if (!problem_.evaluate_block(b, x, w.r.data(), nullptr)) {
                ok = false;
                return;
            }
            sum += w.r.head(s.block_rows(b)).squaredNorm();
        }
        partial[c] = sum;
    });
    if (!ok) {
        return false;
    }
    double total = 0.0;
    for (const double p : partial) {
        total += p;
    }
    if (has_prior_) {
        for (Eigen::Index v = 0; v < s.variable_count; ++v) {
            if (has_prior(s, v)) {
                const double rp = (x[v] - s.prior_mean[v]) / s.prior_sigma[v];
                total += rp * rp;
            }
        }
    }
    *cost = 0.5 * total;
    return std::isfinite(*cost);
}

bool GaussNewton::dense_jacobian(const double* x, double* residuals, double* jacobian) const
{
    const LeastSquaresSpec& s = problem_.spec();
    if (s.variable_count != s.global_count) {
        throw std::logic_error("dense_jacobian: the problem has local variables");
    }
    const size_t B = s.block_count();
    const int n = s.global_count;
    if (!problem_.prepare(x)) {
        return false;
    }
    std::atomic<bool> ok{true};
    for_each_chunk([&](const size_t c, Chunk& w) {
        for (size_t b = c * kChunkBlocks; b < std::min(B, (c + 1) * kChunkBlocks) && ok; ++b) {
            const int rows = s.block_rows(b);
            const int k = s.block_global_count(b);
            const auto row0 = static_cast<Eigen::Index>(s.residual_begin[b]);
            double* out = jacobian + row0 * n;
            // A block over every global writes its rows in place; others scatter.
            double* J = k == n ? out : w.J.data();
            if (!problem_.evaluate_block(b, x, residuals + row0, J)) {
                ok = false;
                return;
            }
            if (k != n) {
                Eigen::Map<RowMajor> dst(out, rows, n);
                dst.setZero();
                const Eigen::Map<const RowMajor> src(J, rows, k);
                const int* gl = s.block_globals(b);
                for (int a = 0; a < k; ++a) {
                    dst.col(gl[a]) = src.col(a);
                }
            }
        }
    });
    return ok;
}

bool GaussNewton::linearize(const double* x, double* cost, double* gradient, double* hessian_values) const
{
    const LeastSquaresSpec& s = problem_.spec();
    const size_t B = s.block_count();
    const auto N = static_cast<size_t>(s.global_count);
    const size_t ngg = gg_entries_.size();
    if (!problem_.prepare(x)) {
        return false;
    }
    std::vector<double> partial_cost(chunk_count_, 0.0);
    std::vector<double> partial_grad(chunk_count_ * N, 0.0);
    std::vector<double> partial_gg(chunk_count_ * ngg, 0.0);
    std::atomic<bool> ok{true};
    for_each_chunk([&](const size_t c, Chunk& w) {
        double sum = 0.0;
        w.gg.triangularView<Eigen::Lower>().setZero();
        w.gg_grad.setZero();
        Eigen::Index stacked_rows = 0;
        for (size_t b = c * kChunkBlocks; b < std::min(B, (c + 1) * kChunkBlocks) && ok; ++b) {
            const int m = s.block_rows(b);
            const int k = s.block_global_count(b);
            const int L = s.block_local_count(b);
            const int width = k + L;
            double* Jdata = w.J.data();
            if (!problem_.evaluate_block(b, x, w.r.data(), Jdata)) {
                ok = false;
                return;
            }
            const Eigen::Map<const RowMajor> J(Jdata, m, width);
            const auto r = w.r.head(m);
            sum += r.squaredNorm();
            const int* gl = s.block_globals(b);
            const auto Jg = J.leftCols(k);
            const auto Jl = J.rightCols(L);
            if (stacked_) {
                // The global x global part of many blocks is one large product, done
                // once per chunk (a blocked, vectorised rank update) instead of one
                // small product per block.
                auto rows = w.stack.middleRows(stacked_rows, m);
                if (k == s.global_count) {
                    rows = Jg;  // every global, so in order: one block copy
                } else {
                    rows.setZero();
                    for (int a = 0; a < k; ++a) {
                        rows.col(gl[a]) = Jg.col(a);
                    }
                }
                w.stack_r.segment(stacked_rows, m) = r;
                stacked_rows += m;
            } else {
                auto H = w.H.topLeftCorner(k, k);
                H.triangularView<Eigen::Lower>().setZero();
                H.selfadjointView<Eigen::Lower>().rankUpdate(Jg.transpose());
                auto gk = w.g.head(k);
                gk.noalias() = Jg.transpose() * r;
                for (int a = 0; a < k; ++a) {
                    w.gg_grad[gl[a]] += gk[a];
                    for (int cc = 0; cc <= a; ++cc) {
                        w.gg(gl[a], gl[cc]) += H(a, cc);
                    }
                }
            }
            if (L == 0) {
                continue;
            }
            // Locals belong to this block alone: their strip and triangle go straight
            // to the output.
            auto lg = w.H.topLeftCorner(L, k);
            lg.noalias() = Jl.transpose() * Jg;
            auto ll = w.H.block(0, k, L, L);
            ll.triangularView<Eigen::Lower>().setZero();
            ll.selfadjointView<Eigen::Lower>().rankUpdate(Jl.transpose());
            auto gl_local = w.g.head(L);
            gl_local.noalias() = Jl.transpose() * r;
            const int l0 = s.local_begin[b];
            double* hv = hessian_values + block_offset_[b];
            for (int i = 0; i < L; ++i) {
                for (int j = 0; j < k; ++j) {
                    *hv++ = lg(i, j);
                }
            }
            for (int i = 0; i < L; ++i) {
                double gi = gl_local[i];
                for (int j = 0; j <= i; ++j) {
                    *hv++ = ll(i, j);
                }
                const int v = l0 + i;
                if (has_prior(s, v)) {
                    const double inv = 1.0 / s.prior_sigma[v];
                    const double rp = (x[v] - s.prior_mean[v]) * inv;
                    sum += rp * rp;
                    gi += rp * inv;
                    *(hv - 1) += inv * inv;
                }
                gradient[v] = gi;
            }
        }
        if (stacked_rows > 0) {
            const auto S = w.stack.topRows(stacked_rows);
            w.gg.selfadjointView<Eigen::Lower>().rankUpdate(S.transpose());
            w.gg_grad.noalias() += S.transpose() * w.stack_r.head(stacked_rows);
        }
        partial_cost[c] = sum;
        double* pg = partial_grad.data() + c * N;
        double* pgg = partial_gg.data() + c * ngg;
        for (size_t v = 0; v < N; ++v) {
            pg[v] = w.gg_grad[static_cast<Eigen::Index>(v)];
        }
        for (size_t e = 0; e < ngg; ++e) {
            pgg[e] = w.gg(gg_entries_[e].first, gg_entries_[e].second);
        }
    });
    if (!ok) {
        return false;
    }
    double total = 0.0;
    for (size_t c = 0; c < chunk_count_; ++c) {
        total += partial_cost[c];
    }
    for (size_t v = 0; v < N; ++v) {
        double gv = 0.0;
        for (size_t c = 0; c < chunk_count_; ++c) {
            gv += partial_grad[c * N + v];
        }
        gradient[v] = gv;
    }
    for (size_t e = 0; e < ngg; ++e) {
        double hv = 0.0;
        for (size_t c = 0; c < chunk_count_; ++c) {
            hv += partial_gg[c * ngg + e];
        }
        hessian_values[e] = hv;
    }
    for (size_t v = 0; v < N; ++v) {
        const auto vi = static_cast<Eigen::Index>(v);
        if (has_prior(s, vi)) {
            const double inv = 1.0 / s.prior_sigma[vi];
            const double rp = (x[v] - s.prior_mean[vi]) * inv;
            total += rp * rp;
            gradient[v] += rp * inv;
            hessian_values[gg_index_[v * N + v]] += inv * inv;
        }
    }
    *cost = 0.5 * total;
    return std::isfinite(*cost);
}

bool GaussNewton::jacobian_triplets(const double* x, Eigen::VectorXd& residuals, std::vector<int>& rows,
                                    std::vector<int>& cols, std::vector<double>& values) const
{
    const LeastSquaresSpec& s = problem_.spec();
    if (!problem_.prepare(x)) {
        return false;
    }
    size_t nnz = 0;
    int priors = 0;
    for (size_t b = 0; b < s.block_count(); ++b) {
        nnz += static_cast<size_t>(s.block_rows(b)) * static_cast<size_t>(s.block_width(b));
    }
    for (Eigen::Index v = 0; v < s.variable_count; ++v) {
        priors += has_prior(s, v) ? 1 : 0;
    }
    residuals.resize(s.residual_count() + priors);
    rows.resize(nnz + static_cast<size_t>(priors));
    cols.resize(rows.size());
    values.resize(rows.size());
    Eigen::VectorXd r(max_rows_);
    RowMajor J(max_rows_, max_width_);
    size_t e = 0;
    for (size_t b = 0; b < s.block_count(); ++b) {
        if (!problem_.evaluate_block(b, x, r.data(), J.data())) {
            return false;
        }
        const int m = s.block_rows(b);
        const int k = s.block_global_count(b);
        const int width = s.block_width(b);
        const int r0 = s.residual_begin[b];
        const Eigen::Map<const RowMajor> Jb(J.data(), m, width);
        for (int i = 0; i < m; ++i) {
            residuals[r0 + i] = r[i];
            for (int j = 0; j < width; ++j) {
                rows[e] = r0 + i;
                cols[e] = j < k ? s.block_globals(b)[j] : s.local_begin[b] + (j - k);
                values[e] = Jb(i, j);
                ++e;
            }
        }
    }
    int row = s.residual_count();
    for (Eigen::Index v = 0; v < s.variable_count; ++v) {
        if (has_prior(s, v)) {
            residuals[row] = (x[v] - s.prior_mean[v]) / s.prior_sigma[v];
            rows[e] = row;
            cols[e] = static_cast<int>(v);
            values[e] = 1.0 / s.prior_sigma[v];
            ++e;
            ++row;
        }
    }
    return residuals.allFinite();
}

}  // namespace rcal
