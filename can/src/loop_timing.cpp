#include "emb/can/loop_timing.hpp"

#include <cmath>

namespace emb::can {

void LoopTiming::record(double lateness_s) {
  double us = lateness_s * 1e6;
  if (!std::isfinite(us) || us < 0.0) us = 0.0;
  if (us > max_us_) max_us_ = us;
  const int bin = us >= kBins ? kBins : static_cast<int>(us);
  if (bins_[static_cast<std::size_t>(bin)] < UINT32_MAX) ++bins_[static_cast<std::size_t>(bin)];
  ++n_;
}

double LoopTiming::percentile_us(double p) const {
  if (n_ == 0) return 0.0;
  const double rank = std::ceil(p / 100.0 * static_cast<double>(n_));
  const auto target = static_cast<std::uint64_t>(rank < 1.0 ? 1.0 : rank);
  std::uint64_t seen = 0;
  for (int b = 0; b <= kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= target) return b == kBins ? max_us_ : static_cast<double>(b) + 1.0;  // upper edge
  }
  return max_us_;
}

}  // namespace emb::can
