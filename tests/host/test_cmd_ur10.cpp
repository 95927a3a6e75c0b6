// The real UR10 measured by a Leica laser tracker (tests/data/ur10-leica, MIT; its
// README tells origin and conversion): `rcal fit` on cal.csv with the real report
// renderer, `rcal eval` on the separate ctl.csv, checked against independent truth:
//   - the nominal error on ctl.csv equals the one computed here, by the test's own
//     reading of robot.yaml and ctl.csv (yaml-cpp and plain text, not rcal's readers)
//     and its own D&H product (rcal_test_fk.hpp, not the firmware's FK), and the
//     data set's README figure (5.253 mm, from the converter's own code);
//   - the calibration reaches the chapter's claim for a complete model on real data:
//     a control-set error at most a tenth of the nominal one.
// The data set is the repository's own copy ($RCAL_UR10_DIR overrides it); its absence
// FAILS this test, saying where it looked.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "rcal_test_cli.hpp"
#include "rcal_test_fk.hpp"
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

const double kDeg = 0.017453292519943295;

Eigen::Vector3d vec3(const YAML::Node& n)
{
    return Eigen::Vector3d(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
}

// robot.yaml's D&H numbers read here (standard D&H, mm and deg: asserted), in SI.
rcal_test::DhRobot read_dh(const std::string& path)
{
    const YAML::Node y = YAML::LoadFile(path);
    assert_string_equal(y["convention"].as<std::string>().c_str(), "dh");
    assert_string_equal(y["units"]["length"].as<std::string>().c_str(), "mm");
    assert_string_equal(y["units"]["angle"].as<std::string>().c_str(), "deg");
    rcal_test::DhRobot r;
    r.base = rcal_test::ref_xyz_rpy(1e-3 * vec3(y["base"]["xyz"]), kDeg * vec3(y["base"]["rpy"]));
    r.tool = rcal_test::ref_xyz_rpy(1e-3 * vec3(y["tool"]["xyz"]), kDeg * vec3(y["tool"]["rpy"]));
    for (const YAML::Node& j : y["joints"]) {
        assert_string_equal(j["type"].as<std::string>().c_str(), "R");
        r.joints.push_back({false, kDeg * j["theta"].as<double>(), 1e-3 * j["d"].as<double>(),
                            1e-3 * j["a"].as<double>(), kDeg * j["alpha"].as<double>()});
    }
    return r;
}

// The mean |measured - D&H product| over the rows of a data file (columns by header
// name; '#' lines are comments) [mm].
double independent_nominal_mean_mm(const rcal_test::DhRobot& robot, const std::string& csv)
{
    std::istringstream in(rcal::read_file(csv));
    std::string line;
    std::vector<std::string> header;
    double sum = 0.0;
    int rows = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string cell; std::getline(ss, cell, ',');) {
            cells.push_back(cell);
        }
        if (header.empty()) {
            header = cells;
            continue;
        }
        const auto at = [&](const std::string& name) {
            for (size_t c = 0; c < header.size(); ++c) {
                if (header[c] == name) {
                    return std::stod(cells.at(c));
                }
            }
            fail_msg("%s: no column %s", csv.c_str(), name.c_str());
            return 0.0;
        };
        Eigen::VectorXd q(6);
        for (int i = 0; i < 6; ++i) {
            q[i] = kDeg * at("q" + std::to_string(i + 1));
        }
        const Eigen::Vector3d measured(at("x"), at("y"), at("z"));
        sum += (1e3 * rcal_test::dh_fk(robot, q).position() - measured).norm();
        ++rows;
    }
    assert_int_equal(rows, 600);
    return sum / rows;
}

void test_ur10_fit_on_cal_is_a_tenth_of_the_nominal_error_on_ctl(void**)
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
    const double truth = independent_nominal_mean_mm(read_dh(robot), ur10 + "/ctl.csv");
    std::printf("UR10 on ctl.csv: nominal %.3f mm (computed here %.6f mm), calibrated on cal.csv %.3f mm\n", before,
                truth, after);
    RCAL_ASSERT_NEAR(before, truth, 1e-6, 0);
    RCAL_ASSERT_NEAR(truth, 5.253, 0.0005, 0);  // the data set's README
    // The chapter's claim for a complete model on real data: the calibrated error on
    // poses it did not see is at most a tenth of the nominal one.
    assert_true(after > 0.0 && after <= 0.1 * truth);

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
        cmocka_unit_test(test_ur10_fit_on_cal_is_a_tenth_of_the_nominal_error_on_ctl),
    };
    return cmocka_run_group_tests_name("cmd_ur10", tests, setup, teardown);
}
