// The pre-shared key of the LCM link (INTERFACE §6), shared by `rcal publish` and
// the controller: a text file holding the key as hexadecimal digits.
//
//   # rcal calibration key, cell 3          <- lines starting with '#' are comments
//   6f1c 9a0e 55d2 ...                      <- hex digits; spaces and line breaks ignored
//
// Make one with `od -An -tx1 -N32 /dev/urandom > rcal.key` and keep it readable
// by its owner only. Text rather than raw bytes: a stray trailing newline cannot
// silently become part of the key, and the file survives copy and paste.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rcal {

/// Key lengths accepted [bytes]: at least 128 bits; at most one SHA-256 block (a
/// longer HMAC key is hashed down to 32 bytes anyway).
inline constexpr std::size_t kMinKeyBytes = 16;
inline constexpr std::size_t kMaxKeyBytes = 64;

/// Reads and parses a key file. Throws InputError "FILE: what" (or "FILE:LINE: what")
/// when it cannot be read, holds a character other than hex digits, blanks and
/// comment lines, an odd number of digits, no key at all, or a key outside
/// kMinKeyBytes..kMaxKeyBytes.
std::vector<std::uint8_t> load_key_file(const std::string& path);

/// The same for text already read; file is used in messages only.
std::vector<std::uint8_t> parse_key(const std::string& text, const std::string& file);

/// True when the file at path can be read by its group or others (worth a warning).
bool key_file_is_exposed(const std::string& path);

/// The link's key as `rcal publish` and `rcal-controller` find it (INTERFACE §6): the
/// file given (--key) when not empty, else $RCAL_KEY_FILE, read by load_key_file.
struct LinkKey {
    std::string file;
    std::vector<std::uint8_t> bytes;
    bool exposed = false;  ///< key_file_is_exposed(file): the caller warns
};
/// Throws UsageError when neither names a file, InputError as load_key_file.
LinkKey find_link_key(const std::string& given);

}  // namespace rcal
