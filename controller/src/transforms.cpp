#include "emb/controller/transforms.hpp"

namespace emb::controller {

namespace {
constexpr double kInvSqrt3 = 0.57735026918962576;
}

AlphaBeta clarke(double a, double b) { return {a, (a + 2.0 * b) * kInvSqrt3}; }

Dq park(const AlphaBeta& ab, double cos_e, double sin_e) {
  return {cos_e * ab.alpha + sin_e * ab.beta, -sin_e * ab.alpha + cos_e * ab.beta};
}

AlphaBeta inversePark(const Dq& dq, double cos_e, double sin_e) {
  return {cos_e * dq.d - sin_e * dq.q, sin_e * dq.d + cos_e * dq.q};
}

}  // namespace emb::controller
