// rcal compensate on a simulated true robot: the seed5 arm with known geometric errors
// (DH numbers, base and tool moved), a calibration equal to the truth; the corrected
// commands must put the TRUE robot (the host's own Eigen product of its description,
// independent of the firmware) where the nominal robot promised. Then the program
// itself: its output is bit for bit the in-process result, and bad input is an error
// naming file and line that writes nothing.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>

#include <Eigen/Geometry>

#include <Eigen/SVD>
#include <sstream>
#include <string>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "calibration/calibration_of.hpp"
#include "calibration/compensation.hpp"
#include "data/simulate.hpp"
#include "fit/identify.hpp"
#include "link/key_file.hpp"
#include "link/publish.hpp"
#include "model/chain.hpp"
#include "model/geometry.hpp"
#include "model/robot.hpp"
#include "rcal/rcal.h"
#include "util/csv.hpp"
#include "util/errors.hpp"
#include "util/io.hpp"
#include "rcal_test_fk.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

// The repository root, from this executable's path
// (build/tests/host-<variant>/host/test_compensate).
std::string repo_path(const std::string& relative)
{
    char self[4096];
    const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
    assert_true(len > 0);
    std::string path(self, static_cast<size_t>(len));
    for (int up = 0; up < 5; ++up) {
        path = path.substr(0, path.rfind('/'));
    }
    return path + "/" + relative;
}

// The nominal robot: tests/data/robots/seed5.yaml.
std::string seed5_text() { return rcal::read_file(repo_path("tests/data/robots/seed5.yaml")); }

// The seed5 arm as built: every DH number, the base and the tool off by up to 0.6 mm
// and 0.06 deg (a tool error of about 2 mm).
const char* const kTrue = R"(name: seed5
units: {length: mm, angle: deg}
convention: dh
base: {xyz: [0.5, 0.3, -0.2], rpy: [0.02, -0.01, 0.03]}
joints:
  - {type: R, theta: 0.03,  d: 252.4, a: 0.2,   alpha: 90.02,  limits: [-170, 170]}
  - {type: R, theta: 90.05, d: -0.3,  a: 319.6, alpha: -0.04,  limits: [-90, 90]}
  - {type: R, theta: -0.02, d: 0.1,   a: 0.3,   alpha: 89.97,  limits: [-120, 120]}
  - {type: R, theta: 0.04,  d: 330.6, a: -0.2,  alpha: -90.05, limits: [-180, 180]}
  - {type: R, theta: -0.06, d: 0.2,   a: 0.1,   alpha: 90.03,  limits: [-120, 120]}
tool: {xyz: [0.2, -0.1, 161.3], rpy: [0.01, 0.02, 0]}
measure: axis
)";

struct Setup {
    rcal::Robot robot;
    rcal::Robot truth;
    rcal::Calibration cal;
};

Setup make_setup()
{
    Setup s{rcal::parse_robot(seed5_text(), "seed5.yaml"), rcal::parse_robot(kTrue, "true.yaml"), {}};
    s.cal = rcal::calibration_for(s.robot, "simulate");
    s.cal.approach = "modinc";
    s.cal.created = "2026-12-13T09:00:00Z";
    s.cal.calibrated = rcal::nominal_chain(s.truth).compile();
    return s;
}

// Smallest singular value [m/rad] of the G = 5 task Jacobian (tool point, and the
// tool axis about the tool x and y axes) of the nominal robot at q (robot units), by
// Eigen's SVD.
// The correction damps a task block whose smallest singular value is below sqrt(3)
// times its threshold (0.12 m/rad for the position, the largest): 0.21 m/rad.
constexpr double kUndamped = 0.22;

double sigma_min(const rcal::Robot& robot, const Eigen::VectorXd& q)
{
    const rcal_model_t model = rcal::nominal_chain(robot).compile();
    rcal_data_t data;
    rcal_data_init(&data, &model);
    const Eigen::VectorXd q_si = rcal::joints_to_si(robot, q);
    rcal_real_t qr[RCAL_MAX_JOINTS];
    for (int i = 0; i < robot.joint_count(); ++i) {
        qr[i] = q_si[i];
    }
    assert_int_equal(rcal_compute_jacobian(&model, &data, qr), RCAL_OK);
    const int n = robot.joint_count();
    Eigen::MatrixXd J(6, n);
    for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < n; ++c) {
            J(r, c) = data.world_J_tool[r * RCAL_JACOBIAN_STRIDE + c];
        }
    }
    const Eigen::Isometry3d T = rcal::from_firmware(data.world_T_tool);
    Eigen::MatrixXd task(5, n);
    task.topRows(3) = J.topRows(3);
    task.row(3) = T.linear().col(0).transpose() * J.bottomRows(3);
    task.row(4) = T.linear().col(1).transpose() * J.bottomRows(3);
    return Eigen::JacobiSVD<Eigen::MatrixXd>(task).singularValues().minCoeff();
}

