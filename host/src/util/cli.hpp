// Command-line parsing shared by every rcal command: long options with or without a
// value, positional arguments, --help. Errors are UsageError (exit 2).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rcal {

struct OptionSpec {
    std::string name;   ///< without the leading dashes, e.g. "approach"; "o" for -o
    bool takes_value;   ///< --name VALUE (also --name=VALUE) versus a flag
    std::string help;   ///< one line for --help
    /// A flag (takes_value false) that may also be given one of these words: as
    /// --name WORD (only a listed word is taken) or --name=WORD; value() is then the
    /// word, "" for the bare flag.
    std::vector<std::string> optional_values = {};
    /// A deprecated spelling of another option: when set, --name is read as --alias_of
    /// (its value is that option's; giving both is an option given twice).
    std::string alias_of = {};
};

/// Parsed command line of one command.
class Args {
public:
    /// Parses argv (the arguments after the command name). Throws UsageError naming the
    /// command for an unknown option, a missing value, or a repeated option.
    Args(const std::string& command, const std::vector<OptionSpec>& specs, const std::vector<std::string>& argv);

    bool help() const { return help_; }
    bool flag(const std::string& name) const { return values_.count(name) != 0; }
    std::optional<std::string> value(const std::string& name) const;
    std::string value_or(const std::string& name, const std::string& fallback) const;
    /// The option's value as a number; UsageError if it is not one (or not finite).
    std::optional<double> number(const std::string& name) const;
    std::optional<long> integer(const std::string& name) const;
    const std::vector<std::string>& positional() const { return positional_; }
    /// Throws UsageError unless the positional count is within [min, max].
    void expect_positional(size_t min, size_t max, const std::string& usage) const;

private:
    std::string command_;
    std::map<std::string, std::string> values_;
    std::vector<std::string> positional_;
    bool help_ = false;
};

/// The items of a comma list ("a,b,c"); UsageError "<option>: empty item in '<text>'"
/// for an empty one (also for empty text).
std::vector<std::string> split_comma_list(const std::string& text, const std::string& option);

/// Formats a help text: usage line, summary, and the option table.
std::string format_help(const std::string& usage, const std::string& summary, const std::vector<OptionSpec>& specs);

}  // namespace rcal
