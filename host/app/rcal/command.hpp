// The rcal subcommands register themselves here, one file each (cmd_<name>.cpp), so
// adding a command touches no shared file.
#pragma once

#include <string>
#include <vector>

namespace rcal {

struct Command {
    std::string name;
    std::string summary;  ///< one line for `rcal --help`
    int order;            ///< position in `rcal --help`
    /// Runs the command on the arguments after its name; returns the exit code or
    /// throws InputError / UsageError (exit 2) or ComputeError (exit 1).
    int (*run)(const std::vector<std::string>& args);
};

std::vector<Command>& commands();

struct RegisterCommand {
    explicit RegisterCommand(const Command& c) { commands().push_back(c); }
};

}  // namespace rcal
