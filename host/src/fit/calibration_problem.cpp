#include "fit/calibration_problem.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "model/geometry.hpp"
#include "util/enum_names.hpp"
#include "util/errors.hpp"

namespace rcal {

static_assert(sizeof(rcal_real_t) == sizeof(double), "the host runs the double-precision firmware");

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Parameters of one model at most (4 * 8 + 6 = 38 for a complete one).
constexpr int kMaxParams = 64;

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

bool fail(std::string* why, const std::string& what)
{
    if (why != nullptr) {
        *why = what;
    }
    return false;
}

void cross(const double* a, const double* b, double* out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// D (rows x 3, row-major): the derivative of the residual's rotation rows (before the
// division by sigma) with respect to a small world rotation omega of the predicted
// tool frame, R_predicted -> exp([omega]x) R_predicted.
//   G = 6: w = log(R_m R_p^T) becomes log(exp(w) exp(-omega)), so D = -J_r^-1(w),
//          J_r^-1(w) = I + [w]x / 2 + beta [w]x^2, beta = 1/t^2 - (1 + cos t)/(2 t sin t).
//   G = 5: e = f(t) s with s = z_p x z_m, t the angle, f = t / sin t; rows x_p . e and
//          y_p . e. With dz_p = omega x z_p: ds = z_p (z_m . omega) - c omega,
//          dt = -(s . omega) / sin t, so de = M omega, M = f (z_p z_m^T - c I) - g s s^T,
//          g = f'(t) / sin t = (sin t - t cos t) / sin^3 t; and d(x_p . e) =
//          (x_p x e) . omega + x_p . de.
void rotation_derivative(const int G, const rcal_transform_t& predicted, const rcal_transform_t& measured,
                         const double* e, double* D)
{
    if (G == 6) {
        const double t2 = dot(e, e);
        const double t = std::sqrt(t2);
        double beta = 1.0 / 12.0 + t2 / 720.0;
        if (t > 1e-4) {
            beta = 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
        }
        const Eigen::Vector3d w(e[0], e[1], e[2]);
        Eigen::Matrix3d W;
        W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
        const Eigen::Matrix3d Jinv = Eigen::Matrix3d::Identity() + 0.5 * W + beta * W * W;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                D[3 * i + j] = -Jinv(i, j);
            }
        }
        return;
    }
    const double* R = predicted.R;
    const double xp[3] = {R[0], R[3], R[6]};
    const double yp[3] = {R[1], R[4], R[7]};
    const double zp[3] = {R[2], R[5], R[8]};
    const double zm[3] = {measured.R[2], measured.R[5], measured.R[8]};
    double s[3];
    cross(zp, zm, s);
    const double sin_t = std::sqrt(dot(s, s));
    const double c = dot(zp, zm);
    const double t = std::atan2(sin_t, c);
    double f = 1.0 + t * t / 6.0;
    double g = 1.0 / 3.0 + 2.0 * t * t / 15.0;
    if (sin_t > 1e-4) {
        f = t / sin_t;
        g = (sin_t - t * std::cos(t)) / (sin_t * sin_t * sin_t);
    }
    double M[9];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            M[3 * i + j] = f * (zp[i] * zm[j] - (i == j ? c : 0.0)) - g * s[i] * s[j];
        }
    }
    const double* axes[2] = {xp, yp};
    for (int row = 0; row < 2; ++row) {
        const double* a = axes[row];
        double ae[3];
        cross(a, e, ae);
        for (int j = 0; j < 3; ++j) {
            D[3 * row + j] = ae[j] + a[0] * M[j] + a[1] * M[3 + j] + a[2] * M[6 + j];
        }
    }
}

}  // namespace

double CalibrationProblem::unit(const int j) const
{
    return model->params[static_cast<size_t>(selected[static_cast<size_t>(j)])].kind == ParamKind::Rotation
               ? kUnitAngle
               : kUnitLength;
}

Eigen::VectorXd CalibrationProblem::delta(const Eigen::VectorXd& x) const
{
    Eigen::VectorXd d = delta0;
    for (int j = 0; j < parameters(); ++j) {
        d[selected[static_cast<size_t>(j)]] = x[j] * unit(j);
    }
    return d;
}

Eigen::VectorXd CalibrationProblem::scaled(const Eigen::VectorXd& d) const
{
    Eigen::VectorXd x(parameters());
    for (int j = 0; j < parameters(); ++j) {
        x[j] = d[selected[static_cast<size_t>(j)]] / unit(j);
    }
    return x;
}

