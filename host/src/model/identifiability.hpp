// The identification Jacobian of Sec. 9 (Eq. 26-31) for any factor chain, and the
// numerical elimination of redundant parameters built on it: stack the Jacobian over
// deterministic pseudo-random configurations, normalise it, and run a rank-revealing
// QR in a chosen column order (fixed_order_qr, which the fit's analysis shares), so a parameter is dropped exactly when its column
// lies in the span of the columns kept before it.
// The error models (error_model.hpp) are built on these; so is the identification
// (a solver's Jacobian is the same rows at the measured poses).
//
// Task rows of the identification Jacobian, by the number G of measured coordinates
// (the convention of every rcal Jacobian, residual and solver):
//   G = 3: dx, dy, dz of the tool point, world frame [m];
//   G = 5: dx, dy, dz, then the small rotation's components about the tool's x and y
//          axes (w.x_tool, w.y_tool) [rad]; the rotation about the tool's own z axis is
//          not measured (Eq. 12);
//   G = 6: dx, dy, dz, wx, wy, wz: the tool point's displacement and the small
//          rotation of the tool, both in the world frame.
// A column is the tool's motion per unit of one parameter (Eq. 27-31): a parameter
// moving along unit axis u gives [u; 0]; one turning about axis u through point p gives
// [u x (p_tool - p); u], before the rows are picked per G.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/random.hpp"

