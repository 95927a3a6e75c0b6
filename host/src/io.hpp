// Small file helpers shared by the commands.
#pragma once

#include <string>

namespace rcal {

/// Writes content to path whole or not at all: a temporary file in the same directory,
/// flushed and fsync'ed, then renamed over path. Throws InputError on failure, leaving
/// any existing file at path untouched.
void write_file_atomic(const std::string& path, const std::string& content);

/// Reads a whole file; throws InputError naming it when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace rcal
