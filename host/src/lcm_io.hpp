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

namespace lcm {
class LCM;
}

namespace rcal {

/// Default channels (INTERFACE §6).
inline const char* const kCalibrationChannel = "RCAL_CALIBRATION";
inline const char* const kStatusChannel = "RCAL_STATUS";

/// The fields of rcalmsg::calibration_t (shared/lcm/rcalmsg/calibration_t.lcm, where
/// every field's unit and frame is documented), in host types.
struct CalibrationMessage {
    std::int32_t version = 0;
    std::int64_t utime = 0;       ///< time of the fit [us since the Unix epoch]
    std::int64_t sequence = 0;    ///< > the controller's active sequence
    std::uint64_t model_hash = 0; ///< robot model hash (carried as int64 bits)
    int joint_count = 0;          ///< 1..8
    std::array<int, 8> joint_type{};
    int task_dims = 0;            ///< G = 3, 5, 6
    std::array<std::array<double, 12>, 9> nominal_link{};    ///< R row-major [-], p [m]
    std::array<std::array<double, 12>, 9> calibrated_link{}; ///< same layout
    double max_link_translation_m = 0.0;
    double max_link_rotation_rad = 0.0;
    std::array<double, 8> max_joint_step{}; ///< [rad revolute, m prismatic]
    std::array<std::uint8_t, 32> auth_tag{};
};

/// Encodes msg with lcm-gen's C++ encoder (the 8-byte fingerprint, then the fields).
/// Throws ComputeError if a count or type does not fit its int8 field.
std::vector<std::uint8_t> encode_calibration(const CalibrationMessage& msg);

/// Decodes bytes with lcm-gen's C++ decoder. Throws InputError if they are not a
/// whole calibration_t (size or fingerprint).
CalibrationMessage decode_calibration(const std::vector<std::uint8_t>& bytes);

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

    /// Publishes bytes on channel. Throws ComputeError when LCM refuses.
    void publish(const std::string& channel, const std::vector<std::uint8_t>& bytes);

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
