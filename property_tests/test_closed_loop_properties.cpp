// Properties of the supervised cascade against the plant (RapidCheck inside Catch2). Each property
// names the requirements it verifies (spec/requirements.yaml). A failure shrinks to a minimal case
// and prints it with RapidCheck's seed; README "Property tests" says how to replay.
#include <rapidcheck/catch.h>

#include <cmath>

#include "emb/node/families.hpp"
#include "harness.hpp"

using namespace emb;
using namespace emb::props;

namespace emb::controller {
inline const char* toString(LoopStructure l) { return l == LoopStructure::kMulti ? "multi" : "single"; }
}  // namespace emb::controller

namespace {
constexpr double kCountsPerRad = 360.0 / (2.0 * 3.141592653589793);
bool finite(const controller::CascadeOutput& c) {
  return std::isfinite(c.v_alpha_V) && std::isfinite(c.v_beta_V) && std::isfinite(c.i_q_ref_A) &&
         std::isfinite(c.omega_ref_rad_s) && std::isfinite(c.omega_est_rad_s) && std::isfinite(c.theta_est_rad);
}
}  // namespace

// Stated bound: peak <= target x 1.02 + 100 N (2 % plus about 14 force-sensor LSB of noise and delay).
TEST_CASE("bounded overshoot", "[property][CTL-001]") {
  rc::prop("a step from rest to any target in [1, 28.5] kN peaks below target + 2 % + 100 N, any family and loops", [] {
    const PlantVariation v = *genPlant();
    const node::LawSelection law = *genLaw();
    const double target = *rc::gen::map(rc::gen::inRange(10, 286), [](int k) { return 100.0 * k; });
    RC_TAG(v.stiffness_scale < 1.0 ? "soft pads" : "stiff pads", node::familyName(law.family),
           node::loopsName(law.loops));
    RunSpec spec{v, {{0.0, true, target}}, {}, 1.0, law};
    double peak = 0.0;
    runClosedLoop(spec, [&](const TickView& t) { peak = std::max(peak, t.truth.clamping_force_N); });
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops) << ", target "
             << target << " N, peak " << peak << " N\n";
    RC_ASSERT(peak <= target * 1.02 + 100.0);
    RC_ASSERT(peak >= target * 0.98);  // and it did get there
  });
}

TEST_CASE("clearance after release", "[property][SUP-004]") {
  rc::prop("after any release the clearance is back at 1 +/- 0.02 mm within 0.5 s and stays", [] {
    const PlantVariation v = *genPlant();
    const double target = *rc::gen::map(rc::gen::inRange(10, 301), [](int k) { return 100.0 * k; });
    const double t_rel = *rc::gen::map(rc::gen::inRange(40, 81), [](int k) { return k / 100.0; });
    RunSpec spec{v, {{0.0, true, target}, {t_rel, false, 0.0}}, {}, t_rel + 0.8};
    double worst = 0.0;
    runClosedLoop(spec, [&](const TickView& t) {
      if (t.t_s >= t_rel + 0.5) worst = std::max(worst, std::abs(t.truth.clearance_mm - 1.0));
    });
    RC_LOG() << describe(v) << ", target " << target << " N, release at " << t_rel << " s, worst |c - 1| " << worst
             << " mm\n";
    RC_ASSERT(worst <= 0.02);
  });
}

// Stated bound: 400 counts (0.35 mm on calibrated): the 150 N threshold on the softest pads (0.7 x)
// is 0.165 mm, the approach at the speed limit during the sample's 2.5 ms age another 0.055 mm, and
// the rest is the position loop's deceleration (worst seen: 310 counts).
TEST_CASE("contact-point switch", "[property][SUP-010][SUP-027]") {
  rc::prop("force control starts only with the pads on the disc, within 400 counts of the true contact", [] {
    const PlantVariation v = *genPlant();
    const auto profile = *genProfile(1.2);
    RunSpec spec{v, profile, {}, 1.2};
    bool last_force = false;
    int switches = 0;
    double worst_counts = 0.0;
    bool before_contact = false;
    bool approach_from_gap = false;  // the last gap elimination began with the pads off the disc
    std::uint8_t last_state = EMB_ST_INIT;
    runClosedLoop(spec, [&](const TickView& t) {
      const auto st = t.out.supervisor.core.state;
      if (st == EMB_ST_GAP_ELIMINATION && last_state != EMB_ST_GAP_ELIMINATION)
        approach_from_gap = t.truth.clearance_mm > 0.0;
      last_state = st;
      const bool force = t.out.supervisor.command.mode == controller::ControlMode::kForce;
      if (force && !last_force) {
        ++switches;
        const double past = (t.state.x[3] - t.state.contact_angle_rad) * kCountsPerRad;
        if (t.truth.clamping_force_N <= 0.0 || past < 0.0) before_contact = true;
        // The count bound is about the approach; a re-apply while still pressed switches deep.
        if (approach_from_gap) worst_counts = std::max(worst_counts, std::abs(past));
      }
      last_force = force;
    });
    RC_LOG() << describe(v) << ", switches " << switches << ", worst " << worst_counts << " counts past contact\n";
    RC_ASSERT(!before_contact);
    RC_ASSERT(worst_counts <= 400.0);
  });
}

