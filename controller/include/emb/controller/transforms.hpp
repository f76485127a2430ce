#pragma once
// The motor maths every layer shares (controller, monitors, plant, bench bound): Clarke (eq. 1,
// amplitude-invariant, i_a + i_b + i_c = 0), Park (eq. 2), their inverses, sqrt(3), and the
// inverter's voltage limit. One copy: the monitors and the plant used to re-derive these.
// Templates on the scalar: the node computes them in emb::Real, the plant (the reference physics)
// in double also when the node is built in float (issue 17 item 2).
#include <type_traits>

#include "emb/controller/real.hpp"

namespace emb::controller {

template <class T>
inline constexpr T kSqrt3_v = static_cast<T>(1.7320508075688772);
template <class T>
inline constexpr T kInvSqrt3_v = static_cast<T>(0.57735026918962576);
inline constexpr Real kSqrt3 = kSqrt3_v<Real>;
inline constexpr Real kInvSqrt3 = kInvSqrt3_v<Real>;

template <class T>
struct BasicAlphaBeta {
  T alpha = T{0};
  T beta = T{0};
};
template <class T>
struct BasicDq {
  T d = T{0};
  T q = T{0};
};
template <class T>
struct BasicPhases {
  T a = T{0};
  T b = T{0};
  T c = T{0};
};
using AlphaBeta = BasicAlphaBeta<Real>;
using Dq = BasicDq<Real>;
using Phases = BasicPhases<Real>;

// Eq. 1 with i_c = -(i_a + i_b): alpha = a, beta = (a + 2 b) / sqrt(3).
template <class T>
[[nodiscard]] constexpr BasicAlphaBeta<T> clarke(T a, T b) {
  return {a, (a + T{2} * b) * kInvSqrt3_v<T>};
}
// Inverse of eq. 1: the three phase values of an alpha-beta vector.
template <class T>
[[nodiscard]] constexpr BasicPhases<T> inverseClarke(const BasicAlphaBeta<T>& ab) {
  const T half{0.5};
  return {ab.alpha, -half * ab.alpha + half * kSqrt3_v<T> * ab.beta, -half * ab.alpha - half * kSqrt3_v<T> * ab.beta};
}
// Eq. 2 with precomputed cos/sin of the electrical angle.
template <class T>
[[nodiscard]] constexpr BasicDq<T> park(const BasicAlphaBeta<T>& ab, T cos_e, T sin_e) {
  return {cos_e * ab.alpha + sin_e * ab.beta, -sin_e * ab.alpha + cos_e * ab.beta};
}
template <class T>
[[nodiscard]] constexpr BasicAlphaBeta<T> inversePark(const std::type_identity_t<BasicDq<T>>& dq, T cos_e, T sin_e) {
  return {cos_e * dq.d - sin_e * dq.q, sin_e * dq.d + cos_e * dq.q};
}

// The largest voltage vector space-vector modulation makes from a DC link (|v| <= V_dc / sqrt(3)),
// times the fraction the current loop may use.
template <class T>
[[nodiscard]] constexpr T voltageLimit_V(T supply_V, std::type_identity_t<T> modulation = T{1}) {
  return modulation * supply_V * kInvSqrt3_v<T>;
}

// cos/sin of (theta + d) from cos/sin of theta, for a small |d| (at most 0.15 rad): a 4th-order
// Taylor series of cos d and sin d (error below 1e-6) instead of a second sin/cos.
struct Rotation {
  Real cos_v = R(1.0);
  Real sin_v = R(0.0);
};
[[nodiscard]] constexpr Rotation rotateBySmallAngle(Real cos_e, Real sin_e, Real d) {
  const Real d2 = d * d;
  const Real cd = R(1.0) - d2 * (R(0.5) - d2 / R(24.0));
  const Real sd = d * (R(1.0) - d2 * (R(1.0) / R(6.0) - d2 / R(120.0)));
  return {cos_e * cd - sin_e * sd, sin_e * cd + cos_e * sd};
}

}  // namespace emb::controller