double CalibrationProblem::joint_sigma(const int i) const
{
    return model->chain.joint_types[static_cast<size_t>(i)] == JointType::Revolute ? sigma.joint : sigma.joint_length;
}

bool CalibrationProblem::validate(std::string* why) const
{
    if (model == nullptr) {
        return fail(why, "no error model");
    }
    const int N = static_cast<int>(model->params.size());
    if (N > kMaxParams) {
        return fail(why, "the model has more than " + std::to_string(kMaxParams) + " parameters");
    }
    if (model->G != 3 && model->G != 5 && model->G != 6) {
        return fail(why, "G must be 3, 5 or 6");
    }
    if (selected.empty()) {
        return fail(why, "no parameter is selected");
    }
    for (size_t j = 0; j < selected.size(); ++j) {
        if (selected[j] < 0 || selected[j] >= N || (j > 0 && selected[j] <= selected[j - 1])) {
            return fail(why, "selected parameter indices out of range or not increasing");
        }
    }
    if (delta0.size() != N || !delta0.allFinite()) {
        return fail(why, "delta0 needs " + std::to_string(N) + " finite entries");
    }
    if (poses.empty()) {
        return fail(why, "no calibration pose");
    }
    if (!(sigma.position > 0) || !(sigma.angle > 0) || !(sigma.joint > 0) || !(sigma.joint_length > 0) ||
        !std::isfinite(sigma.position + sigma.angle + sigma.joint + sigma.joint_length)) {
        return fail(why, "every sigma must be finite and > 0");
    }
    if (!(bound_length > 0) || !(bound_angle > 0)) {
        return fail(why, "the bounds must be > 0");
    }
    if (joints() < 1 || joints() > RCAL_MAX_JOINTS) {
        return fail(why, "the chain needs 1 to " + std::to_string(RCAL_MAX_JOINTS) + " joints");
    }
    return true;
}

std::vector<PoseMeasurement> pose_measurements(const Dataset& data, const std::vector<size_t>& poses)
{
    std::vector<PoseMeasurement> out(poses.size());
    for (size_t k = 0; k < poses.size(); ++k) {
        const Pose& p = data.poses[poses[k]];
        for (Eigen::Index i = 0; i < p.q.size(); ++i) {
            out[k].q[i] = p.q[i];
        }
        out[k].measured = to_firmware(p.world_T_tool());
    }
    return out;
}

void set_position_whitening(PoseMeasurement& pm, const Eigen::Matrix3d& W)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            pm.W[3 * i + j] = W(i, j);
        }
    }
    pm.whitened = true;
}

PoseResiduals::PoseResiduals(const CalibrationProblem& problem) : problem_(problem)
{
    std::string why;
    if (!problem.validate(&why)) {
        throw ComputeError("calibration problem: " + why);
    }
    unit_.resize(problem.selected.size());
    all_selected_ = problem.selected.size() == problem.model->params.size();
    for (int j = 0; j < problem.parameters(); ++j) {
        unit_[static_cast<size_t>(j)] = problem.unit(j);
        all_selected_ = all_selected_ && problem.selected[static_cast<size_t>(j)] == j;
    }
}

bool PoseResiduals::prepare(const double* x)
{
    const auto m = static_cast<size_t>(problem_.parameters());
    if (prepared_ && std::equal(x, x + m, x_.begin())) {
        return true;
    }
    prepared_ = false;
    const Eigen::Map<const Eigen::VectorXd> xv(x, static_cast<Eigen::Index>(m));
    if (!xv.allFinite()) {
        return false;
    }
    try {
        // G = 6 frames whatever the model's G: the residuals need the whole twist.
        frames_ = param_frames(problem_.model->chain, static_cast<int>(problem_.model->params.size()), 6,
                               problem_.delta(xv));
    } catch (const ComputeError&) {
        return false;
    }
    x_.assign(x, x + m);
    prepared_ = true;
    return true;
}

