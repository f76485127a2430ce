#include "emb/testbench/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace emb::testbench {

namespace {

struct Window {
  std::size_t begin;
  std::size_t end;  // exclusive
};

Window segmentWindow(const Scenario& sc, const Signals& sig, std::size_t k) {
  const auto n = sig.force_N.size();
  const auto idx = [&](double t) { return std::min(n, static_cast<std::size_t>(std::llround(t / sig.dt_s))); };
  const double t0 = sc.segments[k].t_s;
  const double t1 = k + 1 < sc.segments.size() ? sc.segments[k + 1].t_s : sc.duration_s;
  return {idx(t0), std::max(idx(t0) + 1, idx(t1))};
}

double tailMean(const std::vector<double>& v, const Window& w) {
  const std::size_t len = w.end - w.begin;
  const std::size_t start = w.end - std::max<std::size_t>(1, len / 5);
  double sum = 0.0;
  for (std::size_t i = start; i < w.end; ++i) sum += v[i];
  return sum / static_cast<double>(w.end - start);
}

// The delay (0-100 ms, 1 ms steps) of the force behind the reference that maximises their
// (Pearson) correlation over the overlap: offsets and scale errors do not move it.
double phaseLag_s(const Scenario& sc, const Signals& sig, const Window& w) {
  const auto stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(1e-3 / sig.dt_s)));
  double best = -2.0;
  double best_lag = 0.0;
  for (std::size_t lag = 0; lag <= 100; ++lag) {
    const std::size_t shift = lag * stride;
    if (w.begin + shift + 2 * stride >= w.end) break;
    double n = 0.0, sr = 0.0, sf = 0.0, srr = 0.0, sff = 0.0, srf = 0.0;
    for (std::size_t i = w.begin; i + shift < w.end; i += stride) {
      const double r = sc.referenceAt(static_cast<double>(i) * sig.dt_s);
      const double f = sig.force_N[i + shift];
      n += 1.0;
      sr += r;
      sf += f;
      srr += r * r;
      sff += f * f;
      srf += r * f;
    }
    const double cov = srf - sr * sf / n;
    const double den = std::sqrt(std::max(0.0, srr - sr * sr / n) * std::max(0.0, sff - sf * sf / n));
    const double corr = den > 0.0 ? cov / den : -1.0;
    if (corr > best) {
      best = corr;
      best_lag = static_cast<double>(shift) * sig.dt_s;
    }
  }
  return best_lag;
}

SegmentMetrics releaseMetrics(const Signals& sig, const Window& w, double t0, double target_mm) {
  SegmentMetrics m;
  m.kind = "release";
  m.t_start_s = t0;
  m.from_N = sig.force_N[w.begin];
  m.to_N = 0.0;
  const auto& c = sig.clearance_mm;
  const double c0 = c[w.begin];
  std::optional<std::size_t> last_out;
  double c_max = c0;
  bool was_in = false;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    const bool in = std::abs(c[i] - target_mm) <= kClearanceTolerance_mm && sig.force_N[i] <= 0.0;
    if (!in) last_out = i;
    if (in && !was_in) ++m.band_entries;
    was_in = in;
    c_max = std::max(c_max, c[i]);
    m.iae_N_s += sig.force_N[i] * sig.dt_s;  // the reference is 0 N: force still applied
  }
  if (!last_out)
    m.settling_time_s = 0.0;
  else if (*last_out + 1 < w.end)
    m.settling_time_s = static_cast<double>(*last_out + 1 - w.begin) * sig.dt_s;
  m.overshoot_pct = std::max(0.0, c_max - target_mm) / target_mm * 100.0;
  m.steady_state_error_pct = std::abs(tailMean(c, w) - target_mm) / target_mm * 100.0;
  const double span = target_mm - c0;
  std::optional<std::size_t> t10;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    const double moved = span != 0.0 ? (c[i] - c0) / span : 1.0;
    if (!m.dead_time_s && (sig.force_N[i] < m.from_N * 0.99 || moved >= 0.01))
      m.dead_time_s = static_cast<double>(i - w.begin) * sig.dt_s;
    if (!t10 && moved >= 0.1) t10 = i;
    if (t10 && !m.rise_time_s && moved >= 0.9) m.rise_time_s = static_cast<double>(i - *t10) * sig.dt_s;
  }
  return m;
}

}  // namespace

