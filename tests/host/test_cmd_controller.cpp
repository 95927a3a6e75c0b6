// build/bin/rcal-controller and `rcal status` as programs (INTERFACE §3, §5), over LCM's
// in-process memq:// only (LCM_DEFAULT_URL=memq:// for every run, so nothing reaches a
// network even if an option were dropped): help, exit codes, the shutdown summary, a
// refused SCHED_FIFO that only costs a line on stderr. The two programs talking over
// real LCM is tests/integration/lcm_netns.sh (a network namespace of its own).
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "calibration/calibration_file.hpp"
#include "model/robot.hpp"
#include "rcal_test_cli.hpp"
#include "rcal_test_truth.hpp"
#include "util/io.hpp"
#include "rcal_test.h"  // last: see its comment

namespace {

std::string dir;

struct Run {
    int code = -1;
    std::string out;
    std::string err;
};

Run run(const std::string& program, const std::string& args)
{
    const std::string o = dir + "/stdout";
    const std::string e = dir + "/stderr";
    const std::string cmd =
        "env -u RCAL_KEY_FILE LCM_DEFAULT_URL=memq:// build/bin/" + program + " " + args + " >" + o + " 2>" + e;
    const int status = std::system(cmd.c_str());
    Run r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = rcal::read_file(o);
    r.err = rcal::read_file(e);
    return r;
}

void expect(const std::string& program, const std::string& args, const int code, const char* in_output)
{
    const Run r = run(program, args);
    if (r.code != code || (std::strstr(r.out.c_str(), in_output) == nullptr &&
                           std::strstr(r.err.c_str(), in_output) == nullptr)) {
        fail_msg("%s %s: exit %d (want %d), stdout '%s', stderr '%s' (want '%s')", program.c_str(), args.c_str(), r.code,
                 code, r.out.c_str(), r.err.c_str(), in_output);
    }
}

std::string key_file()
{
    const std::string path = dir + "/test.key";
    std::ofstream(path) << "# test\n00112233445566778899aabbccddeeff\n";
    ::chmod(path.c_str(), 0600);
    return path;
}

int setup(void**)
{
    if (rcal_test::make_scratch_dir("controller") != 0) {
        return -1;
    }
    dir = rcal_test::scratch_dir();
    return 0;
}

int teardown(void**)
{
    return rcal_test::remove_scratch_dir();
}

const char* const kRobot = "tests/data/robots/puma560.yaml";

void test_controller_help_and_bad_usage(void**)
{
    expect("rcal-controller", "--help", 0, "--target-channel");
    expect("rcal-controller", "--help", 0, "--truth");
    expect("rcal-controller", "--version", 0, "rcal-controller 0.");
    const std::string key = key_file();
    expect("rcal-controller", kRobot, 2, "no key");
    expect("rcal-controller", "", 2, "usage");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --bogus", 2, "unknown option '--bogus'");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --rate 0", 2, "--rate");
    expect("rcal-controller", "--help", 0, "--max-correction-rate");
    for (const char* bad : {" --max-correction-rate 0", " --max-correction-rate -0.5"}) {
        expect("rcal-controller", std::string(kRobot) + " --key " + key + bad, 2,
               "--max-correction-rate must be a positive number of rad/s");
    }
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --max-correction-rate fast", 2,
           "'--max-correction-rate' wants a finite number");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --rate 100000 --max-correction-rate 1e-320", 2,
           "too small or too large to represent");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --priority 120", 2, "--priority");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --max-link-rotation 200", 2,
           "--max-link-rotation");
    // --max-joint-step is the deprecated spelling of --max-correction
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --max-correction 0", 2,
           "--max-correction must be positive");
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --max-joint-step 0", 2,
           "--max-correction must be positive");
    expect("rcal-controller", dir + "/missing.yaml --key " + key, 2, "missing.yaml");
    expect("rcal-controller", std::string(kRobot) + " --key " + dir + "/missing.key", 2, "missing.key");
    // a truth made for another robot
    const rcal::Robot ur5 = rcal::load_robot("tests/data/robots/ur5.yaml");
    rcal::save_calibration(dir + "/ur5.yaml", rcal_test::simulated_truth(ur5, 1, 1e-4, 1e-4));
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --truth " + dir + "/ur5.yaml", 2,
           "made for robot 'ur5'");
    // LCM that cannot be created: exit 1
    expect("rcal-controller", std::string(kRobot) + " --key " + key + " --lcm-url bogus://", 1, "cannot create LCM");
}

void test_controller_runs_and_prints_its_summary(void**)
{
    const std::string key = key_file();
    const rcal::Robot robot = rcal::load_robot(kRobot);
    rcal::save_calibration(dir + "/truth.yaml", rcal_test::simulated_truth(robot, 2, 5e-4, 1e-3));
    // Normal scheduling, as any user may run it.
    Run r = run("rcal-controller", std::string(kRobot) + " --key " + key + " --duration 0.4 --priority 0 --no-mlock " +
                                       "--truth " + dir + "/truth.yaml");
    if (r.code != 0) {
        fail_msg("exit %d: %s", r.code, r.err.c_str());
    }
    for (const char* want : {"rcal-controller summary: puma560", "ticks ", "missed deadlines", "loop jitter",
                             "p99", "correction", "accepted 0, rejected 0", "active sequence   0",
                             "tool error", "published on RCAL_COMMAND"}) {
        if (std::strstr(r.out.c_str(), want) == nullptr) {
            fail_msg("summary lacks '%s':\n%s", want, r.out.c_str());
        }
    }
    assert_non_null(std::strstr(r.err.c_str(), "normal scheduling (--priority 0)"));
    assert_non_null(std::strstr(r.err.c_str(), "built-in trajectory"));
    // SCHED_FIFO where permitted; where refused it says so and keeps going (exit 0).
    r = run("rcal-controller", std::string(kRobot) + " --key " + key + " --duration 0.3 --no-commands --quiet");
    assert_int_equal(r.code, 0);
    assert_true(std::strstr(r.err.c_str(), "SCHED_FIFO priority 80") != nullptr ||
                std::strstr(r.err.c_str(), "SCHED_FIFO refused") != nullptr);
    assert_non_null(std::strstr(r.out.c_str(), "commands          not published"));
    // targets from a channel instead of the built-in trajectory
    r = run("rcal-controller", std::string(kRobot) + " --key " + key + " --duration 0.2 --priority 0 --no-mlock " +
                                   "--target-channel TARGETS");
    assert_int_equal(r.code, 0);
    assert_non_null(std::strstr(r.err.c_str(), "targets from TARGETS"));
}

void test_status_times_out_and_checks_usage(void**)
{
    expect("rcal", "status --help", 0, "--json");
    expect("rcal", "status --timeout 0.3", 1, "no controller status on RCAL_STATUS for 0.3 s");
    expect("rcal", "status --channel OTHER --timeout 0.2 --json", 1, "no controller status on OTHER");
    expect("rcal", "status --timeout 0", 2, "--timeout");
    expect("rcal", "status --count -1", 2, "--count");
    expect("rcal", "status extra", 2, "usage");
    expect("rcal", "status --lcm-url bogus://", 1, "cannot create LCM");
    expect("rcal", "--help", 0, "status ");
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_controller_help_and_bad_usage),
        cmocka_unit_test(test_controller_runs_and_prints_its_summary),
        cmocka_unit_test(test_status_times_out_and_checks_usage),
    };
    return cmocka_run_group_tests_name("cmd_controller", tests, setup, teardown);
}
