// The q-quantile of a sample, for the benchmark programs' medians and 95th percentiles.
#pragma once

#include <algorithm>
#include <vector>

namespace mocap {

/// The value at rank q·(n − 1), rounded, of `v` sorted (0 for an empty sample).
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace mocap
