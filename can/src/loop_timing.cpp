#include "emb/can/loop_timing.hpp"

#include <bit>
#include <cmath>

namespace emb::can {

int LoopTiming::binOf(std::uint32_t us) {
  if (us < static_cast<std::uint32_t>(kLinearBins)) return static_cast<int>(us);
  if (static_cast<double>(us) >= kTopUs) return kBins;
  // The octave k (us in [2^k, 2^(k+1)), 7 <= k <= 14) and the top 6 bits below its leading one.
  const int k = static_cast<int>(std::bit_width(us)) - 1;
  const unsigned shift = static_cast<unsigned>(k - 6);
  const int sub = static_cast<int>(us >> shift) - kSubBins;
  return kLinearBins + (k - 7) * kSubBins + sub;
}

double LoopTiming::upperEdgeUs(int bin) {
  if (bin < kLinearBins) return static_cast<double>(bin) + 1.0;
  if (bin >= kBins) return kTopUs;
  const int k = 7 + (bin - kLinearBins) / kSubBins;
  const int sub = (bin - kLinearBins) % kSubBins;
  return static_cast<double>((kSubBins + sub + 1) << (k - 6));
}

void LoopTiming::record(double lateness_s) {
  double us = lateness_s * 1e6;
  if (!std::isfinite(us) || us < 0.0) us = 0.0;
  if (us > max_us_) max_us_ = us;
  const int bin = us >= kTopUs ? kBins : binOf(static_cast<std::uint32_t>(us));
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
    if (seen >= target) return b == kBins ? max_us_ : upperEdgeUs(b);
  }
  return max_us_;
}

}  // namespace emb::can
