// Running build/bin/rcal from the host tests (INTERFACE §3-5 end to end): a scratch
// directory per test group, and one run's exit status, stdout and stderr. Include
// before rcal_test.h.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "util/io.hpp"

namespace rcal_test {

/// The scratch directory of the running test group ("" before make_scratch_dir).
inline std::string& scratch_dir()
{
    static std::string dir;
    return dir;
}

/// Creates /tmp/rcal-test-<what>-XXXXXX as the scratch directory; 0 or -1 (a cmocka
/// group setup's return).
inline int make_scratch_dir(const std::string& what)
{
    std::string tmpl = "/tmp/rcal-test-" + what + "-XXXXXX";
    if (mkdtemp(&tmpl[0]) == nullptr) {
        return -1;
    }
    scratch_dir() = tmpl;
    return 0;
}

/// Removes the scratch directory; 0 or -1.
inline int remove_scratch_dir()
{
    const std::string cmd = "rm -rf '" + scratch_dir() + "'";
    return std::system(cmd.c_str()) == 0 ? 0 : -1;
}

struct Run {
    int status = -1;  ///< exit status, -1 if killed
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

/// Runs `env build/bin/rcal args` (env: e.g. "VAR=value", or ""); stderr through a file
/// in the scratch directory. Returns status -2 if the shell cannot be started.
inline Run run_rcal(const std::string& args, const std::string& env = "")
{
    Run r;
    const std::string err_file = scratch_dir() + "/stderr.txt";
    const std::string cmd = env + (env.empty() ? "" : " ") + "build/bin/rcal " + args + " 2>" + err_file;
    std::FILE* p = popen(cmd.c_str(), "r");
    if (p == nullptr) {
        r.status = -2;
        return r;
    }
    char buf[4096];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) {
        r.out.append(buf, n);
    }
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = rcal::read_file(err_file);
    return r;
}

}  // namespace rcal_test
