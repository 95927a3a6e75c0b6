#include "util/csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "util/errors.hpp"
#include "util/io.hpp"

namespace rcal {

namespace {

std::string trim(const std::string& s)
{
    const size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) {
        return "";
    }
    const size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& line)
{
    std::vector<std::string> out;
    std::string cur;
    for (const char c : line) {
        if (c == ',') {
            out.push_back(trim(cur));
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(trim(cur));
    return out;
}

}  // namespace

CsvTable CsvTable::parse(const std::string& text, const std::string& file)
{
    CsvTable t;
    t.file_ = file;
    std::istringstream in(text);
    std::string raw;
    int line_no = 0;
    while (std::getline(in, raw)) {
        ++line_no;
        const std::string line = trim(raw);
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::vector<std::string> fields = split(line);
        if (t.columns_.empty()) {
            t.header_line_ = line_no;
            for (size_t i = 0; i < fields.size(); ++i) {
                if (fields[i].empty()) {
                    throw InputError(file, line_no, "header: column " + std::to_string(i + 1) + " has no name");
                }
                if (!t.index_.emplace(fields[i], i).second) {
                    throw InputError(file, line_no, "header: column '" + fields[i] + "' repeated");
                }
            }
            t.columns_ = fields;
            continue;
        }
        if (fields.size() != t.columns_.size()) {
            throw InputError(file, line_no,
                             "row has " + std::to_string(fields.size()) + " fields, the header has " +
                                 std::to_string(t.columns_.size()));
        }
        t.cells_.push_back(std::move(fields));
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
    const std::string& s = cells_[row][col];
    const std::string where = "column '" + columns_[col] + "'";
    if (s.empty()) {
        throw InputError(file_, lines_[row], where + " is empty");
    }
    double v = 0.0;
    if (!parse_decimal(s, &v)) {
        // A plain decimal that overflows is a number, but not a finite one.
        const bool infinite = is_decimal_number(s) || spells_non_finite(s);
        throw InputError(file_, lines_[row],
                         where + ": '" + s + "' is " +
                             (infinite ? "not finite" : "not a number (plain decimal digits, optionally an exponent)"));
    }
    return v;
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
