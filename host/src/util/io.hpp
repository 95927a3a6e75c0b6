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

/// True when text is a plain decimal number, the only spelling rcal's data and robot
/// files accept: an optional sign, digits with an optional decimal point (at least one
/// digit), an optional exponent (e or E, optional sign, digits); nothing before or
/// after. Not hexadecimal (strtod's "0x10"), not "inf"/"nan" spellings, no blanks.
bool is_decimal_number(const std::string& text);

/// True when text spells an infinity or a NaN in one of the ways strtod or YAML know
/// ("inf", "-Infinity", "nan", ".nan", "+.inf", any case): reported as "not finite"
/// rather than "not a number", and, like an overflowing decimal, an error.
bool spells_non_finite(const std::string& text);

/// The value of a plain decimal number (is_decimal_number) by strtod; false, leaving
/// *value untouched, for any other text or a value that overflows to infinity.
bool parse_decimal(const std::string& text, double* value);

}  // namespace rcal
