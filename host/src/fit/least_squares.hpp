// Sparse nonlinear least squares, the form every rcal estimator minimises:
//
//   min_x  0.5 |r(x)|^2 + 0.5 sum_v ((x_v - prior_mean_v) / prior_sigma_v)^2,  lower <= x <= upper
//
// The description (LeastSquaresSpec + a LeastSquaresProblem's residual function) is
// separate from any solver; GaussNewton turns it into the cost, the exact gradient
// J^T r and the Gauss-Newton Hessian J^T J in sparse lower-triangular triplets, which
// is what ipopt_adapter hands to Ipopt.
//
// Structure: the residuals come in blocks (one per measured pose in a calibration).
// Block b depends densely on a few *global* variables (the parameter errors, shared by
// all blocks) and on its own *local* variables (e.g. the pose's joint corrections with
// errors in variables), which no other block sees. That is the arrowhead structure of
// errors-in-variables problems: J^T J is a dense global x global corner, plus per
// block a local x global strip and a local x local triangle. Assembly is O(nnz) in
// time, linear in blocks in memory, and runs on several threads (the blocks are
// evaluated concurrently); the result does not depend on the thread count.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace rcal {

/// The layout, bounds, start point and prior of a block least-squares problem.
/// Variables [0, global_count) are globals; the locals follow, block by block, each
/// block owning a contiguous range of them.
struct LeastSquaresSpec {
    /// A problem with global_count globals (start 0, unbounded) and no blocks yet.
    explicit LeastSquaresSpec(int global_count = 0);

    int global_count = 0;
    int variable_count = 0;            ///< globals + every block's locals
    std::vector<int> residual_begin;   ///< block b's residual rows are [residual_begin[b], residual_begin[b+1])
    std::vector<int> global_begin;     ///< its globals are globals[global_begin[b] .. global_begin[b+1])
    std::vector<int> globals;          ///< global indices per block, strictly increasing within a block
    std::vector<int> local_begin;      ///< its locals are variables [local_begin[b], local_begin[b+1])
    Eigen::VectorXd start;             ///< start point, variable_count entries
    Eigen::VectorXd lower;             ///< lower bounds (-infinity for none)
    Eigen::VectorXd upper;             ///< upper bounds (+infinity for none)
    /// Optional diagonal prior: empty, or variable_count entries each; a variable with
    /// prior_sigma +infinity has no prior term.
    Eigen::VectorXd prior_mean;
    Eigen::VectorXd prior_sigma;

    size_t block_count() const { return residual_begin.size() - 1; }
    /// Rows of r(x), without the prior rows.
    int residual_count() const { return residual_begin.back(); }
    int block_rows(size_t b) const { return residual_begin[b + 1] - residual_begin[b]; }
    int block_global_count(size_t b) const { return global_begin[b + 1] - global_begin[b]; }
    int block_local_count(size_t b) const { return local_begin[b + 1] - local_begin[b]; }
    const int* block_globals(size_t b) const { return globals.data() + global_begin[b]; }
    /// Columns of block b's dense Jacobian: its globals, then its locals.
    int block_width(size_t b) const { return block_global_count(b) + block_local_count(b); }

    /// Appends a block of `rows` residuals depending on block_globals (strictly
    /// increasing, each in [0, global_count)) and on `locals` new local variables
    /// (start 0, unbounded). Returns the index of its first local variable.
    /// Cannot fail by contract (validate() checks the result).
    int add_block(int rows, const std::vector<int>& block_globals, int locals = 0);

    /// Gives variable v the prior term ((x_v - mean) / sigma)^2 / 2; sigma > 0.
    void set_prior(int v, double mean, double sigma);

    /// Checks sizes, index ranges and ordering, bounds (lower <= upper, no NaN), a
    /// finite start, priors with sigma > 0. Returns false with the reason in *why.
    bool validate(std::string* why) const;
};

/// A residual function r(x) on a LeastSquaresSpec's layout.
class LeastSquaresProblem {
public:
    virtual ~LeastSquaresProblem() = default;

    virtual const LeastSquaresSpec& spec() const = 0;

    /// Called by GaussNewton once per evaluation at x (cost, linearize,
    /// jacobian_triplets), from one thread, before any evaluate_block at that x: a
    /// problem may compute here what every block shares (e.g. the compiled chain of the
    /// global variables) and keep it in mutable state that evaluate_block then only
    /// reads. Returns false if the problem cannot be evaluated at x. The default does
    /// nothing. A caller that evaluates blocks itself calls prepare first.
    virtual bool prepare(const double* x) const
    {
        (void)x;
        return true;
    }

