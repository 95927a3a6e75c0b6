// The strict CSV reader: free column order, comments, and errors naming line and column.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "util/csv.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

void test_csv_reads_named_columns_in_any_order(void**)
{
    const rcal::CsvTable t = rcal::CsvTable::parse("# a comment\n\nz, x ,id\n3,1.5e-3,p1\n# mid\n-4, 2 ,p2\n", "d.csv");
    assert_int_equal(t.rows(), 2);
    const size_t x = t.require("x");
    RCAL_ASSERT_NEAR(t.number(0, x), 1.5e-3, 0, 0);
    RCAL_ASSERT_NEAR(t.number(1, t.require("z")), -4, 0, 0);
    assert_string_equal(t.text(1, t.require("id")).c_str(), "p2");
    assert_int_equal(t.line(1), 6);
    assert_false(t.has("y"));
}

void expect_error(const std::string& text, const std::string& what, const char* col)
{
    try {
        const rcal::CsvTable t = rcal::CsvTable::parse(text, "d.csv");
        (void)t.number(0, t.require(col));
    } catch (const rcal::InputError& e) {
        if (std::strstr(e.what(), what.c_str()) == nullptr) {
            fail_msg("'%s' lacks '%s'", e.what(), what.c_str());
        }
        return;
    }
    fail_msg("no error, expected '%s'", what.c_str());
}

void test_csv_bad_files_name_line_and_column(void**)
{
    expect_error("x,y\n1,2\n3\n", "d.csv:3: row has 1 fields, the header has 2", "x");
    expect_error("x,y\n1,abc\n", "d.csv:2: column 'y': 'abc' is not a number", "y");
    expect_error("x,y\n1,nan\n", "d.csv:2: column 'y': 'nan' is not finite", "y");
    expect_error("x,y\n1,inf\n", "not finite", "y");
    expect_error("x,y\n1,\n", "d.csv:2: column 'y' is empty", "y");
    expect_error("x,x\n1,2\n", "d.csv:1: header: column 'x' repeated", "x");
    expect_error("# only\n", "no header row", "x");
    expect_error("x,y\n1,2\n", "d.csv:1: missing column 'z'", "z");
    expect_error("x,y\n1,2x\n", "'2x' is not a number", "y");
    // Plain decimals only: no strtod hexadecimal, no infinity or NaN spellings, no junk
    // before or after the digits (blanks around a separator are not part of a cell).
    expect_error("x,y\n1,0x10\n", "d.csv:2: column 'y': '0x10' is not a number", "y");
    expect_error("x,y\n1,0X1p3\n", "'0X1p3' is not a number", "y");
    expect_error("x,y\n1,-Infinity\n", "'-Infinity' is not finite", "y");
    expect_error("x,y\n1,NaN\n", "'NaN' is not finite", "y");
    expect_error("x,y\n1,1e400\n", "'1e400' is not finite", "y");
    expect_error("x,y\n1,1.5.2\n", "'1.5.2' is not a number", "y");
    expect_error("x,y\n1,1e\n", "'1e' is not a number", "y");
    expect_error("x,y\n1,.\n", "'.' is not a number", "y");
    expect_error("x,y\n1,+-1\n", "'+-1' is not a number", "y");
    expect_error("x,y\n1,1 2\n", "'1 2' is not a number", "y");
    expect_error("x,y\n1,1_000\n", "'1_000' is not a number", "y");
    expect_error("x,,y\n1,2,3\n", "d.csv:1: header: column 2 has no name", "x");
    expect_error("", "d.csv:1: no header row (the file is empty)", "x");
    expect_error("# a\n\n# b\n", "d.csv:3: no header row", "x");
    // Lines end in \n or \r\n; the row count and the line numbers are the same.
    expect_error("x,y\r\n1,2\r\n\r\n3,4,5\r\n", "d.csv:4: row has 3 fields, the header has 2", "x");
    expect_error("# c\nx,y\n3,-\n", "d.csv:3: column 'y': '-' is not a number", "y");
    expect_error("x,y\n\n3,  \t\n", "d.csv:3: column 'y' is empty", "y");
}

// The text of a cell and its value against values written out by hand, and a tiny
// number (strtod's underflow to a subnormal or 0 is a finite number, as before).
void test_csv_cells_and_extreme_values(void**)
{
    const rcal::CsvTable t = rcal::CsvTable::parse("id , v\r\n  p 1 ,1e-310\r\nq,1e-400\r\nr,-1.7976931348623157e308\r\n",
                                                   "d.csv");
    assert_int_equal(t.rows(), 3);
    assert_string_equal(t.text(0, 0).c_str(), "p 1");
    assert_true(t.cell(1, 0) == "q");
    RCAL_ASSERT_NEAR(t.number(0, 1), 1e-310, 0, 0);
    RCAL_ASSERT_NEAR(t.number(1, 1), 0.0, 0, 0);
    RCAL_ASSERT_NEAR(t.number(2, 1), -1.7976931348623157e308, 0, 0);
    assert_int_equal(t.line(2), 4);
}

