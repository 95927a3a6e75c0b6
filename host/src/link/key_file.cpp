#include "link/key_file.hpp"

#include <sys/stat.h>

#include <cstdlib>

#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

int hex_value(const char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

}  // namespace

std::vector<std::uint8_t> parse_key(const std::string& text, const std::string& file)
{
    std::vector<std::uint8_t> key;
    int line = 1;
    int pending = -1;  // high nibble waiting for its low nibble
    bool line_start = true;
    bool comment = false;
    for (const char c : text) {
        if (c == '\n') {
            ++line;
            line_start = true;
            comment = false;
            continue;
        }
        if (comment) {
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') {
            continue;
        }
        if (c == '#' && line_start) {
            comment = true;
            continue;
        }
        line_start = false;
        const int v = hex_value(c);
        if (v < 0) {
            throw InputError(file, line, "a key file holds hex digits only (found '" + std::string(1, c) + "')");
        }
        if (pending < 0) {
            pending = v;
        } else {
            key.push_back(static_cast<std::uint8_t>(pending * 16 + v));
            pending = -1;
        }
    }
    if (pending >= 0) {
        throw InputError(file + ": odd number of hex digits: a key is whole bytes");
    }
    if (key.empty()) {
        throw InputError(file + ": the key is empty");
    }
    if (key.size() < kMinKeyBytes || key.size() > kMaxKeyBytes) {
        throw InputError(file + ": the key has " + std::to_string(key.size()) + " bytes; use " +
                         std::to_string(kMinKeyBytes) + " to " + std::to_string(kMaxKeyBytes) +
                         " (32 random bytes is a good choice)");
    }
    return key;
}

std::vector<std::uint8_t> load_key_file(const std::string& path)
{
    return parse_key(read_file(path), path);
}

bool key_file_is_exposed(const std::string& path)
{
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && (st.st_mode & (S_IRGRP | S_IROTH)) != 0;
}

LinkKey find_link_key(const std::string& given)
{
    LinkKey key;
    key.file = given;
    if (key.file.empty()) {
        const char* const env = std::getenv("RCAL_KEY_FILE");
        key.file = env != nullptr ? env : "";
    }
    if (key.file.empty()) {
        throw UsageError("no key: give --key KEYFILE or set RCAL_KEY_FILE (a controller accepts only "
                         "calibrations tagged with the pre-shared key)");
    }
    key.bytes = load_key_file(key.file);
    key.exposed = key_file_is_exposed(key.file);
    return key;
}

}  // namespace rcal