    /// Evaluates block b at x (spec().variable_count entries): writes residuals[0, rows)
    /// and, when jacobian is not null, the block's dense Jacobian d r_b / d x, row-major,
    /// rows x block_width(b), columns in the order of the block's globals then its
    /// locals. Returns false if r_b cannot be evaluated at x (a solver then shortens
    /// its step); the outputs are then unspecified.
    /// Called concurrently for distinct blocks from several threads: must be reentrant.
    virtual bool evaluate_block(size_t b, const double* x, double* residuals, double* jacobian) const = 0;
};

/// The Gauss-Newton normal equations of a problem, with the sparsity pattern of the
/// lower triangle of J^T J (+ prior) derived once at construction.
///
/// Hessian layout: first the global x global pairs that some block (or a prior)
/// couples, row >= col; then, block by block, the local x global strip (local i of the
/// block, its global j: entry i * globals_b + j) and the local x local lower triangle
/// (entry locals_b * globals_b + i (i + 1) / 2 + j for j <= i).
class GaussNewton {
public:
    /// problem must outlive this object and pass spec().validate(). threads 0 uses
    /// every core. Throws std::length_error if the Hessian has 2^31 or more entries.
    explicit GaussNewton(const LeastSquaresProblem& problem, int threads = 0);

    const LeastSquaresProblem& problem() const { return problem_; }
    size_t hessian_nonzeros() const { return hessian_nnz_; }
    /// Writes the Hessian pattern (row >= col, 0-based) into rows/cols, each
    /// hessian_nonzeros() long.
    void hessian_structure(int* rows, int* cols) const;
    /// The variable_count-square symmetric matrix of hessian_values (hessian_nonzeros()
    /// entries in the layout above, e.g. from linearize), dense; zero where the pattern
    /// has no entry.
    Eigen::MatrixXd dense_hessian(const double* hessian_values) const;

    /// cost = 0.5 |r(x)|^2 + the prior term. Returns false if a block fails.
    bool cost(const double* x, double* cost) const;

    /// The cost, gradient J^T r (+ prior; variable_count entries) and the lower
    /// triangle of J^T J (+ prior; hessian_nonzeros() values in the layout above).
    /// Returns false if a block fails (outputs then unspecified).
    bool linearize(const double* x, double* cost, double* gradient, double* hessian_values) const;

    /// r(x) and its Jacobian over the globals, dense, for a problem without locals
    /// (std::logic_error otherwise): residuals (residual_count() entries) and jacobian
    /// (residual_count() x global_count, row-major; zero where a block does not depend
    /// on a global), block by block over the threads. Returns false if a block fails.
    bool dense_jacobian(const double* x, double* residuals, double* jacobian) const;

    /// r(x) and its Jacobian as triplets (row, col, value), for solvers that factor J
    /// itself and for tests. Rows: the blocks' residuals, then one row
    /// (x_v - mean_v) / sigma_v per variable with a prior, in variable order.
    bool jacobian_triplets(const double* x, Eigen::VectorXd& residuals, std::vector<int>& rows, std::vector<int>& cols,
                           std::vector<double>& values) const;

    /// Cost per call: one evaluate_block per block plus O(nnz(J^T J)) flops, spread
    /// over the threads in fixed chunks of blocks (so the sums, and the results, are
    /// the same for any thread count).
    int threads() const { return threads_; }

private:
    struct Chunk;
    template <typename Fn>
    void for_each_chunk(Fn&& fn) const;

    const LeastSquaresProblem& problem_;
    int threads_ = 1;
    size_t chunk_count_ = 0;
    int max_rows_ = 0;
    int max_width_ = 0;
    std::vector<int> gg_index_;  ///< global_count^2 (row-major, lower used): Hessian entry or -1
    std::vector<std::pair<int, int>> gg_entries_;  ///< (row, col) of the global x global entries
    std::vector<size_t> block_offset_;  ///< first Hessian entry of each block's local part
    size_t hessian_nnz_ = 0;
    bool has_prior_ = false;
    bool stacked_ = false;  ///< assemble global x global sums per chunk (see linearize)
};

}  // namespace rcal
