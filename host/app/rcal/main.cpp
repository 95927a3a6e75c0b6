// rcal: kinematic calibration of serial robot arms. Dispatches to the subcommands and
// maps exceptions to exit codes (INTERFACE §5). The same file is the main of rcal,
// rcal-fit and rcal-link (RCAL_PROGRAM names the one being built, commands.def says
// which links which command): a command of another program is run by exec'ing that
// program, which lies next to this one.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "rcal/rcal.h"
#include "util/errors.hpp"

#ifndef RCAL_PROGRAM
#error "RCAL_PROGRAM (the program's name in commands.def) is set by the Makefile"
#endif

namespace rcal {

const std::vector<CommandInfo>& command_list()
{
    static const std::vector<CommandInfo> all = {
#define RCAL_COMMAND(name, program, order, summary) {#name, #program, order, summary},
#include "commands.def"
#undef RCAL_COMMAND
    };
    return all;
}

std::vector<RegisteredRun>& registered_runs()
{
    static std::vector<RegisteredRun> all;
    return all;
}

}  // namespace rcal

namespace {

// INTERFACE §4: with --json, one object on stdout even when the computation fails.
void print_error_json(const rcal::ComputeError& e)
{
    nlohmann::ordered_json j;
    j["error"] = e.what();
    if (!e.context().empty()) {
        const nlohmann::ordered_json context = nlohmann::ordered_json::parse(e.context(), nullptr, false);
        if (context.is_object()) {
            for (const auto& kv : context.items()) {
                j[kv.key()] = kv.value();
            }
        }
    }
    std::cout << j.dump(2) << "\n";
}

// Replaces this process by PROGRAM (next to this executable) running the command;
// returns only when that fails.
int exec_sibling(const char* program, const std::vector<std::string>& args)
{
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n <= 0) {
        std::cerr << "rcal: error: cannot find this executable to run " << program << ": " << std::strerror(errno)
                  << "\n";
        return 1;
    }
    exe[n] = '\0';
    std::string path = exe;
    path = path.substr(0, path.rfind('/') + 1) + program;
    std::vector<std::string> argv_s = {program};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_s) {
        argv.push_back(&a[0]);
    }
    argv.push_back(nullptr);
    execv(path.c_str(), argv.data());
    std::cerr << "rcal: error: cannot run " << path << " (rcal '" << args[0] << "' lives there; make, or make install, "
              << "builds it): " << std::strerror(errno) << "\n";
    return 1;
}

void print_help()
{
    auto cmds = rcal::command_list();
    std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
    std::cout << "usage: rcal COMMAND [ARGS...]   (rcal COMMAND --help for each)\n\n"
                 "Kinematic calibration of serial robot arms: error models, identification from\n"
                 "measured poses, joint compensation, and the LCM link to controllers.\n\n"
                 "commands:\n";
    for (const auto& c : cmds) {
        std::string name = c.name;
        name.resize(std::max<size_t>(name.size(), 12), ' ');
        std::cout << "  " << name << " " << c.summary << "\n";
    }
    std::cout << "\n  --version    print the version\n  --help       this text\n";
}

}  // namespace

int main(int argc, char** argv)
{
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        print_help();
        return 2;
    }
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        print_help();
        return 0;
    }
    if (args[0] == "--version") {
        std::cout << "rcal " << RCAL_VERSION_STRING << "\n";
        return 0;
    }
    for (const auto& c : rcal::command_list()) {
        if (c.name != args[0]) {
            continue;
        }
        if (std::strcmp(c.program, RCAL_PROGRAM) != 0) {
            return exec_sibling(c.program, args);
        }
        const auto& runs = rcal::registered_runs();
        const auto run = std::find_if(runs.begin(), runs.end(), [&c](const auto& r) { return r.name == c.name; });
        if (run == runs.end()) {
            std::cerr << "rcal: error: internal: " << RCAL_PROGRAM << " does not link the command '" << c.name << "'\n";
            return 1;
        }
        try {
            return run->run(std::vector<std::string>(args.begin() + 1, args.end()));
        } catch (const rcal::InputError& e) {
            std::cerr << "rcal: error: " << e.what() << "\n";
            return 2;
        } catch (const rcal::UsageError& e) {
            std::cerr << "rcal: error: " << e.what() << "\n";
            return 2;
        } catch (const rcal::ComputeError& e) {
            std::cerr << "rcal: error: " << e.what() << "\n";
            if (std::find(args.begin() + 1, args.end(), "--json") != args.end()) {
                print_error_json(e);
            }
            return 1;
        } catch (const std::exception& e) {
            std::cerr << "rcal: error: internal: " << e.what() << "\n";
            return 1;
        }
    }
    std::cerr << "rcal: error: unknown command '" << args[0] << "' (see rcal --help)\n";
    return 2;
}
