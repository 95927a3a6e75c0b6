// Exceptions of the host tool, one per exit code (INTERFACE §5). They are thrown at
// the I/O edge and caught only in main(), which prints "rcal: error: <what>".
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace rcal {

/// Bad input data or file: exit 2. The message names file, line and field.
class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& what) : std::runtime_error(what) {}
    InputError(const std::string& file, int line, const std::string& what)
        : std::runtime_error(file + ":" + std::to_string(line) + ": " + what)
    {
    }
};

/// Bad command line: exit 2.
class UsageError : public std::runtime_error {
public:
    explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

/// The computation failed (no convergence, unidentifiable parameters): exit 1.
/// context: what is known about the failed computation, as the text of a JSON object
/// ("" if nothing), which main() merges into the {"error": what} object it prints on
/// stdout when the command was given --json (INTERFACE §4: one object on stdout).
class ComputeError : public std::runtime_error {
public:
    explicit ComputeError(const std::string& what, std::string context = "")
        : std::runtime_error(what), context_(std::move(context))
    {
    }
    const std::string& context() const { return context_; }

private:
    std::string context_;
};

}  // namespace rcal
