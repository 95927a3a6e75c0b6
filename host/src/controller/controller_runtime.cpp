#include "controller/controller_runtime.hpp"

#include <time.h>

#include <cmath>
#include <exception>

#include "util/errors.hpp"

namespace rcal {

ControllerRuntime::ControllerRuntime(Controller& controller, LcmBus& bus, const RuntimeOptions& options,
                                     std::unique_ptr<ToolError> truth, std::FILE* const log)
    : controller_(controller),
      bus_(bus),
      options_(options),
      truth_(std::move(truth)),
      log_(log),
      ring_(std::make_unique<SpscRing<TickRecord, 4096>>()),
      reporter_(std::make_unique<StatusReporter>(controller.model_hash(), controller.correction_change_limit()))
{
    if (!(options_.rate_hz >= 1.0 && options_.rate_hz <= 100000.0)) {
        throw UsageError("--rate must be 1 to 100000 Hz");
    }
    if (!(options_.status_hz > 0.0 && options_.status_hz <= options_.rate_hz)) {
        throw UsageError("the status rate must be above 0 and at most the loop rate");
    }
}

ControllerRuntime::~ControllerRuntime()
{
    stop();
}

void ControllerRuntime::start()
{
    if (started_) {
        return;
    }
    started_ = true;
    if (options_.lock_memory) {
        const RealtimeSetup locked = make_realtime(0, true);
        const std::lock_guard<std::mutex> lock(mutex_);
        realtime_.locked = locked.locked;
        realtime_.lock_errno = locked.lock_errno;
    }
    bus_.subscribe(options_.calibration_channel, [this](const std::string&, const std::uint8_t* data, std::size_t size) {
        log_receive(controller_.receive_calibration(data, size));
    });
    if (!options_.target_channel.empty()) {
        bus_.subscribe(options_.target_channel, [this](const std::string&, const std::uint8_t* data, std::size_t size) {
            (void)controller_.receive_target(data, size);
        });
    }
    publisher_.start([this] { publisher_thread(); });
    link_.start([this] { link_thread(); });
    loop_.start([this] { loop_thread(); });
}

void ControllerRuntime::stop()
{
    if (!started_ || stopped_) {
        return;
    }
    stopped_ = true;
    stop_loop_.store(true);
    loop_.join();
    stop_publisher_.store(true);
    publisher_.join();
    stop_link_.store(true);
    link_.join();
}

std::string ControllerRuntime::error() const
{
    const std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

RealtimeSetup ControllerRuntime::realtime() const
{
    const std::lock_guard<std::mutex> lock(mutex_);
    return realtime_;
}

ControllerTotals ControllerRuntime::totals() const
{
    return reporter_->totals();
}

void ControllerRuntime::fail(const std::string& what)
{
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (error_.empty()) {
            error_ = what;
        }
    }
    failed_.store(true);
}

void ControllerRuntime::log_receive(const rcal_status_t status)
{
    if (!options_.verbose || log_ == nullptr) {
        return;
    }
    const LinkCounters c = controller_.link_counters();
    if (status == RCAL_OK) {
        std::fprintf(log_, "rcal-controller: calibration accepted (%llu so far)\n",
                     static_cast<unsigned long long>(c.accepted));
    } else {
        std::fprintf(log_, "rcal-controller: calibration rejected (%s): %s; the active one stays\n",
                     reject_reason_names()[rcal_params_reject_index(status)], rcal_status_str(status));
    }
    std::fflush(log_);
}

void ControllerRuntime::loop_thread()
{
    const RealtimeSetup fifo = make_realtime(options_.priority, false);
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        realtime_.fifo = fifo.fifo;
        realtime_.priority = fifo.priority;
        realtime_.fifo_errno = fifo.fifo_errno;
    }
    fifo_done_.store(true);
    const std::int64_t start = monotonic_ns() + static_cast<std::int64_t>(std::llround(1e9 / options_.rate_hz));
    try {
        run_fixed_rate(options_.rate_hz, stop_loop_, 0, [this, start](const TickTiming& t) {
            TickRecord r;
            r.tick = t.index;
            r.utime = realtime_ns() / 1000;
            r.late_ns = t.late_ns;
            r.period_ns = t.period_ns;
            r.missed = t.missed;
            controller_.step(static_cast<double>(t.deadline_ns - start) * 1e-9, &r);
            if (!ring_->push(r)) {
                dropped_.fetch_add(1, std::memory_order_relaxed);
            }
            loop_started_.store(true, std::memory_order_relaxed);
        });
    } catch (const std::exception& e) {
        fail(std::string("control loop: ") + e.what());
    }
}

