// The measurement data loader (INTERFACE §2): units to SI, G = 3/5/6, id and set
// columns, and strict errors naming file, line and column.
#include <cmath>
#include <cstring>
#include <string>

#include "data/dataset.hpp"
#include "model/robot.hpp"
#include "util/errors.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

std::string robot_text(const char* units, const char* measure)
{
    return std::string("name: rp\nunits: ") + units +
           "\nconvention: dh\nbase: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\njoints:\n"
           "  - {type: R, theta: 0, d: 100, a: 50, alpha: 90}\n"
           "  - {type: P, theta: 0, d: 10, a: 0, alpha: 0}\n"
           "tool: {xyz: [0, 0, 50], rpy: [0, 0, 0]}\nmeasure: " +
           measure + "\n";
}

rcal::Robot robot(const char* measure, const char* units = "{length: mm, angle: deg}")
{
    return rcal::parse_robot(robot_text(units, measure), "rp.yaml");
}

void expect_error(const std::string& text, const rcal::Robot& r, const std::string& what)
{
    try {
        (void)rcal::parse_dataset(text, "d.csv", r);
    } catch (const rcal::InputError& e) {
        if (std::strstr(e.what(), what.c_str()) == nullptr) {
            fail_msg("'%s' lacks '%s'", e.what(), what.c_str());
        }
        return;
    }
    fail_msg("no error, expected '%s'", what.c_str());
}

void test_dataset_pose_rows_load_in_si_with_id_and_set(void**)
{
    const rcal::Robot r = robot("pose");
    // A quarter turn about z: q = (cos 45, 0, 0, sin 45).
    const std::string text = "# comment\nset,qz,qy,qx,qw,z,y,x,q2,q1,id\n"
                             "cal,0.7071067811865476,0,0,0.7071067811865476,3,2,1,20,90,p1\n"
                             "\nctl,0,0,0,1,-3,-2,-1,-5,-45,p2\n";
    const rcal::Dataset d = rcal::parse_dataset(text, "d.csv", r);
    assert_int_equal(d.poses.size(), 2);
    assert_int_equal(d.G, 6);
    assert_true(d.has_id && d.has_set);
    const rcal::Pose& p = d.poses[0];
    RCAL_ASSERT_NEAR(p.q[0], M_PI / 2, 1e-15, 0);
    RCAL_ASSERT_NEAR(p.q[1], 0.020, 1e-15, 0);  // prismatic: mm -> m
    RCAL_ASSERT_NEAR(p.position.x(), 0.001, 1e-18, 0);
    RCAL_ASSERT_NEAR(p.position.z(), 0.003, 1e-18, 0);
    RCAL_ASSERT_NEAR(p.rotation(1, 0), 1.0, 1e-15, 0);  // x axis onto y
    RCAL_ASSERT_NEAR(p.rotation(0, 1), -1.0, 1e-15, 0);
    RCAL_ASSERT_NEAR(p.axis.z(), 1.0, 1e-15, 0);
    assert_string_equal(p.id.c_str(), "p1");
    assert_true(p.set == rcal::PoseSet::Calibration);
    assert_true(d.poses[1].set == rcal::PoseSet::Control);
    assert_int_equal(p.line, 3);
    assert_int_equal(d.poses[1].line, 5);
}

