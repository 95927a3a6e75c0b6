// rcal-test-link: the test side of the LCM link, for the integration test and the
// controller benchmark (built by make, never installed).
//
//   rcal-test-link make-calibration ROBOT.yaml -o CALIB.yaml [--seed S]
//                  [--error-length MM] [--error-angle DEG]
//       a calibration file whose calibrated chain is the nominal one with every link
//       moved by known small errors (uniform in +-error per axis; defaults 0.5 mm,
//       0.05 deg), written by save_calibration: a simulated TRUE robot.
//   rcal-test-link encode CALIB.yaml --key KEYFILE --sequence N [--model-hash 0xH] -o MSG.bin
//       the exact bytes `rcal publish` would send (calibration_message +
//       signed_calibration); --model-hash claims another robot (still correctly signed).
//   rcal-test-link send --lcm-url URL --channel CH FILE...
//       publishes each file's bytes as they are, one message each: truncated,
//       bit-flipped, forged or replayed messages made from valid ones.
//   rcal-test-link flood --lcm-url URL --channel CH --key KEYFILE --rate HZ --duration S
//                  --sequence N CALIB_A.yaml CALIB_B.yaml
//       publishes A, B, A, ... with sequences N, N+1, ... at HZ for S seconds (absolute
//       deadlines); prints how many it sent.
//   rcal-test-link probe [--rate 10000] [--duration S] [--priority 80] [--threshold US]
//       an idle fixed-rate loop (SCHED_FIFO): prints "stall UTIME_US LATE_US" for every
//       tick at least --threshold late, then a summary line. Pinned to the CPU of the
//       controller under test, it sees the machine's stalls (e.g. the hypervisor).
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "calibration/calibration_file.hpp"
#include "controller/rt_loop.hpp"
#include "link/key_file.hpp"
#include "link/lcm_io.hpp"
#include "link/publish.hpp"
#include "model/robot.hpp"
#include "rcal_test_truth.hpp"
#include "util/cli.hpp"
#include "util/errors.hpp"