bool PoseResiduals::evaluate(const size_t k, const double* z, double* r, double* J_x, double* J_z) const
{
    assert(prepared_);
    const CalibrationProblem& p = problem_;
    const int G = p.G();
    const int n = p.joints();
    const int m = p.parameters();
    const PoseMeasurement& pm = p.poses[k];
    rcal_real_t q[RCAL_MAX_JOINTS];
    for (int i = 0; i < n; ++i) {
        q[i] = pm.q[i] + (z != nullptr ? z[i] * p.joint_sigma(i) : 0.0);
    }
    // One workspace per thread, bound once: rcal_data_init clears 1.6 kB, a tenth of a
    // pose's evaluation.
    thread_local rcal_data_t data;
    thread_local const rcal_model_t* bound = nullptr;
    thread_local uint32_t bound_joints = 0;
    if (bound != &frames_.model || bound_joints != frames_.model.joint_count) {
        rcal_data_init(&data, &frames_.model);
        bound = &frames_.model;
        bound_joints = frames_.model.joint_count;
    }
    const rcal_status_t st =
        J_z != nullptr ? rcal_compute_jacobian(&frames_.model, &data, q) : rcal_compute_fk(&frames_.model, &data, q);
    if (st != RCAL_OK) {
        return false;
    }
    const rcal_transform_t& T = data.world_T_tool;
    rcal_real_t e[6];
    if (G == 6) {
        rcal_pose_diff(&pm.measured, &T, e);
    } else {
        rcal_axis_diff(&pm.measured, &T, e);
    }
    // Position rows: / sigma_position, or the pose's own whitening W applied to them
    // (to r here, to the Jacobians' first 3 rows below).
    const double wp = pm.whitened ? 1.0 : 1.0 / p.sigma.position;
    const double wa = 1.0 / p.sigma.angle;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Wp(pm.W);
    for (int i = 0; i < 3; ++i) {
        r[i] = pm.whitened ? Wp(i, 0) * e[0] + Wp(i, 1) * e[1] + Wp(i, 2) * e[2] : e[i] * wp;
    }
    double D[9] = {};
    if (G == 5) {
        r[3] = (T.R[0] * e[3] + T.R[3] * e[4] + T.R[6] * e[5]) * wa;
        r[4] = (T.R[1] * e[3] + T.R[4] * e[4] + T.R[7] * e[5]) * wa;
    } else if (G == 6) {
        r[3] = e[3] * wa;
        r[4] = e[4] * wa;
        r[5] = e[5] * wa;
    }
    if (J_x == nullptr && J_z == nullptr) {
        return std::isfinite(r[0] + r[1] + r[2] + (G > 3 ? r[3] + r[4] : 0.0) + (G > 5 ? r[5] : 0.0));
    }
    if (G > 3) {
        rotation_derivative(G, T, pm.measured, e + 3, D);
    }
    if (J_x != nullptr) {
        // Rows of the world twists of every parameter (6 x N, row-major), then per
        // residual row one pass over the selected columns: position rows -v / sigma,
        // rotation rows D omega / sigma, each times the variable's unit.
        const auto N = static_cast<Eigen::Index>(frames_.axes.size());
        double rows[6 * kMaxParams];
        identification_rows(frames_, data, rows);
        const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>> W(rows, 6, N);
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jx(J_x, G, m);
        const Eigen::Map<const Eigen::RowVectorXd> unit(unit_.data(), m);
        const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> Dm(D, G - 3, 3);
        if (all_selected_) {
            Jx.topRows(3) = ((W.topRows(3).array().rowwise() * unit.array()) * (-wp)).matrix();
            if (G > 3) {
                const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxParams> rot =
                    (wa * Dm).lazyProduct(W.bottomRows(3));  // tiny: no blocked GEMM
                Jx.bottomRows(G - 3) = (rot.array().rowwise() * unit.array()).matrix();
            }
        } else {
            for (int j = 0; j < m; ++j) {
                const Eigen::Index c = p.selected[static_cast<size_t>(j)];
                const double u = unit_[static_cast<size_t>(j)];
                Jx.col(j).head(3) = (-wp * u) * W.col(c).head(3);
                if (G > 3) {
                    Jx.col(j).tail(G - 3) = (wa * u) * Dm.lazyProduct(W.col(c).tail(3));
                }
            }
        }
        if (pm.whitened) {
            const Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxParams> top = Jx.topRows(3);
            Jx.topRows(3) = Wp.lazyProduct(top);
        }
    }
    if (J_z != nullptr) {
        const rcal_real_t* J = data.world_J_tool;
        for (int i = 0; i < n; ++i) {
            const double sq = p.joint_sigma(i);
            for (int row = 0; row < 3; ++row) {
                J_z[row * n + i] = -J[row * RCAL_JACOBIAN_STRIDE + i] * wp * sq;
            }
            const double w[3] = {J[3 * RCAL_JACOBIAN_STRIDE + i], J[4 * RCAL_JACOBIAN_STRIDE + i],
                                 J[5 * RCAL_JACOBIAN_STRIDE + i]};
            for (int row = 0; row < G - 3; ++row) {
                J_z[(3 + row) * n + i] = (D[3 * row] * w[0] + D[3 * row + 1] * w[1] + D[3 * row + 2] * w[2]) * wa * sq;
            }
        }
        if (pm.whitened) {
            Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, RCAL_MAX_JOINTS>> Jz(J_z, 3, n);
            const Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor, 3, RCAL_MAX_JOINTS> top = Jz;
            Jz = Wp.lazyProduct(top);
        }
    }
    return true;
}

