// Where a fit's chain becomes the calibration record's: the calibrated chain in the
// robot's own frame (the frame of the controller's nominal chain) and in the nominal
// chain's link frames, whatever error model (edh, inc, modinc) produced it, plus the
// registration (measurement frame <- robot frame) that evaluation on measured data
// applies. The one place the frame is converted (calibration_of, rcal simulate).
#pragma once

#include "rcal/rcal_model.h"

namespace rcal {

/// chain re-expressed in the link frames of reference (same joint count and types):
/// the same forward kinematics for every q (to rounding), with each joint's frame
/// (the frame before its motion, at q = 0) moved by the transform S_i that commutes
/// with the joint's motion - a rotation about its axis and, for a revolute joint, a
/// shift along it; any shift for a prismatic joint - to the pose closest to
/// reference's frame i: the rotation angle maximising tr(R_ref^T R S_i), the origin
/// nearest reference's origin. Link i becomes S_i^-1 L_i S_{i+1} (S_0 = S_{n+1} = I),
/// so link 0 keeps the world frame and link n the tool. Error models differ in these
/// frame choices only (ED&H rebuilds frames on the axis lines, Inc/ModInc keep the
/// nominal ones), so after this a per-link comparison with reference measures the
/// calibration, not the model: it is what the controller's install limits compare.
/// Bit for bit chain when chain == reference.
rcal_model_t in_link_frames_of(const rcal_model_t& chain, const rcal_model_t& reference);

/// A fit's calibrated chain as the record holds it.
struct RobotFrameChain {
    rcal_model_t calibrated{};    ///< in the robot's frame and robot_nominal's link frames
    rcal_transform_t registration{};  ///< measurement frame <- robot frame
};

/// calibrated: the identified chain in the measurement frame the fit worked in, whose
/// nominal chain there is fitted_nominal; robot_nominal: the robot's own nominal chain
/// (the controller's). Unregistered (the fit used the description's frame, so
/// fitted_nominal == robot_nominal): in_link_frames_of(calibrated, robot_nominal) and
/// the identity registration; link 0's errors were seen and stay. Registered (base:
/// auto, or a rough base): a rigid motion of the whole arm cannot be told from the
/// frame, so the chain, in fitted_nominal's link frames, is moved rigidly until its
/// joint-1 frame is robot_nominal's (link 0 = robot_nominal's link 0, the rotation about
/// and shift along axis 1 as the registration put them), and that motion is the
/// registration: registration * link 0 is the measured chain's link 0.
RobotFrameChain to_robot_frame(const rcal_model_t& calibrated, const rcal_model_t& fitted_nominal,
                               const rcal_model_t& robot_nominal, bool registered);

}  // namespace rcal
