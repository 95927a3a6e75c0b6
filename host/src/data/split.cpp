#include "data/split.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "util/errors.hpp"
#include "util/random.hpp"

namespace rcal {

std::vector<size_t> Split::complete() const
{
    std::vector<size_t> all(calibration.size() + control.size());
    std::merge(calibration.begin(), calibration.end(), control.begin(), control.end(), all.begin());
    return all;
}

size_t control_count(const std::string& control, const size_t poses)
{
    const std::string bad = "--control must be a pose count N >= 0 or a fraction in (0, 1), not '" + control + "'";
    if (control.empty()) {
        throw UsageError(bad);
    }
    size_t n = 0;
    if (control.find_first_not_of("0123456789") == std::string::npos) {
        if (control.size() > 12) {
            throw UsageError(bad);
        }
        n = static_cast<size_t>(std::strtoull(control.c_str(), nullptr, 10));
    } else {
        char* end = nullptr;
        const double f = std::strtod(control.c_str(), &end);
        if (end == nullptr || *end != '\0' || !(f > 0.0 && f < 1.0)) {
            throw UsageError(bad);
        }
        n = std::max<size_t>(1, static_cast<size_t>(std::llround(f * static_cast<double>(poses))));
    }
    if (n > 0 && n >= poses) {
        throw UsageError("--control " + control + " leaves no calibration pose (the data has " +
                         std::to_string(poses) + ")");
    }
    return n;
}

Split split_by_set_column(const Dataset& data)
{
    Split s;
    for (size_t i = 0; i < data.poses.size(); ++i) {
        (data.poses[i].set == PoseSet::Control ? s.control : s.calibration).push_back(i);
    }
    return s;
}

Split make_split(const Dataset& data, const std::optional<std::string>& control, const std::uint64_t seed)
{
    Split s;
    const size_t K = data.poses.size();
    if (data.has_set) {
        if (control) {
            throw UsageError("--control conflicts with the set column of " + data.file +
                             ", which fixes the split already");
        }
        s = split_by_set_column(data);
        if (s.calibration.empty()) {
            throw InputError(data.file + ": the set column marks no row 'cal': nothing to calibrate on");
        }
        return s;
    }
    const size_t n = control ? control_count(*control, K) : 0;
    std::vector<size_t> order(K);
    std::iota(order.begin(), order.end(), size_t{0});
    Rng rng(seed);
    for (size_t i = 0; i < n; ++i) {
        const size_t j = i + static_cast<size_t>(rng.below(K - i));
        std::swap(order[i], order[j]);
    }
    s.control.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n));
    std::sort(s.control.begin(), s.control.end());
    std::vector<char> is_control(K, 0);
    for (const size_t i : s.control) {
        is_control[i] = 1;
    }
    for (size_t i = 0; i < K; ++i) {
        if (is_control[i] == 0) {
            s.calibration.push_back(i);
        }
    }
    return s;
}

}  // namespace rcal
