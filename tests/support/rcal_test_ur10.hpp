// Where the real UR10 data set (robot.yaml, cal.csv, ctl.csv, measured by a Leica laser
// tracker; origin and licence in tests/data/ur10-leica/README.md) is, for the host
// tests that use it: $RCAL_UR10_DIR when set (an override), else the repository's own
// copy, tests/data/ur10-leica, relative to the working directory (make runs tests from
// the repository root). Include before rcal_test.h.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>

namespace rcal_test {

/// The repository's copy of the data set, relative to the repository root.
inline const char* ur10_in_repo() { return "tests/data/ur10-leica"; }

/// Where ur10_dir() looks: $RCAL_UR10_DIR if set, else the in-repository copy.
inline std::string ur10_candidate()
{
    const char* env = std::getenv("RCAL_UR10_DIR");
    return env != nullptr && *env != '\0' ? std::string(env) : std::string(ur10_in_repo());
}

/// The data set's directory if it holds robot.yaml, cal.csv and ctl.csv; "" if not.
inline std::string ur10_dir()
{
    const auto exists = [](const std::string& path) { return std::ifstream(path).good(); };
    const std::string c = ur10_candidate();
    if (exists(c + "/robot.yaml") && exists(c + "/cal.csv") && exists(c + "/ctl.csv")) {
        return c;
    }
    return "";
}

/// "the UR10 data set is absent: looked in ..." for a failure message.
inline std::string ur10_absent_message()
{
    const char* pwd = std::getenv("PWD");
    const bool env = std::getenv("RCAL_UR10_DIR") != nullptr && *std::getenv("RCAL_UR10_DIR") != '\0';
    return "the UR10 data set is absent: no robot.yaml, cal.csv and ctl.csv in " + ur10_candidate() +
           (env ? " ($RCAL_UR10_DIR)" : "") + " (from " + std::string(pwd != nullptr ? pwd : ".") +
           "); run the tests from the repository root (make test does), or set RCAL_UR10_DIR";
}

}  // namespace rcal_test
