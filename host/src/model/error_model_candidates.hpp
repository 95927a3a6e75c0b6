// Internal to the error models: the redundant candidate sets each approach starts from,
// before the elimination of Sec. 9 (error_model.cpp) keeps the MCPC subset.
#pragma once

#include <string>
#include <vector>

#include "model/chain.hpp"
#include "model/error_model.hpp"
#include "model/robot.hpp"

namespace rcal {

/// A candidate chain: candidate k sits on the factor with param == k, and the
/// candidates are numbered in chain order.
struct Candidates {
    Chain chain;
    std::vector<Parameter> params;  ///< external is not set yet
    std::vector<int> order;         ///< elimination order (highest priority first)

    /// Appends f; when name is non-empty it becomes candidate params.size() with the
    /// given frame, the factor's value as nominal (incremental errors pass value 0).
    void add(Factor f, const std::string& name = "", const std::string& frame = "", int joint_offset = -1);
};

/// Inc (Sec. 6) or, with offsets, the ModInc candidates (Sec. 8) before elimination.
Candidates incremental_candidates(const Robot& robot, bool offsets);

/// The ED&H candidates (Sec. 5), including the 2 redundant ones per prismatic joint.
/// Throws ComputeError if the rebuilt frames do not reproduce the nominal kinematics.
Candidates edh_candidates(const Robot& robot);

}  // namespace rcal
