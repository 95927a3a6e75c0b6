// Statistics of loop timing (jitter, correction time) for the controller's status and
// summary: count, mean, largest value and percentiles, in constant memory and O(1) per
// sample, so a sample per control tick costs nothing worth measuring.
#pragma once

#include <cstdint>
#include <vector>

namespace rcal {

/// A histogram of durations [ns] with 250 ns bins up to 20 ms and one bin beyond.
/// Percentiles are the upper edge of the bin that holds them (never above the largest
/// sample), so they are exact to 0.25 us; mean and max are exact.
class TimingStats {
public:
    static constexpr std::int64_t kBinNs = 250;
    static constexpr std::int64_t kRangeNs = 20'000'000;

    TimingStats();

    /// Adds one sample [ns]; negative samples count as 0.
    void add(std::int64_t ns);
    /// Forgets every sample.
    void clear();

    std::uint64_t count() const { return count_; }
    /// Mean [us]; 0 without samples.
    double mean_us() const;
    /// Largest sample [us]; 0 without samples.
    double max_us() const;
    /// The p-quantile [us], p in [0, 1]: the smallest bin edge with at least
    /// ceil(p * count) samples at or below it, capped at max_us(); 0 without samples.
    double percentile_us(double p) const;

private:
    std::vector<std::uint32_t> bins_;  ///< kRangeNs / kBinNs bins, then the one beyond
    std::uint64_t count_ = 0;
    double sum_ns_ = 0.0;
    std::int64_t max_ns_ = 0;
};

}  // namespace rcal