// Random targets inside the joint limits, robot units (deg), away from singularities
// (sigma_min >= min_sigma m/rad; 0: any).
std::vector<Eigen::VectorXd> targets(const rcal::Robot& robot, const int count, const double min_sigma = 0.05)
{
    std::mt19937_64 rng(5);
    std::vector<Eigen::VectorXd> out;
    while (static_cast<int>(out.size()) < count) {
        Eigen::VectorXd q(robot.joint_count());
        for (int i = 0; i < robot.joint_count(); ++i) {
            const rcal::JointDesc& j = robot.joints[static_cast<size_t>(i)];
            std::uniform_real_distribution<double> u(j.lower / robot.units.angle_to_si,
                                                     j.upper / robot.units.angle_to_si);
            q[i] = u(rng);
        }
        if ((min_sigma <= 0.0) || (sigma_min(robot, q) >= min_sigma)) {
            out.push_back(q);
        }
    }
    return out;
}

// Position [m] and tool-axis angle [rad] between the nominal promise at q_d and the
// true robot at q_c, both robot units.
void truth_error(const Setup& s, const Eigen::VectorXd& q_d, const Eigen::VectorXd& q_c, double* position,
                 double* axis)
{
    const Eigen::Isometry3d promised = rcal::nominal_chain(s.robot).fk(rcal::joints_to_si(s.robot, q_d));
    const Eigen::Isometry3d reached = rcal::nominal_chain(s.truth).fk(rcal::joints_to_si(s.truth, q_c));
    *position = (promised.translation() - reached.translation()).norm();
    const Eigen::Vector3d a = promised.linear().col(2);
    const Eigen::Vector3d b = reached.linear().col(2);
    *axis = std::atan2(a.cross(b).norm(), a.dot(b));
}

// Every row, whatever its status: the command is within the record's bound and never
// worse than q_d on the TRUE robot in the correction's norm (|dp|^2 + sin^2(axis
// angle), rotation_weight 1 m/rad); converged rows are on target; every target beyond
// the correction's damped band (sigma_min >= kUndamped m/rad: no task block is damped
// with the default thresholds) converges.
void test_compensate_puts_true_robot_on_nominal_targets(void**)
{
    const Setup s = make_setup();
    const rcal_calibration_t record = rcal::calibration_record(s.cal, s.robot, "c.yaml");
    static rcal_correction_data_t data;
    rcal_correction_data_init(&data, &record.nominal);
    rcal::CompensationSummary summary;
    double worst_p = 0.0;
    double worst_a = 0.0;
    double before = 0.0;
    double worst_ratio = 0.0;
    double sum_before = 0.0;
    double sum_after = 0.0;
    size_t away = 0;
    for (const Eigen::VectorXd& q_d : targets(s.robot, 2000, 0.0)) {
        const rcal::Compensated c = rcal::compensate(record, s.robot, q_d, data);
        rcal::tally(summary, s.robot, q_d, c);
        double p0 = 0.0;
        double a0 = 0.0;
        truth_error(s, q_d, q_d, &p0, &a0);
        before = std::max(before, p0);
        double p = 0.0;
        double a = 0.0;
        truth_error(s, q_d, c.q, &p, &a);
        sum_before += p0;
        sum_after += p;
        const double before2 = p0 * p0 + std::sin(a0) * std::sin(a0);
        const double after2 = p * p + std::sin(a) * std::sin(a);
        assert_true(after2 <= before2 + 1e-24);
        worst_ratio = std::max(worst_ratio, std::sqrt(after2 / before2));
        const Eigen::VectorXd q_si = rcal::joints_to_si(s.robot, c.q) - rcal::joints_to_si(s.robot, q_d);
        for (int i = 0; i < q_si.size(); ++i) {
            assert_true(std::isfinite(c.q[i]));
            assert_true(std::fabs(q_si[i]) <= record.max_correction[i] + 1e-15);
        }
        if (sigma_min(s.robot, q_d) >= kUndamped) {
            ++away;
            assert_int_equal(c.status, RCAL_OK);
        }
        if (c.status == RCAL_OK) {
            worst_p = std::max(worst_p, p);
            worst_a = std::max(worst_a, a);
        }
    }
    std::printf("    2000 targets (%zu beyond the damped band): %zu converged, %zu clamped, %zu singular, %zu not "
                "converged; error before up to %.3g mm, after %.3g mm / %.3g mrad (converged), never worse than "
                "q_d (at most x%.3g); corrections up to %.3g deg\n",
                away, summary.converged, summary.clamped, summary.singular, summary.not_converged, 1e3 * before,
                1e3 * worst_p, 1e3 * worst_a, worst_ratio, summary.max_revolute);
    assert_true(before > 1e-3);                  // the errors were real
    std::printf("    mean true tool point error over all 2000: %.3f mm uncorrected, %.3f mm corrected\n",
                1e3 * sum_before / 2000.0, 1e3 * sum_after / 2000.0);
    assert_true(away >= 5U);
    assert_true(sum_after < 0.2 * sum_before); // the damped rows are corrected too, if less
    assert_true(summary.converged >= away);
    RCAL_ASSERT_NEAR(worst_p, 0.0, 1e-9, 0.0);   // 1e-6 mm
    RCAL_ASSERT_NEAR(worst_a, 0.0, 1e-9, 0.0);
}

