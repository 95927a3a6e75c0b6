// Where the real UR10 data set (../shared/datasets/ur10-leica: robot.yaml, cal.csv,
// ctl.csv, measured by a Leica laser tracker) is, for the host tests that use it:
// $RCAL_UR10_DIR, then beside the repository (../shared from a checkout, ../../shared
// from a git worktree under wt/), relative to the working directory (make runs tests
// from the repository root). Include before rcal_test.h.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace rcal_test {

/// Where ur10_dir() looks, in order.
inline std::vector<std::string> ur10_candidates()
{
    std::vector<std::string> out;
    if (const char* env = std::getenv("RCAL_UR10_DIR")) {
        out.push_back(env);
    }
    out.push_back("../shared/datasets/ur10-leica");
    out.push_back("../../shared/datasets/ur10-leica");
    return out;
}

/// The first candidate directory holding robot.yaml, cal.csv and ctl.csv; "" if none.
inline std::string ur10_dir()
{
    const auto exists = [](const std::string& path) { return std::ifstream(path).good(); };
    for (const std::string& c : ur10_candidates()) {
        if (exists(c + "/robot.yaml") && exists(c + "/cal.csv") && exists(c + "/ctl.csv")) {
            return c;
        }
    }
    return "";
}

/// "the UR10 data set is absent: looked in ..." for a failure message.
inline std::string ur10_absent_message()
{
    std::string s = "the UR10 data set is absent: looked in $RCAL_UR10_DIR";
    for (size_t i = std::getenv("RCAL_UR10_DIR") != nullptr ? 1 : 0; i < ur10_candidates().size(); ++i) {
        s += ", " + ur10_candidates()[i];
    }
    const char* pwd = std::getenv("PWD");
    s += " (from " + std::string(pwd != nullptr ? pwd : ".") +
         "); set RCAL_UR10_DIR to the directory holding robot.yaml, cal.csv and ctl.csv";
    return s;
}

}  // namespace rcal_test
