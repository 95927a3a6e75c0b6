// The robot description (INTERFACE §1): what a user writes in ROBOT.yaml, held in SI
// units (m, rad). The only place that reads YAML robot files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "util/format.hpp"

namespace rcal {

enum class JointType : unsigned char { Revolute, Prismatic };
enum class Convention : unsigned char { DH, MDH };

/// Measured task coordinates: G = 3 (tool point), 5 (point + tool z axis), 6 (pose).
enum class Measure : unsigned char { Position = 3, Axis = 5, Pose = 6 };

struct Units {
    std::string length = "mm";  ///< "mm" or "m"
    std::string angle = "deg";  ///< "deg" or "rad"
    double length_to_si = 1e-3;
    double angle_to_si = kRadPerDeg;
};

/// One joint row. theta, alpha [rad]; d, a [m]; limits in joint units (rad or m).
struct JointDesc {
    JointType type = JointType::Revolute;
    double theta = 0.0;
    double d = 0.0;
    double a = 0.0;
    double alpha = 0.0;
    double lower = 0.0;
    double upper = 0.0;
    int line = 0;  ///< line of this row in the source file, for messages
};

struct Robot {
    std::string name;
    std::string source;  ///< file it came from ("" if built in code)
    Units units;
    Convention convention = Convention::DH;
    bool base_auto = false;                                          ///< "base: auto"
    Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();  ///< frame 0 in G
    std::vector<JointDesc> joints;
    Eigen::Isometry3d flange_T_tool = Eigen::Isometry3d::Identity();  ///< tool in last link frame
    Measure measure = Measure::Pose;

    int joint_count() const { return static_cast<int>(joints.size()); }
    int G() const { return static_cast<int>(measure); }
    int revolute_count() const;
    int prismatic_count() const;
    /// "RRPRRR"
    std::string joint_string() const;
    /// Scale factors from the file's units to SI for joint values of joint i.
    double joint_to_si(int i) const;
};

/// Loads and validates a robot description. Throws InputError "FILE:LINE: what" for
/// unknown, missing or repeated keys, wrong types, non-finite numbers, bad units,
/// joint counts outside 1..8, or bad limits.
Robot load_robot(const std::string& path);

/// Parses a description from text; file is used in messages only.
Robot parse_robot(const std::string& text, const std::string& file);

/// 64-bit FNV-1a hash of the description's canonical content (name, convention,
/// joints, base, tool, measure, all numbers in SI at full precision). Identifies the
/// robot a calibration was made for; the same description always gives the same hash.
std::uint64_t model_hash(const Robot& robot);

/// The hash as the 16-digit hex text used in files ("0x0123456789abcdef").
std::string model_hash_text(std::uint64_t hash);

}  // namespace rcal