void test_compensate_record_is_what_the_controller_accepts(void**)
{
    Setup s = make_setup();
    const rcal_calibration_t record = rcal::calibration_record(s.cal, s.robot, "c.yaml");
    assert_int_equal(record.task_dim, 5);
    assert_true((record.model_hash >> 32U) == (s.cal.model_hash >> 32U));
    assert_true((record.model_hash & 0xFFFFFFFFU) == (s.cal.model_hash & 0xFFFFFFFFU));
    // A calibration that moves a joint axis by 10 cm is refused, naming the file.
    s.cal.calibrated.link[2].p[0] += 0.1;
    bool threw = false;
    try {
        (void)rcal::calibration_record(s.cal, s.robot, "far.yaml");
    } catch (const rcal::InputError& e) {
        threw = std::string(e.what()).find("far.yaml: a controller would reject") == 0;
    }
    assert_true(threw);
}

// A fit that had to register the measurement frame (base: auto; the truth stands
// 1.8 m and 120 deg away from the robot's own frame, as a laser tracker would) writes
// its chains in that frame. Compensation and the published message must re-express
// them in the robot's own frame, where the controller's nominal inverse kinematics
// and its targets live: the controller's check accepts them, and the TRUE robot
// (kTrue in its own frame, the host's Eigen product) reaches the nominal targets far
// better than without the correction.
void test_compensate_registered_fit_works_in_the_robot_frame(void**)
{
    std::string text = seed5_text();
    const std::string from = "base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}";
    assert_true(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), "base: auto");
    const rcal::Robot robot = rcal::parse_robot(text, "seed5auto.yaml");
    // Where the true arm sits on its base cannot be seen from tracker data in an
    // unknown frame: the base errors and joint 1's offsets along and about its own axis
    // (theta1, d1) move the whole arm rigidly, like the tracker's frame. The truth has
    // the nominal values there; its other errors are those of kTrue.
    std::string true_text = kTrue;
    const std::string true_base = "base: {xyz: [0.5, 0.3, -0.2], rpy: [0.02, -0.01, 0.03]}";
    const std::string true_joint1 = "theta: 0.03,  d: 252.4,";
    assert_true(true_text.find(true_base) != std::string::npos);
    assert_true(true_text.find(true_joint1) != std::string::npos);
    true_text.replace(true_text.find(true_base), true_base.size(), from);
    true_text.replace(true_text.find(true_joint1), true_joint1.size(), "theta: 0, d: 252,");
    const rcal::Robot truth = rcal::parse_robot(true_text, "true.yaml");
    const Eigen::Isometry3d G_T_robot = Eigen::Translation3d(1.2, -1.1, 0.8) *
                                        Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.1, -0.2, 1.0).normalized());
    rcal_model_t truth_in_G = rcal::nominal_chain(truth).compile();
    truth_in_G.link[0] = rcal::to_firmware(G_T_robot * rcal::from_firmware(truth_in_G.link[0]));
    rcal::SimulationOptions so;
    so.poses = 60;
    so.seed = 11;
    // The true poses by the tests' own FK, not the firmware's.
    const rcal::Dataset data = rcal_test::reference_poses(robot, truth_in_G, so);
    const rcal::Identification id = rcal::identify(robot, data, rcal::IdentifyOptions{});
    assert_true(id.registration.registered);
    assert_string_equal(rcal::meaningless(id).c_str(), "");
    // Through the file, as the commands see it.
    const rcal::Calibration cal =
        rcal::parse_calibration(rcal::format_calibration(rcal::calibration_of(id, robot)), "c.yaml");
    // The chains are in the robot's frame; the registration puts them in the tracker's,
    // more than a metre away.
    const rcal_model_t own_nominal = rcal::nominal_chain(robot).compile();
    assert_memory_equal(&cal.nominal, &own_nominal, sizeof(cal.nominal));
    assert_true(std::hypot(cal.registration.p[0], cal.registration.p[1]) > 1.0);

    const rcal_calibration_t record = rcal::calibration_record(cal, robot, "c.yaml");
    static rcal_correction_data_t work;
    rcal_correction_data_init(&work, &record.nominal);
    const rcal::Chain promised_chain = rcal::nominal_chain(robot);
    const rcal::Chain true_chain = rcal::nominal_chain(truth);
    double before = 0.0;
    double after = 0.0;
    double worst_after = 0.0;
    int n = 0;
    for (const Eigen::VectorXd& q_d : targets(robot, 500, kUndamped)) {
        const rcal::Compensated c = rcal::compensate(record, robot, q_d, work);
        if (c.status != RCAL_OK) {
            continue;
        }
        const Eigen::Vector3d promised = promised_chain.fk(rcal::joints_to_si(robot, q_d)).translation();
        const double e0 = (true_chain.fk(rcal::joints_to_si(robot, q_d)).translation() - promised).norm();
        const double e1 = (true_chain.fk(rcal::joints_to_si(robot, c.q)).translation() - promised).norm();
        before += e0;
        after += e1;
        worst_after = std::max(worst_after, e1);
        ++n;
    }
    assert_true(n >= 490);
    before /= n;
    after /= n;
    std::printf("    registered fit, true robot in its own frame: mean error %.3f mm uncorrected, %.3f mm "
                "corrected (max %.3f mm), %d targets\n",
                1e3 * before, 1e3 * after, 1e3 * worst_after, n);
    assert_true(before > 0.5e-3);
    assert_true(after < 0.1 * before);

    // publish: the message's chains are the robot-frame ones, which a controller of
    // this robot takes in through its own receive path (rcal_link_receive: verify,
    // convert, install into the slot for its nominal chain and model hash).
    const std::vector<uint8_t> key = rcal::parse_key("00112233445566778899aabbccddeeff", "key");
    rcal_hmac_key_t k;
    rcal_hmac_key_init(&k, key.data(), key.size());
    const rcal_model_t controller = rcal::nominal_chain(robot).compile();
    static rcal_slot_t slot;
    assert_int_equal(rcal_slot_init(&slot, &controller, cal.model_hash, nullptr), RCAL_OK);
    static rcal_link_t link;
    rcal_link_init(&link, &slot, &k, nullptr, nullptr);
    // The chains in the measurement frame (what publish once sent): refused, robot mismatch.
    rcal_params_t raw = rcal::calibration_message(cal, 7, rcal::CorrectionBounds{}, "c.yaml");
    const rcal_transform_t nominal_in_G =
        rcal::to_firmware(rcal::from_firmware(cal.registration) * rcal::from_firmware(cal.nominal.link[0]));
    const rcal_transform_t calibrated_in_G = rcal::measurement_chain(cal).link[0];
    for (int e = 0; e < 9; ++e) {
        raw.calibration.nominal.link[0].R[e] = nominal_in_G.R[e];
        raw.calibration.calibrated.link[0].R[e] = calibrated_in_G.R[e];
    }
    for (int e = 0; e < 3; ++e) {
        raw.calibration.nominal.link[0].p[e] = nominal_in_G.p[e];
        raw.calibration.calibrated.link[0].p[e] = calibrated_in_G.p[e];
    }
    std::vector<uint8_t> bytes = rcal::signed_calibration(raw, key);
    assert_int_equal(rcal_link_receive(&link, bytes.data(), bytes.size()), RCAL_E_MISMATCH);
    bytes = rcal::signed_calibration(rcal::calibration_message(cal, 8, rcal::CorrectionBounds{}, "c.yaml"), key);
    assert_int_equal(rcal_link_receive(&link, bytes.data(), bytes.size()), RCAL_OK);
    static rcal_params_t got;
    assert_int_equal(rcal_params_verify(&k, cal.model_hash, 0, bytes.data(), bytes.size(), &got), RCAL_OK);
    assert_memory_equal(&got.calibration.nominal, &record.nominal, sizeof(record.nominal));
    assert_memory_equal(&got.calibration.calibrated, &record.calibrated, sizeof(record.calibrated));
}

