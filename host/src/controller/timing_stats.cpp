#include "controller/timing_stats.hpp"

#include <algorithm>
#include <cmath>

namespace rcal {

namespace {
constexpr std::size_t kBins = static_cast<std::size_t>(TimingStats::kRangeNs / TimingStats::kBinNs);
}

TimingStats::TimingStats() : bins_(kBins + 1, 0U) {}

void TimingStats::add(const std::int64_t ns)
{
    const std::int64_t v = std::max<std::int64_t>(ns, 0);
    const std::size_t bin = std::min(static_cast<std::size_t>(v / kBinNs), kBins);
    ++bins_[bin];
    ++count_;
    sum_ns_ += static_cast<double>(v);
    max_ns_ = std::max(max_ns_, v);
}

void TimingStats::clear()
{
    std::fill(bins_.begin(), bins_.end(), 0U);
    count_ = 0;
    sum_ns_ = 0.0;
    max_ns_ = 0;
}

double TimingStats::mean_us() const
{
    return count_ == 0 ? 0.0 : sum_ns_ / static_cast<double>(count_) * 1e-3;
}

double TimingStats::max_us() const
{
    return static_cast<double>(max_ns_) * 1e-3;
}

double TimingStats::percentile_us(const double p) const
{
    if (count_ == 0) {
        return 0.0;
    }
    const double clamped = std::min(std::max(p, 0.0), 1.0);
    const auto rank =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < bins_.size(); ++b) {
        seen += bins_[b];
        if (seen >= rank) {
            if (b == kBins) {
                return max_us();  // beyond the histogram: the largest sample is the bound
            }
            const double edge_us = static_cast<double>((static_cast<std::int64_t>(b) + 1) * kBinNs) * 1e-3;
            return std::min(edge_us, max_us());
        }
    }
    return max_us();
}

}  // namespace rcal
