// Strict reading of header-named numeric CSV files (INTERFACE §2): a header row names
// the columns, their order is free, '#' starts a comment line, blank lines are
// skipped. Every error names file, line and column.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rcal {

class CsvTable {
public:
    /// Parses text; throws InputError "FILE:LINE: ..." for an empty file, a repeated
    /// or empty column name, or a row with the wrong number of fields.
    static CsvTable parse(const std::string& text, const std::string& file);
    static CsvTable load(const std::string& path);

    const std::string& file() const { return file_; }
    const std::vector<std::string>& columns() const { return columns_; }
    /// Source line (1-based) of the header row, for messages about columns.
    int header_line() const { return header_line_; }
    size_t rows() const { return cells_.size(); }
    bool has(const std::string& column) const { return index_.count(column) != 0; }
    /// Column index; throws InputError "FILE:LINE: missing column 'x'" (header line).
    size_t require(const std::string& column) const;
    std::optional<size_t> find(const std::string& column) const;

    /// The cell as text, and its source line (1-based) for messages.
    const std::string& text(size_t row, size_t col) const { return cells_[row][col]; }
    int line(size_t row) const { return lines_[row]; }
    /// The cell as a finite number; throws InputError "FILE:LINE: column 'x': ..." for
    /// anything else (empty, not a number, NaN, Inf).
    double number(size_t row, size_t col) const;

private:
    std::string file_;
    int header_line_ = 0;
    std::vector<std::string> columns_;
    std::map<std::string, size_t> index_;
    std::vector<std::vector<std::string>> cells_;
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