// --- the program ------------------------------------------------------------------

std::string rcal_binary() { return repo_path("build/bin/rcal"); }

struct Run {
    int status;
    std::string err;
};

Run run_rcal(const std::string& dir, const std::string& args)
{
    const std::string err_file = dir + "/stderr.txt";
    const std::string cmd = rcal_binary() + " compensate " + args + " 2>" + err_file;
    const int raw = std::system(cmd.c_str());
    Run r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, rcal::read_file(err_file)};
    return r;
}

bool exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

void test_compensate_program_matches_library_bit_for_bit(void**)
{
    const Setup s = make_setup();
    char tmpl[] = "/tmp/rcal-compensate-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    rcal::write_file_atomic(dir + "/seed5.yaml", seed5_text());
    rcal::save_calibration(dir + "/cal.yaml", s.cal);
    const std::vector<Eigen::VectorXd> qs = targets(s.robot, 200);
    std::ostringstream csv;
    csv << "# nominal targets\nid,q1,q2,q3,q4,q5\n";
    for (size_t k = 0; k < qs.size(); ++k) {
        char row[256];
        std::snprintf(row, sizeof(row), "p%zu,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, qs[k][0], qs[k][1], qs[k][2],
                      qs[k][3], qs[k][4]);
        csv << row;
    }
    rcal::write_file_atomic(dir + "/targets.csv", csv.str());
    const Run r = run_rcal(dir, dir + "/seed5.yaml " + dir + "/cal.yaml " + dir + "/targets.csv -o " + dir +
                                    "/out.csv");
    assert_int_equal(r.status, 0);
    assert_true(r.err.find("rcal compensate: 200 rows: ") == 0);
    const rcal::CsvTable out = rcal::CsvTable::load(dir + "/out.csv");
    assert_int_equal(out.rows(), 200);
    const rcal_calibration_t record = rcal::calibration_record(s.cal, s.robot, "c.yaml");
    static rcal_correction_data_t data;
    rcal_correction_data_init(&data, &record.nominal);
    for (size_t k = 0; k < qs.size(); ++k) {
        assert_string_equal(out.text(k, out.require("id")).c_str(), ("p" + std::to_string(k)).c_str());
        const rcal::Compensated c = rcal::compensate(record, s.robot, qs[k], data);
        for (int i = 0; i < 5; ++i) {
            const double v = out.number(k, out.require("q" + std::to_string(i + 1)));
            assert_true(v == c.q[i]);  // %.17g round-trips exactly
        }
        assert_string_equal(out.text(k, out.require("status")).c_str(), rcal::status_word(c.status).c_str());
    }
    std::printf("    %s", r.err.c_str());
    assert_int_equal(std::system(("rm -rf " + dir).c_str()), 0);
}

