#pragma once
// The motor maths every layer shares (controller, monitors, plant, bench bound): Clarke (eq. 1,
// amplitude-invariant, i_a + i_b + i_c = 0), Park (eq. 2), their inverses, sqrt(3), and the
// inverter's voltage limit. One copy: the monitors and the plant used to re-derive these.
namespace emb::controller {

inline constexpr double kSqrt3 = 1.7320508075688772;
inline constexpr double kInvSqrt3 = 0.57735026918962576;

struct AlphaBeta {
  double alpha = 0.0;
  double beta = 0.0;
};
struct Dq {
  double d = 0.0;
  double q = 0.0;
};
struct Phases {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
};

// Eq. 1 with i_c = -(i_a + i_b): alpha = a, beta = (a + 2 b) / sqrt(3).
[[nodiscard]] constexpr AlphaBeta clarke(double a, double b) { return {a, (a + 2.0 * b) * kInvSqrt3}; }
// Inverse of eq. 1: the three phase values of an alpha-beta vector.
[[nodiscard]] constexpr Phases inverseClarke(const AlphaBeta& ab) {
  return {ab.alpha, -0.5 * ab.alpha + 0.5 * kSqrt3 * ab.beta, -0.5 * ab.alpha - 0.5 * kSqrt3 * ab.beta};
}
// Eq. 2 with precomputed cos/sin of the electrical angle.
[[nodiscard]] constexpr Dq park(const AlphaBeta& ab, double cos_e, double sin_e) {
  return {cos_e * ab.alpha + sin_e * ab.beta, -sin_e * ab.alpha + cos_e * ab.beta};
}
[[nodiscard]] constexpr AlphaBeta inversePark(const Dq& dq, double cos_e, double sin_e) {
  return {cos_e * dq.d - sin_e * dq.q, sin_e * dq.d + cos_e * dq.q};
}

// The largest voltage vector space-vector modulation makes from a DC link (|v| <= V_dc / sqrt(3)),
// times the fraction the current loop may use.
[[nodiscard]] constexpr double voltageLimit_V(double supply_V, double modulation = 1.0) {
  return modulation * supply_V * kInvSqrt3;
}

// cos/sin of (theta + d) from cos/sin of theta, for a small |d| (at most 0.15 rad): a 4th-order
// Taylor series of cos d and sin d (error below 1e-6) instead of a second sin/cos.
struct Rotation {
  double cos_v = 1.0;
  double sin_v = 0.0;
};
[[nodiscard]] constexpr Rotation rotateBySmallAngle(double cos_e, double sin_e, double d) {
  const double d2 = d * d;
  const double cd = 1.0 - d2 * (0.5 - d2 / 24.0);
  const double sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
  return {cos_e * cd - sin_e * sd, sin_e * cd + cos_e * sd};
}

}  // namespace emb::controller
