#include "fit/statistics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "data/split.hpp"
#include "model/geometry.hpp"
#include "rcal/rcal_kinematics.h"
#include "util/errors.hpp"
#include "util/format.hpp"

namespace rcal {

namespace {

constexpr double kMm = 1e3;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

double norm3(const rcal_real_t* v)
{
    const auto a = static_cast<double>(v[0]);
    const auto b = static_cast<double>(v[1]);
    const auto c = static_cast<double>(v[2]);
    return std::sqrt(a * a + b * b + c * c);
}

// NaN (no poses; the s.dev. of one) as JSON null.
nlohmann::ordered_json number(const double v)
{
    return std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
}

nlohmann::ordered_json summary_json(const ErrorSummary& s)
{
    return {{"mean", number(s.mean)}, {"std", number(s.std)}, {"max", number(s.max)}, {"rms", number(s.rms)}};
}

std::string cell(const double v, const int decimals, const int width)
{
    char buf[48];
    if (std::isnan(v)) {
        std::snprintf(buf, sizeof(buf), "%*s", width, "-");
    } else {
        std::snprintf(buf, sizeof(buf), "%*.*f", width, decimals, v);
    }
    return buf;
}

std::string pad(const std::string& s, const size_t width)
{
    return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

std::string lpad(const std::string& s, const size_t width)
{
    return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

std::string center(const std::string& s, const size_t width)
{
    if (s.size() >= width) {
        return s;
    }
    const size_t left = (width - s.size() + 1) / 2;
    return std::string(left, ' ') + s + std::string(width - s.size() - left, ' ');
}

void trim_right(std::string& s)
{
    while (!s.empty() && s.back() == ' ') {
        s.pop_back();
    }
}

enum class Quantity : unsigned char { Position, Axis, Orientation };

const std::optional<ErrorSummary>* angle_block(const Statistics& s, const Quantity q)
{
    return q == Quantity::Axis ? &s.axis_deg : &s.orientation_deg;
}

std::optional<ErrorSummary> pick(const Statistics& s, const Quantity q)
{
    if (q == Quantity::Position) {
        return s.position_mm;
    }
    return *angle_block(s, q);
}

std::string format_table(const std::vector<TableRow>& rows, const Quantity q)
{
    const char* title = q == Quantity::Position ? "position error (mm)"
                        : q == Quantity::Axis   ? "tool axis error (deg)"
                                                : "orientation error (deg)";
    const int decimals = q == Quantity::Position ? 3 : 4;
    const bool timed = std::any_of(rows.begin(), rows.end(), [](const TableRow& r) { return r.seconds.has_value(); });
    size_t label_width = 6;
    for (const auto& r : rows) {
        label_width = std::max(label_width, r.label.size() + 1);
    }
    const int w = 9;  // width of one number column
    const std::string lead = pad("", label_width) + (timed ? lpad("", 10) : "") + lpad("", 7);
    std::string out = std::string(title) + "\n" + lead;
    for (const char* set : {"calibration set", "control set", "complete set"}) {
        out += " " + center(set, static_cast<size_t>(3 * w));
    }
    trim_right(out);
    out += "\n";
    out += pad("", label_width) + (timed ? lpad("time", 10) : "") + lpad("poses", 7);
    for (int set = 0; set < 3; ++set) {
        out += " " + lpad("average", w) + lpad("s.dev.", w) + lpad("max", w);
    }
    out += "\n";
    for (const auto& r : rows) {
        out += pad(r.label, label_width);
        if (timed) {
            char buf[32];
            if (r.seconds) {
                std::snprintf(buf, sizeof(buf), "%9.3fs", *r.seconds);
            } else {
                std::snprintf(buf, sizeof(buf), "%10s", "-");
            }
            out += buf;
        }
        out += lpad(std::to_string(r.calibration.poses), 7);
        for (const Statistics* s : {&r.calibration, &r.control, &r.complete}) {
            const std::optional<ErrorSummary> e = pick(*s, q);
            out += " ";
            if (s->poses == 0 || !e) {
                out += std::string(static_cast<size_t>(3 * w), ' ');
                continue;
            }
            out += cell(e->mean, decimals, w) + cell(e->std, decimals, w) + cell(e->max, decimals, w);
        }
        trim_right(out);
        out += "\n";
    }
    return out;
}

}  // namespace

PoseErrors compute_pose_errors(const rcal_model_t& model, const Dataset& data)
{
    if (rcal_model_validate(&model) != RCAL_OK) {
        throw ComputeError("the compiled chain is invalid (" + std::string(rcal_status_str(rcal_model_validate(&model))) +
                           ")");
    }
    if (static_cast<int>(model.joint_count) != data.joint_count) {
        throw ComputeError("the chain has " + std::to_string(model.joint_count) + " joints, the data " +
                           std::to_string(data.joint_count));
    }
    PoseErrors e;
    e.G = data.G;
    const size_t K = data.poses.size();
    e.position.resize(K);
    if (data.G >= 5) {
        e.axis.resize(K);
    }
    if (data.G == 6) {
        e.orientation.resize(K);
    }
    rcal_data_t work;
    rcal_data_init(&work, &model);
    for (size_t k = 0; k < K; ++k) {
        const Pose& p = data.poses[k];
        rcal_real_t q[RCAL_MAX_JOINTS];
        for (Eigen::Index j = 0; j < p.q.size(); ++j) {
            q[j] = static_cast<rcal_real_t>(p.q[j]);
        }
        if (rcal_compute_fk(&model, &work, q) != RCAL_OK) {
            throw ComputeError(data.file + ":" + std::to_string(p.line) + ": forward kinematics failed");
        }
        const rcal_transform_t measured = to_firmware(p.world_T_tool());
        const rcal_transform_t* predicted = rcal_get_tool_pose(&work);
        rcal_real_t d[6];
        rcal_axis_diff(&measured, predicted, d);
        e.position[k] = norm3(d);
        if (data.G >= 5) {
            e.axis[k] = norm3(d + 3);
        }
        if (data.G == 6) {
            rcal_pose_diff(&measured, predicted, d);
            e.orientation[k] = norm3(d + 3);
        }
    }
    return e;
}

ErrorSummary summarize_values(const std::vector<double>& values, const std::vector<size_t>& subset, const double scale)
{
    ErrorSummary s;
    const size_t n = subset.size();
    if (n == 0) {
        s.mean = s.std = s.max = s.rms = kNaN;
        return s;
    }
    double sum = 0.0;
    double sum_sq = 0.0;
    double max = 0.0;
    for (const size_t i : subset) {
        const double v = values[i] * scale;
        sum += v;
        sum_sq += v * v;
        max = std::max(max, v);
    }
    const double mean = sum / static_cast<double>(n);
    // Two passes: the deviations from the mean, not sum_sq - n mean^2, which loses
    // the digits that matter when the spread is small against the mean.
    double dev = 0.0;
    for (const size_t i : subset) {
        const double d = values[i] * scale - mean;
        dev += d * d;
    }
    s.mean = mean;
    s.std = n > 1 ? std::sqrt(dev / static_cast<double>(n - 1)) : kNaN;
    s.max = max;
    s.rms = std::sqrt(sum_sq / static_cast<double>(n));
    return s;
}

Statistics summarize(const PoseErrors& errors, const std::vector<size_t>& subset)
{
    Statistics s;
    s.poses = subset.size();
    s.position_mm = summarize_values(errors.position, subset, kMm);
    if (errors.G >= 5) {
        s.axis_deg = summarize_values(errors.axis, subset, kDegPerRad);
    }
    if (errors.G == 6) {
        s.orientation_deg = summarize_values(errors.orientation, subset, kDegPerRad);
    }
    return s;
}

Statistics summarize(const PoseErrors& errors)
{
    std::vector<size_t> all(errors.position.size());
    for (size_t i = 0; i < all.size(); ++i) {
        all[i] = i;
    }
    return summarize(errors, all);
}

nlohmann::ordered_json statistics_json(const Statistics& stats)
{
    nlohmann::ordered_json j = {{"poses", stats.poses}, {"position_mm", summary_json(stats.position_mm)}};
    if (stats.axis_deg) {
        j["axis_deg"] = summary_json(*stats.axis_deg);
    }
    if (stats.orientation_deg) {
        j["orientation_deg"] = summary_json(*stats.orientation_deg);
    }
    return j;
}

std::string format_statistics(const Statistics& stats)
{
    const int w = 10;
    std::string out = pad("", 18) + lpad("poses", 7) + lpad("mean", w) + lpad("s.dev.", w) + lpad("max", w) +
                      lpad("rms", w) + "\n";
    auto row = [&](const char* label, const ErrorSummary& e, const int decimals) {
        out += pad(label, 18) + lpad(std::to_string(stats.poses), 7) + cell(e.mean, decimals, w) +
               cell(e.std, decimals, w) + cell(e.max, decimals, w) + cell(e.rms, decimals, w) + "\n";
    };
    row("position (mm)", stats.position_mm, 3);
    if (stats.axis_deg) {
        row("tool axis (deg)", *stats.axis_deg, 4);
    }
    if (stats.orientation_deg) {
        row("orientation (deg)", *stats.orientation_deg, 4);
    }
    out += "s.dev. is the sample standard deviation (n - 1).\n";
    return out;
}

std::string format_tables(const std::vector<TableRow>& rows)
{
    if (rows.empty()) {
        return "";
    }
    std::string out = format_table(rows, Quantity::Position);
    const Statistics& first = rows.front().complete;
    if (first.axis_deg) {
        out += "\n" + format_table(rows, Quantity::Axis);
    }
    if (first.orientation_deg) {
        out += "\n" + format_table(rows, Quantity::Orientation);
    }
    out += "s.dev. is the sample standard deviation (n - 1); positions in mm, angles in deg.\n";
    return out;
}

std::string format_eval(const Robot& robot, const std::string& label, const Dataset& data, const PoseErrors& errors)
{
    const Statistics all = summarize(errors);
    std::string text = robot.name + " (" + robot.joint_string() + ", G = " + std::to_string(robot.G()) + "): " + label +
                       " chain on " + data.file + "\n" + format_statistics(all);
    if (data.has_set) {
        const Split split = split_by_set_column(data);
        TableRow row;
        row.label = label;
        row.calibration = summarize(errors, split.calibration);
        row.control = summarize(errors, split.control);
        row.complete = all;
        text += "\nby the data's set column:\n" + format_tables({row});
    }
    return text;
}

}  // namespace rcal
