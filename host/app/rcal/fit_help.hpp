// The summary of `rcal fit --help` (what the fit does, the figures it goes by), kept
// out of cmd_fit.cpp's run. Its figures come from where they live: the defaults of
// IdentifyOptions (fit/identify.hpp) and the fit's constants, never restated here.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "fit/calibration_problem.hpp"
#include "fit/fit.hpp"
#include "fit/identify.hpp"
#include "model/identifiability.hpp"
#include "util/format.hpp"

namespace rcal {

// "1e-4": a power of ten as the help text writes it.
inline std::string power_of_ten(const double v)
{
    char buf[32];
    std::snprintf(buf, sizeof(buf), "1e%d", static_cast<int>(std::lround(std::log10(v))));
    return buf;
}

// The summary of `rcal fit --help`. Its figures come from where they live: the
// defaults of IdentifyOptions and the fit's constants.
inline std::string fit_summary()
{
    const IdentifyOptions d;
    const std::string reduced_above = std::to_string(kReducedAbovePoses);
    const std::string rank_tolerance = power_of_ten(kRankTolerance);
    const std::string poorly = fmt("%g", 1.0 / kPoorlyResolved);
    const std::string register_mm = fmt("%g", d.register_threshold * 1e3);
    const std::string min_gain = fmt("%g", d.select.min_gain * 100.0) + "%";
    const std::string outlier_quantile = fmt("%g", 1.0 - d.outliers.test.alpha);
    return "Identifies the error parameters (rcal model) from measured poses and prints, like\n"
           "the chapter's Tables 4-7, the position (and axis / orientation) errors before and\n"
           "after on the calibration, control and complete sets, the time, and the parameters\n"
           "with their standard deviations.\n"
           "\n"
           "Residuals: per pose the measured minus the predicted tool point (G = 3), plus the\n"
           "tool axis (G = 5: the rotation taking the predicted axis onto the measured one,\n"
           "about the tool's x and y) or orientation (G = 6: log(R_meas R_pred^T)), each\n"
           "divided by its sigma; predictions by the firmware's FK. Jacobians are analytic\n"
           "(Eq. 26-31). Every parameter is bounded (--bound-length, --bound-angle).\n"
           "\n"
           "Modes (Sec. 3): measuring = joints exact, poses measured with noise; matching =\n"
           "known poses (a dime), joints read with noise. Matching, or a stated encoder noise\n"
           "(--sigma-joint, --sigma-joint-length) in either mode, turns on errors in\n"
           "variables (EIV, --no-eiv turns it off; --eiv turns it on when measuring): each\n"
           "pose also gets joint corrections dq with the prior N(0, sigma-joint), and the\n"
           "poses are weighted by the tight pose sigmas. With EIV Ipopt solves the full space\n"
           "(the arrowhead of joint corrections and parameters) up to " + reduced_above + " poses and the\n"
           "reduced form above (the corrections eliminated per pose inside each evaluation,\n"
           "the same minimum); --eiv-form chooses.\n"
           "\n"
           "Solvers (Sec. 3.4): ipopt (Gauss-Newton Hessian, exact gradient); linear = the\n"
           "iterative linearisation of Eq. 10, SuiteSparseQR steps until E_it is stable;\n"
           "amoeba = Nelder-Mead (NLopt) on E_op, restarted until a restart gains nothing,\n"
           "no EIV; kalman = the extended Kalman filter with P0 from the bounds, one pass\n"
           "over the poses in file order (--kalman-passes). A list runs each: the table\n"
           "compares them (Table 5), the first is written (-o) and is the JSON's; the\n"
           "others are under \"runs\".\n"
           "\n"
           "Honesty: std from the covariance at the solution, scaled by the reduced\n"
           "chi-square; the condition number of the column-scaled Jacobian; parameters whose\n"
           "column lies within " + rank_tolerance + " of the span of the ones before it (a rank-revealing QR)\n"
           "cannot be resolved: exit 1 naming them, and no calibration file. Parameters whose\n"
           "std is over " + poorly + " times what it would be alone are warned about. A solver that does\n"
           "not converge also exits 1.\n"
           "\n"
           "The measurement frame is registered first (Horn/Kabsch on the tool points) with\n"
           "base: auto or when the nominal mean error exceeds " + register_mm + " mm; the calibration file's\n"
           "chains stay in the robot's frame, and its registration carries the measured one.\n"
           "--select: start from --params, add the parameter whose fit lowers the mean\n"
           "position error over the calibration poses most (Sec. 11.3), stop when that gains\n"
           "under " + min_gain + "; --select cv: the same path, stopped when the k-fold held-out error\n"
           "(--folds, dealt by --seed) stops falling.\n"
           "\n"
           "Outliers (--outliers " + std::string(outlier_mode_name(d.outliers.mode)) +
           ", the default): a least-squares fit of every\n"
           "calibration pose, then a robust fit from there (IRLS: Huber, then Cauchy weights\n"
           "per pose, the scale from the median residual), then each pose's standardised\n"
           "residual with its leverage; a pose above chi2_G(" + outlier_quantile + ") is a gross error, named\n"
           "(id, line, residual) and left out of the fit. More than --outlier-share of the\n"
           "calibration poses: exit 1 naming them. --outliers LIST removes the poses named.";
}

}  // namespace rcal
