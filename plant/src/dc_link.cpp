#include "emb/plant/dc_link.hpp"

#include <algorithm>
#include <cmath>

namespace emb::plant {

namespace {

// dv/dt = a - b v over one phase of the tick (the diode either conducts or not throughout).
struct Linear {
  double a = 0.0;
  double b = 0.0;
  [[nodiscard]] double at(double v0, double t) const {
    if (b <= 0.0) return v0 + a * t;
    const double v_inf = a / b;
    return v_inf + (v0 - v_inf) * std::exp(-b * t);
  }
  // The time at which v, starting at v0, reaches `level`; a negative value when it never does.
  [[nodiscard]] double timeTo(double v0, double level) const {
    if (b <= 0.0) return a != 0.0 ? (level - v0) / a : -1.0;
    const double v_inf = a / b;
    const double ratio = (v0 - v_inf) / (level - v_inf);
    return ratio >= 1.0 ? std::log(ratio) / b : -1.0;
  }
};

}  // namespace

DcLinkStep stepDcLink(const DcLinkParams& p, DcLinkState& s, double inverter_W, double source_V, bool chopper_failed,
                      double dt_s) {
  DcLinkStep out;
  // The chopper's comparator (hysteresis), sampled at the tick's start.
  if (s.bus_V >= p.chopper_on_V) s.chopper_on = true;
  if (s.bus_V <= p.chopper_off_V) s.chopper_on = false;
  const bool chopping = s.chopper_on && p.chopper_fitted && !chopper_failed;
  const double c = p.capacitance_F;
  const double v0 = s.bus_V;
  // The inverter's DC current from its power at the tick's start voltage (held; 1 V floor so that a
  // bus collapsed by a dead source does not divide by zero).
  const double i_inv = (std::isfinite(inverter_W) ? inverter_W : 0.0) / std::max(v0, 1.0);
  const double vs = std::isfinite(source_V) ? std::max(source_V, 0.0) : 0.0;
  Linear open;  // the source not conducting
  open.a = -i_inv / c;
  open.b = chopping ? 1.0 / (p.chopper_resistance_ohm * c) : 0.0;
  Linear conducting = open;
  conducting.a += vs / (p.source_resistance_ohm * c);
  conducting.b += 1.0 / (p.source_resistance_ohm * c);

  double v1 = 0.0;
  double source_charge = 0.0;  // integral of the source current over the tick
  // One exponential for both the end voltage and the charge (conducting.b > 0 always).
  const auto conduct = [&](double v_start, double t) {
    const double v_inf = conducting.a / conducting.b;
    const double bt = conducting.b * t;
    if (bt != s.memo_bt) {
      s.memo_bt = bt;
      s.memo_exp = std::exp(-bt);
    }
    const double e = s.memo_exp;
    const double integral_v = v_inf * t + (v_start - v_inf) * (1.0 - e) / conducting.b;
    source_charge += (vs * t - integral_v) / p.source_resistance_ohm;
    return v_inf + (v_start - v_inf) * e;
  };
  if (p.source_sinks_current) {
    v1 = conduct(v0, dt_s);
  } else if (v0 <= vs) {
    // Conducting; with net regeneration v rises to the source's voltage, where the diode blocks and
    // the rest of the tick runs open.
    const bool rising = conducting.b > 0.0 ? conducting.a / conducting.b > vs : conducting.a > 0.0;
    const double t1 = rising ? conducting.timeTo(v0, vs) : -1.0;
    if (t1 < 0.0 || t1 >= dt_s) {
      v1 = conduct(v0, dt_s);
    } else {
      const double at_vs = conduct(v0, t1);
      v1 = open.at(at_vs, dt_s - t1);
    }
  } else {
    // Open until v falls to the source's voltage (the inverter drawing), then conducting.
    const double t1 = open.timeTo(v0, vs);
    if (t1 < 0.0 || t1 >= dt_s) {
      v1 = open.at(v0, dt_s);
    } else {
      v1 = conduct(vs, dt_s - t1);
    }
  }
  if (!std::isfinite(v1)) v1 = vs;
  v1 = std::max(v1, 0.0);  // the inverter's body diodes clamp a reversed bus
  // Chopper energy over the tick: g * integral of v^2, exact for a linear v(t).
  if (chopping) out.chopper_energy_J = dt_s * (v0 * v0 + v0 * v1 + v1 * v1) / (3.0 * p.chopper_resistance_ohm);
  out.source_current_A = source_charge / dt_s;
  s.bus_V = v1;
  return out;
}

const char* validateDcLink(const DcLinkParams& p) {
  const auto pos = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!(std::isfinite(p.capacitance_F) && p.capacitance_F >= 0.0 && p.capacitance_F <= 1.0))
    return "dc_link.capacitance_F: must be in [0, 1] (0: an ideal source)";
  if (!p.modelled()) return "";
  if (!pos(p.source_resistance_ohm) || p.source_resistance_ohm > 100.0)
    return "dc_link.source_resistance_ohm: must be in (0, 100]";
  if (!pos(p.chopper_resistance_ohm) || p.chopper_resistance_ohm > 1e4)
    return "dc_link.chopper_resistance_ohm: must be in (0, 1e4]";
  if (!(pos(p.chopper_off_V) && std::isfinite(p.chopper_on_V) && p.chopper_on_V > p.chopper_off_V))
    return "dc_link.chopper_on_V/chopper_off_V: need 0 < off < on";
  return "";
}

}  // namespace emb::plant
