// rcal-controller's threads around a Controller (controller.hpp) and one LCM bus:
//
//   loop       fixed rate (rt_loop.hpp), SCHED_FIFO when permitted: every tick takes
//              the target, corrects it (Controller::step) and pushes the tick's record
//              into a wait-free ring; it never blocks, allocates or touches LCM.
//   link       LCM handle(): calibrations into Controller::receive_calibration (the
//              slot's only writer), joint targets into Controller::receive_target.
//   publisher  drains the ring every millisecond: publishes each joint_command_t,
//              computes the simulated tool error, and at status_hz publishes
//              controller_status_t; a last status when stopping.
//
// Start and stop from one thread (the program's main thread).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "controller/controller.hpp"
#include "controller/lock_free.hpp"
#include "controller/rt_loop.hpp"
#include "link/lcm_io.hpp"

namespace rcal {

struct RuntimeOptions {
    double rate_hz = 1000.0;
    std::string calibration_channel = kCalibrationChannel;
    std::string status_channel = kStatusChannel;
    std::string command_channel = "RCAL_COMMAND";  ///< "" publishes no commands
    std::string target_channel;                     ///< "" follows the built-in trajectory
    double status_hz = 10.0;
    int priority = 80;         ///< SCHED_FIFO priority of the loop, 1..99; 0: don't try
    bool lock_memory = true;   ///< mlockall before the threads start
    bool verbose = true;       ///< a log line per received calibration
};

class ControllerRuntime {
public:
    /// controller and bus must outlive the runtime; truth may be null (no simulated
    /// error); log gets the informational lines (stderr in the program).
    ControllerRuntime(Controller& controller, LcmBus& bus, const RuntimeOptions& options,
                      std::unique_ptr<ToolError> truth, std::FILE* log);
    ControllerRuntime(const ControllerRuntime&) = delete;
    ControllerRuntime& operator=(const ControllerRuntime&) = delete;
    ~ControllerRuntime();

    /// Locks memory (when asked), subscribes and starts the three threads.
    void start();
    /// Stops the loop, then lets the publisher drain and send a last status, then stops
    /// the link. Idempotent.
    void stop();
    /// True once a thread failed (e.g. LCM stopped working); see error().
    bool failed() const { return failed_.load(); }
    std::string error() const;

    /// The real-time settings that took effect (complete once the loop runs).
    RealtimeSetup realtime() const;
    /// Totals of the ticks the publisher took; call after stop() for the final ones.
    ControllerTotals totals() const;
    std::uint64_t commands_published() const { return commands_.load(); }
    std::uint64_t dropped() const { return dropped_.load(); }
    /// True once the loop has run its first tick.
    bool running() const { return loop_started_.load(); }

private:
    void loop_thread();
    void link_thread();
    void publisher_thread();
    void publish_until_stopped();
    void fail(const std::string& what);
    void log_receive(rcal_status_t status);

    Controller& controller_;
    LcmBus& bus_;
    RuntimeOptions options_;
    std::unique_ptr<ToolError> truth_;
    std::FILE* log_;

    std::unique_ptr<SpscRing<TickRecord, 4096>> ring_;
    std::unique_ptr<StatusReporter> reporter_;  ///< the publisher's; read after it stopped
    RealtimeSetup realtime_;
    std::atomic<bool> fifo_done_{false};

    std::atomic<bool> stop_loop_{false};
    std::atomic<bool> stop_publisher_{false};
    std::atomic<bool> stop_link_{false};
    std::atomic<bool> loop_started_{false};
    std::atomic<bool> failed_{false};
    std::atomic<std::uint64_t> commands_{0};
    std::atomic<std::uint64_t> dropped_{0};
    std::atomic<std::uint64_t> publish_errors_{0};
    mutable std::mutex mutex_;  ///< guards error_ and realtime_ between threads
    std::string error_;
    bool started_ = false;
    bool stopped_ = false;

    Thread loop_;
    Thread link_;
    Thread publisher_;
};

}  // namespace rcal
