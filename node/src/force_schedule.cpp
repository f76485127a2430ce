#include "emb/node/force_schedule.hpp"

#include <algorithm>
#include <cmath>

#include "emb/node/node_params.hpp"

namespace emb::node {

namespace {
bool posFinite(double v) { return std::isfinite(v) && v > 0.0; }

// dF/ds of eq. 10 at deformation s (N/mm).
double padSlope_N_per_mm(const ActuatorNameplate& n, double s_mm) {
  return (3.0 * n.pad_a1_N_per_mm3 * s_mm + 2.0 * n.pad_a2_N_per_mm2) * s_mm + n.pad_a3_N_per_mm;
}

double nameplateStiffness_N_per_rad(const ActuatorNameplate& n, double force_N) {
  return padSlope_N_per_mm(n, n.padDeformationAt_mm(force_N)) * n.travel_per_rad_mm;
}
}  // namespace

controller::Diagnostic ForceScheduleParams::validate(double force_range_N) const {
  if (!(std::isfinite(reference_force_N) && reference_force_N > 0.0 && reference_force_N <= force_range_N))
    return "force_schedule.reference_force_N: must be in (0, force_range_N]";
  return {};
}

controller::Diagnostic deriveForceSchedule(const ActuatorNameplate& n, ForceScheduleParams& s) {
  if (auto e = s.validate(n.force_range_N); !e.empty()) return e;
  s.nominal_step_N = n.force_range_N / static_cast<double>(ForceScheduleParams::kNominalPoints - 1);
  for (int k = 0; k < ForceScheduleParams::kNominalPoints; ++k)
    s.nominal_stiffness_N_per_rad[static_cast<std::size_t>(k)] =
        nameplateStiffness_N_per_rad(n, s.nominal_step_N * static_cast<double>(k));
  s.reference_stiffness_N_per_rad = nameplateStiffness_N_per_rad(n, s.reference_force_N);
  if (!posFinite(s.reference_stiffness_N_per_rad))
    return "force_schedule.reference_force_N: the nameplate's pad curve gives no stiffness there";
  return {};
}

double nominalStiffness_N_per_rad(const ForceScheduleParams& s, double force_N) {
  constexpr int kLast = ForceScheduleParams::kNominalPoints - 1;
  if (!(s.nominal_step_N > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double x = std::clamp(force_N / s.nominal_step_N, 0.0, static_cast<double>(kLast));
  const int k = std::min(static_cast<int>(x), kLast - 1);
  const double frac = x - static_cast<double>(k);
  const auto i = static_cast<std::size_t>(k);
  return s.nominal_stiffness_N_per_rad[i] +
         frac * (s.nominal_stiffness_N_per_rad[i + 1] - s.nominal_stiffness_N_per_rad[i]);
}

double learnedStiffness_N_per_rad(const ForceScheduleParams& s, const supervisor::ForceCurve& c, double force_N) {
  using supervisor::ForceCurve;
  if (!c.valid || !(c.level_step_N > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const auto slope = [&](int j) {
    const auto i = static_cast<std::size_t>(j);
    const double span = c.angle_rad[i + 1] - c.angle_rad[i];
    return span > 0.0 ? c.level_step_N / span : std::numeric_limits<double>::quiet_NaN();
  };
  // Segment j's slope belongs to its midpoint (j + 0.5) level_step_N.
  const double x = force_N / c.level_step_N - 0.5;
  constexpr int kLastSegment = ForceCurve::kLevels - 1;
  if (x <= 0.0) return slope(0);
  if (x < static_cast<double>(kLastSegment)) {
    const int j = static_cast<int>(x);
    const double frac = x - static_cast<double>(j);
    return slope(j) + frac * (slope(j + 1) - slope(j));
  }
  const double f_last = (kLastSegment + 0.5) * c.level_step_N;
  return slope(kLastSegment) * nominalStiffness_N_per_rad(s, force_N) / nominalStiffness_N_per_rad(s, f_last);
}

double stiffnessRatio(const ForceScheduleParams& s, const supervisor::ForceCurve& curve, double force_N) {
  if (!s.enabled || !std::isfinite(force_N) || !posFinite(s.reference_stiffness_N_per_rad)) return 1.0;
  const double k = learnedStiffness_N_per_rad(s, curve, std::max(force_N, 0.0));
  const double r = k / s.reference_stiffness_N_per_rad;
  return std::isfinite(r) && r > 0.0 ? r : 1.0;
}

}  // namespace emb::node
