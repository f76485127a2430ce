#pragma once
// Wake-up lateness of a periodic loop against its absolute deadlines: a fixed histogram, so
// recording is O(1), integer-only and allocation-free. 1 us bins below 128 us (where the 100 us p99
// limit of CAN-008 is judged), then 64 bins per octave (each at most 1/64 = 1.6 % of its value
// wide) up to 32.768 ms, then one overflow bin: 640 bins, 2.5 KiB. It was 20,001 one-microsecond
// bins (80 KiB), which fit the Linux program but not a microcontroller's RAM (issue 17: the node
// image did not fit 16 KiB).
#include <array>
#include <cstdint>

namespace emb::can {

class LoopTiming {
 public:
  static constexpr int kLinearBins = 128;  // 0-127 us, 1 us each
  static constexpr int kSubBins = 64;      // per octave above
  static constexpr int kOctaves = 8;       // 128 us .. 32.768 ms
  static constexpr int kBins = kLinearBins + kOctaves * kSubBins;
  static constexpr double kTopUs = 32768.0;            // at and above: the overflow bin (max_us keeps the value)
  void record(double lateness_s);                      // wake time minus the deadline it slept for (>= 0 in practice)
  void overrun() { ++overruns_; }                      // the period's work ended after the next deadline
  [[nodiscard]] double percentile_us(double p) const;  // p in [0, 100]; a bin's upper edge; 0 with no samples
  [[nodiscard]] double max_us() const { return max_us_; }
  [[nodiscard]] std::uint64_t samples() const { return n_; }
  [[nodiscard]] std::uint64_t overruns() const { return overruns_; }
  // The bin of a lateness in whole microseconds, and a bin's upper edge in us (kBins: the overflow).
  [[nodiscard]] static int binOf(std::uint32_t us);
  [[nodiscard]] static double upperEdgeUs(int bin);

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t n_ = 0;
  std::uint64_t overruns_ = 0;
  double max_us_ = 0.0;
};

}  // namespace emb::can
