// The real UR10 measured by a Leica laser tracker (tests/data/ur10-leica, MIT; its
// README gives the figures used here as truth): `rcal fit` on cal.csv with the
// real report renderer, `rcal eval` on the separate ctl.csv. Known: the nominal model
// errs 5.253 mm on average on ctl.csv; a complete model fitted on cal.csv reaches
// about 0.435 mm there, a floor set by the robot itself (non-geometric errors), not
// by the tracker's noise. The data set is the repository's own copy ($RCAL_UR10_DIR
// overrides it); its absence FAILS this test, saying where it looked.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rcal_test_cli.hpp"
#include "rcal_test_ur10.hpp"
#include "util/io.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

using rcal_test::Run;
const std::string& dir = rcal_test::scratch_dir();
std::string ur10;  // the data set's directory

int setup(void**)
{
    ur10 = rcal_test::ur10_dir();
    if (ur10.empty()) {
        std::fprintf(stderr, "test_cmd_ur10: %s\n", rcal_test::ur10_absent_message().c_str());
        return -1;
    }
    return rcal_test::make_scratch_dir("ur10");
}

int teardown(void**) { return rcal_test::remove_scratch_dir(); }

double mean_mm(const Run& r)
{
    if (r.status != 0) {
        fail_msg("rcal eval: exit %d: %s", r.status, r.err.c_str());
    }
    return nlohmann::json::parse(r.out)["position_mm"]["mean"].get<double>();
}

bool is_png(const std::string& path)
{
    const std::string s = rcal::read_file(path);
    return s.size() > 1000 && s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

void test_ur10_fit_on_cal_reaches_the_known_floor_on_ctl(void**)
{
    const std::string robot = ur10 + "/robot.yaml";
    const std::string calib = dir + "/ur10.cal.yaml";
    const std::string report = dir + "/report";
    const Run fit = rcal_test::run_rcal("fit " + robot + " " + ur10 + "/cal.csv -o " + calib + " --report " + report);
    if (fit.status != 0) {
        fail_msg("rcal fit: exit %d: %s", fit.status, fit.err.c_str());
    }

    const double before = mean_mm(rcal_test::run_rcal("eval " + robot + " nominal " + ur10 + "/ctl.csv --json"));
    const double after = mean_mm(rcal_test::run_rcal("eval " + robot + " " + calib + " " + ur10 + "/ctl.csv --json"));
    std::printf("UR10 on ctl.csv: nominal %.3f mm, calibrated on cal.csv %.3f mm\n", before, after);
    RCAL_ASSERT_NEAR(before, 5.253, 0.0005, 0);
    // 0.435 mm is the data set's known floor; 3% above it still counts as reached.
    assert_true(after > 0.40 && after < 0.435 * 1.03);

    // The real renderer (tools/report.py, matplotlib) ran: the page and its figures.
    const std::string html = rcal::read_file(report + "/index.html");
    for (const char* png : {"errors_per_pose.png", "histograms.png", "parameters.png", "workspace.png"}) {
        if (!is_png(report + "/" + png) || html.find(png) == std::string::npos) {
            fail_msg("--report: %s/%s missing, not a PNG or not on the page", report.c_str(), png);
        }
    }
    assert_true(html.find("ur10") != std::string::npos);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ur10_fit_on_cal_reaches_the_known_floor_on_ctl),
    };
    return cmocka_run_group_tests_name("cmd_ur10", tests, setup, teardown);
}
