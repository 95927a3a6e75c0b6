#include "util/report_dir.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "util/errors.hpp"

namespace rcal {

std::string report_script()
{
    if (const char* env = std::getenv("RCAL_REPORT_SCRIPT")) {
        return env;
    }
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n <= 0) {
        return "";
    }
    exe[n] = '\0';
    std::string dir = exe;
    dir = dir.substr(0, dir.rfind('/'));
    for (const std::string& c : {dir + "/../../tools/report.py", dir + "/../share/rcal/report.py"}) {
        if (access(c.c_str(), R_OK) == 0) {
            return c;
        }
    }
    return "";
}

void make_report_directory(const std::string& dir)
{
    std::string at;
    size_t pos = 0;
    while (pos != std::string::npos) {
        pos = dir.find('/', pos + 1);
        at = dir.substr(0, pos);
        if (at.empty() || mkdir(at.c_str(), 0777) == 0 || errno == EEXIST) {
            continue;
        }
        throw InputError("--report " + dir + ": cannot create " + at + ": " + std::strerror(errno));
    }
    struct stat st {};
    if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        throw InputError("--report " + dir + ": not a directory");
    }
}

// Runs /usr/bin/python3 SCRIPT DIR with its stdout on our stderr (stdout may be JSON).
void render_report(const std::string& dir)
{
    const std::string script = report_script();
    if (script.empty() || access(script.c_str(), R_OK) != 0) {
        throw ComputeError("--report: " + dir + "/report.json is written, but the renderer report.py was not found "
                           "(set RCAL_REPORT_SCRIPT, or install rcal with make install)");
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) {
        throw ComputeError("--report: cannot start the renderer: " + std::string(std::strerror(errno)));
    }
    if (pid == 0) {
        dup2(2, 1);
        execl("/usr/bin/python3", "python3", script.c_str(), dir.c_str(), static_cast<char*>(nullptr));
        std::fprintf(stderr, "rcal: error: --report: cannot run /usr/bin/python3: %s\n", std::strerror(errno));
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw ComputeError("--report: " + script + " failed (exit " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); " + dir +
                           "/report.json is written. It needs Debian's python3-matplotlib and python3-numpy.");
    }
}

}  // namespace rcal
