#include "util/cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "util/errors.hpp"

namespace rcal {

namespace {

// "a|b|c"
std::string join_words(const std::vector<std::string>& words)
{
    std::string s;
    for (const std::string& w : words) {
        s += (s.empty() ? "" : "|") + w;
    }
    return s;
}

}  // namespace

Args::Args(const std::string& command, const std::vector<OptionSpec>& specs, const std::vector<std::string>& argv)
    : command_(command)
{
    auto find = [&](const std::string& name) -> const OptionSpec* {
        for (const auto& s : specs) {
            if (s.name == name) {
                return &s;
            }
        }
        return nullptr;
    };
    bool options_done = false;
    for (size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (options_done || a.size() < 2 || a[0] != '-' || (a[1] != '-' && a.size() != 2) ||
            (a[1] >= '0' && a[1] <= '9') || a[1] == '.') {
            positional_.push_back(a);
            continue;
        }
        if (a == "--") {
            options_done = true;
            continue;
        }
        if (a == "--help" || a == "-h") {
            help_ = true;
            continue;
        }
        std::string name = (a[1] == '-') ? a.substr(2) : a.substr(1);
        std::optional<std::string> inline_value;
        const size_t eq = name.find('=');
        if (eq != std::string::npos) {
            inline_value = name.substr(eq + 1);
            name = name.substr(0, eq);
        }
        const OptionSpec* spec = find(name);
        if (spec == nullptr) {
            // A program of its own (rcal-controller) is named whole, a subcommand after rcal.
            const std::string program = command_.rfind("rcal", 0) == 0 ? command_ : "rcal " + command_;
            throw UsageError("unknown option '" + a + "' for " + program + " (see " + program + " --help)");
        }
        if (!spec->alias_of.empty()) {
            name = spec->alias_of;
        }
        if (values_.count(name) != 0) {
            throw UsageError("option '--" + name + "' given twice");
        }
        if (!spec->takes_value) {
            const std::vector<std::string>& words = spec->optional_values;
            const auto listed = [&words](const std::string& w) {
                return std::find(words.begin(), words.end(), w) != words.end();
            };
            if (inline_value && !listed(*inline_value)) {
                throw UsageError("option '--" + name + "' takes no value" +
                                 (words.empty() ? std::string() : ", or one of " + join_words(words)));
            }
            if (!inline_value && i + 1 < argv.size() && listed(argv[i + 1])) {
                inline_value = argv[++i];
            }
            values_[name] = inline_value.value_or("");
            continue;
        }
        if (inline_value) {
            values_[name] = *inline_value;
        } else if (i + 1 < argv.size()) {
            values_[name] = argv[++i];
        } else {
            throw UsageError("option '--" + name + "' needs a value");
        }
    }
}

std::optional<std::string> Args::value(const std::string& name) const
{
    const auto it = values_.find(name);
    if (it == values_.end()) {
        return std::nullopt;
    }
    return it->second;
}

std::string Args::value_or(const std::string& name, const std::string& fallback) const
{
    return value(name).value_or(fallback);
}

std::optional<double> Args::number(const std::string& name) const
{
    const auto v = value(name);
    if (!v) {
        return std::nullopt;
    }
    char* end = nullptr;
    const double d = std::strtod(v->c_str(), &end);
    if (v->empty() || end == nullptr || *end != '\0' || !std::isfinite(d)) {
        throw UsageError("option '--" + name + "' wants a finite number, not '" + *v + "'");
    }
    return d;
}

std::optional<long> Args::integer(const std::string& name) const
{
    const auto v = value(name);
    if (!v) {
        return std::nullopt;
    }
    char* end = nullptr;
    const long n = std::strtol(v->c_str(), &end, 10);
    if (v->empty() || end == nullptr || *end != '\0') {
        throw UsageError("option '--" + name + "' wants an integer, not '" + *v + "'");
    }
    return n;
}

void Args::expect_positional(const size_t min, const size_t max, const std::string& usage) const
{
    if (positional_.size() < min || positional_.size() > max) {
        throw UsageError("wrong number of arguments; usage: " + usage);
    }
}

std::string format_help(const std::string& usage, const std::string& summary, const std::vector<OptionSpec>& specs)
{
    std::ostringstream out;
    out << "usage: " << usage << "\n\n" << summary << "\n";
    if (!specs.empty()) {
        out << "\noptions:\n";
        for (const auto& s : specs) {
            std::string left = (s.name.size() == 1 ? "-" : "--") + s.name + (s.takes_value ? " VALUE" : "") +
                               (s.optional_values.empty() ? "" : " [" + join_words(s.optional_values) + "]");
            out << "  " << left;
            for (size_t k = left.size(); k < 24; ++k) {
                out << ' ';
            }
            out << " " << s.help << "\n";
        }
    }
    out << "  --help                   this text\n";
    return out.str();
}

std::vector<std::string> split_comma_list(const std::string& text, const std::string& option)
{
    std::vector<std::string> out;
    size_t at = 0;
    while (at <= text.size()) {
        const size_t end = std::min(text.find(',', at), text.size());
        std::string item = text.substr(at, end - at);
        if (item.empty()) {
            throw UsageError(option + ": empty item in '" + text + "'");
        }
        out.push_back(std::move(item));
        at = end + 1;
    }
    return out;
}

}  // namespace rcal
