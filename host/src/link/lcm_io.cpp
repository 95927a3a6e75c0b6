#include "link/lcm_io.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstring>

#include "rcalmsg/calibration_t.hpp"
#include "rcalmsg/controller_status_t.hpp"
#include "rcalmsg/joint_command_t.hpp"
#include "rcalmsg/joint_target_t.hpp"
#include "util/errors.hpp"

namespace rcal {

namespace {

std::int8_t to_int8(const int v, const char* what)
{
    if (v < -128 || v > 127) {
        throw ComputeError(std::string("LCM message: ") + what + " " + std::to_string(v) +
                           " does not fit its int8 field");
    }
    return static_cast<std::int8_t>(v);
}

std::uint64_t u64(const std::int64_t v)
{
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof(u));
    return u;
}

std::int64_t i64(const std::uint64_t u)
{
    std::int64_t v;
    std::memcpy(&v, &u, sizeof(v));
    return v;
}

}  // namespace

namespace {

// The generated message's link rows [R row-major, p] of a compiled chain, links
// 0..joint_count; the rest stay zero.
void put_chain(double out[9][12], const rcal_model_t& m)
{
    for (uint32_t i = 0; i <= m.joint_count; ++i) {
        for (size_t k = 0; k < 9; ++k) {
            out[i][k] = m.link[i].R[k];
        }
        for (size_t k = 0; k < 3; ++k) {
            out[i][9 + k] = m.link[i].p[k];
        }
    }
}

void get_chain(rcal_model_t& m, const rcalmsg::calibration_t& c, const double in[9][12])
{
    std::memset(&m, 0, sizeof(m));  // padding too: the firmware's decoder zeroes its record whole
    m.joint_count = static_cast<uint32_t>(c.joint_count);
    for (uint32_t i = 0; i < m.joint_count; ++i) {
        m.joint_type[i] = static_cast<uint8_t>(c.joint_type[i]);
    }
    for (uint32_t i = 0; i <= m.joint_count; ++i) {
        for (size_t k = 0; k < 9; ++k) {
            m.link[i].R[k] = in[i][k];
        }
        for (size_t k = 0; k < 3; ++k) {
            m.link[i].p[k] = in[i][9 + k];
        }
    }
}

}  // namespace

std::vector<std::uint8_t> encode_calibration(const rcal_params_t& params)
{
    const rcal_calibration_t& p = params.calibration;
    rcalmsg::calibration_t c{};
    c.version = RCAL_PARAMS_VERSION;
    c.utime = params.utime;
    c.sequence = i64(p.sequence);
    c.model_hash = i64(p.model_hash);
    const int n = static_cast<int>(std::min<uint32_t>(p.nominal.joint_count, 1000U));
    c.joint_count = to_int8(n, "joint_count");
    if (n > static_cast<int>(RCAL_PARAMS_MESSAGE_JOINTS) || p.calibrated.joint_count != p.nominal.joint_count) {
        throw ComputeError("LCM message: joint_count " + std::to_string(n) +
                           " is more than 8 or differs between the chains");
    }
    for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
        c.joint_type[i] = to_int8(p.nominal.joint_type[i], "joint_type");
        c.max_correction[i] = p.max_correction[i];
        c.joint_min[i] = p.joint_min[i];
        c.joint_max[i] = p.joint_max[i];
    }
    c.task_dim = to_int8(static_cast<int>(std::min<uint32_t>(p.task_dim, 1000U)), "task_dim");
    put_chain(c.nominal_link, p.nominal);
    put_chain(c.calibrated_link, p.calibrated);
    c.max_link_translation_m = params.max_link_translation_m;
    c.max_link_rotation_rad = params.max_link_rotation_rad;
    std::vector<std::uint8_t> bytes(static_cast<size_t>(c.getEncodedSize()));
    if (c.encode(bytes.data(), 0, static_cast<int>(bytes.size())) != static_cast<int>(bytes.size())) {
        throw ComputeError("calibration message: LCM's encoder failed");
    }
    return bytes;
}

