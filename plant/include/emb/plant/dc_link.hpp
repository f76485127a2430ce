#pragma once
// The DC link between the 48 V supply and the inverter (issue 15 item 5; not in the paper, whose
// supply is an ideal 48 V source): a source behind a resistance feeding a capacitance, the inverter
// drawing (or, when the pads back-drive the motor, returning) the motor's electrical power, and a
// brake chopper that burns what the source cannot take back. plant/PARAMETERS.md, "DC link", says
// where the numbers come from and why the chopper and not a regenerative current limit.
//
// Circuit (one node, the capacitor voltage v):
//   C dv/dt = i_source - i_inverter - i_chopper
//   i_source  = (V_source - v) / R_source, only while positive unless the source can sink current
//               (the node's 48 V comes from a DC/DC converter off the traction battery: it cannot)
//   i_inverter = P / v, P = 1.5 (v_alpha i_alpha + v_beta i_beta) (lossless average-value inverter,
//               amplitude-invariant Clarke: the motor's electrical input power)
//   i_chopper = v / R_chopper while the chopper conducts; it switches on at chopper_on_V and off at
//               chopper_off_V (a hardware comparator with hysteresis, sampled once per tick here)
// The bridge-off state of this model applies the zero voltage vector (all phases at one potential:
// an active short circuit), which draws no DC-link current; safety_concept.md states what a bridge
// with every switch open would do instead.

namespace emb::plant {

struct DcLinkParams {
  // 0: an ideal source (the paper's model; the table5 set). The calibrated sets use 1 mF.
  double capacitance_F = 0.0;
  double source_resistance_ohm = 0.1;   // converter output resistance + 2 x 5 m of 2.5 mm^2 cable
  bool source_sinks_current = false;    // false: a DC/DC converter with an output diode
  double chopper_on_V = 58.0;           // below the SUPPLY monitor's 60 V, above the 40-56 V supply range
  double chopper_off_V = 57.0;          // above the supply range and its measurement noise
  double chopper_resistance_ohm = 4.0;  // 840 W at 58 V: above a full-scale release's peak regeneration
  bool chopper_fitted = true;
  [[nodiscard]] bool modelled() const { return capacitance_F > 0.0; }
};

struct DcLinkState {
  double bus_V = 48.0;
  bool chopper_on = false;
  // exp(-memo_bt) for the last conducting phase's b t: a whole tick of conduction with the chopper
  // in the same state repeats it, so the exponential is computed when b t changes (issue 18 item 3).
  double memo_bt = -1.0;
  double memo_exp = 1.0;
};

// What one tick did (the chopper's state is the one sampled at the tick's start).
struct DcLinkStep {
  double source_current_A = 0.0;  // mean over the tick
  double chopper_energy_J = 0.0;
};

// Advances the DC link over dt_s with the inverter's power `inverter_W` (> 0: motoring) and the
// source's open-circuit voltage `source_V` held. Exact for the linear circuit over the tick (the
// R C of 0.1 ms is the tick itself: an explicit step would ring), with the diode's switching
// instant solved for. `chopper_failed`: the chopper cannot conduct (its switch or resistor open).
DcLinkStep stepDcLink(const DcLinkParams& p, DcLinkState& s, double inverter_W, double source_V, bool chopper_failed,
                      double dt_s);

// "" when the parameters are usable, else "dc_link.field: problem".
[[nodiscard]] const char* validateDcLink(const DcLinkParams& p);

}  // namespace emb::plant
