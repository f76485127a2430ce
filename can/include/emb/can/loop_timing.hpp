#pragma once
// Wake-up lateness of a periodic loop against its absolute deadlines: a fixed histogram (1 us bins
// up to 20 ms, then one overflow bin), so recording is O(1) and allocation-free.
#include <array>
#include <cstdint>

namespace emb::can {

class LoopTiming {
 public:
  static constexpr int kBins = 20000;
  void record(double lateness_s);                      // wake time minus the deadline it slept for (>= 0 in practice)
  void overrun() { ++overruns_; }                      // the period's work ended after the next deadline
  [[nodiscard]] double percentile_us(double p) const;  // p in [0, 100]; 0 with no samples
  [[nodiscard]] double max_us() const { return max_us_; }
  [[nodiscard]] std::uint64_t samples() const { return n_; }
  [[nodiscard]] std::uint64_t overruns() const { return overruns_; }

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t n_ = 0;
  std::uint64_t overruns_ = 0;
  double max_us_ = 0.0;
};

}  // namespace emb::can