void test_compensate_program_errors_name_file_and_write_nothing(void**)
{
    const Setup s = make_setup();
    char tmpl[] = "/tmp/rcal-compensate-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    rcal::write_file_atomic(dir + "/seed5.yaml", seed5_text());
    rcal::save_calibration(dir + "/cal.yaml", s.cal);
    const std::string base = dir + "/seed5.yaml " + dir + "/cal.yaml ";
    const std::string out = dir + "/out.csv";

    rcal::write_file_atomic(dir + "/t1.csv", "q1,q2,q4,q5\n1,2,3,4\n");
    Run r = run_rcal(dir, base + dir + "/t1.csv -o " + out);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("rcal: error: " + dir + "/t1.csv:1: missing column 'q3'") == 0);
    assert_false(exists(out));

    rcal::write_file_atomic(dir + "/t2.csv", "q1,q2,q3,q4,q5\n1,2,30,4,50\n# fine so far\n1,2,x,4,5\n");
    r = run_rcal(dir, base + dir + "/t2.csv -o " + out);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("rcal: error: " + dir + "/t2.csv:4: column 'q3'") == 0);
    assert_false(exists(out));

    r = run_rcal(dir, base + dir + "/t2.csv");
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("needs -o") != std::string::npos);

    // A calibration made for another robot, and one a controller would refuse.
    std::string other = seed5_text();
    other.replace(other.find("a: 320"), 6, "a: 321");
    rcal::write_file_atomic(dir + "/other.yaml", other);
    rcal::write_file_atomic(dir + "/t3.csv", "q1,q2,q3,q4,q5\n1,2,30,4,50\n");
    r = run_rcal(dir, dir + "/other.yaml " + dir + "/cal.yaml " + dir + "/t3.csv -o " + out);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("model hash") != std::string::npos);
    rcal::Calibration far = s.cal;
    far.calibrated.link[3].p[1] += 0.1;
    rcal::save_calibration(dir + "/far.yaml", far);
    r = run_rcal(dir, dir + "/seed5.yaml " + dir + "/far.yaml " + dir + "/t3.csv -o " + out);
    assert_int_equal(r.status, 2);
    assert_true(r.err.find("would reject") != std::string::npos);
    assert_false(exists(out));

    // An existing output survives a failed run untouched.
    rcal::write_file_atomic(out, "keep\n");
    r = run_rcal(dir, base + dir + "/t1.csv -o " + out);
    assert_int_equal(r.status, 2);
    assert_string_equal(rcal::read_file(out).c_str(), "keep\n");
    assert_int_equal(std::system(("rm -rf " + dir).c_str()), 0);
}

