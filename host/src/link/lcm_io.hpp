// The LCM link (INTERFACE §6): the only file of the host that includes LCM, both
// liblcm and lcm-gen's C++ bindings of shared/lcm/rcalmsg (STYLE C10). Everything
// here speaks raw encoded bytes or plain host structs, so callers and tests compile
// without LCM's headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rcal/rcal_params.h"

namespace lcm {
class LCM;
}

namespace rcal {

/// Default channels (INTERFACE §6).
inline const char* const kCalibrationChannel = "RCAL_CALIBRATION";
inline const char* const kStatusChannel = "RCAL_STATUS";

/// The calibration message (rcalmsg::calibration_t, shared/lcm/rcalmsg/calibration_t.lcm,
/// where every field's unit and frame is documented) is the firmware's decoded record,
/// rcal_params_t, on the host too: one shape with one set of names from the publisher to
/// the controller; only lcm-gen's generated code (inside lcm_io.cpp) holds the wire
/// names. Encodes params with lcm-gen's C++ encoder (the 8-byte fingerprint, then the
/// fields): version RCAL_PARAMS_VERSION, joint count and types from params.nominal, the
/// links 0..joint_count of both chains (zeros beyond), auth_tag zero (rcal_params_sign
/// writes it). Throws ComputeError if the joint count is outside 0..8 or a joint type
/// or task_dim does not fit its int8 field.
std::vector<std::uint8_t> encode_calibration(const rcal_params_t& params);

/// Decodes bytes with lcm-gen's C++ decoder into the record (no verification: that is
/// rcal_params_verify's), and the message's version and auth_tag when asked for. Throws
/// InputError if they are not a whole calibration_t (size or fingerprint) or carry more
/// than 8 joints.
rcal_params_t decode_calibration(const std::vector<std::uint8_t>& bytes, std::int32_t* version = nullptr,
                                 std::array<std::uint8_t, 32>* auth_tag = nullptr);

/// The fields of rcalmsg::controller_status_t (shared/lcm/rcalmsg/controller_status_t.lcm
/// documents each), in host types.
struct ControllerStatus {
    std::int32_t version = 2;
    std::int64_t utime = 0;             ///< time of the report [us since the Unix epoch]
    std::int64_t active_sequence = 0;   ///< 0: the nominal chain (no calibration)
    std::uint64_t model_hash = 0;       ///< the controller's robot (carried as int64 bits)
    std::int64_t accepted = 0;
    std::array<std::int64_t, 8> rejected{};  ///< by reason: RCAL_PARAMS_REJECT_* index
    std::int32_t last_error = 0;        ///< rcal_status_t of the last rejection, 0: none
    std::int64_t ticks = 0;
    double period_mean_us = 0.0;
    double jitter_p99_us = 0.0;
    double jitter_max_us = 0.0;
    std::int64_t missed_deadlines = 0;
    double correction_mean_us = 0.0;
    double correction_max_us = 0.0;
    std::int64_t active_since_utime = 0;  ///< when the active calibration took over, 0: none
    double tool_error_mean_mm = -1.0;     ///< simulated truth only; -1 without one
    double tool_error_max_mm = -1.0;
    double correction_change_max = 0.0;    ///< largest per-tick change of q_c - q_d [rad, m], interval
    double correction_change_limit = 0.0;  ///< max_correction_rate x period [rad, m]
};

/// The fields of rcalmsg::joint_command_t, in host types.
struct JointCommand {
    std::int32_t version = 1;
    std::int64_t utime = 0;            ///< [us since the Unix epoch]
    std::int64_t active_sequence = 0;  ///< calibration that corrected it, 0: none
    int joint_count = 0;
    std::array<double, 8> q_target{};     ///< [rad revolute, m prismatic]
    std::array<double, 8> q_corrected{};  ///< same units
    std::int32_t status = 0;           ///< rcal_status_t of the correction
};

/// The fields of rcalmsg::joint_target_t, in host types.
struct JointTarget {
    std::int32_t version = 1;
    std::int64_t utime = 0;   ///< [us since the Unix epoch]
    int joint_count = 0;
    std::array<double, 8> q_target{};  ///< [rad revolute, m prismatic]
};

/// Encoders (lcm-gen's C++; the 8-byte fingerprint, then the fields). They write into
/// a caller's buffer of at least the type's size, so a fast publisher allocates nothing,
/// and return the bytes written. Throw ComputeError when out is too small or a count
/// does not fit its int8 field.
inline constexpr std::size_t kControllerStatusSize = 208;
inline constexpr std::size_t kJointCommandSize = 161;
inline constexpr std::size_t kJointTargetSize = 85;
std::size_t encode_status(const ControllerStatus& msg, std::uint8_t* out, std::size_t capacity);
std::size_t encode_command(const JointCommand& msg, std::uint8_t* out, std::size_t capacity);
std::size_t encode_target(const JointTarget& msg, std::uint8_t* out, std::size_t capacity);

/// Decoders (lcm-gen's C++): false, out untouched, unless data holds exactly one whole
/// message of the type (size and fingerprint).
bool decode_status(const std::uint8_t* data, std::size_t size, ControllerStatus* out);
bool decode_command(const std::uint8_t* data, std::size_t size, JointCommand* out);
bool decode_target(const std::uint8_t* data, std::size_t size, JointTarget* out);

/// lcm-gen's fingerprints (getHash()) of the rcalmsg types, for the tests that pin them.
struct LcmFingerprints {
    std::uint64_t calibration;
    std::uint64_t controller_status;
    std::uint64_t joint_command;
    std::uint64_t joint_target;
};
LcmFingerprints lcm_fingerprints();

/// One LCM instance (lcm::LCM): publish raw bytes, subscribe raw handlers, and
/// dispatch them from handle(). Not thread-safe beyond what liblcm guarantees
/// (publish from any thread; handle from one).
class LcmBus {
public:
    /// Called with the channel and the message bytes, during handle().
    using Handler = std::function<void(const std::string& channel, const std::uint8_t* data, std::size_t size)>;

    /// Connects to url (e.g. "memq://", "udpm://239.255.76.67:7667?ttl=0"); an empty
    /// url means LCM's own choice: the LCM_DEFAULT_URL environment variable, else
    /// LCM's default UDP multicast URL. Throws ComputeError naming the URL when LCM
    /// cannot be created (exit 1).
    explicit LcmBus(const std::string& url);
    ~LcmBus();
    LcmBus(const LcmBus&) = delete;
    LcmBus& operator=(const LcmBus&) = delete;

    /// Publishes bytes on channel. Throws ComputeError when LCM refuses. Thread-safe
    /// (liblcm synchronises internally), also while another thread is in handle().
    void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes);
    void publish(const std::string& channel, const std::uint8_t* data, std::size_t size);

    /// Calls handler for every message on channel (an LCM channel regex).
    void subscribe(const std::string& channel, Handler handler);

    /// Waits up to timeout_ms for a message and dispatches what arrived; returns true
    /// when something was handled. Throws ComputeError on an LCM error.
    bool handle(int timeout_ms);

    /// The URL LCM was created with, as given ("" for LCM's own choice).
    const std::string& url() const { return url_; }

private:
    std::string url_;
    std::unique_ptr<lcm::LCM> lcm_;
    std::vector<std::unique_ptr<Handler>> handlers_;  ///< owned; LCM holds raw pointers
};

}  // namespace rcal
