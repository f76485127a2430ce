#pragma once
// Clarke (eq. 1, amplitude-invariant, i_a + i_b + i_c = 0) and Park (eq. 2) transforms.

namespace emb::controller {

struct AlphaBeta {
  double alpha = 0.0;
  double beta = 0.0;
};
struct Dq {
  double d = 0.0;
  double q = 0.0;
};

// Eq. 1 with i_c = -(i_a + i_b): alpha = a, beta = (a + 2 b) / sqrt(3).
[[nodiscard]] AlphaBeta clarke(double a, double b);
// Eq. 2 with precomputed cos/sin of the electrical angle.
[[nodiscard]] Dq park(const AlphaBeta& ab, double cos_e, double sin_e);
[[nodiscard]] AlphaBeta inversePark(const Dq& dq, double cos_e, double sin_e);

}  // namespace emb::controller
