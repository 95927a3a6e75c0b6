// Per-pose errors and their summaries against closed forms: a planar 2R arm whose
// tool pose is known exactly, with measurements displaced by known amounts.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/dataset.hpp"
#include "fit/statistics.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal_test_robots.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const std::string kPlanar = rcal_test::planar_2r_yaml("pose");

// Pose k at q = (0.3 k, -0.2 k): tool at the closed-form point, orientation Rz(q1 + q2).
rcal::Pose exact_pose(const int k)
{
    rcal::Pose p;
    p.q.resize(2);
    p.q << 0.3 * k, -0.2 * k;
    const double a = p.q[0];
    const double b = p.q[0] + p.q[1];
    p.position << 0.7 * std::cos(a) + 0.4 * std::cos(b), 0.7 * std::sin(a) + 0.4 * std::sin(b), 0.0;
    p.rotation = rcal::rot(rcal::Axis::Z, b);
    p.axis = p.rotation.col(2);
    p.line = k + 2;
    return p;
}

// Four poses displaced by 1, 2, 3, 4 mm (in different directions); poses 0 and 1
// tilted about the tool x axis by 0.01 and 0.03 rad (axis and orientation errors),
// poses 2 and 3 turned about the tool z axis by 0.02 and 0.04 rad (orientation only).
rcal::Dataset displaced()
{
    rcal::Dataset d;
    d.file = "d.csv";
    d.G = 6;
    d.joint_count = 2;
    const Eigen::Vector3d dirs[4] = {{1, 0, 0}, {0, 0.6, 0.8}, {0, 0, -1}, {-0.6, 0.8, 0}};
    for (int k = 0; k < 4; ++k) {
        rcal::Pose p = exact_pose(k);
        p.position += 1e-3 * (k + 1) * dirs[k];
        const Eigen::Matrix3d turn =
            k < 2 ? rcal::rot(rcal::Axis::X, k == 0 ? 0.01 : 0.03) : rcal::rot(rcal::Axis::Z, k == 2 ? 0.02 : 0.04);
        p.rotation = p.rotation * turn;
        p.axis = p.rotation.col(2);
        d.poses.push_back(p);
    }
    return d;
}

std::vector<std::string> tokens(const std::string& line)
{
    std::vector<std::string> out;
    std::istringstream in(line);
    std::string w;
    while (in >> w) {
        out.push_back(w);
    }
    return out;
}

// The first line of text that starts with label.
std::string line_of(const std::string& text, const std::string& label)
{
    const size_t at = text.find("\n" + label) + 1;
    return text.substr(at, text.find('\n', at) - at);
}

rcal_model_t planar_model() { return rcal::nominal_chain(rcal::parse_robot(kPlanar, "planar.yaml")).compile(); }

void test_statistics_pose_errors_match_the_known_displacements(void**)
{
    const rcal::PoseErrors e = rcal::compute_pose_errors(planar_model(), displaced());
    const double pos[4] = {1e-3, 2e-3, 3e-3, 4e-3};
    const double axis[4] = {0.01, 0.03, 0, 0};
    const double orient[4] = {0.01, 0.03, 0.02, 0.04};
    RCAL_ASSERT_VEC_NEAR(e.position.data(), pos, 4, 1e-15, 0);
    RCAL_ASSERT_VEC_NEAR(e.axis.data(), axis, 4, 1e-12, 0);
    RCAL_ASSERT_VEC_NEAR(e.orientation.data(), orient, 4, 1e-12, 0);
}

void test_statistics_summaries_use_the_sample_std(void**)
{
    const rcal::Statistics s = rcal::summarize(rcal::compute_pose_errors(planar_model(), displaced()));
    assert_int_equal(s.poses, 4);
    // 1, 2, 3, 4 mm: mean 2.5, sample s.dev. sqrt(5/3), rms sqrt(30/4).
    RCAL_ASSERT_NEAR(s.position_mm.mean, 2.5, 1e-12, 0);
    RCAL_ASSERT_NEAR(s.position_mm.std, std::sqrt(5.0 / 3.0), 1e-12, 0);
    RCAL_ASSERT_NEAR(s.position_mm.max, 4.0, 1e-12, 0);
    RCAL_ASSERT_NEAR(s.position_mm.rms, std::sqrt(7.5), 1e-12, 0);
    assert_true(s.axis_deg && s.orientation_deg);
    const double deg = 180.0 / M_PI;
    RCAL_ASSERT_NEAR(s.orientation_deg->mean, 0.025 * deg, 1e-9, 0);
    RCAL_ASSERT_NEAR(s.orientation_deg->max, 0.04 * deg, 1e-9, 0);
    RCAL_ASSERT_NEAR(s.axis_deg->mean, 0.01 * deg, 1e-9, 0);
    // A subset, and the empty and single-pose edge cases.
    const rcal::PoseErrors e = rcal::compute_pose_errors(planar_model(), displaced());
    const rcal::Statistics two = rcal::summarize(e, {1, 3});
    RCAL_ASSERT_NEAR(two.position_mm.mean, 3.0, 1e-12, 0);
    RCAL_ASSERT_NEAR(two.position_mm.std, std::sqrt(2.0), 1e-12, 0);
    const rcal::Statistics none = rcal::summarize(e, {});
    assert_int_equal(none.poses, 0);
    assert_true(std::isnan(none.position_mm.mean));
    assert_true(std::isnan(rcal::summarize(e, {2}).position_mm.std));
}

