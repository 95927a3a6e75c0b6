#include "util/csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

bool blank(const char c) { return c == ' ' || c == '\t' || c == '\r'; }

// [*a, *b) without the blanks at either end.
inline void trim(const char** a, const char** b)
{
    if (*a < *b && !blank(**a) && !blank((*b)[-1])) {
        return;  // the usual cell
    }
    while (*a < *b && blank(**a)) {
        ++*a;
    }
    while (*b > *a && blank((*b)[-1])) {
        --*b;
    }
}

// The first ',' in [p, b), or b. Sixteen bytes a step where SSE2 is there (x86-64
// always); it reads nothing outside [p, b).
const char* next_comma(const char* p, const char* const b)
{
#if defined(__SSE2__)
    const __m128i comma = _mm_set1_epi8(',');
    for (; b - p >= 16; p += 16) {
        const __m128i block = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        const int mask = _mm_movemask_epi8(_mm_cmpeq_epi8(block, comma));
        if (mask != 0) {
            return p + __builtin_ctz(static_cast<unsigned>(mask));
        }
    }
#endif
    while (p < b && *p != ',') {
        ++p;
    }
    return p;
}

}  // namespace

CsvTable CsvTable::parse(std::string text, const std::string& file)
{
    CsvTable t;
    t.file_ = file;
    t.text_ = std::move(text);
    const std::string& s = t.text_;
    if (s.size() > UINT32_MAX) {
        throw InputError(file, 1, "the file is larger than 4 GiB");
    }
    const char* const base = s.data();
    const char* const stop = base + s.size();
    const auto span = [base](const char* a, const char* b) {
        return Span{static_cast<std::uint32_t>(a - base), static_cast<std::uint32_t>(b - a)};
    };
    int line_no = 0;
    const char* pos = base;
    while (pos < stop) {
        ++line_no;
        const void* nl = std::memchr(pos, '\n', static_cast<size_t>(stop - pos));
        const char* a = pos;
        const char* b = nl != nullptr ? static_cast<const char*>(nl) : stop;
        pos = nl != nullptr ? b + 1 : stop;
        trim(&a, &b);
        if (a == b || *a == '#') {
            continue;
        }
        if (t.columns_.empty()) {
            t.header_line_ = line_no;
            for (const char* f = a;;) {
                const char* fe = next_comma(f, b);
                const char* ca = f;
                const char* cb = fe;
                trim(&ca, &cb);
                std::string name(ca, cb);
                const size_t i = t.columns_.size();
                if (name.empty()) {
                    throw InputError(file, line_no, "header: column " + std::to_string(i + 1) + " has no name");
                }
                if (!t.index_.emplace(name, i).second) {
                    throw InputError(file, line_no, "header: column '" + name + "' repeated");
                }
                t.columns_.push_back(std::move(name));
                if (fe == b) {
                    break;
                }
                f = fe + 1;
            }
            continue;
        }
        const size_t width = t.columns_.size();
        if (t.lines_.empty()) {
            // Room for the rest of the file at this row's length, plus a tenth, so
            // that the cells are not copied on the way.
            const size_t estimate = static_cast<size_t>(stop - a) / static_cast<size_t>(pos - a) + 1;
            t.cells_.reserve((estimate + estimate / 10 + 16) * width);
            t.lines_.reserve(estimate + estimate / 10 + 16);
        }
        // The row's cells go straight to cells_; a row of the wrong width throws.
        size_t fields = 0;
        for (const char* f = a;;) {
            const char* fe = next_comma(f, b);
            const char* ca = f;
            const char* cb = fe;
            trim(&ca, &cb);
            if (fields < width) {
                t.cells_.push_back(span(ca, cb));
            }
            ++fields;
            if (fe == b) {
                break;
            }
            f = fe + 1;
        }
        if (fields != width) {
            throw InputError(file, line_no,
                             "row has " + std::to_string(fields) + " fields, the header has " + std::to_string(width));
        }
        t.lines_.push_back(line_no);
    }
    if (t.columns_.empty()) {
        throw InputError(file, line_no > 0 ? line_no : 1, "no header row (the file is empty)");
    }
    return t;
}

CsvTable CsvTable::load(const std::string& path) { return parse(read_file(path), path); }

std::optional<size_t> CsvTable::find(const std::string& column) const
{
    const auto it = index_.find(column);
    if (it == index_.end()) {
        return std::nullopt;
    }
    return it->second;
}

size_t CsvTable::require(const std::string& column) const
{
    const auto i = find(column);
    if (!i) {
        throw InputError(file_, header_line_, "missing column '" + column + "'");
    }
    return *i;
}

double CsvTable::not_a_number(const size_t row, const size_t col) const
{
    const std::string_view s = cell(row, col);
    const std::string where = "column '" + columns_[col] + "'";
    if (s.empty()) {
        throw InputError(file_, lines_[row], where + " is empty");
    }
    // A plain decimal that overflows is a number, but not a finite one.
    const bool infinite = is_decimal_number(s) || spells_non_finite(s);
    throw InputError(file_, lines_[row],
                     where + ": '" + std::string(s) + "' is " +
                         (infinite ? "not finite" : "not a number (plain decimal digits, optionally an exponent)"));
}

std::string format_csv_number(const double v, const int digits)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    return buf;
}

std::string format_csv_cells(const std::vector<std::string>& columns, const std::vector<std::vector<std::string>>& rows,
                             const std::vector<std::string>& comments)
{
    std::ostringstream out;
    for (const auto& c : comments) {
        out << "# " << c << "\n";
    }
    for (size_t i = 0; i < columns.size(); ++i) {
        out << (i ? "," : "") << columns[i];
    }
    out << "\n";
    for (const auto& r : rows) {
        for (size_t i = 0; i < r.size(); ++i) {
            out << (i ? "," : "") << r[i];
        }
        out << "\n";
    }
    return out.str();
}

std::string format_csv(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows,
                       const std::vector<std::string>& comments)
{
    std::vector<std::vector<std::string>> cells;
    cells.reserve(rows.size());
    for (const auto& r : rows) {
        std::vector<std::string> c;
        c.reserve(r.size());
        for (const double v : r) {
            c.push_back(format_csv_number(v));
        }
        cells.push_back(std::move(c));
    }
    return format_csv_cells(columns, cells, comments);
}

}  // namespace rcal