void ControllerRuntime::link_thread()
{
    try {
        while (!stop_link_.load()) {
            (void)bus_.handle(50);
        }
    } catch (const std::exception& e) {
        fail(std::string("LCM receive: ") + e.what());
    }
}

void ControllerRuntime::publisher_thread()
{
    try {
        publish_until_stopped();
    } catch (const std::exception& e) {
        fail(std::string("publisher: ") + e.what());
    }
}

void ControllerRuntime::publish_until_stopped()
{
    const auto status_period = static_cast<std::int64_t>(std::llround(1e9 / options_.status_hz));
    std::int64_t next_status = monotonic_ns() + status_period;
    std::uint8_t buf[kControllerStatusSize > kJointCommandSize ? kControllerStatusSize : kJointCommandSize];
    auto publish = [this, &buf](const std::string& channel, const std::size_t size) {
        try {
            bus_.publish(channel, buf, size);
            return true;
        } catch (const ComputeError& e) {
            if (publish_errors_.fetch_add(1) == 0 && log_ != nullptr) {
                std::fprintf(log_, "rcal-controller: warning: %s (further failures are only counted)\n", e.what());
            }
            return false;
        }
    };
    constexpr int kMissedLines = 100;
    int missed_lines = 0;
    std::uint64_t missed = 0;
    auto send_status = [&] {
        const ControllerStatus s = reporter_->report(realtime_ns() / 1000, controller_.link_counters());
        publish(options_.status_channel, encode_status(s, buf, sizeof(buf)));
    };
    for (;;) {
        const bool stopping = stop_publisher_.load();
        TickRecord r;
        while (ring_->pop(&r)) {
            if (r.missed > missed && log_ != nullptr && missed_lines < kMissedLines) {
                // One line per event, with the time, so a test can tell the machine's
                // stalls (a probe on the same CPU sees them too) from the loop's own.
                std::fprintf(log_,
                             "rcal-controller: warning: missed %llu deadline(s) before tick %llu (utime %lld, %.1f us "
                             "late)%s\n",
                             static_cast<unsigned long long>(r.missed - missed), static_cast<unsigned long long>(r.tick),
                             static_cast<long long>(r.utime), static_cast<double>(r.late_ns) * 1e-3,
                             ++missed_lines == kMissedLines ? "; further misses are only counted" : "");
                std::fflush(log_);
            }
            missed = r.missed;
            reporter_->add(r, truth_ ? truth_->of(r) : -1.0);
            if (!options_.command_channel.empty()) {
                JointCommand c;
                c.utime = r.utime;
                c.active_sequence = static_cast<std::int64_t>(r.sequence);
                c.joint_count = static_cast<int>(r.joint_count);
                c.q_target = r.q_target;
                c.q_corrected = r.q_corrected;
                c.status = r.status;
                if (publish(options_.command_channel, encode_command(c, buf, sizeof(buf)))) {
                    commands_.fetch_add(1, std::memory_order_relaxed);
                }
            }
        }
        const std::int64_t now = monotonic_ns();
        if (stopping) {
            send_status();
            return;
        }
        if (now >= next_status) {
            send_status();
            next_status += status_period;
            if (next_status <= now) {
                next_status = now + status_period;
            }
        }
        const timespec ms{0, 1'000'000};
        nanosleep(&ms, nullptr);
    }
}

}  // namespace rcal
