#include "util/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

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
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw InputError(path + ": cannot open: " + std::strerror(errno));
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

bool is_decimal_number(const std::string& text)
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

bool spells_non_finite(const std::string& text)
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

bool parse_decimal(const std::string& text, double* const value)
{
    if (!is_decimal_number(text)) {
        return false;
    }
    const double v = std::strtod(text.c_str(), nullptr);
    if (!std::isfinite(v)) {
        return false;
    }
    *value = v;
    return true;
}

}  // namespace rcal
