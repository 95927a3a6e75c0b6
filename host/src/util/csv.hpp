// Strict reading of header-named numeric CSV files (INTERFACE §2): a header row names
// the columns, their order is free, '#' starts a comment line, blank lines are
// skipped. Every error names file, line and column. The table keeps the file's text
// and, per cell, where it stands in it: reading allocates per row of the file at most
// amortised, never per cell; the fields are found sixteen bytes a step (SSE2).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "util/io.hpp"

namespace rcal {

class CsvTable {
public:
    /// Parses text; throws InputError "FILE:LINE: ..." for an empty file, a repeated
    /// or empty column name, or a row with the wrong number of fields.
    static CsvTable parse(std::string text, const std::string& file);
    static CsvTable load(const std::string& path);

    const std::string& file() const { return file_; }
    const std::vector<std::string>& columns() const { return columns_; }
    /// Source line (1-based) of the header row, for messages about columns.
    int header_line() const { return header_line_; }
    size_t rows() const { return lines_.size(); }
    bool has(const std::string& column) const { return index_.count(column) != 0; }
    /// Column index; throws InputError "FILE:LINE: missing column 'x'" (header line).
    size_t require(const std::string& column) const;
    std::optional<size_t> find(const std::string& column) const;

    /// The cell as text, and its source line (1-based) for messages.
    std::string text(size_t row, size_t col) const { return std::string(cell(row, col)); }
    /// The cell as it stands in the file (blanks around it trimmed), without a copy.
    std::string_view cell(size_t row, size_t col) const
    {
        const Span& c = cells_[row * columns_.size() + col];
        return std::string_view(text_).substr(c.offset, c.length);
    }
    int line(size_t row) const { return lines_[row]; }
    /// The cell as a finite number; throws InputError "FILE:LINE: column 'x': ..." for
    /// anything else (empty, not a number, NaN, Inf).
    double number(size_t row, size_t col) const
    {
        double v = 0.0;
        return parse_decimal(cell(row, col), &v) ? v : not_a_number(row, col);
    }

private:
    /// Throws the InputError for a cell that is not a finite number.
    [[noreturn]] double not_a_number(size_t row, size_t col) const;
    struct Span {
        std::uint32_t offset;
        std::uint32_t length;
    };
    std::string file_;
    std::string text_;  ///< the file's text; cells_ point into it
    int header_line_ = 0;
    std::vector<std::string> columns_;
    std::map<std::string, size_t> index_;
    std::vector<Span> cells_;  ///< row-major, columns_.size() a row
    std::vector<int> lines_;
};

/// Writes a numeric table as CSV text with a header; values with 10 significant digits.
std::string format_csv(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows,
                       const std::vector<std::string>& comments = {});

/// Writes a table of ready-made cells (text, or numbers through format_csv_number) as
/// CSV text with a header; each comment becomes a "# " line before the header.
std::string format_csv_cells(const std::vector<std::string>& columns,
                             const std::vector<std::vector<std::string>>& rows,
                             const std::vector<std::string>& comments = {});

/// A number with the given significant digits (format_csv uses 10).
std::string format_csv_number(double v, int digits = 10);

}  // namespace rcal
