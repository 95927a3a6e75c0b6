// How far a compiled chain's predictions are from the measurements: per-pose errors
// (firmware FK, the same code the robot runs), their summaries, and the reports of
// INTERFACE §4 (JSON blocks) and of the chapter's Tables 4-7 (text).
//
// Summaries use the sample standard deviation (divisor n - 1), as the chapter's
// "s. dev." does; lengths are reported in mm and angles in deg whatever the robot's
// file units.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "data/dataset.hpp"
#include "rcal/rcal_model.h"

namespace rcal {

/// Per-pose errors of a chain on a data set (one entry per pose, file order).
struct PoseErrors {
    int G = 3;
    std::vector<double> position;     ///< |p_measured - p_predicted| [m]
    std::vector<double> axis;         ///< angle between measured and predicted tool z axes [rad]; G >= 5, else empty
    std::vector<double> orientation;  ///< rotation angle of R_measured R_predicted^T [rad]; G = 6, else empty
};

/// The errors of model's predictions (rcal_compute_fk at each pose's joints) against
/// data. Throws ComputeError if model fails rcal_model_validate or its joint count
/// differs from the data's. O(poses).
PoseErrors compute_pose_errors(const rcal_model_t& model, const Dataset& data);

/// Summary of a sample of non-negative errors. All NaN for no values; std is the
/// sample standard deviation (n - 1), NaN for one value.
struct ErrorSummary {
    double mean = 0.0;
    double std = 0.0;
    double max = 0.0;
    double rms = 0.0;
};

/// mean, sample std, max and rms of values, each multiplied by scale (e.g. 1000 for m -> mm).
ErrorSummary summarize_values(const std::vector<double>& values, const std::vector<size_t>& subset, double scale);

/// The statistics block of INTERFACE §4 for a set of poses.
struct Statistics {
    size_t poses = 0;
    ErrorSummary position_mm;
    std::optional<ErrorSummary> axis_deg;         ///< G >= 5
    std::optional<ErrorSummary> orientation_deg;  ///< G = 6
};

/// Statistics of the poses listed in subset (indices into errors' vectors).
Statistics summarize(const PoseErrors& errors, const std::vector<size_t>& subset);
/// Statistics of every pose.
Statistics summarize(const PoseErrors& errors);

/// {"poses": K, "position_mm": {"mean", "std", "max", "rms"}, "axis_deg": {...},
/// "orientation_deg": {...}}, keys in that order; the angle blocks only where
/// measured, NaN as null.
nlohmann::ordered_json statistics_json(const Statistics& stats);

/// A text block for one set of poses: a row per measured quantity with poses, mean,
/// s.dev., max, rms, and a line saying s.dev. is the sample standard deviation.
std::string format_statistics(const Statistics& stats);

/// One row of a chapter-style table (Tables 4-7): e.g. "before" and "after", or one
/// row per solver.
struct TableRow {
    std::string label;
    std::optional<double> seconds;  ///< the time column, shown if any row has one
    Statistics calibration;
    Statistics control;             ///< poses == 0: the control columns stay blank
    Statistics complete;
};

/// The tables of Tables 4-7: columns calibration set, control set, complete set, each
/// with average / s.dev. / max, after the label, time and calibration pose count.
/// One table for positions (mm), and one each for axis and orientation errors (deg)
/// where the rows measured them; a closing note on s.dev. (n - 1).
std::string format_tables(const std::vector<TableRow>& rows);

/// `rcal eval`'s text: "ROBOT (JOINTS, G = g): LABEL chain on FILE", the statistics of
/// every pose (format_statistics) and, when the data has a set column, the table by
/// set (format_tables, one row named label).
std::string format_eval(const Robot& robot, const std::string& label, const Dataset& data, const PoseErrors& errors);

}  // namespace rcal