void test_dataset_axis_rows_give_a_rotation_with_that_z(void**)
{
    const rcal::Robot r = robot("axis", "{length: m, angle: rad}");
    const double s = std::sqrt(0.5);
    const std::string text = "q1,q2,x,y,z,ux,uy,uz\n0.5,0.25,1,2,3," + std::to_string(s) + ",0," + std::to_string(s) +
                             "\n0,0,0,0,0,0,0,-1\n";
    const rcal::Dataset d = rcal::parse_dataset(text, "d.csv", r);
    assert_false(d.has_id || d.has_set);
    RCAL_ASSERT_NEAR(d.poses[0].q[0], 0.5, 0, 0);
    RCAL_ASSERT_NEAR(d.poses[0].position.y(), 2.0, 0, 0);
    for (const rcal::Pose& p : d.poses) {
        const Eigen::Matrix3d& R = p.rotation;
        RCAL_ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-14, 0);
        RCAL_ASSERT_NEAR(R.determinant(), 1.0, 1e-14, 0);
        RCAL_ASSERT_NEAR((R.col(2) - p.axis).norm(), 0, 1e-12, 0);
        assert_true(p.set == rcal::PoseSet::Unassigned);
    }
    RCAL_ASSERT_NEAR(d.poses[0].axis.x(), s, 1e-6, 0);
    RCAL_ASSERT_NEAR(d.poses[1].axis.z(), -1.0, 0, 0);
}

void test_dataset_position_rows_ignore_unused_measurements(void**)
{
    const rcal::Robot r = robot("position");
    const rcal::Dataset d = rcal::parse_dataset("q1,q2,x,y,z,ux,uy,uz\n1,2,3,4,5,0,1,0\n", "d.csv", r);
    assert_int_equal(d.G, 3);
    RCAL_ASSERT_NEAR(d.poses[0].axis.z(), 1.0, 0, 0);  // unmeasured: the default
    // Unused columns are still checked.
    expect_error("q1,q2,x,y,z,ux,uy,uz\n1,2,3,4,5,0,2,0\n", r, "d.csv:2: columns 'ux', 'uy', 'uz'");
}

void test_dataset_round_trips_through_format(void**)
{
    for (const char* measure : {"position", "axis", "pose"}) {
        const rcal::Robot r = robot(measure);
        const std::string text =
            "id,q1,q2,x,y,z,ux,uy,uz,qw,qx,qy,qz,set\n"
            "a,12.5,-3.25,100.125,-200.5,300.75,0.6,0,0.8,0.5,0.5,0.5,0.5,ctl\n"
            "b,-170,7,1,2,3,0,-1,0,0.9238795325112867,0,0.3826834323650898,0,cal\n";
        const rcal::Dataset d = rcal::parse_dataset(text, "d.csv", r);
        const rcal::Dataset back = rcal::parse_dataset(rcal::format_dataset(d, r, {"written by a test"}), "e.csv", r);
        assert_int_equal(back.poses.size(), 2);
        assert_true(back.has_id && back.has_set);
        for (size_t i = 0; i < 2; ++i) {
            const rcal::Pose& a = d.poses[i];
            const rcal::Pose& b = back.poses[i];
            RCAL_ASSERT_NEAR((a.q - b.q).norm(), 0, 1e-12, 0);
            RCAL_ASSERT_NEAR((a.position - b.position).norm(), 0, 1e-12, 0);
            RCAL_ASSERT_NEAR((a.axis - b.axis).norm(), 0, 1e-11, 0);
            RCAL_ASSERT_NEAR((a.rotation - b.rotation).norm(), 0, 1e-11, 0);
            assert_string_equal(a.id.c_str(), b.id.c_str());
            assert_true(a.set == b.set);
        }
    }
}

