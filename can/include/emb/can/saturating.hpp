#pragma once
// Counters that stop at their maximum instead of wrapping (issue 12 item 11: error_frames_,
// bus_off_ and dropped_events_ wrapped). A wrapped counter reads as "few errors" after a storm.
#include <cstdint>
#include <limits>

namespace emb::can {

template <class T>
constexpr void saturatingIncrement(T& c) {
  if (c < std::numeric_limits<T>::max()) ++c;
}

}  // namespace emb::can
