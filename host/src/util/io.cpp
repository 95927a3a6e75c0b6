#include "util/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "util/errors.hpp"

namespace rcal {

void write_file_atomic(const std::string& path, const std::string& content)
{
    std::string tmpl = path + ".tmp.XXXXXX";
    const int fd = mkstemp(tmpl.data());
    if (fd < 0) {
        throw InputError(path + ": cannot create a temporary file: " + std::strerror(errno));
    }
    const char* p = content.data();
    size_t left = content.size();
    bool ok = true;
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            ok = false;
            break;
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    const int saved = errno;
    ok = ok && ::fsync(fd) == 0;
    ok = (::close(fd) == 0) && ok;
    // mkstemp creates 0600; output files get the usual 0644 less the umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ok = ok && ::chmod(tmpl.c_str(), 0666 & ~mask) == 0;
    if (!ok || std::rename(tmpl.c_str(), path.c_str()) != 0) {
        const int err = ok ? errno : saved;
        ::unlink(tmpl.c_str());
        throw InputError(path + ": cannot write: " + std::strerror(err));
    }
}

std::string read_file(const std::string& path)
{
    // One read into a buffer of the file's size (a CSV of 10 000 poses is about 1 MB).
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) {
        throw InputError(path + ": cannot open: " + std::strerror(errno));
    }
    std::string text;
    struct stat st {};
    if (::fstat(::fileno(f), &st) == 0 && st.st_size > 0) {
        text.resize(static_cast<size_t>(st.st_size));
        text.resize(std::fread(&text[0], 1, text.size(), f));
    }
    char buf[65536];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) {  // what fstat did not announce
        text.append(buf, n);
    }
    const bool failed = std::ferror(f) != 0;
    const int err = errno;
    std::fclose(f);
    if (failed) {
        throw InputError(path + ": cannot read: " + std::strerror(err));
    }
    return text;
}

bool is_decimal_number(const std::string_view text)
{
    const auto digit = [&text](const size_t k) {
        return k < text.size() && std::isdigit(static_cast<unsigned char>(text[k])) != 0;
    };
    size_t k = 0;
    if (k < text.size() && (text[k] == '+' || text[k] == '-')) {
        ++k;
    }
    size_t digits = 0;
    for (; digit(k); ++k) {
        ++digits;
    }
    if (k < text.size() && text[k] == '.') {
        ++k;
        for (; digit(k); ++k) {
            ++digits;
        }
    }
    if (digits == 0) {
        return false;
    }
    if (k < text.size() && (text[k] == 'e' || text[k] == 'E')) {
        ++k;
        if (k < text.size() && (text[k] == '+' || text[k] == '-')) {
            ++k;
        }
        if (!digit(k)) {
            return false;
        }
        for (; digit(k); ++k) {
        }
    }
    return k == text.size();
}

bool spells_non_finite(const std::string_view text)
{
    std::string t;
    for (const char c : text) {
        t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    size_t k = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1U : 0U;
    k += (k < t.size() && t[k] == '.') ? 1U : 0U;
    const std::string rest = t.substr(k);
    return rest == "inf" || rest == "infinity" || rest == "nan" || (rest.rfind("nan(", 0) == 0 && rest.back() == ')');
}

namespace {

// Eight ASCII digits at p, if they are eight digits: their value (the classic SWAR
// conversion, three multiplications); -1 otherwise. Little-endian loads only.
inline std::int64_t eight_digits(const char* const p)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    std::uint64_t v = 0;
    std::memcpy(&v, p, sizeof v);
    const bool all = ((v & 0xF0F0F0F0F0F0F0F0ULL) | (((v + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) >> 4)) ==
                     0x3333333333333333ULL;
    if (!all) {
        return -1;
    }
    v -= 0x3030303030303030ULL;
    v = (v * 10) + (v >> 8);  // pairs of digits in each 16-bit half
    v = (((v & 0x000000FF000000FFULL) * (100 + (1000000ULL << 32))) +
         (((v >> 16) & 0x000000FF000000FFULL) * (1 + (10000ULL << 32)))) >>
        32;
    return static_cast<std::int64_t>(v & 0xFFFFFFFFULL);
#else
    (void)p;
    return -1;
#endif
}

// Exact powers of ten in double (10^22 is the largest).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

}  // namespace

bool parse_decimal(const std::string_view text, double* const value)
{
    // One pass checks the spelling of is_decimal_number and gathers the digits. With at
    // most 19 digits, a mantissa m <= 2^53 and |exponent| <= 22, m and 10^e are exact
    // doubles and one multiplication or division rounds correctly (Clinger's fast
    // path): the value strtod gives. Anything else goes to std::from_chars. 19 digits
    // always fit in 64 bits, so the loops gather without a check per digit; with more,
    // m wraps (unsigned, defined) and is not used.
    const char* p = text.data();
    const char* const end = p + text.size();
    const bool negative = p < end && *p == '-';
    p += (p < end && (*p == '+' || *p == '-')) ? 1 : 0;
    const auto digit = [](const char c) { return static_cast<unsigned>(c - '0') < 10U; };
    std::uint64_t m = 0;
    const char* const first = p;
    for (; p < end && digit(*p); ++p) {
        m = 10 * m + static_cast<unsigned>(*p - '0');
    }
    std::ptrdiff_t digits = p - first;
    long exponent = 0;
    if (p < end && *p == '.') {
        const char* const after = ++p;
        for (std::int64_t d8 = 0; end - p >= 8 && (d8 = eight_digits(p)) >= 0; p += 8) {
            m = 100000000 * m + static_cast<std::uint64_t>(d8);
        }
        for (; p < end && digit(*p); ++p) {
            m = 10 * m + static_cast<unsigned>(*p - '0');
        }
        exponent = -static_cast<long>(p - after);
        digits += p - after;
    }
    if (digits == 0) {
        return false;
    }
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        const bool minus = p < end && *p == '-';
        p += (p < end && (*p == '+' || *p == '-')) ? 1 : 0;
        if (p == end || !digit(*p)) {
            return false;
        }
        long e = 0;
        for (; p < end && digit(*p); ++p) {
            e = std::min(10 * e + (*p - '0'), 100000L);  // far beyond any double
        }
        exponent += minus ? -e : e;
    }
    if (p != end) {
        return false;
    }
    double v = 0.0;
    if (digits <= 19 && m <= (std::uint64_t{1} << 53) && exponent >= -22 && exponent <= 22) {
        v = static_cast<double>(m);
        v = exponent >= 0 ? v * kPow10[exponent] : v / kPow10[-exponent];
        v = negative ? -v : v;
    } else {
        // from_chars takes no '+'.
        const std::string_view digits_text = text[0] == '+' ? text.substr(1) : text;
        const std::from_chars_result r =
            std::from_chars(digits_text.data(), digits_text.data() + digits_text.size(), v);
        if (r.ec == std::errc::result_out_of_range) {
            // Overflow (not finite) or underflow (strtod's 0 or subnormal): strtod
            // decides, on this rare path only.
            v = std::strtod(std::string(text).c_str(), nullptr);
        } else if (r.ec != std::errc() || r.ptr != digits_text.data() + digits_text.size()) {
            return false;
        }
    }
    if (!std::isfinite(v)) {
        return false;
    }
    *value = v;
    return true;
}

}  // namespace rcal