namespace {

const EnumName<EivForm> kEivForms[] = {{EivForm::Auto, "auto"}, {EivForm::Full, "full"}, {EivForm::Reduced, "reduced"}};

}  // namespace

EivForm parse_eiv_form(const std::string& text)
{
    if (const auto f = enum_value(kEivForms, text)) {
        return *f;
    }
    throw UsageError("unknown EIV form '" + text + "' (" + enum_choices(kEivForms) + ")");
}

const char* eiv_form_name(const EivForm f) { return enum_name(kEivForms, f); }

void set_global_layout(const CalibrationProblem& problem, LeastSquaresSpec& spec)
{
    const Eigen::VectorXd x0 = problem.scaled(problem.delta0);
    for (int j = 0; j < problem.parameters(); ++j) {
        const bool rotation =
            problem.model->params[static_cast<size_t>(problem.selected[static_cast<size_t>(j)])].kind ==
            ParamKind::Rotation;
        const double b = (rotation ? problem.bound_angle : problem.bound_length) / problem.unit(j);
        spec.lower[j] = -b;
        spec.upper[j] = b;
        spec.start[j] = std::clamp(x0[j], -b, b);
    }
}

namespace {

// The block layout of K poses with G rows each, every block seeing all m globals, and
// `locals` local variables per block (with an N(0, 1) prior each), built in one go
// (add_block per pose would resize the vectors K times).
LeastSquaresSpec block_layout(const CalibrationProblem& problem, const int locals)
{
    const int m = problem.parameters();
    const auto K = problem.poses.size();
    LeastSquaresSpec s(m);
    s.residual_begin.resize(K + 1);
    s.global_begin.resize(K + 1);
    s.local_begin.resize(K + 1);
    s.globals.resize(K * static_cast<size_t>(m));
    for (size_t k = 0; k <= K; ++k) {
        s.residual_begin[k] = static_cast<int>(k) * problem.G();
        s.global_begin[k] = static_cast<int>(k) * m;
        s.local_begin[k] = m + static_cast<int>(k) * locals;
    }
    for (size_t k = 0; k < K; ++k) {
        for (int j = 0; j < m; ++j) {
            s.globals[k * static_cast<size_t>(m) + static_cast<size_t>(j)] = j;
        }
    }
    s.variable_count = m + static_cast<int>(K) * locals;
    s.start = Eigen::VectorXd::Zero(s.variable_count);
    s.lower = Eigen::VectorXd::Constant(s.variable_count, -kInf);
    s.upper = Eigen::VectorXd::Constant(s.variable_count, kInf);
    if (locals > 0) {
        s.prior_mean = Eigen::VectorXd::Zero(s.variable_count);
        s.prior_sigma = Eigen::VectorXd::Constant(s.variable_count, 1.0);
        s.prior_sigma.head(m).setConstant(kInf);
    }
    set_global_layout(problem, s);
    return s;
}

}  // namespace

FullSpaceProblem::FullSpaceProblem(const CalibrationProblem& problem)
    : spec_(block_layout(problem, problem.eiv ? problem.joints() : 0)), residuals_(problem)
{
}

bool FullSpaceProblem::prepare(const double* x) const { return residuals_.prepare(x); }

bool FullSpaceProblem::evaluate_block(const size_t b, const double* x, double* residuals, double* jacobian) const
{
    const CalibrationProblem& p = residuals_.problem();
    const int m = p.parameters();
    const int G = p.G();
    if (!p.eiv) {
        return residuals_.evaluate(b, nullptr, residuals, jacobian, nullptr);
    }
    const int n = p.joints();
    const double* z = x + spec_.local_begin[b];
    if (jacobian == nullptr) {
        return residuals_.evaluate(b, z, residuals, nullptr, nullptr);
    }
    double Jx[6 * kMaxParams];
    double Jz[6 * RCAL_MAX_JOINTS];
    if (!residuals_.evaluate(b, z, residuals, Jx, Jz)) {
        return false;
    }
    const int w = m + n;
    for (int i = 0; i < G; ++i) {
        std::copy(Jx + i * m, Jx + (i + 1) * m, jacobian + i * w);
        std::copy(Jz + i * n, Jz + (i + 1) * n, jacobian + i * w + m);
    }
    return true;
}

