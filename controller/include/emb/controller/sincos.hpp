#pragma once
// sin and cos of the electrical angle for the node (issue 17 item 2).
//
// In a float build the node does not call libm for them: newlib's sinf and glibc's sinf differ in
// the last bit for some arguments, and the node's loops amplify a last-bit difference into a
// different tick for a decision (measured: a FORCE_STUCK 107 ms apart between the host's float
// build and the target). The polynomial below uses only IEEE additions and multiplications (the
// node is built with -ffp-contract=off), so the host's float32 build and the Cortex-M4F compute the
// same bits, and the PIL comparison can ask for the same tick. It is also cheaper than newlib's
// sinf (90 instructions each, two per tick). The double build keeps std::sin/std::cos.
#include <cmath>
#include <type_traits>

#include "emb/controller/real.hpp"

namespace emb::controller {

template <class T>
struct BasicSinCos {
  T sin_v;
  T cos_v;
};
using SinCos = BasicSinCos<Real>;

// Cody-Waite reduction by pi/2 (hi has 8 significant bits: k * hi is exact for the k used here),
// then Taylor series on [-pi/4, pi/4] to x^9 and x^10: truncation below 3e-9, so float's rounding
// (about 6e-8 absolute) is the error. k * hi stays exact up to k = 2^16, so up to 64,000 rad;
// beyond that the argument is first reduced by fmod (exact, but by float's 2 pi, 1.7e-7 rad off a
// turn). The node passes at most pole_pairs x (one turn + a count). Non-finite in, NaN out.
template <class T>
[[nodiscard]] BasicSinCos<T> sinCosPoly(T x) {
  if (!std::isfinite(x)) return {x - x, x - x};
  constexpr T kTwoPi = static_cast<T>(6.283185307179586);
  if (std::abs(x) > T{64000}) x = std::fmod(x, kTwoPi);
  constexpr T kTwoOverPi = static_cast<T>(0.6366197723675814);
  constexpr T kPio2Hi = static_cast<T>(1.5703125);
  constexpr T kPio2Lo = static_cast<T>(4.8382679489661923e-4);
  const T k = std::nearbyint(x * kTwoOverPi);
  const T r = (x - k * kPio2Hi) - k * kPio2Lo;
  const T r2 = r * r;
  const T s = r * (T{1} + r2 * (static_cast<T>(-1.0 / 6) +
                                r2 * (static_cast<T>(1.0 / 120) +
                                      r2 * (static_cast<T>(-1.0 / 5040) + r2 * static_cast<T>(1.0 / 362880)))));
  const T c = T{1} + r2 * (static_cast<T>(-0.5) +
                           r2 * (static_cast<T>(1.0 / 24) +
                                 r2 * (static_cast<T>(-1.0 / 720) +
                                       r2 * (static_cast<T>(1.0 / 40320) + r2 * static_cast<T>(-1.0 / 3628800)))));
  switch (static_cast<int>(k) & 3) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

// What the node uses: the polynomial in float, libm in double.
[[nodiscard]] inline SinCos nodeSinCos(Real x) {
  if constexpr (std::is_same_v<Real, float>) {
    return sinCosPoly(x);
  } else {
    return {std::sin(x), std::cos(x)};
  }
}

// |(a, b)|: in float a plain square root of the sum (IEEE-exact on both ends; hypotf is libm's and
// may differ in the last bit), in double std::hypot as before. Currents are far from overflow.
[[nodiscard]] inline Real nodeHypot(Real a, Real b) {
  if constexpr (std::is_same_v<Real, float>) {
    return std::sqrt(a * a + b * b);
  } else {
    return std::hypot(a, b);
  }
}

}  // namespace emb::controller
