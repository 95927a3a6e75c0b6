// Kinematic error models (Sec. 4-9 of the reference chapter): for any serial chain of
// 1-8 revolute/prismatic joints, a Minimal, Complete and Parametrically Continuous
// (MCPC) set of N = 4R + 2P + G error parameters (Eq. 11-12), by one of the chapter's
// three approaches, proved minimal numerically (Sec. 9) and split into external and
// internal parameters (Eq. 13).
//
// Every approach starts from the robot's joint axes at q = 0, taken from the nominal
// chain of the description, so dh, mdh, any base and any tool are handled alike:
//   Approach::EDH    Extended D&H (Sec. 5, Eq. 15-20): frames rebuilt on the axis
//                    lines; D&H links where consecutive axes are not parallel, Hayati
//                    (Eq. 16) where they are and the link is RR or RP, PR (Eq. 17) where
//                    a prismatic joint is followed by a parallel axis; the gripper R6 or
//                    P6 (Eq. 19); the base as a D&H link from the measurement frame G,
//                    Hayati when z_G is parallel to joint 1's axis and apart from it, the
//                    Eq. 33 form X0, Y0, chi0, psi0 when the two coincide. The parameters
//                    are the errors of these quantities; those carrying a joint variable
//                    (Eq. 20) are the joint offsets. The 2 redundant translations of each
//                    prismatic joint are then eliminated.
//   Approach::Inc    Incremental (Sec. 6, Eq. 21-22): B_i right before joint i+1's motion,
//                    in that joint's frame (z = its axis): R(x,dalpha_i) R(y,dbeta_i)
//                    T(x,da_i) T(y,db_i) when joint i+1 is revolute, the two rotations
//                    when prismatic; C = R(x) R(y) R(z) T(x) T(y) T(z) at the tool.
//   Approach::ModInc Modified Incremental (Sec. 8, Eq. 24-25): Inc plus the joint offsets
//                    D_i = Rz(dq_i) / Tz(dq_i) at each joint's motion, then the B and C
//                    terms redundant with them eliminated.
// Elimination (identifiability.hpp): candidates are ordered, and a candidate is dropped
// when its identification column over many configurations lies in the span of the
// columns kept before it. ModInc puts every dq_i first (kept unless truly
// unobservable), then all candidates in chain order. ED&H puts its joint offsets first
// too (so they stay explicit, and a prismatic joint loses two translations), then
// chain order, with the gripper's rotations last when G < 6 (the tool point stays in
// Cartesian terms). Inc keeps chain order. With G < 6 only the G measured rows count,
// which drops the 6 - G terms the measurement cannot see.
//
// Parallel axes: two axes count as parallel when the sine of their angle is below
// kParallelTolerance (0.1, i.e. 5.7 deg). Below it D&H's offset h = l / angle would run
// beyond ten link lengths and grows without bound, so the parallel forms are used;
// above it D&H is far from its singularity.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "model/chain.hpp"
#include "model/identifiability.hpp"
#include "model/robot.hpp"
#include "rcal/rcal_kinematics.h"

