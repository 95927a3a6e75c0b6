// `rcal export --urdf`: a calibration as a URDF, for the tools that read the robot's
// description (ROS, Pinocchio, FIGAROH, robot_calibration's users).
//
// The calibrated chain of the record (in the robot's own frame, calibration_file.hpp)
// is world_T_tool(q) = L0 Rz|Tz(q1) L1 ... Rz|Tz(qn) Ln, joint offsets folded into the
// L_i. A URDF's joint i turns its child frame K_i about axis a_i = A_i e_z (A_i of
// model/chain.hpp's axis_frame; the identity for a D&H row). With C_i = L0 M1 ... L_{i-1}
// the calibrated frame of joint i (z on its axis), any K_i = C_i Z_i A_i^T with Z_i
// commuting with the joint's motion (Rz(phi) Tz(s) for R, Rz(phi) T(x, y, z) for P)
// gives the same kinematics; Z_i is chosen so that K_i lies where the nominal URDF's
// child frame does (the links' visuals stay on them). Then exactly
//   origin_1     = K_0^-1 L0 Z_1 A_1^T                   (K_0: base_link = the robot's base)
//   origin_i     = A_{i-1} Z_{i-1}^-1 L_{i-1} Z_i A_i^T  (i = 2..n)
//   tip_link     = A_n Z_n^-1 L_n tool^-1                (from K_n; tool of the YAML)
// and the URDF's forward kinematics, K_0 origin_1 Rot(a_1, q1) ... tip_link tool,
// equals the calibrated chain for the same joint readings. The axes are kept (written
// as unit vectors where the file did not: a prismatic joint's travel scales with it
// in readers that do not normalise).
#pragma once

#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "model/robot.hpp"

namespace rcal {

/// What export_urdf and export_dh write.
struct ExportedFile {
    std::string text;                ///< the URDF document or the robot YAML
    std::vector<std::string> notes;  ///< what a user should know (added links, the tip)
};

/// The calibrated URDF of robot (made for it: check_calibration_matches first).
/// A URDF robot: its own file with each movable joint's <origin> on the path rewritten
/// (the fixed joints between them kept as they are) and the fixed joint into tip_link
/// rewritten (when tip_link is the last movable joint's child, a fixed joint
/// "rcal_tip_joint" to a new link "rcal_tip" carries the calibrated tip), everything
/// else kept. A D&H robot: a URDF generated from the calibrated chain: links
/// base_link (the description's frame 0), link1..linkn, flange (frame n) and tool0 (the
/// tool). with_registration adds the measurement frame of the fit as a link "world" (or
/// "tracker" when the file has a "world") with a fixed joint to the tree's root.
/// calibration_file names the calibration in the header comment.
ExportedFile export_urdf(const Robot& robot, const Calibration& cal, bool with_registration,
                       const std::string& calibration_file);

/// The calibrated chain (record, robot frame) as an rcal robot YAML in D&H with
/// Hayati's beta (convention dh, INTERFACE §1: the ED&H link forms of Eq. 15-16), in
/// robot's units, with robot's name, measure and limits. Frame 0 on axis 1 nearest the
/// nominal frame 0 (base: its pose); link i a D&H row (frame i at the foot of the
/// common normal of axes i and i+1) where those axes are not parallel within
/// kParallelTolerance, else a Hayati row with beta (d = 0, frame i where axis i+1
/// crosses the plane through frame i-1's origin normal to axis i), each x the way of
/// the nominal frame's; frame n on axis n nearest the nominal flange (tool: the
/// rest); theta_i holds the calibrated zero (offsets included). Every chain of 1-8 R/P joints has such a table. Checked: each
/// axis of the table lies on the calibrated one and its poses equal the calibrated
/// chain's to 1e-9 m / 1e-9 rad; where not (rounding), ComputeError naming the joint.
/// notes name the Hayati rows and say to fit the table again with ED&H.
ExportedFile export_dh(const Robot& robot, const Calibration& cal, const std::string& calibration_file);

}  // namespace rcal
