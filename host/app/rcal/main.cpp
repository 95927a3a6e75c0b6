// rcal: kinematic calibration of serial robot arms. Dispatches to the subcommands and
// maps exceptions to exit codes (INTERFACE §5).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "rcal/rcal.h"
#include "util/errors.hpp"

namespace rcal {

std::vector<Command>& commands()
{
    static std::vector<Command> all;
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

void print_help()
{
    auto cmds = rcal::commands();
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
    for (const auto& c : rcal::commands()) {
        if (c.name != args[0]) {
            continue;
        }
        try {
            return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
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
