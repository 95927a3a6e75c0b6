// The strict CSV reader: free column order, comments, and errors naming line and column.
#include <cstring>
#include <string>

#include "csv.hpp"
#include "errors.hpp"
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
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_reads_named_columns_in_any_order),
        cmocka_unit_test(test_csv_bad_files_name_line_and_column),
    };
    return cmocka_run_group_tests_name("csv", tests, nullptr, nullptr);
}