std::vector<SegmentMetrics> segmentMetrics(const Scenario& sc, const Signals& sig, double release_clearance_mm) {
  std::vector<SegmentMetrics> out;
  const auto& f = sig.force_N;
  for (std::size_t k = 0; k < sc.segments.size(); ++k) {
    const Segment& seg = sc.segments[k];
    const Window w = segmentWindow(sc, sig, k);
    if (w.begin >= f.size()) break;
    if (seg.kind == SegmentKind::kRelease) {
      out.push_back(releaseMetrics(sig, w, seg.t_s, release_clearance_mm));
      continue;
    }
    SegmentMetrics m;
    m.kind = segmentKindName(seg.kind);
    m.t_start_s = seg.t_s;
    m.from_N = f[w.begin];
    const bool sine = seg.kind == SegmentKind::kSine;
    m.to_N = sine ? seg.amplitude_N : seg.force_N;
    const double span = sine ? seg.amplitude_N : m.to_N - m.from_N;
    const double band =
        sine ? kSineBandFraction * std::abs(span) : std::max(kSettlingFraction * std::abs(span), kSettlingFloor_N);
    std::optional<std::size_t> last_out;
    double worst_excess = 0.0;
    const double dir = span >= 0.0 ? 1.0 : -1.0;
    bool was_in = false;
    double sq_sum = 0.0;
    double peak_err = 0.0;
    double n_counted = 0.0;
    for (std::size_t i = w.begin; i < w.end; ++i) {
      const double ref = sc.referenceAt(static_cast<double>(i) * sig.dt_s);
      const double err = f[i] - ref;
      m.iae_N_s += std::abs(err) * sig.dt_s;
      // Sine: the cusps of |sin| (reference below 10 % of the amplitude) are left out; there the
      // pads lift off and no force loop can follow a reference that turns at 157 kN/s.
      const bool counted = !sine || ref >= kSineIgnoreBelowFraction * std::abs(span);
      const bool in = std::abs(err) <= band;
      if (counted && !in) last_out = i;
      if (counted && in && !was_in) ++m.band_entries;
      if (counted) was_in = in;
      if (counted) {
        sq_sum += err * err;
        peak_err = std::max(peak_err, std::abs(err));
        n_counted += 1.0;
      }
      // Overshoot: beyond the final target in the step's direction (sine: beyond the reference).
      const double excess = sine ? err : dir * (f[i] - m.to_N);
      worst_excess = std::max(worst_excess, excess);
    }
    if (sine) {
      // Tracked, not settled: no settling time (the old "settling 1.984 s" of every sine run was the
      // last cusp), the error over the counted samples and the lag instead.
      const double amp = std::abs(span);
      if (amp > 0.0 && n_counted > 0.0) {
        m.rms_error_pct = std::sqrt(sq_sum / n_counted) / amp * 100.0;
        m.peak_error_pct = peak_err / amp * 100.0;
      }
      m.phase_lag_s = phaseLag_s(sc, sig, w);
    } else if (!last_out) {
      m.settling_time_s = 0.0;
    } else if (*last_out + 1 < w.end) {
      m.settling_time_s = static_cast<double>(*last_out + 1 - w.begin) * sig.dt_s;
    }
    m.overshoot_pct = std::abs(span) > 0.0 ? worst_excess / std::abs(span) * 100.0 : 0.0;
    if (sine) {
      // Tracking error: RMS of force - reference over the last 20 %, in % of the amplitude.
      const std::size_t start = w.end - std::max<std::size_t>(1, (w.end - w.begin) / 5);
      double ss = 0.0;
      for (std::size_t i = start; i < w.end; ++i) {
        const double e = f[i] - sc.referenceAt(static_cast<double>(i) * sig.dt_s);
        ss += e * e;
      }
      m.steady_state_error_pct =
          std::abs(span) > 0.0 ? std::sqrt(ss / static_cast<double>(w.end - start)) / std::abs(span) * 100.0 : 0.0;
    } else {
      m.steady_state_error_pct = m.to_N > 0.0 ? std::abs(tailMean(f, w) - m.to_N) / m.to_N * 100.0 : 0.0;
    }
    std::optional<std::size_t> t10;
    for (std::size_t i = w.begin; i < w.end && std::abs(span) > 0.0; ++i) {
      const double moved = (f[i] - m.from_N) / span;
      if (!m.dead_time_s && moved >= 0.01) m.dead_time_s = static_cast<double>(i - w.begin) * sig.dt_s;
      if (!t10 && moved >= 0.1) t10 = i;
      if (t10 && !m.rise_time_s && moved >= 0.9) m.rise_time_s = static_cast<double>(i - *t10) * sig.dt_s;
    }
    out.push_back(m);
  }
  return out;
}

