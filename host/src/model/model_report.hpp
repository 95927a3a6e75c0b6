// What `rcal model` prints, built here so the command only parses and prints: the
// error-parameter set of a robot as the text table or the JSON object of INTERFACE
// §3-4, and the warning when a geometry cannot identify the complete model.
#pragma once

#include <string>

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

}  // namespace rcal
