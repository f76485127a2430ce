#include "emb/controller/field_weakening.hpp"

#include <algorithm>
#include <cmath>

namespace emb::controller {

// |v|^2 = (R i_d - w L i_q)^2 + (R i_q + w L i_d + w psi)^2 = a i_d^2 + b i_d + c with
// a = R^2 + w^2 L^2, b = 2 w^2 L psi (the R terms cancel), c = |v(i_d = 0)|^2. Both roots of
// |v|^2 = v_limit^2 are negative when c > v_limit^2 (b > 0); the larger one is the least weakening.
Real fieldWeakeningD_A(const FieldWeakeningMotor& m, Real omega_rad_s, Real i_q_A, Real v_limit_V, Real cap_A) {
  const Real w = static_cast<Real>(m.pole_pairs) * omega_rad_s;
  const Real wl = w * m.inductance_H;
  const Real vq0 = m.resistance_ohm * i_q_A + w * m.flux_wb;
  const Real c = wl * wl * i_q_A * i_q_A + vq0 * vq0 - v_limit_V * v_limit_V;
  if (!(c > R(0.0))) return R(0.0);  // i_d = 0 fits (also: a NaN input gives no weakening)
  const Real a = m.resistance_ohm * m.resistance_ohm + wl * wl;
  const Real b = R(2.0) * w * wl * m.flux_wb;
  const Real disc = b * b - R(4.0) * a * c;
  const Real i_d = disc >= R(0.0) ? (-b + std::sqrt(disc)) / (R(2.0) * a) : -b / (R(2.0) * a);
  return std::clamp(i_d, -cap_A, R(0.0));
}

// (R i_d - w L i_q)^2 + (R i_q + w psi')^2 = v^2 with psi' = psi + L i_d, i_d = -cap:
// w^2 (L^2 i_q^2 + psi'^2) + 2 w R i_q (psi' - L i_d) + R^2 (i_d^2 + i_q^2) - v^2 = 0, the positive root.
Real fieldWeakeningSpeedLimit_rad_s(const FieldWeakeningMotor& m, Real i_q_A, Real v_limit_V, Real cap_A) {
  const Real i_d = -cap_A;
  const Real psi = m.flux_wb + m.inductance_H * i_d;
  const Real iq = std::abs(i_q_A);
  const Real qa = m.inductance_H * m.inductance_H * iq * iq + psi * psi;
  const Real qb = R(2.0) * m.resistance_ohm * iq * (psi - m.inductance_H * i_d);
  const Real qc = m.resistance_ohm * m.resistance_ohm * (i_d * i_d + iq * iq) - v_limit_V * v_limit_V;
  if (!(qc < R(0.0))) return R(0.0);
  if (!(qa > R(0.0))) return R(1e9);  // flux cancelled and no q current: no voltage limit on speed
  const Real w_e = (-qb + std::sqrt(qb * qb - R(4.0) * qa * qc)) / (R(2.0) * qa);
  return w_e / static_cast<Real>(m.pole_pairs);
}

Real fieldWeakeningCap_A(const FieldWeakeningParams& p, const FieldWeakeningMotor& m, Real current_limit_A) {
  if (!p.enabled) return R(0.0);
  return std::min({p.max_d_current_A, m.flux_wb / m.inductance_H, R(0.95) * current_limit_A});
}

}  // namespace emb::controller