void test_dataset_bad_files_name_file_line_and_column(void**)
{
    const rcal::Robot r6 = robot("pose");
    const rcal::Robot r5 = robot("axis");
    const rcal::Robot r3 = robot("position");
    const std::string good3 = "q1,q2,x,y,z\n";
    expect_error("q1,q2,q3,x,y,z\n1,2,3,4,5,6\n", r3,
                 "d.csv:1: wrong joint count: column 'q3', but robot 'rp' has 2 joints (q1..q2)");
    expect_error("q1,x,y,z\n1,4,5,6\n", r3, "d.csv:1: wrong joint count: column 'q2' is missing; robot 'rp' has 2");
    expect_error("q1,q2,x,y\n1,2,3,4\n", r3, "d.csv:1: missing column 'z'");
    expect_error("# c\nq1,q2,x,y,z,temp\n1,2,3,4,5,6\n", r3, "d.csv:2: unknown column 'temp'");
    expect_error(good3 + "1,2,3,4,x5\n", r3, "d.csv:2: column 'z': 'x5' is not a number");
    expect_error(good3 + "1,2,3,4,5\n1,nan,3,4,5\n", r3, "d.csv:3: column 'q2': 'nan' is not finite");
    expect_error(good3 + "1,2,3,inf,5\n", r3, "d.csv:2: column 'y': 'inf' is not finite");
    expect_error(good3 + "1,2,3,4\n", r3, "d.csv:2: row has 4 fields, the header has 5");
    expect_error(good3, r3, "d.csv:1: no data rows");
    expect_error("q1,q2,x,y,z,set\n1,2,3,4,5,train\n", r3, "d.csv:2: column 'set': 'train' must be cal or ctl");
    expect_error("q1,q2,x,y,z,ux,uy\n1,2,3,4,5,0,1\n", r3,
                 "d.csv:1: missing column 'uz' (the ux..uz columns come together)");
    expect_error(good3 + "1,2, ,4,5\n", r3, "d.csv:2: column 'x' is empty");
    expect_error(good3 + "1,2,3,4,5\r\n1,2,3,4,5,6\r\n", r3, "d.csv:3: row has 6 fields, the header has 5");
    expect_error("q1,q2,x,y,z\n1,2,3,4,5\n", r5, "d.csv:1: missing column 'ux' (measure: axis");
    expect_error("q1,q2,x,y,z,ux,uy,uz\n1,2,3,4,5,0,0,1.000002\n", r5,
                 "d.csv:2: columns 'ux', 'uy', 'uz': the axis has norm 1.000002, not 1 within 1e-6");
    expect_error("q1,q2,x,y,z\n1,2,3,4,5\n", r6, "d.csv:1: missing column 'qw' (measure: pose");
    expect_error("q1,q2,x,y,z,qw,qx,qy,qz\n1,2,3,4,5,1,0,0,0\n1,2,3,4,5,0.9,0,0,0\n", r6,
                 "d.csv:3: columns 'qw', 'qx', 'qy', 'qz': the quaternion has norm 0.9, not 1");
    try {
        (void)rcal::load_dataset("/nonexistent/d.csv", r3);
        fail_msg("no error for a missing file");
    } catch (const rcal::InputError& e) {
        assert_non_null(std::strstr(e.what(), "/nonexistent/d.csv: cannot open: No such file"));
    }
    // Within 1e-6 of unit is accepted.
    const rcal::Dataset d = rcal::parse_dataset("q1,q2,x,y,z,ux,uy,uz\n1,2,3,4,5,0,0,1.0000009\n", "d.csv", r5);
    RCAL_ASSERT_NEAR(d.poses[0].axis.norm(), 1.0, 1e-15, 0);
}

void test_dataset_rotation_with_z_is_proper_for_any_axis(void**)
{
    const Eigen::Vector3d axes[] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0.6, -0.8, 0}, {0, 1e-9, -1}};
    for (const Eigen::Vector3d& a : axes) {
        const Eigen::Vector3d z = a.normalized();
        const Eigen::Matrix3d R = rcal::rotation_with_z(z);
        RCAL_ASSERT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12, 0);
        RCAL_ASSERT_NEAR(R.determinant(), 1.0, 1e-12, 0);
        RCAL_ASSERT_NEAR((R.col(2) - z).norm(), 0, 1e-12, 0);
    }
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dataset_pose_rows_load_in_si_with_id_and_set),
        cmocka_unit_test(test_dataset_axis_rows_give_a_rotation_with_that_z),
        cmocka_unit_test(test_dataset_position_rows_ignore_unused_measurements),
        cmocka_unit_test(test_dataset_round_trips_through_format),
        cmocka_unit_test(test_dataset_bad_files_name_file_line_and_column),
        cmocka_unit_test(test_dataset_rotation_with_z_is_proper_for_any_axis),
    };
    return cmocka_run_group_tests_name("dataset", tests, nullptr, nullptr);
}