namespace {

using rcal::UsageError;

std::int64_t sequence_of(const rcal::Args& args)
{
    const auto v = args.value("sequence");
    if (!v) {
        throw UsageError("--sequence N is required");
    }
    errno = 0;
    char* end = nullptr;
    const long long n = std::strtoll(v->c_str(), &end, 10);
    if (v->empty() || *end != '\0' || errno == ERANGE) {
        throw UsageError("--sequence wants an int64, not '" + *v + "'");
    }
    return static_cast<std::int64_t>(n);
}

int make_calibration(const std::vector<std::string>& argv)
{
    const std::vector<rcal::OptionSpec> specs = {{"o", true, "output calibration file"},
                                                 {"seed", true, "random seed (default 1)"},
                                                 {"error-length", true, "largest link offset per axis [mm] (default 0.5)"},
                                                 {"error-angle", true, "largest link rotation per axis [deg] (default 0.05)"}};
    const rcal::Args args("rcal-test-link make-calibration", specs, argv);
    args.expect_positional(1, 1, "rcal-test-link make-calibration ROBOT.yaml -o CALIB.yaml");
    const auto out = args.value("o");
    if (!out) {
        throw UsageError("-o CALIB.yaml is required");
    }
    const rcal::Robot robot = rcal::load_robot(args.positional()[0]);
    const double e_len = args.number("error-length").value_or(0.5) * 1e-3;
    const double e_ang = args.number("error-angle").value_or(0.05) * M_PI / 180.0;
    const rcal::Calibration cal =
        rcal_test::simulated_truth(robot, static_cast<std::uint64_t>(args.integer("seed").value_or(1)), e_len, e_ang);
    rcal::save_calibration(*out, cal);
    std::cout << "wrote " << *out << ": " << robot.name << " with every link off by up to " << e_len * 1e3
              << " mm and " << e_ang * 180.0 / M_PI << " deg per axis\n";
    return 0;
}

std::vector<std::uint8_t> signed_message(const std::string& cal_file, const std::vector<std::uint8_t>& key,
                                         const std::int64_t sequence, const std::uint64_t* model_hash)
{
    const rcal::Calibration cal = rcal::load_calibration(cal_file);
    rcal_params_t msg = rcal::calibration_message(cal, sequence, rcal::CorrectionBounds{}, cal_file);
    if (model_hash != nullptr) {
        msg.calibration.model_hash = *model_hash;
    }
    return rcal::signed_calibration(msg, key);
}

int encode(const std::vector<std::string>& argv)
{
    const std::vector<rcal::OptionSpec> specs = {{"key", true, "key file"},
                                                 {"sequence", true, "sequence number"},
                                                 {"model-hash", true, "claim this model hash instead (0x...)"},
                                                 {"o", true, "output file"}};
    const rcal::Args args("rcal-test-link encode", specs, argv);
    args.expect_positional(1, 1, "rcal-test-link encode CALIB.yaml --key KEY --sequence N -o MSG.bin");
    const auto out = args.value("o");
    const auto key = args.value("key");
    if (!out || !key) {
        throw UsageError("--key and -o are required");
    }
    std::uint64_t hash = 0;
    const auto h = args.value("model-hash");
    if (h) {
        hash = std::strtoull(h->c_str(), nullptr, 0);
    }
    const std::vector<std::uint8_t> bytes =
        signed_message(args.positional()[0], rcal::load_key_file(*key), sequence_of(args), h ? &hash : nullptr);
    std::ofstream f(*out, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) {
        throw rcal::InputError("cannot write " + *out);
    }
    return 0;
}

int send(const std::vector<std::string>& argv)
{
    const std::vector<rcal::OptionSpec> specs = {{"lcm-url", true, "LCM URL"}, {"channel", true, "channel"}};
    const rcal::Args args("rcal-test-link send", specs, argv);
    args.expect_positional(1, 1000, "rcal-test-link send --lcm-url URL --channel CH FILE...");
    rcal::LcmBus bus(args.value_or("lcm-url", ""));
    const std::string channel = args.value_or("channel", rcal::kCalibrationChannel);
    for (const std::string& file : args.positional()) {
        std::ifstream f(file, std::ios::binary);
        if (!f) {
            throw rcal::InputError("cannot read " + file);
        }
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        bus.publish(channel, bytes);
        std::cout << "sent " << file << " (" << bytes.size() << " bytes) on " << channel << "\n";
    }
    return 0;
}

int flood(const std::vector<std::string>& argv)
{
    const std::vector<rcal::OptionSpec> specs = {{"lcm-url", true, "LCM URL"},    {"channel", true, "channel"},
                                                 {"key", true, "key file"},       {"rate", true, "messages per second"},
                                                 {"duration", true, "seconds"},   {"sequence", true, "first sequence"}};
    const rcal::Args args("rcal-test-link flood", specs, argv);
    args.expect_positional(2, 2, "rcal-test-link flood ... CALIB_A.yaml CALIB_B.yaml");
    const auto key_file = args.value("key");
    if (!key_file) {
        throw UsageError("--key is required");
    }
    const std::vector<std::uint8_t> key = rcal::load_key_file(*key_file);
    const rcal::Calibration cal[2] = {rcal::load_calibration(args.positional()[0]),
                                      rcal::load_calibration(args.positional()[1])};
    const double rate = args.number("rate").value_or(100.0);
    const double duration = args.number("duration").value_or(10.0);
    std::int64_t sequence = sequence_of(args);
    rcal::LcmBus bus(args.value_or("lcm-url", ""));
    const std::string channel = args.value_or("channel", rcal::kCalibrationChannel);
    const auto count = static_cast<long>(rate * duration);
    const auto period = static_cast<std::int64_t>(1e9 / rate);
    std::int64_t deadline = rcal::monotonic_ns();
    for (long k = 0; k < count; ++k, ++sequence) {
        const auto which = static_cast<size_t>(k % 2);
        const std::vector<std::uint8_t> bytes = rcal::signed_calibration(
            rcal::calibration_message(cal[which], sequence, rcal::CorrectionBounds{}, args.positional()[which]), key);
        deadline += period;
        timespec ts{static_cast<time_t>(deadline / 1000000000), static_cast<long>(deadline % 1000000000)};
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
        bus.publish(channel, bytes);
    }
    std::cout << "flood: sent " << count << " calibrations at " << rate << " Hz, sequences " << sequence - count
              << " to " << sequence - 1 << "\n";
    return 0;
}

std::atomic<bool> g_stop{false};

extern "C" void on_stop(int)
{
    g_stop.store(true);
}

// A loop that does nothing but wake up, at the same priority and on the same CPU as
// the controller under test (both pinned by the caller): every stall of that CPU
// (the hypervisor descheduling it, an interrupt storm) shows as a late tick here too,
// so a test can tell the machine's stalls from the controller's own misses.
int probe(const std::vector<std::string>& argv)
{
    const std::vector<rcal::OptionSpec> specs = {{"rate", true, "ticks per second (default 10000)"},
                                                 {"duration", true, "seconds (default 10)"},
                                                 {"priority", true, "SCHED_FIFO priority (default 80)"},
                                                 {"threshold", true, "report ticks this late [us] (default 300)"}};
    const rcal::Args args("rcal-test-link probe", specs, argv);
    const double rate = args.number("rate").value_or(10000.0);
    const double duration = args.number("duration").value_or(10.0);
    const auto threshold_ns = static_cast<std::int64_t>(args.number("threshold").value_or(300.0) * 1e3);
    const rcal::RealtimeSetup rt = rcal::make_realtime(static_cast<int>(args.integer("priority").value_or(80)), true);
    std::vector<std::pair<std::int64_t, std::int64_t>> stalls;  // utime [us], late [ns]
    stalls.reserve(10000);
    std::int64_t worst = 0;
    // SIGTERM / SIGINT end it early, with the report.
    std::signal(SIGTERM, on_stop);
    std::signal(SIGINT, on_stop);
    std::uint64_t ticks = 0;
    const std::uint64_t missed = rcal::run_fixed_rate(rate, g_stop, static_cast<std::uint64_t>(rate * duration),
                                                      [&](const rcal::TickTiming& t) {
        ticks = t.index + 1;
        worst = std::max(worst, t.late_ns);
        if (t.late_ns >= threshold_ns && stalls.size() < stalls.capacity()) {
            stalls.emplace_back(rcal::realtime_ns() / 1000, t.late_ns);
        }
    });
    for (const auto& s : stalls) {
        std::printf("stall %lld %.1f\n", static_cast<long long>(s.first), static_cast<double>(s.second) * 1e-3);
    }
    std::printf("probe: %llu ticks at %.0f Hz, %zu stalls of %.0f us or more, %llu missed deadlines, worst %.1f us; %s\n",
                static_cast<unsigned long long>(ticks), rate, stalls.size(), static_cast<double>(threshold_ns) * 1e-3,
                static_cast<unsigned long long>(missed), static_cast<double>(worst) * 1e-3, rt.describe().c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    const std::vector<std::string> args(argv + 1, argv + argc);
    const std::string usage = "usage: rcal-test-link make-calibration|encode|send|flood|probe ... (see the source)";
    try {
        if (args.empty()) {
            throw UsageError(usage);
        }
        const std::vector<std::string> rest(args.begin() + 1, args.end());
        if (args[0] == "make-calibration") {
            return make_calibration(rest);
        }
        if (args[0] == "encode") {
            return encode(rest);
        }
        if (args[0] == "send") {
            return send(rest);
        }
        if (args[0] == "flood") {
            return flood(rest);
        }
        if (args[0] == "probe") {
            return probe(rest);
        }
        throw UsageError(usage);
    } catch (const rcal::ComputeError& e) {
        std::cerr << "rcal-test-link: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "rcal-test-link: error: " << e.what() << "\n";
        return 2;
    }
}
