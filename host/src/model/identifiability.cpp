#include "model/identifiability.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "rcal/rcal.h"
#include "util/errors.hpp"

namespace rcal {

ParamFrames param_frames(const Chain& chain, const int param_count, const int G, const Eigen::VectorXd& delta)
{
    if (G != 3 && G != 5 && G != 6) {
        throw ComputeError("identification rows: G must be 3, 5 or 6, not " + std::to_string(G));
    }
    ParamFrames f;
    f.G = G;
    f.model = chain.compile(delta);
    if (rcal_model_validate(&f.model) != RCAL_OK) {
        throw ComputeError("identification rows: the compiled chain is invalid");
    }
    f.axes.assign(static_cast<size_t>(param_count), ParamAxis{});
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(chain.joint_count());
    // Walk the chain in the frame of the last joint passed (or the world), exactly as
    // compile() folds the constant factors into the link after that joint.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    int joint = -1;
    for (size_t k = 0; k < chain.factors.size(); ++k) {
        const Factor& fac = chain.factors[k];
        if (fac.kind == Factor::Kind::Joint) {
            T = Eigen::Isometry3d::Identity();
            joint = fac.joint;
            continue;
        }
        if (fac.param >= 0 && fac.param < param_count) {
            ParamAxis& a = f.axes[static_cast<size_t>(fac.param)];
            // Rotation or translation about/along the factor's own axis: the axis is the
            // same before and after the factor, and a rotation keeps the origin.
            const Eigen::Vector3d u = T.linear().col(static_cast<Eigen::Index>(fac.axis));
            const Eigen::Vector3d p = T.translation();
            a.joint = joint;
            a.rotation = fac.kind == Factor::Kind::Rot;
            for (int i = 0; i < 3; ++i) {
                a.u[i] = u[i];
                a.p[i] = p[i];
            }
        }
        T = T * chain.factor_transform(k, q0, delta);
    }
    return f;
}

void identification_rows(const ParamFrames& frames, const rcal_data_t& fk, double* out)
{
    const size_t n = frames.axes.size();
    const rcal_transform_t& tool = fk.world_T_tool;
    for (size_t k = 0; k < n; ++k) {
        const ParamAxis& a = frames.axes[k];
        double u[3];
        double p[3];
        if (a.joint < 0) {
            for (int i = 0; i < 3; ++i) {
                u[i] = a.u[i];
                p[i] = a.p[i];
            }
        } else {
            const rcal_transform_t& F = fk.world_T_joint[a.joint];
            for (int i = 0; i < 3; ++i) {
                u[i] = F.R[3 * i] * a.u[0] + F.R[3 * i + 1] * a.u[1] + F.R[3 * i + 2] * a.u[2];
                p[i] = F.R[3 * i] * a.p[0] + F.R[3 * i + 1] * a.p[1] + F.R[3 * i + 2] * a.p[2] + F.p[i];
            }
        }
        double col[6];
        if (a.rotation) {
            // Eq. 29-31 at the tool point: v = u x (p_tool - p), w = u.
            const double r[3] = {tool.p[0] - p[0], tool.p[1] - p[1], tool.p[2] - p[2]};
            col[0] = u[1] * r[2] - u[2] * r[1];
            col[1] = u[2] * r[0] - u[0] * r[2];
            col[2] = u[0] * r[1] - u[1] * r[0];
            col[3] = u[0];
            col[4] = u[1];
            col[5] = u[2];
        } else {
            col[0] = u[0];
            col[1] = u[1];
            col[2] = u[2];
            col[3] = col[4] = col[5] = 0.0;
        }
        out[k] = col[0];
        out[n + k] = col[1];
        out[2 * n + k] = col[2];
        if (frames.G == 6) {
            out[3 * n + k] = col[3];
            out[4 * n + k] = col[4];
            out[5 * n + k] = col[5];
        } else if (frames.G == 5) {
            // Components about the tool's x and y axes (columns 0 and 1 of its R).
            out[3 * n + k] = tool.R[0] * col[3] + tool.R[3] * col[4] + tool.R[6] * col[5];
            out[4 * n + k] = tool.R[1] * col[3] + tool.R[4] * col[4] + tool.R[7] * col[5];
        }
    }
}

std::vector<Eigen::VectorXd> sample_configurations(const Robot& robot, const int count, const std::uint64_t seed)
{
    Rng rng(seed);
    std::vector<Eigen::VectorXd> qs;
    qs.reserve(static_cast<size_t>(std::max(count, 0)));
    for (int c = 0; c < count; ++c) {
        Eigen::VectorXd q(robot.joint_count());
        for (int i = 0; i < robot.joint_count(); ++i) {
            const JointDesc& j = robot.joints[static_cast<size_t>(i)];
            q[i] = j.lower + (j.upper - j.lower) * rng.uniform();
        }
        qs.push_back(q);
    }
    return qs;
}

double length_scale(const Robot& robot)
{
    const rcal_model_t m = nominal_chain(robot).compile();
    double L = 0.0;
    for (uint32_t k = 0; k <= m.joint_count; ++k) {
        L += std::sqrt(m.link[k].p[0] * m.link[k].p[0] + m.link[k].p[1] * m.link[k].p[1] +
                       m.link[k].p[2] * m.link[k].p[2]);
    }
    for (const JointDesc& j : robot.joints) {
        if (j.type == JointType::Prismatic) {
            L += std::max(std::abs(j.lower), std::abs(j.upper));
        }
    }
    return std::max(L, 0.01);
}

namespace {

// The smallest singular value of the live columns with column j added: the triangle R
// of the QR so far (W's top rows of the live columns) bordered by j's reflected top
// part and the norm of what is left of it. Cost O(r^3) by a dense SVD.
double smallest_singular_value(const Eigen::MatrixXd& W, const std::vector<Eigen::Index>& live, const Eigen::Index j,
                               const Eigen::Index r, const double rest)
{
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(r + 1, r + 1);
    for (Eigen::Index k = 0; k < r; ++k) {
        R.col(k).head(k + 1) = W.col(live[static_cast<size_t>(k)]).head(k + 1);
    }
    R.col(r).head(r) = W.col(j).head(r);
    R(r, r) = rest;
    return Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues()(r);
}

}  // namespace

FixedOrderQr fixed_order_qr(const Eigen::MatrixXd& A, const double tol, const bool relations,
                            const double sigma_floor)
{
    const Eigen::Index m = A.rows();
    const Eigen::Index n = A.cols();
    FixedOrderQr out;
    out.dead.assign(static_cast<size_t>(n), false);
    out.coefficients.assign(static_cast<size_t>(n), Eigen::VectorXd());
    out.residual.assign(static_cast<size_t>(n), 0.0);
    // W holds the reflected columns; reflection k (vector v_k on rows k.., v_k(0) = 1,
    // with factor tau_k) zeroes live column k below row k.
    Eigen::MatrixXd W = A;
    std::vector<Eigen::VectorXd> v;
    std::vector<double> tau;
    const auto reflect = [&](Eigen::Ref<Eigen::VectorXd> w, const size_t upto) {
        for (size_t k = 0; k < upto; ++k) {
            const Eigen::Index r = static_cast<Eigen::Index>(k);
            auto tail = w.tail(m - r);
            tail -= (tau[k] * v[k].dot(tail)) * v[k];
        }
    };
    for (Eigen::Index j = 0; j < n; ++j) {
        const auto r = static_cast<Eigen::Index>(v.size());
        reflect(W.col(j), v.size());
        const double rest = r < m ? W.col(j).tail(m - r).norm() : 0.0;
        if (rest <= tol || (sigma_floor > 0.0 && smallest_singular_value(W, out.live, j, r, rest) <= sigma_floor)) {
            out.dead[static_cast<size_t>(j)] = true;
            continue;
        }
        Eigen::VectorXd h = W.col(j).tail(m - r);
        double beta = 0.0;
        double t = 0.0;
        Eigen::VectorXd essential(m - r - 1);
        h.makeHouseholder(essential, t, beta);
        Eigen::VectorXd vk(m - r);
        vk << 1.0, essential;
        W.col(j).tail(m - r).setZero();
        W(r, j) = beta;
        v.push_back(std::move(vk));
        tau.push_back(t);
        out.live.push_back(j);
    }
    if (!relations || out.live.empty()) {
        return out;
    }
    // The relations by a dense Householder QR of the live columns (Eigen's), an
    // independent factorisation of the same span.
    Eigen::MatrixXd live(m, static_cast<Eigen::Index>(out.live.size()));
    for (size_t k = 0; k < out.live.size(); ++k) {
        live.col(static_cast<Eigen::Index>(k)) = A.col(out.live[k]);
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> hqr(live);
    for (Eigen::Index j = 0; j < n; ++j) {
        if (out.dead[static_cast<size_t>(j)]) {
            Eigen::VectorXd c = hqr.solve(A.col(j));
            out.residual[static_cast<size_t>(j)] = (A.col(j) - live * c).norm();
            out.coefficients[static_cast<size_t>(j)] = std::move(c);
        }
    }
    return out;
}

ColumnElimination eliminate_columns(const ParamFrames& frames, const std::vector<int>& order,
                                    const std::vector<Eigen::VectorXd>& configurations, const double length,
                                    const bool relations)
{
    const size_t n_all = frames.axes.size();
    const int G = frames.G;
    const Eigen::Index rows = static_cast<Eigen::Index>(configurations.size()) * G;
    const Eigen::Index cols = static_cast<Eigen::Index>(order.size());
    Eigen::MatrixXd J(rows, cols);
    rcal_data_t data;
    rcal_data_init(&data, &frames.model);
    std::vector<double> block(static_cast<size_t>(G) * n_all);
    rcal_real_t q[RCAL_MAX_JOINTS];
    for (size_t c = 0; c < configurations.size(); ++c) {
        for (Eigen::Index i = 0; i < configurations[c].size(); ++i) {
            q[i] = configurations[c][i];
        }
        if (rcal_compute_fk(&frames.model, &data, q) != RCAL_OK) {
            throw ComputeError("identifiability: non-finite configuration");
        }
        identification_rows(frames, data, block.data());
        for (int r = 0; r < G; ++r) {
            const double scale = r < 3 ? 1.0 / length : 1.0;
            for (Eigen::Index j = 0; j < cols; ++j) {
                J(static_cast<Eigen::Index>(c) * G + r, j) =
                    block[static_cast<size_t>(r) * n_all + static_cast<size_t>(order[static_cast<size_t>(j)])] * scale;
            }
        }
    }

    ColumnElimination out;
    out.dead.assign(n_all, true);
    out.relation.assign(n_all, {});
    out.residual.assign(n_all, 0.0);
    out.column_norm.assign(n_all, 0.0);
    const double zero_norm = kRankTolerance * std::sqrt(static_cast<double>(rows));
    std::vector<double> norm(static_cast<size_t>(cols));
    for (Eigen::Index j = 0; j < cols; ++j) {
        const double nj = J.col(j).norm();
        out.column_norm[static_cast<size_t>(order[static_cast<size_t>(j)])] = nj < zero_norm ? 0.0 : nj;
        if (nj < zero_norm) {
            J.col(j).setZero();
            norm[static_cast<size_t>(j)] = 0.0;
        } else {
            J.col(j) /= nj;
            norm[static_cast<size_t>(j)] = nj;
        }
    }

    // Each column is tested against the span of the kept ones before it; several
    // columns each just beyond kRankTolerance of that span can still leave the kept set
    // nearly singular together (near-parallel joint axes of a measured description,
    // Modified Incremental). Then the pass is run again with each column also required
    // to keep the kept set's smallest singular value above kSigmaFloor, which drops the
    // column that closes the near-dependency. Where the first pass's set is well
    // conditioned the second would keep the same columns (adding a column never raises
    // the smallest singular value), so it runs only when needed.
    constexpr double kSigmaFloor = kRankTolerance / 5;
    std::vector<Eigen::Index> kept;
    std::vector<Eigen::Index> dropped;
    FixedOrderQr rr;
    Eigen::VectorXd sv;
    for (const double floor : {0.0, kSigmaFloor}) {
        rr = fixed_order_qr(J, kRankTolerance, relations, floor);
        kept.clear();
        dropped.clear();
        out.dead.assign(n_all, true);
        for (Eigen::Index j = 0; j < cols; ++j) {
            if (rr.dead[static_cast<size_t>(j)] || norm[static_cast<size_t>(j)] == 0.0) {
                dropped.push_back(j);
            } else {
                kept.push_back(j);
                out.dead[static_cast<size_t>(order[static_cast<size_t>(j)])] = false;
            }
        }
        out.rank = static_cast<int>(kept.size());
        if (kept.empty()) {
            return out;
        }
        Eigen::MatrixXd Jk(rows, static_cast<Eigen::Index>(kept.size()));
        for (size_t k = 0; k < kept.size(); ++k) {
            Jk.col(static_cast<Eigen::Index>(k)) = J.col(kept[k]);
        }
        // The cross-check from a dense Householder QR of the kept columns: J_k = Q R
        // has the singular values of R.
        const Eigen::HouseholderQR<Eigen::MatrixXd> hqr(Jk);
        const Eigen::Index nk = Jk.cols();
        const Eigen::MatrixXd R = hqr.matrixQR().topRows(nk).triangularView<Eigen::Upper>();
        sv = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
        if (sv(nk - 1) >= kRankTolerance / 10) {
            break;
        }
    }
    out.sigma_max = sv(0);
    out.sigma_min = sv(sv.size() - 1);
    if (out.sigma_min < kRankTolerance / 10) {
        throw ComputeError("identifiability: the kept columns' smallest singular value (" +
                           std::to_string(out.sigma_min) + ") contradicts the rank-revealing QR");
    }
    for (const Eigen::Index jd : dropped) {
        const size_t pd = static_cast<size_t>(order[static_cast<size_t>(jd)]);
        if (!relations || norm[static_cast<size_t>(jd)] == 0.0) {
            continue;
        }
        // A zero-norm column is dead in the QR too, so live == kept here.
        const Eigen::VectorXd& x = rr.coefficients[static_cast<size_t>(jd)];
        out.residual[pd] = rr.residual[static_cast<size_t>(jd)];
        for (size_t k = 0; k < kept.size(); ++k) {
            const double c = x[static_cast<Eigen::Index>(k)];
            if (std::abs(c) > kRelationThreshold) {
                // Undo the column normalisation: the row scaling cancels.
                out.relation[pd].push_back({order[static_cast<size_t>(kept[k])],
                                            c * norm[static_cast<size_t>(jd)] / norm[static_cast<size_t>(kept[k])]});
            }
        }
    }
    return out;
}

}  // namespace rcal
