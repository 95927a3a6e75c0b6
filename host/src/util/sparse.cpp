#include "util/sparse.hpp"

#include <SuiteSparseQR.hpp>

#include <string>

#include "util/errors.hpp"

namespace rcal {

namespace {

// A cholmod view of an Eigen matrix: SPQR takes non-const pointers but only reads
// its inputs, so the const_casts below never lead to a write.
cholmod_sparse view(const SparseMatrix& A)
{
    cholmod_sparse s{};
    s.nrow = static_cast<size_t>(A.rows());
    s.ncol = static_cast<size_t>(A.cols());
    s.nzmax = static_cast<size_t>(A.nonZeros());
    s.p = const_cast<long*>(A.outerIndexPtr());
    s.i = const_cast<long*>(A.innerIndexPtr());
    s.nz = nullptr;
    s.x = const_cast<double*>(A.valuePtr());
    s.z = nullptr;
    s.stype = 0;
    s.itype = CHOLMOD_LONG;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
}

cholmod_dense view(const Eigen::MatrixXd& B)
{
    cholmod_dense d{};
    d.nrow = static_cast<size_t>(B.rows());
    d.ncol = static_cast<size_t>(B.cols());
    d.nzmax = d.nrow * d.ncol;
    d.d = d.nrow;
    d.x = const_cast<double*>(B.data());
    d.z = nullptr;
    d.xtype = CHOLMOD_REAL;
    d.dtype = CHOLMOD_DOUBLE;
    return d;
}

void check_compressed(const SparseMatrix& A)
{
    if (!A.isCompressed()) {
        throw ComputeError("sparse QR: the matrix must be in compressed form");
    }
}

}  // namespace

SparseQr::SparseQr() : common_(std::make_unique<cholmod_common>())
{
    cholmod_l_start(common_.get());
    if (common_->status < CHOLMOD_OK) {
        throw ComputeError("sparse QR: cholmod_l_start failed (status " + std::to_string(common_->status) + ")");
    }
    // One task at a time: the factorisation, and so which columns come out dead, must
    // not depend on thread scheduling.
    common_->SPQR_grain = 1;
    common_->SPQR_nthreads = 1;
}

SparseQr::~SparseQr() { cholmod_l_finish(common_.get()); }

namespace {

void check_status(const cholmod_common* cc, const char* what)
{
    if (cc->status < CHOLMOD_OK) {
        throw ComputeError(std::string("sparse QR: ") + what + " failed (cholmod status " +
                           std::to_string(cc->status) + ")");
    }
}

// Copies a result and frees it, whatever happens.
Eigen::MatrixXd take_dense(cholmod_dense* X, cholmod_common* cc, const char* what)
{
    if (X == nullptr) {
        check_status(cc, what);
        throw ComputeError(std::string("sparse QR: ") + what + " returned no result");
    }
    Eigen::MatrixXd out(static_cast<Eigen::Index>(X->nrow), static_cast<Eigen::Index>(X->ncol));
    const double* x = static_cast<const double*>(X->x);
    for (size_t c = 0; c < X->ncol; ++c) {
        for (size_t r = 0; r < X->nrow; ++r) {
            out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x[r + c * X->d];
        }
    }
    cholmod_l_free_dense(&X, cc);
    check_status(cc, "cholmod_l_free_dense");
    return out;
}

}  // namespace

LeastSquares SparseQr::solve(const SparseMatrix& A, const Eigen::MatrixXd& B, const double tol, const bool min_norm)
{
    check_compressed(A);
    if (B.rows() != A.rows()) {
        throw ComputeError("sparse QR: right-hand side has " + std::to_string(B.rows()) + " rows, the matrix " +
                           std::to_string(A.rows()));
    }
    cholmod_common* cc = common_.get();
    cholmod_sparse a = view(A);
    cholmod_dense b = view(B);
    cholmod_dense* x = min_norm ? SuiteSparseQR_min2norm<double>(SPQR_ORDERING_DEFAULT, tol, &a, &b, cc)
                                : SuiteSparseQR<double>(SPQR_ORDERING_FIXED, tol, &a, &b, cc);
    LeastSquares ls;
    ls.x = take_dense(x, cc, min_norm ? "SuiteSparseQR_min2norm" : "SuiteSparseQR (solve)");
    ls.rank = cc->SPQR_istat[4];
    return ls;
}

LeastSquares SparseQr::solve_basic(const SparseMatrix& A, const Eigen::MatrixXd& B, const double tol)
{
    return solve(A, B, tol, false);
}

LeastSquares SparseQr::solve_min_norm(const SparseMatrix& A, const Eigen::MatrixXd& B, const double tol)
{
    return solve(A, B, tol, true);
}

SparseMatrix sparse_from_dense(const Eigen::MatrixXd& A)
{
    SparseMatrix S(A.rows(), A.cols());
    Eigen::Matrix<long, Eigen::Dynamic, 1> per_column(A.cols());
    for (Eigen::Index c = 0; c < A.cols(); ++c) {
        per_column[c] = static_cast<long>((A.col(c).array() != 0.0).count());
    }
    S.reserve(per_column);
    for (Eigen::Index c = 0; c < A.cols(); ++c) {
        for (Eigen::Index r = 0; r < A.rows(); ++r) {
            if (A(r, c) != 0.0) {
                S.insert(r, c) = A(r, c);
            }
        }
    }
    S.makeCompressed();
    return S;
}

}  // namespace rcal
