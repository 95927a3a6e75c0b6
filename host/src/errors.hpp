// Exceptions of the host tool, one per exit code (INTERFACE §5). They are thrown at
// the I/O edge and caught only in main(), which prints "rcal: error: <what>".
#pragma once

#include <stdexcept>
#include <string>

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
class ComputeError : public std::runtime_error {
public:
    explicit ComputeError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace rcal