// --trajectory --rate [--max-correction-rate]: rows are ticks of the controller's loop
// (5 kHz). A path that moves the target 0.2 deg per row and then holds: the correction,
// read from the output itself, starts from zero, changes by at most the rate limit /
// rate per row (the firmware's default 0.5 rad/s, then 0.2 rad/s given on the command
// line), and once it has caught up it is the stateless answer (the library's
// compensate, the one `rcal compensate` without --trajectory gives) exactly.
// --rate or --max-correction-rate without --trajectory, a rate or a limit that is not
// a positive number, and a limit too small to represent per tick exit 2 and write nothing.
void test_compensate_program_trajectory_is_rate_limited(void**)
{
    const Setup s = make_setup();
    char tmpl[] = "/tmp/rcal-compensate-XXXXXX";
    const std::string dir = mkdtemp(tmpl);
    rcal::write_file_atomic(dir + "/seed5.yaml", seed5_text());
    rcal::save_calibration(dir + "/cal.yaml", s.cal);
    const Eigen::VectorXd start = targets(s.robot, 1)[0];
    const int moving = 10;
    const int rows = moving + 200;
    std::vector<Eigen::VectorXd> qs;
    std::ostringstream csv;
    csv << "q1,q2,q3,q4,q5\n";
    for (int k = 0; k < rows; ++k) {
        Eigen::VectorXd q = start;
        q[3] += 0.2 * std::min(k, moving);  // deg
        qs.push_back(q);
        char row[256];
        std::snprintf(row, sizeof(row), "%.17g,%.17g,%.17g,%.17g,%.17g\n", q[0], q[1], q[2], q[3], q[4]);
        csv << row;
    }
    rcal::write_file_atomic(dir + "/path.csv", csv.str());
    const double rate = 5000.0;
    const std::string base = dir + "/seed5.yaml " + dir + "/cal.yaml " + dir + "/path.csv -o " + dir + "/out.csv";
    const rcal_calibration_t record = rcal::calibration_record(s.cal, s.robot, "c.yaml");
    static rcal_correction_data_t data;
    // {option, limit [rad/s]}: the firmware's default (0.5 rad/s, as documented), then one given
    for (const auto& [option, rad_per_s] : {std::pair<std::string, double>{"", 0.5}, {" --max-correction-rate 0.2", 0.2}}) {
        const double limit_deg = rad_per_s / rate / s.robot.units.angle_to_si;
        const Run r = run_rcal(dir, base + " --trajectory --rate 5000" + option);
        assert_int_equal(r.status, 0);
        std::printf("    %s", r.err.c_str());
        assert_true(r.err.find("tracking at 5000 Hz") != std::string::npos);
        const rcal::CsvTable out = rcal::CsvTable::load(dir + "/out.csv");
        assert_int_equal(out.rows(), static_cast<size_t>(rows));
        rcal_correction_data_init(&data, &record.nominal);
        Eigen::VectorXd previous = Eigen::VectorXd::Zero(5);
        double worst = 0.0;
        double stateless_worst = 0.0;
        Eigen::VectorXd stateless_previous;
        int caught_up = -1;
        for (int k = 0; k < rows; ++k) {
            const Eigen::VectorXd& q_d = qs[static_cast<size_t>(k)];
            Eigen::VectorXd delta(5);
            for (int i = 0; i < 5; ++i) {
                delta[i] = out.number(static_cast<size_t>(k), out.require("q" + std::to_string(i + 1))) - q_d[i];
            }
            worst = std::max(worst, (delta - previous).cwiseAbs().maxCoeff());
            previous = delta;
            const rcal::Compensated c = rcal::compensate(record, s.robot, q_d, data);
            const Eigen::VectorXd stateless = c.q - q_d;
            if (stateless_previous.size() == 5) {
                stateless_worst = std::max(stateless_worst, (stateless - stateless_previous).cwiseAbs().maxCoeff());
            }
            stateless_previous = stateless;
            bool same = true;
            for (int i = 0; i < 5; ++i) {
                same = same && out.number(static_cast<size_t>(k), out.require("q" + std::to_string(i + 1))) == c.q[i];
            }
            if (same && caught_up < 0 && k >= moving) {
                caught_up = k;
            }
            if (caught_up >= 0) {
                assert_true(same);
            }
        }
        print_message("    %.2g rad/s: largest per-row change of the correction %.4g deg (limit %.4g deg at 5 kHz; the "
                      "target moves 0.2 deg per row, the stateless correction %.4g deg per row), the stateless answer "
                      "from row %d on\n",
                      rad_per_s, worst, limit_deg, stateless_worst, caught_up);
        assert_true(worst <= limit_deg * (1.0 + 1e-9));
        assert_true(worst > 0.99 * limit_deg);  // it did hold the correction back
        assert_true(caught_up > moving);
        // the summary states the limit it used, per row in the robot's angle unit
        char want[64];
        std::snprintf(want, sizeof(want), "limit %.6g %s per row", limit_deg, s.robot.units.angle.c_str());
        assert_true(r.err.find(want) != std::string::npos);
    }
    // usage errors: exit 2, a message naming the option, no output file
    assert_int_equal(std::remove((dir + "/out.csv").c_str()), 0);
    for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
             {" --rate 250", "--rate needs --trajectory"},
             {" --max-correction-rate 0.2", "--max-correction-rate needs --trajectory"},
             {" --trajectory --rate 0", "--rate must be"},
             {" --trajectory --max-correction-rate 0", "--max-correction-rate must be a positive number of rad/s"},
             {" --trajectory --max-correction-rate -1", "--max-correction-rate must be a positive number of rad/s"},
             {" --trajectory --max-correction-rate fast", "'--max-correction-rate' wants a finite number"},
             {" --trajectory --max-correction-rate inf", "'--max-correction-rate' wants a finite number"},
             {" --trajectory --rate 100000 --max-correction-rate 1e-320", "too small or too large to represent"},
         }) {
        const Run bad = run_rcal(dir, base + args);
        assert_int_equal(bad.status, 2);
        if (bad.err.find(message) == std::string::npos) {
            fail_msg("'%s': wanted '%s' in: %s", args.c_str(), message.c_str(), bad.err.c_str());
        }
        assert_int_equal(::access((dir + "/out.csv").c_str(), F_OK), -1);
    }
    assert_int_equal(std::system(("rm -rf " + dir).c_str()), 0);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_compensate_puts_true_robot_on_nominal_targets),
        cmocka_unit_test(test_compensate_record_is_what_the_controller_accepts),
        cmocka_unit_test(test_compensate_registered_fit_works_in_the_robot_frame),
        cmocka_unit_test(test_compensate_program_matches_library_bit_for_bit),
        cmocka_unit_test(test_compensate_program_trajectory_is_rate_limited),
        cmocka_unit_test(test_compensate_program_errors_name_file_and_write_nothing),
    };
    return cmocka_run_group_tests_name("compensate", tests, nullptr, nullptr);
}