TEST_CASE("limits", "[property][CTL-002][CTL-005]") {
  rc::prop("the current reference stays within its limit and no output is NaN or Inf, faults or not", [] {
    const PlantVariation v = *genPlant();
    const auto profile = *genProfile(1.0);
    std::vector<FaultSpec> faults;
    if (*rc::gen::arbitrary<bool>()) faults.push_back(*genFault());
    RunSpec spec{v, profile, faults, 1.0};
    spec.law.loops = *rc::gen::element(controller::LoopStructure::kMulti, controller::LoopStructure::kSingle);
    const auto params = paramsFor(v);
    const double limit = params.cascade.current_limit_A;
    bool ok = true;
    double worst = 0.0;
    double worst_vector_A = 0.0;  // |(i_d_ref, i_q_ref)|: with field weakening the d axis shares the circle
    double worst_voltage = 0.0;   // |(v_d, v_q)| over the inscribed circle of the measured supply's hexagon
    runClosedLoop(spec, [&](const TickView& t) {
      const auto& c = t.out.cascade;
      worst = std::max(worst, std::abs(c.i_q_ref_A));
      worst_vector_A = std::max(worst_vector_A, std::hypot(c.i_d_ref_A, c.i_q_ref_A));
      if (t.frame.supply_valid && t.frame.supply_V > 1.0)
        worst_voltage = std::max(worst_voltage, std::hypot(c.v_d_V, c.v_q_V) / (t.frame.supply_V / std::sqrt(3.0)));
      if (!v.field_weakening && c.i_d_ref_A != 0.0) ok = false;  // i_d = 0 means 0
      if (c.i_d_ref_A > 0.0) ok = false;                         // field weakening only weakens
      if (!finite(c) || !std::isfinite(t.out.supervisor.command.setpoint) ||
          !std::isfinite(t.out.supervisor.core.target_N))
        ok = false;
    });
    RC_LOG() << describe(v) << ": |i_q_ref| " << worst << " A, |i_ref| " << worst_vector_A << " A (limit " << limit
             << "), |v| / (V_dc / sqrt 3) " << worst_voltage << "\n";
    RC_ASSERT(ok);
    RC_ASSERT(worst <= limit + 1e-9);
    RC_ASSERT(worst_vector_A <= limit * (1.0 + 1e-9));
    // The modulation limit (0.95) of the measured supply's inscribed circle, which the current loop
    // clamps to (CTL-002, CTL-005).
    RC_ASSERT(worst_voltage <= params.cascade.modulation_limit * (1.0 + 1e-6));
  });
}

