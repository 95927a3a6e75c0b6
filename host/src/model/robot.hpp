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
/// dh, mdh: the joints are D&H rows; URDF: the chain of a URDF file (model/urdf.hpp),
/// each joint an origin and an axis.
enum class Convention : unsigned char { DH, MDH, URDF };

/// Measured task coordinates: G = 3 (tool point), 5 (point + tool z axis), 6 (pose).
enum class Measure : unsigned char { Position = 3, Axis = 5, Pose = 6 };

struct Units {
    std::string length = "mm";  ///< "mm" or "m"
    std::string angle = "deg";  ///< "deg" or "rad"
    double length_to_si = 1e-3;
    double angle_to_si = kRadPerDeg;
};

/// One joint row. theta, alpha, beta [rad]; d, a [m]; limits in joint units (rad or m).
/// beta (convention dh only, optional, 0 when absent): Hayati's rotation about the
/// link's y axis for a joint axis (nearly) parallel to the next one, Eq. 16:
/// A_i = R(z, theta_i) T(z, d_i) T(x, a_i) R(x, alpha_i) R(y, beta_i).
struct JointDesc {
    JointType type = JointType::Revolute;
    double theta = 0.0;
    double d = 0.0;
    double a = 0.0;
    double alpha = 0.0;
    double beta = 0.0;
    double lower = 0.0;
    double upper = 0.0;
    int line = 0;  ///< line of this row in the source file (the URDF's for convention URDF)
    /// Convention URDF only (theta, d, a, alpha stay 0): the transform from the previous
    /// movable joint's frame (base_link for the first) to this joint's frame at q = 0,
    /// the fixed joints between folded in; the joint moves about (R) or along (P) axis,
    /// a unit vector in its own frame: frame_i(q) = frame_{i-1} * origin * Motion(axis, q).
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    std::string name;  ///< the URDF joint's name ("" for a D&H row)
};

/// Where a URDF robot's chain comes from (`urdf: {file, base_link, tip_link}`).
struct UrdfSource {
    std::string file;  ///< as written in the YAML (relative to it)
    std::string path;  ///< the path it was read from
    std::string base_link;
    std::string tip_link;
};

/// The encoder noise known for the robot (`encoder_noise: {revolute, prismatic}`, in the
/// file's angle / length unit, INTERFACE §1): the standard deviation of one joint
/// reading [rad | m]; 0 where not given. Not part of the model hash (it describes the
/// robot's sensors, not its geometry).
struct EncoderNoise {
    double revolute = 0.0;
    double prismatic = 0.0;
    bool given() const { return revolute > 0.0 || prismatic > 0.0; }
};

struct Robot {
    std::string name;
    std::string source;  ///< file it came from ("" if built in code)
    Units units;
    Convention convention = Convention::DH;
    bool base_auto = false;                                          ///< "base: auto"
    Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();  ///< frame 0 in G
    std::vector<JointDesc> joints;
    UrdfSource urdf;  ///< convention URDF only
    /// Convention URDF: the last movable joint's frame to tip_link (the fixed joints
    /// after it); identity otherwise.
    Eigen::Isometry3d last_T_tip = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d flange_T_tool = Eigen::Isometry3d::Identity();  ///< tool in last link (URDF: tip_link) frame
    Measure measure = Measure::Pose;
    EncoderNoise encoder_noise;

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
/// joint counts outside 1..8, bad limits, or an encoder_noise that is not > 0 or
/// does not match the joint types; for a description with `urdf:`, also
/// every error of its URDF's chain (read_urdf_chain: the URDF's file and line).
Robot load_robot(const std::string& path);

/// Parses a description from text; file is used in messages only.
Robot parse_robot(const std::string& text, const std::string& file);

/// 64-bit FNV-1a hash of the description's canonical content (name, convention,
/// joints, base, tool, measure, all numbers in SI at full precision). Identifies the
/// robot a calibration was made for; the same description always gives the same hash.
/// A row's beta counts where it is not 0 (a table without beta hashes as it always
/// did; `beta: 0` is the same robot as no beta).
/// For a URDF chain it covers the chain's geometry as read (each movable joint's type,
/// folded origin and axis, the tip's fixed transform), not the file's name, its link
/// names or anything else in it: editing a visual keeps the hash, moving a joint
/// changes it. A D&H table and a URDF of the same arm hash differently (the joint
/// frames differ, and a hash cannot be tolerant of the rounding between the two).
std::uint64_t model_hash(const Robot& robot);

/// The hash as the 16-digit hex text used in files ("0x0123456789abcdef").
std::string model_hash_text(std::uint64_t hash);

/// Metres per length unit and radians per angle unit by the unit's name ("mm", "m";
/// "deg", "rad": the names robot and calibration files use); 0 for any other name.
double length_unit_to_si(const std::string& unit);
double angle_unit_to_si(const std::string& unit);

}  // namespace rcal