namespace rcal {

enum class Approach : unsigned char { EDH, Inc, ModInc };
enum class ParamKind : unsigned char { Rotation, Translation };

/// "edh", "inc", "modinc"; throws UsageError for anything else.
Approach parse_approach(const std::string& text);
const char* approach_name(Approach a);  ///< "edh" | "inc" | "modinc"
const char* kind_name(ParamKind k);     ///< "rotation" | "translation"

/// Sine of the angle below which two axes are treated as parallel (see the file comment).
constexpr double kParallelTolerance = 0.1;
/// The base is Hayati when z_G is parallel to joint 1's axis and the two lines are more
/// than this fraction of length_scale() apart; closer, the Eq. 33 form is used (a Hayati
/// base with l0 near 0 is not parametrically continuous).
constexpr double kBaseApartFraction = 0.01;

/// One error parameter of a model.
struct Parameter {
    /// The chapter's notation in ASCII: inc/modinc "dalpha0", "dbeta0", "da0", "db0",
    /// "dq1", ..., gripper "dalpha6", "dbeta6", "dgamma6", "da6", "db6", "dc6"; edh the
    /// quantity whose error it is: "theta1", "h1", "l1", "phi1", "beta2", gripper
    /// "gamma6", "beta6", "alpha6", "c6", "b6", "a6", base "theta0", "h0", "l0", "phi0",
    /// "beta0" or "X0", "Y0", "chi0", "psi0" (Eq. 33).
    std::string name;
    ParamKind kind = ParamKind::Rotation;
    std::string frame;      ///< "base", "link 2", "joint 3", "gripper"
    double nominal = 0.0;   ///< SI value of the underlying quantity [rad or m]; 0 for incremental errors
    bool external = false;  ///< in the span of a rigid motion of the base or the tool (Eq. 13)
    int factor = -1;        ///< index into ErrorModel::chain.factors
    int joint_offset = -1;  ///< 0-based joint whose zero offset this is (its error adds to q), or -1
};

/// A candidate dropped by the elimination.
struct Elimination {
    std::string name;
    ParamKind kind = ParamKind::Rotation;
    std::vector<std::string> redundant_with;  ///< kept parameters whose combination it is
    /// SI: column(name) = sum coefficients[k] * column(redundant_with[k]); one unit of
    /// the eliminated parameter acts as that combination of the kept ones.
    std::vector<double> coefficients;
    /// "redundant", "not seen with G = 5", "no effect on the tool" or "not identifiable
    /// in this geometry".
    std::string reason;
};

/// How well the kept set is determined over the analysis configurations (Sec. 9).
struct Identifiability {
    int configurations = 0;  ///< poses stacked (kAnalysisConfigurations)
    int rank = 0;            ///< numerical rank of the kept columns (== params.size())
    double condition = 0.0;  ///< condition number of the column-normalised identification matrix
};

struct ErrorModel {
    Approach approach = Approach::ModInc;
    int R = 0;
    int P = 0;
    int G = 6;
    int N = 0;  ///< 4R + 2P + G (Eq. 12): the size of a complete minimal model
    /// Internal parameters found: those not in the span of a rigid motion of the base
    /// and of the tool. Eq. 13's 4R + 2P - 6 holds when those 6 + G motions are
    /// independent; where they overlap (every revolute axis parallel: the vertical
    /// translation is shared; no revolute joint: all translations are), more of the
    /// parameters are internal, e.g. a PPP gantry's 3 squareness angles.
    int N_internal = 0;
    /// The factor chain; kept parameter k sits on the factor with param == k
    /// (k = 0..params.size()-1); eliminated candidates carry no param. chain.fk(q, delta)
    /// with delta = 0 is the robot's nominal kinematics.
    Chain chain;
    /// The kept MCPC set in chain order: N of them, fewer if geometry-deficient.
    std::vector<Parameter> params;
    std::vector<Elimination> eliminated;  ///< the candidates dropped, in chain order
    /// Non-empty exactly when params.size() < N: the parameters of the complete set the
    /// same approach keeps for this robot moved slightly off its special geometry (tool
    /// point, then tool orientation, then everything) that cannot be identified here.
    /// The elimination then takes that complete set first, so these are exactly the
    /// ones dropped from it, N - params.size() names (see replaced), each in eliminated
    /// with its relation to the kept ones.
    std::vector<std::string> deficient;
    /// Candidates outside that complete set that this geometry keeps: (the dropped
    /// member whose role it takes over, not counted in deficient, or "" when none can be
    /// singled out, and then deficient has one name more; the candidate kept).
    std::vector<std::pair<std::string, std::string>> replaced;
    Identifiability identifiability;

    int N_internal_eq13() const { return 4 * R + 2 * P - 6; }  ///< Eq. 13's count
};

/// How much of the analysis build_error_model does.
enum class ModelDetail : unsigned char {
    Full,       ///< everything (what `rcal model` prints)
    /// What a fit needs: the same kept set, chain, identifiability and deficient names
    /// as Full, without the external/internal split (every `external` false,
    /// N_internal 0), without the relations of the eliminated candidates (empty
    /// redundant_with) and without the G = 6 comparison behind their reasons (which
    /// are "redundant" or "no effect on the tool", or "not identifiable in this
    /// geometry"). About a quarter of Full's time.
    Parameters
};

/// Builds the MCPC error model of robot by approach (see the file comment), G from
/// robot.measure. Deterministic: the same description gives the same model on every
/// run and machine. Throws ComputeError if the construction meets a geometry it cannot
/// handle or the numerical analysis fails. Cost: a few rank-revealing QRs of
/// (G * kAnalysisConfigurations) x (about 5n + 18) matrices, a few milliseconds
/// (one such QR with ModelDetail::Parameters on a complete geometry).
ErrorModel build_error_model(const Robot& robot, Approach approach, ModelDetail detail = ModelDetail::Full);

/// The per-parameter frames of model for parameter errors delta (params.size() long,
/// or empty for zero); run rcal_compute_fk(&frames.model, ...) per pose, then
/// identification_rows. Build once per delta.
ParamFrames model_frames(const ErrorModel& model, const Eigen::VectorXd& delta);

/// The G x N identification rows of one pose (row-major, out[r * N + k], task rows as
/// in identifiability.hpp): fk must be rcal_compute_fk(&frames.model, ...) at the pose.
/// No allocation; reentrant.
void identification_rows(const ErrorModel& model, const ParamFrames& frames, const rcal_data_t& fk, double* out);

}  // namespace rcal