void test_statistics_lower_G_reports_fewer_blocks(void**)
{
    rcal::Dataset d = displaced();
    d.G = 5;
    rcal::PoseErrors e = rcal::compute_pose_errors(planar_model(), d);
    assert_true(e.orientation.empty());
    rcal::Statistics s = rcal::summarize(e);
    assert_true(s.axis_deg && !s.orientation_deg);
    d.G = 3;
    s = rcal::summarize(rcal::compute_pose_errors(planar_model(), d));
    assert_true(!s.axis_deg && !s.orientation_deg);
    const nlohmann::ordered_json j = rcal::statistics_json(s);
    assert_false(j.contains("axis_deg"));
    assert_false(j.contains("orientation_deg"));
}

void test_statistics_json_block_has_the_interface_keys(void**)
{
    const rcal::Statistics s = rcal::summarize(rcal::compute_pose_errors(planar_model(), displaced()));
    const nlohmann::ordered_json j = rcal::statistics_json(s);
    assert_int_equal(j.at("poses").get<int>(), 4);
    for (const char* block : {"position_mm", "axis_deg", "orientation_deg"}) {
        for (const char* key : {"mean", "std", "max", "rms"}) {
            assert_true(j.at(block).at(key).is_number());
        }
    }
    RCAL_ASSERT_NEAR(j["position_mm"]["mean"].get<double>(), 2.5, 1e-12, 0);
    assert_string_equal(j.begin().key().c_str(), "poses");
    // NaN (an empty set) reads as null.
    const nlohmann::ordered_json empty = rcal::statistics_json(rcal::Statistics{0, {NAN, NAN, NAN, NAN}, {}, {}});
    assert_true(empty["position_mm"]["mean"].is_null());
}

void test_statistics_tables_are_laid_out_like_the_chapter(void**)
{
    const rcal::PoseErrors e = rcal::compute_pose_errors(planar_model(), displaced());
    rcal::TableRow before{"before", std::nullopt, rcal::summarize(e, {0, 1}), rcal::summarize(e, {2, 3}),
                          rcal::summarize(e)};
    rcal::TableRow after{"ipopt", 0.012, rcal::summarize(e), rcal::summarize(e, {}), rcal::summarize(e)};
    const std::string t = rcal::format_tables({before, after});
    assert_true(t.find("position error (mm)") != std::string::npos);
    assert_true(t.find("calibration set") != std::string::npos);
    assert_true(t.find("control set") != std::string::npos);
    assert_true(t.find("complete set") != std::string::npos);
    assert_true(t.find("tool axis error (deg)") != std::string::npos);
    assert_true(t.find("orientation error (deg)") != std::string::npos);
    assert_true(t.find("(n - 1)") != std::string::npos);
    // before: cal 1, 2 mm -> 1.500 / 0.707 / 2.000; control 3, 4 mm -> 3.500 / 0.707 / 4.000.
    const std::string line = line_of(t, "before");
    assert_true(tokens(line) == std::vector<std::string>({"before", "-", "2", "1.500", "0.707", "2.000", "3.500",
                                                          "0.707", "4.000", "2.500", "1.291", "4.000"}));
    // after: blank control columns, the complete set still in its own columns.
    const std::string line2 = line_of(t, "ipopt");
    assert_true(tokens(line2) ==
                std::vector<std::string>({"ipopt", "0.012s", "4", "2.500", "1.291", "4.000", "2.500", "1.291", "4.000"}));
    assert_int_equal(line.size(), line2.size());
    assert_int_equal(line.rfind("2.500"), line2.rfind("2.500"));
}

void test_statistics_rejects_a_chain_for_another_arm(void**)
{
    rcal_model_t m = planar_model();
    m.joint_count = 3;
    m.link[3] = m.link[2];
    try {
        (void)rcal::compute_pose_errors(m, displaced());
    } catch (const rcal::ComputeError&) {
        return;
    }
    fail_msg("no error for a 3-joint chain on 2-joint data");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_statistics_pose_errors_match_the_known_displacements),
        cmocka_unit_test(test_statistics_summaries_use_the_sample_std),
        cmocka_unit_test(test_statistics_lower_G_reports_fewer_blocks),
        cmocka_unit_test(test_statistics_json_block_has_the_interface_keys),
        cmocka_unit_test(test_statistics_tables_are_laid_out_like_the_chapter),
        cmocka_unit_test(test_statistics_rejects_a_chain_for_another_arm),
    };
    return cmocka_run_group_tests_name("statistics", tests, nullptr, nullptr);
}
