#include <algorithm>
#include <cmath>

#include "agronav/tools/metrics.hpp"

namespace agronav {

CenterlineError CenterlineErrorOf(const Steering& predicted, const Steering& truth) {
  return {predicted.offset_px - truth.offset_px, predicted.offset - truth.offset,
          predicted.heading_deg - truth.heading_deg};
}

Summary SummarizeAbsolute(std::vector<double> values) {
  Summary s;
  s.count = static_cast<long long>(values.size());
  if (values.empty()) return s;
  for (double& v : values) v = std::abs(v);
  std::sort(values.begin(), values.end());
  auto quantile = [&](double q) {
    const double position = q * (values.size() - 1);
    const size_t low = static_cast<size_t>(std::floor(position));
    const size_t high = std::min(low + 1, values.size() - 1);
    return values[low] + (position - low) * (values[high] - values[low]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / values.size();
  return s;
}

}  // namespace agronav
