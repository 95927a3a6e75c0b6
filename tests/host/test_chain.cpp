// The host's factor chain against closed forms, and its compiled chain against the
// firmware's FK (the issue's 1e-12 agreement, double build).
#include <cmath>
#include <random>

#include "model/chain.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "rcal_test_robots.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

const char* const kMdh = R"(name: mdh7
units: {length: mm, angle: deg}
convention: mdh
base: {xyz: [100, -50, 20], rpy: [3, -4, 30]}
joints:
  - {type: R, theta: 0, d: 340, a: 0, alpha: 0}
  - {type: R, theta: 0, d: 0, a: 0, alpha: -90}
  - {type: R, theta: 0, d: 400, a: 0, alpha: 90}
  - {type: P, theta: 10, d: 20, a: 30, alpha: 90}
  - {type: R, theta: 0, d: 400, a: 0, alpha: -90}
  - {type: R, theta: 0, d: 0, a: 0, alpha: 90}
  - {type: R, theta: 0, d: 126, a: 0, alpha: -90}
tool: {xyz: [10, 20, 30], rpy: [40, 50, 60]}
measure: pose
)";

const std::string kPlanar = rcal_test::planar_2r_yaml("position");

void test_chain_planar_matches_closed_form(void**)
{
    const rcal::Chain c = rcal::nominal_chain(rcal::parse_robot(kPlanar, "p"));
    Eigen::VectorXd q(2);
    q << 0.3, -1.1;
    const Eigen::Isometry3d T = c.fk(q);
    RCAL_ASSERT_NEAR(T.translation().x(), 0.7 * std::cos(0.3) + 0.4 * std::cos(0.3 - 1.1), 1e-15, 0);
    RCAL_ASSERT_NEAR(T.translation().y(), 0.7 * std::sin(0.3) + 0.4 * std::sin(0.3 - 1.1), 1e-15, 0);
}

void test_chain_compiled_fk_agrees_with_firmware_fk(void**)
{
    const rcal::Robot robot = rcal::parse_robot(kMdh, "mdh7.yaml");
    const rcal::Chain c = rcal::nominal_chain(robot);
    const rcal_model_t m = c.compile();
    assert_int_equal(rcal_model_validate(&m), RCAL_OK);
    assert_int_equal(m.joint_count, 7);
    assert_int_equal(m.joint_type[3], RCAL_JOINT_PRISMATIC);
    rcal_data_t data;
    rcal_data_init(&data, &m);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 200; ++k) {
        Eigen::VectorXd q(7);
        rcal_real_t qr[7];
        for (int i = 0; i < 7; ++i) {
            q[i] = (i == 3) ? u(rng) * 0.1 : u(rng);
            qr[i] = q[i];
        }
        const Eigen::Isometry3d want = c.fk(q);
        assert_int_equal(rcal_compute_fk(&m, &data, qr), RCAL_OK);
        const Eigen::Isometry3d got = rcal::from_firmware(data.world_T_tool);
        const double scale = want.translation().norm();
        for (int r = 0; r < 3; ++r) {
            RCAL_ASSERT_NEAR(got.translation()[r], want.translation()[r], 1e-12 * scale, 0);
            for (int col = 0; col < 3; ++col) {
                RCAL_ASSERT_NEAR(got.linear()(r, col), want.linear()(r, col), 1e-12, 0);
            }
        }
    }
}

void test_chain_parameters_add_to_their_factor(void**)
{
    rcal::Chain c = rcal::nominal_chain(rcal::parse_robot(kPlanar, "p"));
    // Give the second link length (Tx(a) of joint 2) a parameter.
    int found = 0;
    for (auto& f : c.factors) {
        if (f.kind == rcal::Factor::Kind::Trans && f.axis == rcal::Axis::X && std::abs(f.value - 0.4) < 1e-15) {
            f.param = 0;
            ++found;
        }
    }
    assert_int_equal(found, 1);
    assert_int_equal(c.param_count(), 1);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
    Eigen::VectorXd d(1);
    d << 0.05;
    RCAL_ASSERT_NEAR(c.fk(q, d).translation().x(), 1.15, 1e-15, 0);
    const rcal_model_t m = c.compile(d);
    RCAL_ASSERT_NEAR(m.link[2].p[0], 0.45, 1e-15, 0);
}

