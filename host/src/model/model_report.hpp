// What `rcal model` prints, built here so the command only parses and prints: the
// error-parameter set of a robot as the text table or the JSON object of INTERFACE
// §3-4, and the warning when a geometry cannot identify the complete model. Also
// `rcal fk`'s nominal tool pose and its two shapes.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/error_model.hpp"
#include "model/robot.hpp"

namespace rcal {

/// "" when the model is complete; else the sentence that names the parameters this
/// geometry cannot identify (and what is estimated in their stead).
std::string model_warning(const Robot& robot, const ErrorModel& m);

/// The model as a table in the robot file's units (internal_only: only the internal
/// parameters), with the eliminated candidates and their Jacobian-column relations.
std::string format_model_table(const Robot& robot, const ErrorModel& m, Approach approach, bool internal_only);

/// The model as the JSON object of INTERFACE §4 (`rcal model --json`), indented 2.
std::string format_model_json(const Robot& robot, const ErrorModel& m, Approach approach, bool internal_only);

/// The nominal tool pose G_T_tool [m] for joint readings q_file (robot file units),
/// through the compiled chain and the firmware's FK, what a controller runs. Throws
/// ComputeError for a compiled chain the firmware refuses, UsageError when the FK
/// refuses the joints (not finite in SI).
Eigen::Isometry3d nominal_tool_pose(const Robot& robot, const Eigen::VectorXd& q_file);

/// `rcal fk`'s output for the pose T: the table (xyz in the length unit, rpy in the
/// angle unit, the tool z axis) or, json, one JSON line.
std::string format_tool_pose(const Robot& robot, const Eigen::Isometry3d& T, bool json);

}  // namespace rcal
