// The node's float sin/cos (controller/sincos.hpp, issue 17 item 2): accurate to float's rounding
// over the arguments the node passes and far beyond, NaN for non-finite input, and what the double
// build uses is libm's.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <type_traits>

#include "emb/controller/sincos.hpp"

using emb::controller::sinCosPoly;

TEST_CASE("sinCosPoly<float> is within 2.5e-7 of sin and cos over +-1000 rad", "[sincos][TGT-001]") {
  double worst = 0.0;
  for (int k = -2000000; k <= 2000000; k += 7) {
    const float x = static_cast<float>(k) * 5e-4F;
    const auto sc = sinCosPoly(x);
    const double xd = static_cast<double>(x);
    worst = std::max({worst, std::abs(static_cast<double>(sc.sin_v) - std::sin(xd)),
                      std::abs(static_cast<double>(sc.cos_v) - std::cos(xd))});
  }
  CHECK(worst < 2.5e-7);
}

TEST_CASE("sinCosPoly<float> at the quadrant boundaries and beyond the fmod threshold", "[sincos][TGT-001]") {
  for (const double xd : {0.0, 1.5707963267948966, 3.141592653589793, 4.71238898038469, -1.5707963267948966, 999.9,
                          1000.1, 12345.6, -54321.0, 63999.0, 64001.0, -1e6}) {
    const auto x = static_cast<float>(xd);
    const auto sc = sinCosPoly(x);
    // Beyond 64,000 rad the reduction by float's 2 pi (off by 1.7e-7 rad a turn) adds its error,
    // and float's own resolution there is 4e-3 rad (2^-24 of the value) anyway.
    const double tol = std::abs(xd) > 64000.0 ? 0.05 : std::abs(xd) > 1000.0 ? 2e-6 : 2.5e-7;
    CHECK(std::abs(static_cast<double>(sc.sin_v) - std::sin(static_cast<double>(x))) < tol);
    CHECK(std::abs(static_cast<double>(sc.cos_v) - std::cos(static_cast<double>(x))) < tol);
    CHECK(std::abs(static_cast<double>(sc.sin_v * sc.sin_v + sc.cos_v * sc.cos_v) - 1.0) < 1e-6);
  }
}

TEST_CASE("sinCosPoly of a non-finite angle is NaN, never a number that looks like an angle", "[sincos][TGT-001]") {
  for (const float x : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::quiet_NaN()}) {
    const auto sc = sinCosPoly(x);
    CHECK(std::isnan(sc.sin_v));
    CHECK(std::isnan(sc.cos_v));
  }
}

TEST_CASE("the node's sin/cos is libm's in the double build and the polynomial in float", "[sincos][TGT-001]") {
  const emb::Real x = emb::R(2.345);
  const auto sc = emb::controller::nodeSinCos(x);
  if constexpr (std::is_same_v<emb::Real, float>) {
    CHECK(sc.sin_v == sinCosPoly(x).sin_v);
  } else {
    CHECK(sc.sin_v == std::sin(x));
    CHECK(sc.cos_v == std::cos(x));
  }
}