// A dh row with Hayati's beta is Rz(theta) Tz(d) Tx(a) Rx(alpha) Ry(beta) (Eq. 16):
// the host's chain and the firmware's FK of its compiled chain against the 4x4
// matrices written out here.
void test_chain_hayati_beta_row_is_the_written_product(void**)
{
    const rcal::Robot robot = rcal::parse_robot(R"(name: hayati
units: {length: m, angle: rad}
convention: dh
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
joints:
  - {type: R, theta: 0.1, d: 0.2, a: 0.3, alpha: 0.4, beta: 0.5}
  - {type: P, theta: -0.2, d: 0.05, a: 0.25, alpha: -0.3, beta: -0.15}
tool: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}
measure: pose
)",
                                                "hayati.yaml");
    const auto rz = [](double t) {
        Eigen::Matrix4d m;
        m << std::cos(t), -std::sin(t), 0, 0, std::sin(t), std::cos(t), 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
        return m;
    };
    const auto rx = [](double t) {
        Eigen::Matrix4d m;
        m << 1, 0, 0, 0, 0, std::cos(t), -std::sin(t), 0, 0, std::sin(t), std::cos(t), 0, 0, 0, 0, 1;
        return m;
    };
    const auto ry = [](double t) {
        Eigen::Matrix4d m;
        m << std::cos(t), 0, std::sin(t), 0, 0, 1, 0, 0, -std::sin(t), 0, std::cos(t), 0, 0, 0, 0, 1;
        return m;
    };
    const auto tr = [](double x, double z) {
        Eigen::Matrix4d m;
        m << 1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, z, 0, 0, 0, 1;
        return m;
    };
    const rcal::Chain c = rcal::nominal_chain(robot);
    const rcal_model_t m = c.compile();
    rcal_data_t data;
    rcal_data_init(&data, &m);
    for (const double q1 : {0.0, 0.7, -2.1}) {
        for (const double q2 : {0.0, 0.12, -0.3}) {
            const Eigen::Matrix4d want = rz(q1 + 0.1) * tr(0, 0.2) * tr(0.3, 0) * rx(0.4) * ry(0.5) * rz(-0.2) *
                                         tr(0, 0.05 + q2) * tr(0.25, 0) * rx(-0.3) * ry(-0.15) * tr(0, 0.1);
            const Eigen::Vector2d q(q1, q2);
            const rcal_real_t qr[2] = {q1, q2};
            assert_int_equal(rcal_compute_fk(&m, &data, qr), RCAL_OK);
            const Eigen::Matrix4d host = c.fk(q).matrix();
            const Eigen::Matrix4d firmware = rcal::from_firmware(data.world_T_tool).matrix();
            RCAL_ASSERT_NEAR((host - want).norm(), 0.0, 1e-15, 0);
            RCAL_ASSERT_NEAR((firmware - want).norm(), 0.0, 1e-12, 0);
        }
    }
    // Without beta a row is the plain D&H one: no Ry factor (the base and the tool have
    // one each).
    const auto ry_count = [](const rcal::Chain& chain) {
        size_t count = 0;
        for (const rcal::Factor& f : chain.factors) {
            count += (f.kind == rcal::Factor::Kind::Rot && f.axis == rcal::Axis::Y) ? 1 : 0;
        }
        return count;
    };
    rcal::Robot plain = robot;
    plain.joints[0].beta = 0.0;
    plain.joints[1].beta = 0.0;
    assert_int_equal(ry_count(c), 4);
    assert_int_equal(ry_count(rcal::nominal_chain(plain)), 2);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chain_planar_matches_closed_form),
        cmocka_unit_test(test_chain_compiled_fk_agrees_with_firmware_fk),
        cmocka_unit_test(test_chain_parameters_add_to_their_factor),
        cmocka_unit_test(test_chain_hayati_beta_row_is_the_written_product),
    };
    return cmocka_run_group_tests_name("chain", tests, nullptr, nullptr);
}
