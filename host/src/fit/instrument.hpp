// The measuring instrument's noise model: how uncertain each measured tool point is.
//   Instrument::Isotropic     one sigma per coordinate (Sigmas::position), the same for
//                             every point: a CMM, a fixture, a camera rig close by.
//   Instrument::LaserTracker  a laser tracker at `at` (the measurement frame's
//                             coordinates): along the beam (interferometer / ADM) the
//                             error is sigma_r = radial_a + radial_b d, across it (the
//                             angle encoders) sigma_t = angular_a + angular_b d in each of
//                             the two perpendicular directions, d the point's distance
//                             from the tracker. So each point has its own 3x3 covariance
//                                 S = sigma_r^2 u u^T + sigma_t^2 (I - u u^T),
//                             u the unit beam direction, and its position residual is
//                             whitened by W = S^(-1/2) = u u^T / sigma_r + (I - u u^T) / sigma_t
//                             (W^T W = S^-1): the weighted least squares of Sec. 3.1 with the
//                             right weights, still one 3x3 block per pose (sparse).
// A Leica AT960-class tracker: about 10 um + 1 um/m radial, 15 um + 6 um/m across (the
// defaults; a data sheet's MPE is about twice the sigma, so these are conservative).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace rcal {

enum class Instrument : unsigned char { Isotropic, LaserTracker };

/// "isotropic", "laser-tracker"; UsageError otherwise.
Instrument parse_instrument(const std::string& text);
const char* instrument_name(Instrument i);

struct TrackerNoise {
    Eigen::Vector3d at = Eigen::Vector3d::Zero();  ///< the tracker in the measurement frame [m]
    double radial_a = 10e-6;   ///< along the beam: sigma = radial_a + radial_b * distance [m]
    double radial_b = 1e-6;    ///< [m per m]
    double angular_a = 15e-6;  ///< across the beam, per direction: angular_a + angular_b * distance [m]
    double angular_b = 6e-6;   ///< [m per m]

    /// Sigma along and across the beam for a point at distance d [m].
    double radial(double d) const { return radial_a + radial_b * d; }
    double across(double d) const { return angular_a + angular_b * d; }
    /// The point's covariance S [m^2] (see the file comment). A point at the tracker
    /// (d = 0) has no beam direction: isotropic with the larger sigma.
    Eigen::Matrix3d covariance(const Eigen::Vector3d& point) const;
    /// W = S^(-1/2) [1/m], symmetric, W^T W = S^-1.
    Eigen::Matrix3d whitening(const Eigen::Vector3d& point) const;
    /// False with the reason when a coefficient is negative or not finite, or a sigma
    /// would be 0 (radial_a or angular_a not > 0).
    bool validate(std::string* why) const;
};

/// The command line's tracker options into t (each left at its default when not
/// given): at "X,Y,Z" [mm], radial and angular "A,B" [mm, mm per m of distance].
/// UsageError naming the option for a list that is not 3 (2) numbers, a bad value, or
/// any of them given with an instrument other than LaserTracker.
void parse_tracker_options(Instrument instrument, TrackerNoise& t, const std::optional<std::string>& at,
                           const std::optional<std::string>& radial, const std::optional<std::string>& angular);

}  // namespace rcal
