#include "emb/testbench/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "emb/testbench/params.hpp"

namespace emb::testbench {

using nlohmann::json;

// Segments are in time order (the loader refuses others): the active one by binary search. A
// linear scan per tick, plus a recursion into every earlier ramp, made 1,000 ramps over 60 s take
// 312 s (issue 12 item 7).
int Scenario::segmentAt(double t_s) const {
  const auto it =
      std::upper_bound(segments.begin(), segments.end(), t_s, [](double t, const Segment& s) { return t < s.t_s; });
  return static_cast<int>(it - segments.begin()) - 1;
}

// The target segment k asks for at t, given the target it started from.
double Scenario::valueOf(std::size_t k, double t_s, double start_N) const {
  const Segment& seg = segments[k];
  switch (seg.kind) {
    case SegmentKind::kHold:
      return seg.force_N;
    case SegmentKind::kRamp: {
      const double frac = seg.ramp_s > 0.0 ? std::min(1.0, (t_s - seg.t_s) / seg.ramp_s) : 1.0;
      return start_N + (seg.force_N - start_N) * frac;
    }
    case SegmentKind::kSine: {
      const double v = seg.amplitude_N * std::sin(2.0 * std::numbers::pi * seg.frequency_hz * (t_s - seg.t_s));
      return seg.abs ? std::abs(v) : seg.force_N + v;
    }
    default:
      return 0.0;  // release, reset, calibrate: no target
  }
}

// Where segment k starts: where segment k-1 was just before segment k began.
double Scenario::startOf(std::size_t k) const {
  if (segment_start_N.size() == segments.size()) return segment_start_N[k];
  double start = 0.0;
  for (std::size_t j = 1; j <= k; ++j) start = valueOf(j - 1, segments[j].t_s - 1e-9, start);
  return start;
}

void Scenario::prepare() {
  segment_start_N.assign(segments.size(), 0.0);
  for (std::size_t j = 1; j < segments.size(); ++j)
    segment_start_N[j] = valueOf(j - 1, segments[j].t_s - 1e-9, segment_start_N[j - 1]);
}

BrakeRequest Scenario::requestAt(double t_s) const {
  const int idx = segmentAt(t_s);
  if (idx < 0) return {};
  const auto k = static_cast<std::size_t>(idx);
  const Segment& seg = segments[k];
  switch (seg.kind) {
    case SegmentKind::kRelease:
      return {};
    case SegmentKind::kReset:
      return {false, 0.0, true, false};
    case SegmentKind::kCalibrate:
      return {false, 0.0, false, true};
    case SegmentKind::kHold:
    case SegmentKind::kRamp:
    case SegmentKind::kSine:
      return {true, valueOf(k, t_s, seg.kind == SegmentKind::kRamp ? startOf(k) : 0.0)};
  }
  return {};
}

const char* segmentKindName(SegmentKind k) {
  switch (k) {
    case SegmentKind::kHold:
      return "hold";
    case SegmentKind::kRamp:
      return "ramp";
    case SegmentKind::kSine:
      return "sine";
    case SegmentKind::kRelease:
      return "release";
    case SegmentKind::kReset:
      return "reset";
    case SegmentKind::kCalibrate:
      return "calibrate";
  }
  return "hold";
}

ActiveFaults Scenario::faultsAt(double t_s) const {
  ActiveFaults a;
  for (const auto& f : faults)
    if (f.activeAt(t_s)) sim::addFault(a, f, t_s);
  return a;
}

namespace {

void checkForce(double f, const std::string& where) {
  if (f < 0.0) throw InputError(where + ": must be >= 0 N");
  if (f > kMaxCommandForce_N) throw InputError(where + ": above the 60 kN maximum clamping force");
}

}  // namespace

Scenario scenarioFromJson(const json& j, const std::string& where) {
  Scenario s;
  ObjectReader r(j, where);
  r.text("name", s.name);
  r.text("description", s.description);
  if (!r.has("duration_s")) throw InputError(r.path("duration_s") + ": missing");
  r.number("duration_s", s.duration_s);
  // At least one force-loop period (1 ms): a shorter run would end before its first step (a
  // duration under half a tick ran zero steps and exited 0, issue 12 item 9).
  // At most 15 minutes: the thermal runs (issue 15) need minutes; the metrics keep two doubles per
  // tick (900 s at 10 kHz: 144 MB), which bounds it.
  if (!(s.duration_s >= 0.001 && s.duration_s <= 900.0))
    throw InputError(r.path("duration_s") + ": must be in [0.001, 900] s");
  r.number("initial_clearance_mm", s.initial_clearance_mm);
  if (!(s.initial_clearance_mm >= 0.0 && s.initial_clearance_mm <= 5.0))
    throw InputError(r.path("initial_clearance_mm") + ": must be in [0, 5] mm");
  if (r.has("initial_temperature_C")) {
    double t = 0.0;
    r.number("initial_temperature_C", t);
    if (!(t >= -40.0 && t <= 150.0)) throw InputError(r.path("initial_temperature_C") + ": must be in [-40, 150] C");
    s.initial_temperature_C = t;
  }
  r.number("command_delay_s", s.command_delay_s);
  if (!(s.command_delay_s >= 0.0 && s.command_delay_s <= 1.0))
    throw InputError(r.path("command_delay_s") + ": must be in [0, 1] s");
  const json* segs = r.child("segments");
  if (segs == nullptr) throw InputError(r.path("segments") + ": missing");
  if (!segs->is_array() || segs->empty()) throw InputError(r.path("segments") + ": must be a non-empty array");
  if (segs->size() > 1000) throw InputError(r.path("segments") + ": more than 1000 segments");
  double last_t = -1.0;
  for (std::size_t k = 0; k < segs->size(); ++k) {
    const std::string w = r.path("segments") + "[" + std::to_string(k) + "]";
    ObjectReader rs((*segs)[k], w);
    Segment seg;
    std::string type;
    if (!rs.has("type")) throw InputError(w + ".type: missing");
    rs.text("type", type);
    if (!rs.has("t_s")) throw InputError(w + ".t_s: missing");
    rs.number("t_s", seg.t_s);
    if (seg.t_s < 0.0) throw InputError(w + ".t_s: must be >= 0");
    if (seg.t_s >= s.duration_s) throw InputError(w + ".t_s: must be before duration_s");
    if (seg.t_s < last_t) throw InputError(w + ".t_s: segments must be in time order");
    last_t = seg.t_s;
    if (type == "hold" || type == "ramp") {
      seg.kind = type == "hold" ? SegmentKind::kHold : SegmentKind::kRamp;
      if (!rs.has("force_N")) throw InputError(w + ".force_N: missing");
      rs.number("force_N", seg.force_N);
      checkForce(seg.force_N, w + ".force_N");
      if (seg.kind == SegmentKind::kRamp) {
        if (!rs.has("ramp_s")) throw InputError(w + ".ramp_s: missing");
        rs.number("ramp_s", seg.ramp_s);
        if (!(seg.ramp_s > 0.0 && seg.ramp_s <= 60.0)) throw InputError(w + ".ramp_s: must be in (0, 60] s");
      }
    } else if (type == "sine") {
      seg.kind = SegmentKind::kSine;
      if (!rs.has("amplitude_N")) throw InputError(w + ".amplitude_N: missing");
      rs.number("amplitude_N", seg.amplitude_N);
      rs.number("force_N", seg.force_N);
      rs.number("frequency_hz", seg.frequency_hz);
      rs.boolean("abs", seg.abs);
      if (seg.amplitude_N < 0.0) throw InputError(w + ".amplitude_N: must be >= 0 N");
      if (!(seg.frequency_hz > 0.0 && seg.frequency_hz <= 50.0))
        throw InputError(w + ".frequency_hz: must be in (0, 50] Hz");
      checkForce(seg.abs ? seg.amplitude_N : seg.force_N + seg.amplitude_N, w + ".amplitude_N");
      if (!seg.abs) checkForce(seg.force_N - seg.amplitude_N, w + ".force_N - amplitude_N");
    } else if (type == "release") {
      seg.kind = SegmentKind::kRelease;
    } else if (type == "reset") {
      seg.kind = SegmentKind::kReset;
    } else if (type == "calibrate") {
      seg.kind = SegmentKind::kCalibrate;
    } else {
      throw InputError(w + ".type: unknown segment type '" + type + "' (hold, ramp, sine, release, reset, calibrate)");
    }
    rs.finish();
    s.segments.push_back(seg);
  }
  std::string cal = "restored";
  r.text("calibration", cal);
  if (cal != "restored" && cal != "run")
    throw InputError(r.path("calibration") + ": must be \"restored\" or \"run\", not '" + cal + "'");
  s.run_calibration = cal == "run";
  if (r.has("calibration_clearance_mm")) {
    double c = 0.0;
    r.number("calibration_clearance_mm", c);
    if (s.run_calibration) throw InputError(r.path("calibration_clearance_mm") + ": only with a restored calibration");
    if (!(c >= 0.0 && c <= 5.0)) throw InputError(r.path("calibration_clearance_mm") + ": must be in [0, 5] mm");
    s.calibration_clearance_mm = c;
  }
  if (const json* fl = r.child("faults")) {
    if (!fl->is_array()) throw InputError(r.path("faults") + ": must be an array");
    if (fl->size() > 1000) throw InputError(r.path("faults") + ": more than 1000 faults");
    for (std::size_t k = 0; k < fl->size(); ++k) {
      const std::string w = r.path("faults") + "[" + std::to_string(k) + "]";
      ObjectReader rf((*fl)[k], w);
      FaultInjection f;
      std::string type;
      if (!rf.has("type")) throw InputError(w + ".type: missing");
      rf.text("type", type);
      if (!sim::faultByName(type.c_str(), f.kind))
        throw InputError(w + ".type: unknown fault '" + type + "' (" + sim::faultKindList() + ")");
      if (!rf.has("t_s")) throw InputError(w + ".t_s: missing");
      rf.number("t_s", f.t_s);
      if (!(f.t_s >= 0.0 && f.t_s < s.duration_s)) throw InputError(w + ".t_s: must be in [0, duration_s)");
      if (rf.has("duration_s")) {
        rf.number("duration_s", f.duration_s);
        if (!(f.duration_s > 0.0 && f.duration_s <= 1e9))
          throw InputError(w + ".duration_s: must be in (0, 1e9] s (leave it out for a fault to the end of the run)");
      }
      if (f.kind == FaultKind::kForceOffset) {
        if (!rf.has("offset_N")) throw InputError(w + ".offset_N: missing");
        rf.number("offset_N", f.offset_N);
        if (!(std::abs(f.offset_N) <= kMaxCommandForce_N)) throw InputError(w + ".offset_N: beyond +/-60 kN");
      }
      if (f.kind == FaultKind::kSupply) {
        if (!rf.has("supply_V")) throw InputError(w + ".supply_V: missing");
        rf.number("supply_V", f.supply_V);
        if (!(f.supply_V >= 0.0 && f.supply_V <= 100.0)) throw InputError(w + ".supply_V: must be in [0, 100] V");
      }
      if (f.kind == FaultKind::kPadSwell || f.kind == FaultKind::kPadWear) {
        if (!rf.has("shift_mm")) throw InputError(w + ".shift_mm: missing");
        rf.number("shift_mm", f.shift_mm);
        if (!(f.shift_mm > 0.0 && f.shift_mm <= 3.0)) throw InputError(w + ".shift_mm: must be in (0, 3] mm");
      }
      if (f.kind == FaultKind::kCoolingLoss) {
        if (!rf.has("scale")) throw InputError(w + ".scale: missing");
        rf.number("scale", f.scale);
        if (!(f.scale > 1.0 && f.scale <= 100.0)) throw InputError(w + ".scale: must be in (1, 100] for cooling_loss");
      }
      if (f.kind == FaultKind::kPadFade || f.kind == FaultKind::kFrictionRise) {
        if (!rf.has("scale")) throw InputError(w + ".scale: missing");
        rf.number("scale", f.scale);
        const bool fade = f.kind == FaultKind::kPadFade;
        if (fade && !(f.scale >= 0.3 && f.scale < 1.0))
          throw InputError(w + ".scale: must be in [0.3, 1) for pad_fade");
        if (!fade && !(f.scale > 1.0 && f.scale <= 10.0))
          throw InputError(w + ".scale: must be in (1, 10] for friction_rise");
      }
      if (f.kind == FaultKind::kForceGain) {
        if (!rf.has("scale")) throw InputError(w + ".scale: missing");
        rf.number("scale", f.scale);
        if (!(f.scale >= 0.5 && f.scale <= 2.0 && f.scale != 1.0))
          throw InputError(w + ".scale: must be in [0.5, 2] and not 1 for force_gain");
      }
      if (f.kind == FaultKind::kForceDrift) {
        if (!rf.has("rate_N_per_s")) throw InputError(w + ".rate_N_per_s: missing");
        rf.number("rate_N_per_s", f.rate_N_per_s);
        if (!(std::abs(f.rate_N_per_s) <= kMaxCommandForce_N && f.rate_N_per_s != 0.0))
          throw InputError(w + ".rate_N_per_s: must be non-zero and within +/-60 kN/s");
      }
      if (rf.has("detect_within_s")) {
        rf.number("detect_within_s", f.detect_within_s);
        if (!(f.detect_within_s > 0.0 && f.detect_within_s <= 60.0))
          throw InputError(w + ".detect_within_s: must be in (0, 60] s");
      }
      rf.finish();
      s.faults.push_back(f);
    }
  }
  if (const json* o = r.child("overrides")) {
    BrakeParams probe;  // checked now, so a bad override fails at load, not mid-run
    applyOverrides(probe, *o, r.path("overrides"));
    s.overrides = *o;
  }
  r.finish();
  s.prepare();
  return s;
}

json toJson(const Scenario& s) {
  json segs = json::array();
  for (const auto& seg : s.segments) {
    json js = {{"t_s", seg.t_s}, {"type", segmentKindName(seg.kind)}};
    if (seg.kind == SegmentKind::kHold || seg.kind == SegmentKind::kRamp) js["force_N"] = seg.force_N;
    if (seg.kind == SegmentKind::kRamp) js["ramp_s"] = seg.ramp_s;
    if (seg.kind == SegmentKind::kSine) {
      js["amplitude_N"] = seg.amplitude_N;
      js["frequency_hz"] = seg.frequency_hz;
      js["abs"] = seg.abs;
      js["force_N"] = seg.force_N;
    }
    segs.push_back(js);
  }
  json j = {{"name", s.name},
            {"description", s.description},
            {"duration_s", s.duration_s},
            {"initial_clearance_mm", s.initial_clearance_mm},
            {"command_delay_s", s.command_delay_s},
            {"segments", segs}};
  if (s.initial_temperature_C) j["initial_temperature_C"] = *s.initial_temperature_C;
  if (!s.overrides.is_null()) j["overrides"] = s.overrides;
  j["calibration"] = s.run_calibration ? "run" : "restored";
  if (s.calibration_clearance_mm) j["calibration_clearance_mm"] = *s.calibration_clearance_mm;
  if (!s.faults.empty()) {
    json fl = json::array();
    for (const auto& f : s.faults) {
      json jf = {{"type", faultName(f.kind)}, {"t_s", f.t_s}};
      if (f.duration_s < 1e9) jf["duration_s"] = f.duration_s;
      if (f.kind == FaultKind::kForceOffset) jf["offset_N"] = f.offset_N;
      if (f.kind == FaultKind::kSupply) jf["supply_V"] = f.supply_V;
      if (f.kind == FaultKind::kPadSwell || f.kind == FaultKind::kPadWear) jf["shift_mm"] = f.shift_mm;
      if (sim::isDisturbance(f.kind) || f.kind == FaultKind::kCoolingLoss || f.kind == FaultKind::kForceGain)
        jf["scale"] = f.scale;
      if (f.kind == FaultKind::kForceDrift) jf["rate_N_per_s"] = f.rate_N_per_s;
      if (f.detect_within_s > 0.0) jf["detect_within_s"] = f.detect_within_s;
      fl.push_back(jf);
    }
    j["faults"] = fl;
  }
  return j;
}

Scenario loadScenarioFile(const std::filesystem::path& path) {
  Scenario s = scenarioFromJson(readJsonFile(path, "scenario file"), path.filename().string());
  if (s.name.empty()) s.name = path.stem().string();
  return s;
}

}  // namespace emb::testbench
