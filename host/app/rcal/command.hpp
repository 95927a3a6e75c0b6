// The rcal subcommands: commands.def lists them all (name, program, place in --help,
// summary); each cmd_<name>.cpp registers the function that runs it, so adding a
// command touches that list and its own file only.
#pragma once

#include <string>
#include <vector>

namespace rcal {

/// Runs a command on the arguments after its name; returns the exit code or throws
/// InputError / UsageError (exit 2) or ComputeError (exit 1).
using CommandRun = int (*)(const std::vector<std::string>& args);

struct CommandInfo {
    const char* name;
    const char* program;  ///< the executable that links it (commands.def)
    int order;            ///< position in `rcal --help`
    const char* summary;  ///< one line for `rcal --help`
};

/// commands.def, in its order.
const std::vector<CommandInfo>& command_list();

struct RegisteredRun {
    std::string name;
    CommandRun run;
};
std::vector<RegisteredRun>& registered_runs();

struct RegisterCommand {
    RegisterCommand(const char* name, const CommandRun run) { registered_runs().push_back({name, run}); }
};

}  // namespace rcal
