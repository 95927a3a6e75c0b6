// Sparse QR through SuiteSparseQR (SPQR): the only file that includes SuiteSparse
// (STYLE C10). A SparseQr owns one cholmod_common (started in the constructor,
// finished in the destructor) and checks its status after every call; a failed call
// throws ComputeError. Matrices cross this boundary as Eigen types, so no SuiteSparse
// type leaks into the rest of the host.
//
// One SparseQr is not thread-safe (cholmod_common is scratch); use one per thread.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

struct cholmod_common_struct;

namespace rcal {

/// Column-compressed sparse matrix of the host's sparse linear algebra.
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, long>;

/// Solution of a least-squares problem.
struct LeastSquares {
    Eigen::MatrixXd x;  ///< n x nrhs
    long rank = 0;      ///< numerical rank SPQR found with the tolerance used
};

class SparseQr {
public:
    SparseQr();
    ~SparseQr();
    SparseQr(const SparseQr&) = delete;
    SparseQr& operator=(const SparseQr&) = delete;

    /// Basic least-squares solution X = A \ B (SPQR's backslash with the column order
    /// kept): minimises |A X - B| column by column; when A is rank deficient (by tol,
    /// as in rank_fixed_order) the dead columns' unknowns are set to 0. B is m x nrhs.
    /// Throws ComputeError on a size mismatch or if SPQR fails. Allocates.
    LeastSquares solve_basic(const SparseMatrix& A, const Eigen::MatrixXd& B, double tol);

    /// Minimum 2-norm least-squares solution (SuiteSparseQR_min2norm, fill-reducing
    /// ordering): for m < n the X of least norm with A X = B, otherwise the
    /// least-squares solution. tol as above. Throws ComputeError on a size mismatch or
    /// if SPQR fails. Allocates.
    LeastSquares solve_min_norm(const SparseMatrix& A, const Eigen::MatrixXd& B, double tol);

private:
    LeastSquares solve(const SparseMatrix& A, const Eigen::MatrixXd& B, double tol, bool min_norm);

    std::unique_ptr<cholmod_common_struct> common_;
};

/// The dense matrix A as a SparseMatrix, leaving out entries that are exactly zero.
SparseMatrix sparse_from_dense(const Eigen::MatrixXd& A);

}  // namespace rcal