double chattering_N(const Scenario& sc, const Signals& sig, const std::vector<SegmentMetrics>& segs) {
  double sum_var = 0.0;
  double count = 0.0;
  for (std::size_t k = 0; k < segs.size(); ++k) {
    if (sc.segments[k].kind != SegmentKind::kHold) continue;
    const Window w = segmentWindow(sc, sig, k);
    if (!segs[k].settling_time_s) continue;  // never settled: its swing is not ripple
    const std::size_t begin =
        std::min(w.end - 1, w.begin + static_cast<std::size_t>(std::llround(*segs[k].settling_time_s / sig.dt_s)));
    const double n = static_cast<double>(w.end - begin);
    double mean = 0.0;
    for (std::size_t i = begin; i < w.end; ++i) mean += sig.force_N[i];
    mean /= n;
    for (std::size_t i = begin; i < w.end; ++i) sum_var += (sig.force_N[i] - mean) * (sig.force_N[i] - mean);
    count += n;
  }
  return count > 0.0 ? std::sqrt(sum_var / count) : 0.0;
}

nlohmann::json toJson(const Metrics& m) {
  using nlohmann::json;
  const auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json segs = json::array();
  for (const auto& s : m.segments) {
    segs.push_back({{"kind", s.kind},
                    {"band_entries", s.band_entries},
                    {"iae_N_s", s.iae_N_s},
                    {"rms_error_pct", opt(s.rms_error_pct)},
                    {"peak_error_pct", opt(s.peak_error_pct)},
                    {"phase_lag_s", opt(s.phase_lag_s)},
                    {"t_start_s", s.t_start_s},
                    {"from_N", s.from_N},
                    {"to_N", s.to_N},
                    {"settling_time_s", opt(s.settling_time_s)},
                    {"overshoot_pct", s.overshoot_pct},
                    {"steady_state_error_pct", s.steady_state_error_pct},
                    {"dead_time_s", opt(s.dead_time_s)},
                    {"rise_time_s", opt(s.rise_time_s)}});
  }
  json transitions = json::array();
  for (const auto& t : m.transitions) transitions.push_back({{"t_s", t.t_s}, {"from", t.from}, {"to", t.to}});
  json faults = json::array();
  for (const auto& f : m.faults) faults.push_back({{"t_s", f.t_s}, {"code", f.code}});
  json checks = json::array();
  for (const auto& c : m.fault_checks) {
    checks.push_back({{"injected", c.injected},
                      {"t_s", c.t_s},
                      {"expected_codes", c.expected_codes},
                      {"detected_t_s", opt(c.detected_t_s)},
                      {"detected_code", c.detected_code},
                      {"latency_s", opt(c.latency_s)},
                      {"limit_s", c.limit_s},
                      {"reaction", c.reaction},
                      {"within_limit", c.within_limit},
                      {"condition_t_s", opt(c.condition_t_s)}});
  }
  json supply_events = json::array();
  for (const auto& f : m.supply_events) supply_events.push_back({{"t_s", f.t_s}, {"code", f.code}});
  json thermal_events = json::array();
  for (const auto& f : m.thermal_events) thermal_events.push_back({{"t_s", f.t_s}, {"code", f.code}});
  return {{"scenario", m.scenario},
          {"controller", m.controller},
          {"loops", m.loops},
          {"dt_s", m.dt_s},
          {"segments", segs},
          {"chattering_N", m.chattering_N},
          {"peak_force_N", m.peak_force_N},
          {"max_abs_current_A", m.max_abs_current_A},
          {"final_clearance_mm", m.final_clearance_mm},
          {"transitions", transitions},
          {"faults", faults},
          {"fault_checks", checks},
          {"thermal",
           {{"peak_winding_C", m.peak_winding_C},
            {"min_current_limit_A", m.min_current_limit_A},
            {"derate_start_s", opt(m.derate_start_s)},
            {"events", thermal_events}}},
          {"dc_link",
           {{"peak_bus_V", m.peak_bus_V},
            {"min_bus_V", m.min_bus_V},
            {"chopper_energy_J", m.chopper_energy_J},
            {"events", supply_events}}},
          {"final_state", m.final_state},
          {"contact_error_mm", opt(m.contact_error_mm)},
          {"sim_steps", m.sim_steps},
          {"wall_time_s", m.wall_time_s}};
}

}  // namespace emb::testbench
