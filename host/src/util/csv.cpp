#include "util/csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

bool blank(const char c) { return c == ' ' || c == '\t' || c == '\r'; }

// [a, b) without the blanks at either end.
void trim(const std::string& s, size_t* a, size_t* b)
{
    while (*a < *b && blank(s[*a])) {
        ++*a;
    }
    while (*b > *a && blank(s[*b - 1])) {
        --*b;
    }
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
    std::vector<Span> fields;
    int line_no = 0;
    size_t pos = 0;
    while (pos < s.size()) {
        ++line_no;
        size_t end = s.find('\n', pos);
        if (end == std::string::npos) {
            end = s.size();
        }
        size_t a = pos;
        size_t b = end;
        pos = end + 1;
        trim(s, &a, &b);
        if (a == b || s[a] == '#') {
            continue;
        }
        fields.clear();
        for (size_t f = a;;) {
            const void* comma = std::memchr(s.data() + f, ',', b - f);
            const size_t fe = comma != nullptr ? static_cast<size_t>(static_cast<const char*>(comma) - s.data()) : b;
            size_t ca = f;
            size_t cb = fe;
            trim(s, &ca, &cb);
            fields.push_back(Span{static_cast<std::uint32_t>(ca), static_cast<std::uint32_t>(cb - ca)});
            if (comma == nullptr) {
                break;
            }
            f = fe + 1;
        }
        if (t.columns_.empty()) {
            t.header_line_ = line_no;
            for (size_t i = 0; i < fields.size(); ++i) {
                std::string name = s.substr(fields[i].offset, fields[i].length);
                if (name.empty()) {
                    throw InputError(file, line_no, "header: column " + std::to_string(i + 1) + " has no name");
                }
                if (!t.index_.emplace(name, i).second) {
                    throw InputError(file, line_no, "header: column '" + name + "' repeated");
                }
                t.columns_.push_back(std::move(name));
            }
            continue;
        }
        if (fields.size() != t.columns_.size()) {
            throw InputError(file, line_no,
                             "row has " + std::to_string(fields.size()) + " fields, the header has " +
                                 std::to_string(t.columns_.size()));
        }
        t.cells_.insert(t.cells_.end(), fields.begin(), fields.end());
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

double CsvTable::number(const size_t row, const size_t col) const
{
    const std::string_view s = cell(row, col);
    double v = 0.0;
    if (parse_decimal(s, &v)) {
        return v;
    }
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