rcal_params_t decode_calibration(const std::vector<std::uint8_t>& bytes, std::int32_t* const version,
                                 std::array<std::uint8_t, 32>* const auth_tag)
{
    rcalmsg::calibration_t c{};
    const int used = c.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
    if (used < 0 || static_cast<size_t>(used) != bytes.size()) {
        throw InputError("not an rcalmsg.calibration_t of " + std::to_string(c.getEncodedSize()) + " bytes (" +
                         std::to_string(bytes.size()) + " bytes, or another fingerprint)");
    }
    if (c.joint_count < 0 || c.joint_count > static_cast<int>(RCAL_PARAMS_MESSAGE_JOINTS)) {
        throw InputError("rcalmsg.calibration_t: joint_count " + std::to_string(c.joint_count) + " is not 0..8");
    }
    rcal_params_t params;
    std::memset(&params, 0, sizeof(params));
    rcal_calibration_t& p = params.calibration;
    p.sequence = u64(c.sequence);
    p.model_hash = u64(c.model_hash);
    p.task_dim = static_cast<uint32_t>(static_cast<uint8_t>(c.task_dim));
    get_chain(p.nominal, c, c.nominal_link);
    get_chain(p.calibrated, c, c.calibrated_link);
    params.utime = c.utime;
    params.max_link_translation_m = c.max_link_translation_m;
    params.max_link_rotation_rad = c.max_link_rotation_rad;
    for (size_t i = 0; i < static_cast<size_t>(c.joint_count); ++i) {
        p.max_correction[i] = c.max_correction[i];
        p.joint_min[i] = c.joint_min[i];
        p.joint_max[i] = c.joint_max[i];
    }
    if (version != nullptr) {
        *version = c.version;
    }
    if (auth_tag != nullptr) {
        std::memcpy(auth_tag->data(), c.auth_tag, sizeof(c.auth_tag));
    }
    return params;
}

namespace {

template <class Msg>
std::size_t encode_into(const Msg& m, std::uint8_t* const out, const std::size_t capacity, const char* what)
{
    const int size = m.getEncodedSize();
    if (static_cast<std::size_t>(size) > capacity || m.encode(out, 0, static_cast<int>(capacity)) != size) {
        throw ComputeError(std::string(what) + ": LCM's encoder needs " + std::to_string(size) + " bytes, " +
                           std::to_string(capacity) + " given");
    }
    return static_cast<std::size_t>(size);
}

template <class Msg>
bool decode_whole(Msg& m, const std::uint8_t* const data, const std::size_t size)
{
    if (data == nullptr || size != static_cast<std::size_t>(Msg().getEncodedSize())) {
        return false;
    }
    return m.decode(data, 0, static_cast<int>(size)) == static_cast<int>(size);
}

// One field from the host struct to lcm-gen's or back: the same type as it is, the
// model hash as its 64 bits, a joint count into its int8 field (checked).
template <class T>
void put(T& to, const T& from)
{
    to = from;
}
void put(std::int64_t& to, const std::uint64_t from)
{
    to = i64(from);
}
void put(std::uint64_t& to, const std::int64_t from)
{
    to = u64(from);
}
void put(std::int8_t& to, const int from)
{
    to = to_int8(from, "joint_count");
}
void put(int& to, const std::int8_t from)
{
    to = from;
}
template <class To, class From>
void put_array(To& to, const From& from)
{
    for (size_t i = 0; i < 8; ++i) {
        to[i] = from[i];
    }
}

// Each message's fields, either way (host -> lcm-gen to encode, lcm-gen -> host to decode).
template <class To, class From>
void copy_status(To& t, const From& f)
{
    put(t.version, f.version);
    put(t.utime, f.utime);
    put(t.active_sequence, f.active_sequence);
    put(t.model_hash, f.model_hash);
    put(t.accepted, f.accepted);
    put_array(t.rejected, f.rejected);
    put(t.last_error, f.last_error);
    put(t.ticks, f.ticks);
    put(t.period_mean_us, f.period_mean_us);
    put(t.jitter_p99_us, f.jitter_p99_us);
    put(t.jitter_max_us, f.jitter_max_us);
    put(t.missed_deadlines, f.missed_deadlines);
    put(t.correction_mean_us, f.correction_mean_us);
    put(t.correction_max_us, f.correction_max_us);
    put(t.active_since_utime, f.active_since_utime);
    put(t.tool_error_mean_mm, f.tool_error_mean_mm);
    put(t.tool_error_max_mm, f.tool_error_max_mm);
    put(t.correction_change_max, f.correction_change_max);
    put(t.correction_change_limit, f.correction_change_limit);
}

template <class To, class From>
void copy_command(To& t, const From& f)
{
    put(t.version, f.version);
    put(t.utime, f.utime);
    put(t.active_sequence, f.active_sequence);
    put(t.joint_count, f.joint_count);
    put_array(t.q_target, f.q_target);
    put_array(t.q_corrected, f.q_corrected);
    put(t.status, f.status);
}

template <class To, class From>
void copy_target(To& t, const From& f)
{
    put(t.version, f.version);
    put(t.utime, f.utime);
    put(t.joint_count, f.joint_count);
    put_array(t.q_target, f.q_target);
}

}  // namespace