TEST_CASE("fault reaction", "[property][SUP-012][SUP-017][SUP-028]") {
  rc::prop("every injected fault is detected within its stated time and the reaction follows", [] {
    const PlantVariation v = *genPlant();
    const double target = *rc::gen::map(rc::gen::inRange(50, 251), [](int k) { return 100.0 * k; });
    const FaultSpec f = *genFault();
    RunSpec spec{v, {{0.0, true, target}}, {f}, f.onset_s + f.duration_s + 0.05};
    const auto p = paramsFor(v);
    const double dt = p.supervisor.dt_s;
    const auto deb = [&](int m) { return p.supervisor.timings.debounce_s[static_cast<std::size_t>(m)]; };
    const double sample = p.sensors.force_decimation * dt * (p.sensors.force_delay_samples + 1);
    int code = EMB_MON_FORCE_DROPOUT;
    unsigned also = 0U;  // another monitor that may find the fault first
    double limit = 0.0;
    switch (f.kind) {
      case sim::FaultKind::kForceDropout:
        code = EMB_MON_FORCE_DROPOUT;
        limit = deb(code) + sample;
        break;
      case sim::FaultKind::kForceOffset:
        // An offset that takes the reading out of range is found as FORCE_RANGE first (3 ms), and a
        // sensor found dead is not judged implausible on top (supervisor_core.c EMB_SUP_SENSOR_DEAD).
        code = EMB_MON_FORCE_IMPLAUSIBLE;
        also = 1U << EMB_MON_FORCE_RANGE;
        limit = deb(code) + sample;
        break;
      case sim::FaultKind::kEncoderLost:
        code = EMB_MON_ENCODER;
        limit = deb(code) + dt;
        break;
      case sim::FaultKind::kSupply:
        code = EMB_MON_SUPPLY;
        limit = deb(code) + dt;
        break;
      case sim::FaultKind::kCommandLoss:
        code = EMB_MON_COMMAND;
        limit = deb(code) + dt;
        break;
      default:
        RC_FAIL("generator produced a fault without an unconditional detection time");
    }
    RC_TAG(sim::faultName(f.kind));
    double detected = -1.0;
    // The supply's detection counts from the measured DC link leaving the window: the bus follows
    // the source through its R C (plant/dc_link.hpp) when the source rises, and falls only as fast
    // as the inverter drains the capacitor when it drops (the converter's diode blocks): 5 ms for
    // 40 -> 36 V at a 5 kN hold. The node can only see the bus; that it leaves the window while the
    // fault lasts is asserted (every profile here holds a force, so the inverter draws).
    double from_s = f.onset_s;
    bool condition_seen = f.kind != sim::FaultKind::kSupply;
    bool was_out = false;
    const auto& mon = p.supervisor.monitors;
    bool reaction_ok = true;
    runClosedLoop(spec, [&](const TickView& t) {
      const auto& core = t.out.supervisor.core;
      // The start of the measured bus's last continuous exit from the window before the detection
      // (a slow fall chatters across the threshold in the measurement noise: the debounce restarts).
      const bool out = t.frame.supply_V < mon.supply_min_V || t.frame.supply_V > mon.supply_max_V;
      if (f.kind == sim::FaultKind::kSupply && detected < 0.0 && t.t_s >= f.onset_s) {
        if (out && !was_out) from_s = t.t_s;
        condition_seen = condition_seen || out;
        was_out = out;
      }
      if (detected < 0.0 && (((core.latched_faults >> code) & 1U) != 0U || (core.latched_faults & also) != 0U))
        detected = t.t_s;
      if (core.state == EMB_ST_FAULT) {
        const auto mode = t.out.supervisor.command.mode;
        if (core.reaction == EMB_REACT_BRIDGE_OFF && mode != controller::ControlMode::kOff) reaction_ok = false;
        if (core.reaction == EMB_REACT_FORCE_BY_POSITION && mode != controller::ControlMode::kPosition)
          reaction_ok = false;
        // On the estimate: the force loop on the pads, a position (approach, release) off them.
        if (core.reaction == EMB_REACT_FORCE_BY_ESTIMATE &&
            (mode == controller::ControlMode::kOff || core.demand != EMB_DEMAND_FORCE_BY_ESTIMATE))
          reaction_ok = false;
        if (core.reaction == EMB_REACT_HOLD_COMMAND && core.target_N != std::min(target, 28500.0)) reaction_ok = false;
      }
    });
    RC_LOG() << describe(v) << ", " << sim::faultName(f.kind) << " at " << f.onset_s << " s for " << f.duration_s
             << " s, condition from " << from_s << " s, detected at " << detected << " s, limit " << limit << " s\n";
    RC_ASSERT(condition_seen);
    RC_ASSERT(detected >= f.onset_s);
    RC_ASSERT(detected - from_s <= limit + 1e-9);
    RC_ASSERT(reaction_ok);
  });
}

TEST_CASE("false-alarm freedom", "[property][SUP-023]") {
  rc::prop("no fault is reported on a healthy plant within spec, whatever the commands", [] {
    const PlantVariation v = *genPlant();
    const auto profile = *genProfile(1.5);
    // Every family and loop structure: the node's cross-check against its estimate (issue 19) is a
    // FORCE_IMPLAUSIBLE condition, and the estimate depends on how each law moves the motor.
    const node::LawSelection law = *genLaw();
    RC_TAG(node::familyName(law.family), node::loopsName(law.loops));
    RunSpec spec{v, profile, {}, 1.5, law};
    std::uint16_t faults = 0;
    double first = -1.0;
    runClosedLoop(spec, [&](const TickView& t) {
      if (faults == 0 && t.out.supervisor.core.latched_faults != 0) first = t.t_s;
      faults |= t.out.supervisor.core.latched_faults;
    });
    RC_LOG() << describe(v) << ", " << node::familyName(law.family) << " " << node::loopsName(law.loops)
             << ", faults 0x" << std::hex << faults << std::dec << " first at " << first << " s\n";
    RC_ASSERT(faults == 0);
  });
}
