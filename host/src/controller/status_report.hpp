// What `rcal status` prints for one controller_status_t message, built here so the
// command only listens and prints: one text line, or one JSON object on one line
// (the keys of INTERFACE §4).
#pragma once

#include <string>

#include "link/lcm_io.hpp"

namespace rcal {

/// The message as one JSON object on one line (no newline); channel is where it came.
std::string status_json(const ControllerStatus& s, const std::string& channel);

/// The message as one line of text (no newline).
std::string status_line(const ControllerStatus& s);

}  // namespace rcal
