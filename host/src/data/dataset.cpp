#include "data/dataset.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

constexpr double kUnitTolerance = 1e-6;

// "q<k>" with k a positive decimal number without leading zeros; 0 otherwise.
int joint_column_number(const std::string& name)
{
    if (name.size() < 2 || name[0] != 'q' || name[1] == '0') {
        return 0;
    }
    int k = 0;
    for (size_t i = 1; i < name.size(); ++i) {
        if (name[i] < '0' || name[i] > '9' || k > 1000) {
            return 0;
        }
        k = 10 * k + (name[i] - '0');
    }
    return k;
}

std::string joint_range(const Robot& robot)
{
    const int n = robot.joint_count();
    return n == 1 ? "q1" : "q1..q" + std::to_string(n);
}

// The columns of a group (ux uy uz, or qw qx qy qz): all of them, or none when the
// group is not required.
std::optional<std::vector<size_t>> group(const CsvTable& t, const std::vector<std::string>& names, const bool required,
                                         const std::string& why_required)
{
    size_t present = 0;
    for (const auto& c : names) {
        present += t.has(c) ? 1U : 0U;
    }
    if (present == 0 && !required) {
        return std::nullopt;
    }
    std::vector<size_t> idx;
    for (const auto& c : names) {
        if (!t.has(c)) {
            const std::string why =
                required ? why_required : "the " + names.front() + ".." + names.back() + " columns come together";
            throw InputError(t.file(), t.header_line(), "missing column '" + c + "' (" + why + ")");
        }
        idx.push_back(t.require(c));
    }
    return idx;
}

std::string names_text(const std::vector<std::string>& names)
{
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) {
        s += (i ? ", '" : "'") + names[i] + "'";
    }
    return s;
}

// The group's numbers (3 or 4 of them, the rest 0), checked to be a unit vector
// within 1e-6.
Eigen::Vector4d unit_vector(const CsvTable& t, const size_t row, const std::vector<size_t>& cols,
                            const std::vector<std::string>& names, const char* what)
{
    Eigen::Vector4d v = Eigen::Vector4d::Zero();
    for (size_t i = 0; i < cols.size() && i < 4; ++i) {
        v[static_cast<Eigen::Index>(i)] = t.number(row, cols[i]);
    }
    const double norm = v.norm();
    if (!(std::abs(norm - 1.0) <= kUnitTolerance)) {
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%.9g", norm);
        throw InputError(t.file(), t.line(row),
                         "columns " + names_text(names) + ": the " + what + " has norm " + buf +
                             ", not 1 within 1e-6");
    }
    return v / norm;
}

}  // namespace

Eigen::Isometry3d Pose::world_T_tool() const
{
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotation;
    T.translation() = position;
    return T;
}

Eigen::Matrix3d rotation_with_z(const Eigen::Vector3d& z)
{
    // The smallest rotation taking (0, 0, 1) onto a unit vector u with u_z >= 0
    // (Rodrigues; well conditioned there). For z_z < 0, a half turn about x first.
    auto smallest = [](const Eigen::Vector3d& u) {
        const Eigen::Vector3d v(-u.y(), u.x(), 0.0);  // (0, 0, 1) x u
        Eigen::Matrix3d K;
        K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
        return Eigen::Matrix3d(Eigen::Matrix3d::Identity() + K + K * K / (1.0 + u.z()));
    };
    if (z.z() >= 0.0) {
        return smallest(z);
    }
    const Eigen::Matrix3d half_turn_x = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    return half_turn_x * smallest(half_turn_x * z);
}

