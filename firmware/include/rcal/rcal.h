/// rcal firmware library: kinematic compensation for serial robot arms.
///
/// Units are SI throughout: lengths in m, angles in rad, time in s. Frames follow the
/// a_T_b naming (a_T_b maps b coordinates to a). Nothing in the library allocates,
/// uses stdio, recurses, or keeps mutable global state; all memory is the caller's.
#ifndef RCAL_H
#define RCAL_H

#include "rcal_calibration.h"
#include "rcal_config.h"
#include "rcal_correction.h"
#include "rcal_kinematics.h"
#include "rcal_link.h"
#include "rcal_model.h"
#include "rcal_params.h"
#include "rcal_sha256.h"
#include "rcal_slot.h"
#include "rcal_status.h"

/// Library version, "MAJOR.MINOR.PATCH".
#define RCAL_VERSION_STRING "0.1.0"

#endif /* RCAL_H */
