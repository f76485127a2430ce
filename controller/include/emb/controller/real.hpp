#pragma once
// The scalar type of the node's hot path (issue 17 item 2): Real on the host by default, float
// when the build defines EMB_REAL_FLOAT (the cortex-m4 and float32 presets). The Cortex-M4F's FPU
// is single precision; Real is emulated there at 50-1,600 instructions an operation
// (target/README.md). What stays Real on purpose, and why, is in docs/float32.md: the plant and
// sensors, parameter files, Diagnostic's number formatting, and the accumulated encoder count
// (an integer).
//
// Literals of the hot path are written R(0.5): rounded once, at compile time, to Real, so that
// -Wconversion -Wdouble-promotion catch every stray Real in the float build, and the Real
// build computes exactly what it computed before the type was a choice.
#include <limits>

#include "emb/controller/real.h"

namespace emb {

using Real = emb_real;

namespace detail {
void literalBeyondRealRange();  // never defined: calling it makes R() of such a literal a compile error
}
// NOLINTNEXTLINE(readability-identifier-naming): short on purpose, it wraps every literal of the hot path
consteval Real R(double v) {
  // A literal beyond float's range (a 1e300 sentinel) would be inf in the float build.
  if (v > static_cast<double>(std::numeric_limits<Real>::max()) ||
      v < -static_cast<double>(std::numeric_limits<Real>::max()))
    detail::literalBeyondRealRange();
  return static_cast<Real>(v);
}

// Where a value of the host (a parameter file, the plant's truth) becomes the node's: rounded once.
constexpr Real toReal(double v) { return static_cast<Real>(v); }

}  // namespace emb
