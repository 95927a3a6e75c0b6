// Measurement data (INTERFACE §2): one measured pose per CSV row, read strictly on top
// of CsvTable and held in SI (m, rad) in the measurement frame G. Used for pose
// measuring and pose matching alike (the file does not say which side is noisy).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/robot.hpp"
#include "rcal/rcal_config.h"
#include "util/csv.hpp"

namespace rcal {

/// Joint values of one pose: a vector of at most RCAL_MAX_JOINTS entries, stored
/// inline (no heap allocation per pose).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RCAL_MAX_JOINTS, 1>;

/// The `set` column: which half of the calibration/control split a row belongs to.
enum class PoseSet : unsigned char {
    Unassigned,   ///< the file has no set column
    Calibration,  ///< "cal"
    Control       ///< "ctl"
};

struct Pose {
    JointVector q;                                           ///< joint readings [rad | m], one per joint
    Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< measured tool point in G [m]
    /// Measured tool z axis in G, unit: the ux uy uz columns (G = 5), the rotation's z
    /// column (G = 6), (0, 0, 1) and unmeasured for G = 3.
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    /// Measured tool orientation G_R_tool: from the quaternion (G = 6); for G = 5 a
    /// rotation whose z column is `axis` (its x, y columns unmeasured); identity for G = 3.
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    std::string id;                                          ///< the id column, "" without one
    PoseSet set = PoseSet::Unassigned;
    int line = 0;                                            ///< source line, for messages

    /// position and rotation as one transform G_T_tool (see `rotation` for G < 6).
    Eigen::Isometry3d world_T_tool() const;
};

struct Dataset {
    std::string file;            ///< where it came from, for messages
    int G = 3;                   ///< task coordinates carried: the robot's measure (3, 5, 6)
    int joint_count = 0;
    bool has_id = false;         ///< the file had an id column
    bool has_set = false;        ///< the file had a set column
    std::vector<Pose> poses;     ///< in file order; at least one
};

/// Reads data for robot: q1..qn (robot units), x y z (robot length unit), ux uy uz
/// (required for G = 5), qw qx qy qz (required for G = 6), optional id and set.
/// Column order is free. Throws InputError "FILE:LINE: what" naming the column for: a
/// missing column; a q column beyond q<n> or a missing one ("wrong joint count",
/// naming the robot and its n); an unknown column; an incomplete axis or quaternion
/// group; a cell that is empty, not a number, NaN or Inf; an axis or quaternion whose
/// norm is off 1 by more than 1e-6; a set other than cal or ctl; no data rows.
/// Columns the robot's measure does not use (ux.. for G = 3) are checked, then ignored.
/// Nothing is returned from a file with a bad row. O(rows).
Dataset load_dataset(const std::string& path, const Robot& robot);
Dataset parse_dataset(const std::string& text, const std::string& file, const Robot& robot);
Dataset dataset_from_table(const CsvTable& table, const Robot& robot);

/// The data as CSV text that load_dataset reads back: id (if has_id), q1..qn, x y z,
/// then ux uy uz (G = 5) or qw qx qy qz (G = 6, qw >= 0), then set (if has_set); robot
/// units, 12 significant digits; each comment a "# " line before the header.
std::string format_dataset(const Dataset& data, const Robot& robot, const std::vector<std::string>& comments = {});

/// format_dataset written whole or not at all (write_file_atomic).
void save_dataset(const std::string& path, const Dataset& data, const Robot& robot,
                  const std::vector<std::string>& comments = {});

/// A rotation whose z column is the unit vector z (the x, y columns follow from z
/// alone: the smallest turn from G's z axis for z_z >= 0); for G = 5 data.
Eigen::Matrix3d rotation_with_z(const Eigen::Vector3d& z);

}  // namespace rcal
