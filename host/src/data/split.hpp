// The calibration / control split of a data set (Sec. 11.3): the calibration set is
// fitted, the control set only checked. From the data's `set` column when it has one,
// else `--control N|FRACTION` poses drawn deterministically from `--seed` (rcal's own
// generator, so every machine draws the same poses).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "data/dataset.hpp"

namespace rcal {

struct Split {
    std::vector<size_t> calibration;  ///< pose indices, increasing
    std::vector<size_t> control;      ///< pose indices, increasing; may be empty
    std::vector<size_t> complete() const;  ///< every pose, increasing
};

/// How many of `poses` the --control value asks for: a whole number N >= 0 (N poses)
/// or a fraction in (0, 1) (rounded to the nearest count, at least 1). Throws UsageError for
/// anything else or for a count that leaves no calibration pose.
size_t control_count(const std::string& control, size_t poses);

/// The rows marked cal and ctl by the data's set column (every row calibrates when
/// it has none). Cannot fail by contract; either half may be empty.
Split split_by_set_column(const Dataset& data);

/// The split of data. With a set column: its cal and ctl rows (then `control` must be
/// empty, else UsageError; InputError if no row is cal). Without: control_count(control)
/// poses chosen uniformly at random with seed (a partial Fisher-Yates shuffle), the
/// rest calibrate; no control value (or "0") means every pose calibrates.
Split make_split(const Dataset& data, const std::optional<std::string>& control, std::uint64_t seed);

}  // namespace rcal