// The splitter's sixteen-byte steps: cells shorter and longer than 16 bytes, blanks
// and tabs around them, a comma at every offset of a block, and a file whose later rows
// are far longer than its first (more rows than the first row's length promised room
// for). Each cell against a split written here with std::string::find.
void test_csv_splits_long_and_short_cells(void**)
{
    std::uint64_t state = 99;
    const auto next = [&state](const unsigned n) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<unsigned>((state >> 33) % n);
    };
    const int columns = 5;
    std::string text = "a,b,c,d,e\n1,2,3,4,5\n";
    std::vector<std::vector<std::string>> want = {{"1", "2", "3", "4", "5"}};
    for (int r = 0; r < 3000; ++r) {
        std::vector<std::string> row;
        for (int c = 0; c < columns; ++c) {
            std::string cell;
            const unsigned len = 1 + next(r < 100 ? 40 : 3);
            for (unsigned k = 0; k < len; ++k) {
                cell += static_cast<char>('0' + next(10));
            }
            const char* pad[] = {"", " ", "\t", "  \t "};
            text += std::string(pad[next(4)]) + cell + pad[next(4)] + (c + 1 < columns ? "," : "");
            row.push_back(cell);
        }
        text += next(2) == 0 ? "\n" : "\r\n";
        want.push_back(row);
    }
    const rcal::CsvTable t = rcal::CsvTable::parse(text, "d.csv");
    assert_int_equal(t.rows(), want.size());
    for (size_t r = 0; r < want.size(); ++r) {
        for (size_t c = 0; c < static_cast<size_t>(columns); ++c) {
            if (t.cell(r, c) != want[r][c]) {
                fail_msg("row %zu column %zu: '%s', want '%s'", r, c, t.text(r, c).c_str(), want[r][c].c_str());
            }
        }
        assert_int_equal(t.line(r), static_cast<int>(r) + 2);
    }
    // A row too wide, the extra field past a sixteen-byte block: line and counts named.
    expect_error("x,y\n1,2\n12345678901234567,12345678901234567,3\n", "d.csv:3: row has 3 fields, the header has 2", "x");
    expect_error("x,y\n1,2,,\n", "d.csv:2: row has 4 fields, the header has 2", "x");
}

void test_csv_plain_decimals_in_every_spelling(void**)
{
    const rcal::CsvTable t =
        rcal::CsvTable::parse("a,b,c,d,e,f,g\n-2.5e-3, .5 ,7.,+3,1E2,-0,0012.50\n", "d.csv");
    const double want[] = {-2.5e-3, 0.5, 7.0, 3.0, 100.0, 0.0, 12.5};
    for (size_t c = 0; c < 7; ++c) {
        RCAL_ASSERT_NEAR(t.number(0, c), want[c], 0, 0);
    }
}

// parse_decimal against strtod, the independent reference, bit for bit: random plain
// decimals of 1 to 25 digits with and without a point and an exponent (the fast path
// and the std::from_chars path both), and spellings it must refuse.
void test_parse_decimal_matches_strtod(void**)
{
    std::uint64_t state = 12345;
    const auto next = [&state](const unsigned n) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<unsigned>((state >> 33) % n);
    };
    for (int i = 0; i < 200000; ++i) {
        std::string t = next(3) == 0 ? "-" : next(4) == 0 ? "+" : "";
        const unsigned len = 1 + next(25);
        const unsigned point = next(len + 2);
        for (unsigned k = 0; k < len; ++k) {
            if (k == point) {
                t += '.';
            }
            t += static_cast<char>('0' + next(10));
        }
        if (next(2) == 0) {
            t += next(2) == 0 ? 'e' : 'E';
            t += next(3) == 0 ? "-" : next(2) == 0 ? "+" : "";
            t += std::to_string(next(next(5) == 0 ? 330 : 30));
        }
        double v = 0.0;
        const double want = std::strtod(t.c_str(), nullptr);
        const bool ok = rcal::parse_decimal(t, &v);
        if (!std::isfinite(want)) {
            assert_false(ok);
            continue;
        }
        if (!ok || std::memcmp(&v, &want, sizeof v) != 0) {
            fail_msg("'%s': %.17g (ok %d), strtod %.17g", t.c_str(), v, ok, want);
        }
    }
    for (const char* bad : {"", "+", "-", ".", "e5", "1e", "1e+", "1.2.3", "--1", "1 ", " 1", "0x1", "1f", "inf"}) {
        double v = 7.0;
        assert_false(rcal::parse_decimal(bad, &v));
        RCAL_ASSERT_NEAR(v, 7.0, 0, 0);
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_reads_named_columns_in_any_order),
        cmocka_unit_test(test_csv_bad_files_name_line_and_column),
        cmocka_unit_test(test_csv_plain_decimals_in_every_spelling),
        cmocka_unit_test(test_csv_splits_long_and_short_cells),
        cmocka_unit_test(test_csv_cells_and_extreme_values),
        cmocka_unit_test(test_parse_decimal_matches_strtod),
    };
    return cmocka_run_group_tests_name("csv", tests, nullptr, nullptr);
}