namespace rcal {

/// The elementary motion of one parameter, fixed in the frame of the joint it rides on.
struct ParamAxis {
    int joint = -1;         ///< joint (0-based) whose moved frame (world_T_joint[joint]) holds u, p; -1 = world
    bool rotation = false;  ///< rotation about u through p, or translation along u
    double u[3] = {0, 0, 0};  ///< unit axis in that frame
    double p[3] = {0, 0, 0};  ///< a point on the axis in that frame [m] (rotations)
};

/// Everything the per-pose rows need for one parameter vector delta: built once per
/// delta (O(factors)), then used for every pose.
struct ParamFrames {
    rcal_model_t model{};          ///< chain.compile(delta): run rcal_compute_fk with it
    int G = 6;                     ///< measured coordinates: 3, 5 or 6
    std::vector<ParamAxis> axes;   ///< one per parameter index 0..param_count-1
};

/// Builds the frames of parameters 0..param_count-1 of chain at parameter errors delta
/// (empty = all zero, else param_count long). A parameter index no factor carries
/// gets a zero axis (its column is zero). Throws ComputeError if the compiled chain is
/// invalid. Allocates param_count entries.
ParamFrames param_frames(const Chain& chain, int param_count, int G, const Eigen::VectorXd& delta);

/// Writes the G x axes.size() identification rows (row-major, out[r * N + k]) of one
/// pose: fk must hold rcal_compute_fk(&frames.model, ...) at that pose. Task rows as in
/// the file comment. About 30 flops per parameter, no allocation, reentrant.
void identification_rows(const ParamFrames& frames, const rcal_data_t& fk, double* out);

/// count joint configurations [SI] drawn uniformly within the robot's joint limits by
/// splitmix64 from seed: the same numbers on every machine and run.
std::vector<Eigen::VectorXd> sample_configurations(const Robot& robot, int count, std::uint64_t seed);

/// A length [m] typical of the robot: the sum of the compiled nominal chain's link
/// offsets plus each prismatic joint's largest travel (at least 1 cm). Translation rows
/// are divided by it so rotations and translations weigh alike in the rank decisions.
double length_scale(const Robot& robot);

/// A column that lies within this distance of the span of the columns kept before it
/// is dropped. Columns are normalised to unit length after the row scaling above, so
/// this is relative: a parameter whose own signature is under 1e-4 of its effect
/// cannot be estimated from real measurements anyway. Measured on the test arms:
/// exactly dependent columns come out below 1e-13; near-dependencies of a measured
/// description (the UR10 of the shared data set, whose tool point lies 4e-10 m off
/// joint 6's axis and whose tool axis is 8e-4 rad off it) between 1e-11 and 5e-6; the
/// weakest genuinely independent column at 1e-2. The tolerance is far above
/// sqrt(machine epsilon), so a kept column never amplifies rounding into the next
/// decisions (by at most 1e-16 / 1e-4).
constexpr double kRankTolerance = 1e-4;
/// Coefficients of a redundancy relation (normalised columns) at or below this are
/// reported as zero.
constexpr double kRelationThreshold = 1e-6;
/// Configurations the identifiability analysis stacks (G rows each).
constexpr int kAnalysisConfigurations = 96;
/// Seed of those configurations.
constexpr std::uint64_t kAnalysisSeed = 0x5ec9a11b2a7e5eedULL;

/// Result of fixed_order_qr().
struct FixedOrderQr {
    std::vector<bool> dead;            ///< per column of A
    std::vector<Eigen::Index> live;    ///< the live columns, in order
    /// Per column: for a dead one (when relations were asked for), its least-squares
    /// coefficients on the live columns (live.size() long); empty for a live one.
    std::vector<Eigen::VectorXd> coefficients;
    std::vector<double> residual;      ///< per dead column: |a_j - A_live c_j| (relations only)
};

/// The rank-revealing QR in a fixed column order that both the error models' redundancy
/// elimination (eliminate_columns) and the fit's resolution analysis use: a dense
/// Householder QR of A (m x n) taking the columns in their order, where column j is
/// dead when what remains of it after the reflections of the live columns before it
/// has norm <= tol (Heath's rank detection, as SuiteSparseQR's fixed ordering does it),
/// so with unit-norm columns j is dropped exactly when it lies within tol of the span
/// of the live columns before it. With relations, each dead column's least-squares
/// combination of all live columns (by Eigen's Householder QR of the live columns) and
/// the norm of what it leaves. With sigma_floor > 0 a column is also dead when keeping
/// it would bring the smallest singular value of the live columns (with it) to
/// sigma_floor or below (an SVD of the (rank+1)-square triangle per column: O(n rank^3)
/// more). Cost O(m n rank); allocates.
FixedOrderQr fixed_order_qr(const Eigen::MatrixXd& A, double tol, bool relations, double sigma_floor = 0.0);

struct RelationTerm {
    int param;           ///< a kept parameter index
    double coefficient;  ///< SI: column(dropped) = sum coefficient * column(kept)
};

/// Result of eliminate_columns().
struct ColumnElimination {
    std::vector<bool> dead;  ///< per parameter index; true = dropped
    /// Per dropped index: the combination of kept ones its column equals.
    std::vector<std::vector<RelationTerm>> relation;
    std::vector<double> residual;     ///< per dropped index: normalised distance from that combination
    std::vector<double> column_norm;  ///< per index: norm of the row-scaled column; 0 = no effect
    int rank = 0;                     ///< kept count
    double sigma_min = 0.0;           ///< smallest and largest singular value of the normalised
    double sigma_max = 0.0;           ///< kept columns (Eigen, the cross-check)
};

/// Runs the elimination over the parameters listed in order (each index once; indices
/// not listed take no part and count as dead): stacks the identification rows of
/// frames at every configuration (G rows each), divides translation rows by length,
/// normalises each column, and factors the columns in the given order with
/// fixed_order_qr and tolerance kRankTolerance. A column whose row-scaled norm is
/// below kRankTolerance * sqrt(rows) is a parameter without effect on the measured
/// coordinates (its entries are rounding noise): it is zeroed, and so dropped. For
/// each dropped column it solves for its combination of the kept ones (least squares
/// by a dense Householder QR of the kept columns) and lists the terms above
/// kRelationThreshold; the singular values of the kept columns cross-check the QR.
/// When the kept columns' smallest singular value is below kRankTolerance / 10 (columns
/// each beyond the tolerance of the span before them, yet nearly dependent together:
/// near-parallel axes), the elimination runs again with fixed_order_qr's sigma_floor
/// at kRankTolerance / 5, which also drops a column that would close such a
/// near-dependency (its relation then leaves a residual above the tolerance). Throws
/// ComputeError if the cross-check still fails (the decision would not be
/// trustworthy). Cost: one FK and identification_rows per configuration, dense QRs of
/// the (G * configurations) x order.size() matrix; allocates. With
/// relations false the relations are not solved (relation stays empty, residual 0):
/// the same kept set and cross-check, for callers that need only those.
ColumnElimination eliminate_columns(const ParamFrames& frames, const std::vector<int>& order,
                                    const std::vector<Eigen::VectorXd>& configurations, double length,
                                    bool relations = true);

}  // namespace rcal