Dataset dataset_from_table(const CsvTable& t, const Robot& robot)
{
    const int n = robot.joint_count();
    const int G = robot.G();
    const std::vector<std::string> axis_names = {"ux", "uy", "uz"};
    const std::vector<std::string> quat_names = {"qw", "qx", "qy", "qz"};
    for (const auto& c : t.columns()) {
        const int k = joint_column_number(c);
        if (k > n) {
            throw InputError(t.file(), t.header_line(),
                             "wrong joint count: column '" + c + "', but robot '" + robot.name + "' has " +
                                 std::to_string(n) + " joint" + (n == 1 ? "" : "s") + " (" + joint_range(robot) + ")");
        }
        const bool known = k > 0 || c == "x" || c == "y" || c == "z" || c == "id" || c == "set" || c == "ux" ||
                           c == "uy" || c == "uz" || c == "qw" || c == "qx" || c == "qy" || c == "qz";
        if (!known) {
            throw InputError(t.file(), t.header_line(),
                             "unknown column '" + c + "' (known: id, set, " + joint_range(robot) +
                                 ", x, y, z, ux, uy, uz, qw, qx, qy, qz)");
        }
    }
    std::vector<size_t> qcol;
    for (int i = 1; i <= n; ++i) {
        const std::string c = "q" + std::to_string(i);
        if (!t.has(c)) {
            throw InputError(t.file(), t.header_line(),
                             "wrong joint count: column '" + c + "' is missing; robot '" + robot.name + "' has " +
                                 std::to_string(n) + " joint" + (n == 1 ? "" : "s") + " (" + joint_range(robot) + ")");
        }
        qcol.push_back(t.require(c));
    }
    const size_t xcol[3] = {t.require("x"), t.require("y"), t.require("z")};
    const auto ucol = group(t, axis_names, G == 5, "measure: axis needs the tool axis");
    const auto qwcol = group(t, quat_names, G == 6, "measure: pose needs the orientation quaternion");
    const auto idcol = t.find("id");
    const auto setcol = t.find("set");
    if (t.rows() == 0) {
        throw InputError(t.file(), t.header_line(), "no data rows");
    }

    Dataset d;
    d.file = t.file();
    d.G = G;
    d.joint_count = n;
    d.has_id = idcol.has_value();
    d.has_set = setcol.has_value();
    d.poses.resize(t.rows());
    const double length = robot.units.length_to_si;
    JointVector joint_scale(n);
    for (int i = 0; i < n; ++i) {
        joint_scale[i] = robot.joint_to_si(i);
    }
    for (size_t r = 0; r < t.rows(); ++r) {
        Pose& p = d.poses[r];
        p.line = t.line(r);
        p.q.resize(n);
        for (int i = 0; i < n; ++i) {
            p.q[i] = t.number(r, qcol[static_cast<size_t>(i)]) * joint_scale[i];
        }
        for (int i = 0; i < 3; ++i) {
            p.position[i] = t.number(r, xcol[i]) * length;
        }
        Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
        if (ucol) {
            axis = unit_vector(t, r, *ucol, axis_names, "axis").head<3>();
        }
        Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
        if (qwcol) {
            const Eigen::Vector4d w = unit_vector(t, r, *qwcol, quat_names, "quaternion");
            rotation = Eigen::Quaterniond(w[0], w[1], w[2], w[3]).toRotationMatrix();
        }
        if (G == 6) {
            p.rotation = rotation;
            p.axis = rotation.col(2);
        } else if (G == 5) {
            p.axis = axis;
            p.rotation = rotation_with_z(axis);
        }
        if (idcol) {
            p.id = t.text(r, *idcol);
        }
        if (setcol) {
            const std::string_view s = t.cell(r, *setcol);
            if (s == "cal") {
                p.set = PoseSet::Calibration;
            } else if (s == "ctl") {
                p.set = PoseSet::Control;
            } else {
                throw InputError(t.file(), t.line(r), "column 'set': '" + std::string(s) + "' must be cal or ctl");
            }
        }
    }
    return d;
}

Dataset parse_dataset(const std::string& text, const std::string& file, const Robot& robot)
{
    return dataset_from_table(CsvTable::parse(text, file), robot);
}

Dataset load_dataset(const std::string& path, const Robot& robot)
{
    return dataset_from_table(CsvTable::load(path), robot);
}

std::string format_dataset(const Dataset& data, const Robot& robot, const std::vector<std::string>& comments)
{
    constexpr int kDigits = 12;
    const int n = robot.joint_count();
    std::vector<std::string> columns;
    if (data.has_id) {
        columns.emplace_back("id");
    }
    for (int i = 1; i <= n; ++i) {
        columns.push_back("q" + std::to_string(i));
    }
    columns.insert(columns.end(), {"x", "y", "z"});
    if (data.G == 5) {
        columns.insert(columns.end(), {"ux", "uy", "uz"});
    } else if (data.G == 6) {
        columns.insert(columns.end(), {"qw", "qx", "qy", "qz"});
    }
    if (data.has_set) {
        columns.emplace_back("set");
    }
    std::vector<std::vector<std::string>> rows;
    rows.reserve(data.poses.size());
    for (const Pose& p : data.poses) {
        std::vector<std::string> row;
        row.reserve(columns.size());
        if (data.has_id) {
            row.push_back(p.id);
        }
        for (int i = 0; i < n; ++i) {
            row.push_back(format_csv_number(p.q[i] / robot.joint_to_si(i), kDigits));
        }
        for (int i = 0; i < 3; ++i) {
            row.push_back(format_csv_number(p.position[i] / robot.units.length_to_si, kDigits));
        }
        if (data.G == 5) {
            for (int i = 0; i < 3; ++i) {
                row.push_back(format_csv_number(p.axis[i], kDigits));
            }
        } else if (data.G == 6) {
            Eigen::Quaterniond q(p.rotation);
            if (q.w() < 0.0) {
                q.coeffs() = -q.coeffs();
            }
            for (const double v : {q.w(), q.x(), q.y(), q.z()}) {
                row.push_back(format_csv_number(v, kDigits));
            }
        }
        if (data.has_set) {
            row.emplace_back(p.set == PoseSet::Control ? "ctl" : "cal");
        }
        rows.push_back(std::move(row));
    }
    return format_csv_cells(columns, rows, comments);
}

void save_dataset(const std::string& path, const Dataset& data, const Robot& robot,
                  const std::vector<std::string>& comments)
{
    write_file_atomic(path, format_dataset(data, robot, comments));
}

}  // namespace rcal
