// Robot descriptions (INTERFACE §1 YAML) shared by the host tests. Include before
// rcal_test.h.
#pragma once

#include <string>

namespace rcal_test {

/// A planar 2R arm in m and rad with links 0.7 and 0.4 along x, base and tool at the
/// identity: tool at (0.7 cos q1 + 0.4 cos(q1 + q2), 0.7 sin q1 + 0.4 sin(q1 + q2), 0),
/// oriented Rz(q1 + q2). measure: position, axis or pose.
inline std::string planar_2r_yaml(const std::string& measure)
{
    return "name: planar\n"
           "units: {length: m, angle: rad}\n"
           "convention: dh\n"
           "base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
           "joints:\n"
           "  - {type: R, theta: 0, d: 0, a: 0.7, alpha: 0}\n"
           "  - {type: R, theta: 0, d: 0, a: 0.4, alpha: 0}\n"
           "tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
           "measure: " +
           measure + "\n";
}

}  // namespace rcal_test
