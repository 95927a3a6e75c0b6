// Small file helpers shared by the commands.
#pragma once

#include <string>
#include <string_view>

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
bool is_decimal_number(std::string_view text);

/// True when text spells an infinity or a NaN in one of the ways strtod or YAML know
/// ("inf", "-Infinity", "nan", ".nan", "+.inf", any case): reported as "not finite"
/// rather than "not a number", and, like an overflowing decimal, an error.
bool spells_non_finite(std::string_view text);

/// The value of a plain decimal number (is_decimal_number), correctly rounded: strtod's
/// value (an exact fast path for up to 19 digits, else std::from_chars; an underflow
/// gives 0 or a subnormal as strtod does); false, leaving *value untouched, for any other text or a value that
/// overflows to infinity. Allocates nothing.
bool parse_decimal(std::string_view text, double* value);

}  // namespace rcal
