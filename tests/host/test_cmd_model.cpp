// rcal model's redundancy relations (Sec. 9, Table 2) are relations between columns
// of the identification Jacobian, printed so that the units balance, and checked
// against closed-form truth: on seed5, db2 (a translation along joint 2's x axis)
// moves the tool as a turn of joint 2 minus a turn of joint 3 by 1/a2 rad per length
// unit (a2 = 320 mm), and da5 as dq5 - dbeta5 by 1/161 rad/mm (the tool length).
// The deficient geometry of scara_on_axis names exactly what is lost.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "rcal_test_cli.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

using rcal_test::Run;

Run rcal(const std::string& args) { return rcal_test::run_rcal(args); }

int setup(void**) { return rcal_test::make_scratch_dir("model"); }
int teardown(void**) { return rcal_test::remove_scratch_dir(); }

std::string deg_per_mm(const double length_mm)
{
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.6g deg/mm", 180.0 / M_PI / length_mm);
    return buf;
}

void test_cmd_model_relations_are_between_columns_with_balanced_units(void**)
{
    Run r = rcal("model tests/data/robots/seed5.yaml");
    assert_int_equal(r.status, 0);
    const std::string db2 = "J(db2) = " + deg_per_mm(320) + " J(dq2) - " + deg_per_mm(320) + " J(dq3)";
    const std::string da5 = "J(da5) = " + deg_per_mm(161) + " J(dq5) - " + deg_per_mm(161) + " J(dbeta5)";
    if (r.out.find(db2) == std::string::npos || r.out.find(da5) == std::string::npos) {
        fail_msg("missing '%s' or '%s' in:\n%s", db2.c_str(), da5.c_str(), r.out.c_str());
    }
    assert_true(r.out.find("J(dbeta1) = J(dq1)") != std::string::npos);
    // Never the old value-equation reading "da5 = 0.355874 deg/mm dq5".
    assert_true(r.out.find("da5 = ") == std::string::npos);

    r = rcal("model tests/data/robots/seed5.yaml --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    bool seen = false;
    for (const auto& e : j["eliminated"]) {
        if (e["name"] != "da5") {
            continue;
        }
        seen = true;
        assert_true(e["redundant_with"] == nlohmann::json::array({"dq5", "dbeta5"}));
        assert_true(e["coefficient_units"] == nlohmann::json::array({"rad/m", "rad/m"}));
        RCAL_ASSERT_NEAR(e["coefficients"][0].get<double>(), 1.0 / 0.161, 0, 1e-9);
        RCAL_ASSERT_NEAR(e["coefficients"][1].get<double>(), -1.0 / 0.161, 0, 1e-9);
        assert_string_equal(e["relation"].get<std::string>().c_str(), da5.c_str());
    }
    assert_true(seen);
}

void test_cmd_model_deficient_geometry_names_what_is_lost(void**)
{
    // G = 3 with the tool point on joint 4's axis: 15 of 17. The Incremental set loses
    // exactly two, each named with what it is confounded with.
    Run r = rcal("model tests/data/robots/scara_on_axis.yaml --approach inc --json");
    assert_int_equal(r.status, 0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_int_equal(j["parameters"].size(), 15);
    assert_int_equal(j["deficient"].size(), 2);
    assert_true(j["replaced"].empty());
    const std::string& warning = r.err;
    assert_true(warning.find("identifies 15 of the 17") != std::string::npos);
    for (const auto& d : j["deficient"]) {
        const std::string name = d.get<std::string>();
        assert_true(warning.find(name + " (J(" + name + ") = ") != std::string::npos);
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cmd_model_relations_are_between_columns_with_balanced_units),
        cmocka_unit_test(test_cmd_model_deficient_geometry_names_what_is_lost),
    };
    return cmocka_run_group_tests_name("cmd_model", tests, setup, teardown);
}