bool reduced_pose(const PoseResiduals& residuals, const size_t k, double* z, double* r_hat, double* J_hat)
{
    const CalibrationProblem& p = residuals.problem();
    if (!p.eiv) {
        return residuals.evaluate(k, nullptr, r_hat, J_hat, nullptr);
    }
    const int G = p.G();
    const int n = p.joints();
    const int m = p.parameters();
    using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 6, RCAL_MAX_JOINTS>;
    using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RCAL_MAX_JOINTS, 1>;
    double r[6];
    double Jz_data[6 * RCAL_MAX_JOINTS];
    double Jx_data[6 * kMaxParams];
    Eigen::Map<Vec> zv(z, n);
    // Gauss-Newton on |r(z)|^2 + |z|^2: (Jz^T Jz + I) step = -(Jz^T r + z); once a step
    // is below 1e-8 it is taken and the pose evaluated once more there. Gauss-Newton
    // converges only linearly when the residuals are large (real data), so z is
    // stationary to about that step, not to rounding: |L^T r|^2 = |r|^2 + |Jz^T r|^2
    // would equal the cost |r|^2 + |z|^2 only to first order in the stationarity error,
    // and the solver's line search compares costs. r^ is therefore scaled to the exact
    // cost at this z (which is within second order of the inner minimum); the
    // gradient and J^T J keep first-order errors of 1e-8, harmless for the steps.
    constexpr int kMaxInner = 20;
    bool last = false;
    for (int it = 0;; ++it) {
        if (!residuals.evaluate(k, z, r, last && J_hat != nullptr ? Jx_data : nullptr, Jz_data)) {
            return false;
        }
        const Eigen::Map<const Mat> Jz(Jz_data, G, n);
        const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>> rv(r, G);
        if (last) {
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> S = Jz * Jz.transpose();
            S.diagonal().array() += 1.0;
            const Eigen::LLT<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> L(S);
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> Lm = L.matrixL();
            Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>> out(r_hat, G);
            out.noalias() = Lm.transpose() * rv;
            const double projected = out.squaredNorm();
            const double exact = rv.squaredNorm() + zv.squaredNorm();
            if (projected > 1e-300) {
                out *= std::sqrt(exact / projected);
            }
            if (J_hat != nullptr) {
                Eigen::Map<RowMajor> Jh(J_hat, G, m);
                Jh = Eigen::Map<const RowMajor>(Jx_data, G, m);
                L.matrixL().solveInPlace(Jh);
            }
            return out.allFinite();
        }
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, RCAL_MAX_JOINTS, RCAL_MAX_JOINTS> A =
            Jz.transpose() * Jz;
        A.diagonal().array() += 1.0;
        const Vec g = Jz.transpose() * rv + zv;
        const Vec step = -A.llt().solve(g);
        if (!step.allFinite()) {
            return false;
        }
        last = step.cwiseAbs().maxCoeff() <= 1e-8 * (1.0 + zv.cwiseAbs().maxCoeff()) || it + 2 >= kMaxInner;
        zv += step;
    }
}

ReducedProblem::ReducedProblem(const CalibrationProblem& problem)
    : spec_(block_layout(problem, 0)), residuals_(problem),
      z_(problem.poses.size() * static_cast<size_t>(problem.joints()), 0.0)
{
}

bool ReducedProblem::prepare(const double* x) const { return residuals_.prepare(x); }

bool ReducedProblem::evaluate_block(const size_t b, const double* /*x*/, double* residuals, double* jacobian) const
{
    return reduced_pose(residuals_, b, z_.data() + b * static_cast<size_t>(residuals_.problem().joints()), residuals,
                        jacobian);
}

const double* ReducedProblem::joint_corrections(const size_t k) const
{
    return z_.data() + k * static_cast<size_t>(residuals_.problem().joints());
}

void ReducedProblem::set_joint_corrections(const Eigen::VectorXd& z) const
{
    if (static_cast<size_t>(z.size()) == z_.size()) {
        std::copy(z.data(), z.data() + z.size(), z_.begin());
    }
}

}  // namespace rcal