std::size_t encode_status(const ControllerStatus& m, std::uint8_t* const out, const std::size_t capacity)
{
    rcalmsg::controller_status_t c{};
    copy_status(c, m);
    return encode_into(c, out, capacity, "controller_status_t");
}

bool decode_status(const std::uint8_t* const data, const std::size_t size, ControllerStatus* const out)
{
    rcalmsg::controller_status_t c{};
    if (!decode_whole(c, data, size)) {
        return false;
    }
    copy_status(*out, c);
    return true;
}

std::size_t encode_command(const JointCommand& m, std::uint8_t* const out, const std::size_t capacity)
{
    rcalmsg::joint_command_t c{};
    copy_command(c, m);
    return encode_into(c, out, capacity, "joint_command_t");
}

bool decode_command(const std::uint8_t* const data, const std::size_t size, JointCommand* const out)
{
    rcalmsg::joint_command_t c{};
    if (!decode_whole(c, data, size)) {
        return false;
    }
    copy_command(*out, c);
    return true;
}

std::size_t encode_target(const JointTarget& m, std::uint8_t* const out, const std::size_t capacity)
{
    rcalmsg::joint_target_t c{};
    copy_target(c, m);
    return encode_into(c, out, capacity, "joint_target_t");
}

bool decode_target(const std::uint8_t* const data, const std::size_t size, JointTarget* const out)
{
    rcalmsg::joint_target_t c{};
    if (!decode_whole(c, data, size)) {
        return false;
    }
    copy_target(*out, c);
    return true;
}

LcmFingerprints lcm_fingerprints()
{
    return {u64(rcalmsg::calibration_t::getHash()), u64(rcalmsg::controller_status_t::getHash()),
            u64(rcalmsg::joint_command_t::getHash()), u64(rcalmsg::joint_target_t::getHash())};
}

LcmBus::LcmBus(const std::string& url) : url_(url), lcm_(std::make_unique<lcm::LCM>(url))
{
    if (!lcm_->good()) {
        throw ComputeError("cannot create LCM with URL '" + (url.empty() ? std::string("(LCM's default)") : url) +
                           "'; check --lcm-url or LCM_DEFAULT_URL");
    }
}

LcmBus::~LcmBus() = default;

void LcmBus::publish(const std::string& channel, const std::vector<std::uint8_t>& bytes)
{
    publish(channel, bytes.data(), bytes.size());
}

void LcmBus::publish(const std::string& channel, const std::uint8_t* const data, const std::size_t size)
{
    if (lcm_->publish(channel, data, static_cast<unsigned int>(size)) != 0) {
        throw ComputeError("LCM could not publish " + std::to_string(size) + " bytes on " + channel);
    }
}

void LcmBus::subscribe(const std::string& channel, Handler handler)
{
    handlers_.push_back(std::make_unique<Handler>(std::move(handler)));
    Handler* const h = handlers_.back().get();
    lcm_->subscribeFunction(
        channel,
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& chan, Handler* self) {
            (*self)(chan, static_cast<const std::uint8_t*>(rbuf->data), static_cast<std::size_t>(rbuf->data_size));
        },
        h);
}

bool LcmBus::handle(const int timeout_ms)
{
    const int r = lcm_->handleTimeout(timeout_ms);
    if (r < 0) {
        throw ComputeError("LCM failed while receiving");
    }
    return r > 0;
}

}  // namespace rcal
