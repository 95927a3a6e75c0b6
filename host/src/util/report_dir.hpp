// The --report directory of `rcal fit`: created like mkdir -p, and rendered by
// tools/report.py (report.json -> index.html + PNGs) in a child python3 process.
#pragma once

#include <string>

namespace rcal {

/// Creates dir and its parents (mode 0777 less the umask) where missing. Throws
/// InputError naming what cannot be created, or when dir is not a directory.
void make_report_directory(const std::string& dir);

/// The renderer: $RCAL_REPORT_SCRIPT, else tools/report.py of the source tree the
/// executable was built in (build/bin/rcal -> tools/report.py), else the installed
/// <prefix>/share/rcal/report.py next to <prefix>/bin/rcal; "" when none is found.
std::string report_script();

/// Runs /usr/bin/python3 report_script() dir, its stdout on our stderr (stdout may
/// carry JSON). Throws ComputeError when the renderer is missing or fails.
void render_report(const std::string& dir);

}  // namespace rcal
