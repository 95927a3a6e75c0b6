// Deterministic pseudo-random numbers for everything that must give the same answer
// on every machine and run (configuration sampling, perturbations, simulation). Never
// std:: distributions: their output is implementation-defined.
#pragma once

#include <cstdint>

namespace rcal {

/// splitmix64 (Steele, Lea, Flood 2014): 64-bit state, full period, the reference
/// output sequence (seed 0 gives 0xe220a8397b1dcdaf first).
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    /// The next 64 random bits.
    std::uint64_t next();
    /// Uniform in [0, 1): the top 53 bits of next() times 2^-53.
    double uniform();

private:
    std::uint64_t state_;
};

}  // namespace rcal
