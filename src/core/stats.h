// Summaries of distance lists (residuals, drift, errors) as facerig reports them.
#pragma once
#include <algorithm>
#include <vector>

namespace facerig {

struct Summary {
  double mean = 0, p95 = 0, max = 0;  // all 0 for an empty list
};

/// Mean, 95th percentile (the value at rank floor(0.95 n)) and maximum.
inline Summary summarize(std::vector<double> values) {
  Summary s;
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / double(values.size());
  s.p95 = values[std::min(values.size() - 1, std::size_t(0.95 * double(values.size())))];
  s.max = values.back();
  return s;
}

/// The q-quantile (q in [0, 1]) of `values`: the value at rank round(q (n - 1)); 0 for an
/// empty list. (summarize's p95 ranks floor(0.95 n), as facerig's reports always have.)
inline double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const auto k = std::min(values.size() - 1, std::size_t(std::clamp(q, 0.0, 1.0) * double(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + long(k), values.end());
  return values[k];
}

}  // namespace facerig
