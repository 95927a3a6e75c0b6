// Deterministic pseudo-random numbers for everything rcal draws (the control split,
// simulated poses and noise): the same seed gives the same sequence on every machine
// and compiler, which std:: distributions do not promise.
#pragma once

#include <cstdint>

namespace rcal {

/// One step of SplitMix64 (Steele, Lea, Flood 2014): advances state and returns the
/// next output. Used to expand a seed into xoshiro's state.
std::uint64_t splitmix64(std::uint64_t& state);

/// xoshiro256** 1.0 (Blackman, Vigna 2018), seeded through SplitMix64. Plain value,
/// copyable; not thread-safe (one per thread).
class Rng {
public:
    explicit Rng(std::uint64_t seed);
    /// A generator with this exact xoshiro256** state (not all zero), e.g. the
    /// reference implementation's test state {1, 2, 3, 4}.
    static Rng from_state(std::uint64_t s0, std::uint64_t s1, std::uint64_t s2, std::uint64_t s3);

    /// The next 64 random bits.
    std::uint64_t next();
    /// Uniform in [0, 1), 53 random bits.
    double uniform();
    /// Uniform in [lo, hi).
    double uniform(double lo, double hi);
    /// Uniform integer in [0, n) without modulo bias (rejection); n > 0.
    std::uint64_t below(std::uint64_t n);
    /// Standard normal deviate (Marsaglia's polar method; uses only log and sqrt).
    double normal();

private:
    std::uint64_t s_[4];
    double spare_ = 0.0;
    bool has_spare_ = false;
};

}  // namespace rcal
