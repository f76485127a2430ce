#include "emb/node/force_schedule.hpp"

#include <algorithm>
#include <cmath>

#include "emb/node/node_params.hpp"

namespace emb::node {

namespace {
bool posFinite(Real v) { return std::isfinite(v) && v > R(0.0); }

// dF/ds of eq. 10 at deformation s (N/mm).
Real padSlope_N_per_mm(const ActuatorNameplate& n, Real s_mm) {
  return (R(3.0) * n.pad_a1_N_per_mm3 * s_mm + R(2.0) * n.pad_a2_N_per_mm2) * s_mm + n.pad_a3_N_per_mm;
}

Real nameplateStiffness_N_per_rad(const ActuatorNameplate& n, Real force_N) {
  return padSlope_N_per_mm(n, n.padDeformationAt_mm(force_N)) * n.travel_per_rad_mm;
}
}  // namespace

controller::Diagnostic ForceScheduleParams::validate(Real force_range_N) const {
  if (!(std::isfinite(reference_force_N) && reference_force_N > R(0.0) && reference_force_N <= force_range_N))
    return "force_schedule.reference_force_N: must be in (0, force_range_N]";
  return {};
}

controller::Diagnostic deriveForceSchedule(const ActuatorNameplate& n, ForceScheduleParams& s) {
  if (auto e = s.validate(n.force_range_N); !e.empty()) return e;
  s.nominal_step_N = n.force_range_N / static_cast<Real>(ForceScheduleParams::kNominalPoints - 1);
  for (int k = 0; k < ForceScheduleParams::kNominalPoints; ++k)
    s.nominal_stiffness_N_per_rad[static_cast<std::size_t>(k)] =
        nameplateStiffness_N_per_rad(n, s.nominal_step_N * static_cast<Real>(k));
  s.reference_stiffness_N_per_rad = nameplateStiffness_N_per_rad(n, s.reference_force_N);
  if (!posFinite(s.reference_stiffness_N_per_rad))
    return "force_schedule.reference_force_N: the nameplate's pad curve gives no stiffness there";
  return {};
}

Real nominalStiffness_N_per_rad(const ForceScheduleParams& s, Real force_N) {
  constexpr int kLast = ForceScheduleParams::kNominalPoints - 1;
  if (!(s.nominal_step_N > R(0.0))) return std::numeric_limits<Real>::quiet_NaN();
  const Real x = std::clamp(force_N / s.nominal_step_N, R(0.0), static_cast<Real>(kLast));
  const int k = std::min(static_cast<int>(x), kLast - 1);
  const Real frac = x - static_cast<Real>(k);
  const auto i = static_cast<std::size_t>(k);
  return s.nominal_stiffness_N_per_rad[i] +
         frac * (s.nominal_stiffness_N_per_rad[i + 1] - s.nominal_stiffness_N_per_rad[i]);
}

Real learnedStiffness_N_per_rad(const ForceScheduleParams& s, const supervisor::ForceCurve& c, Real force_N) {
  using supervisor::ForceCurve;
  if (!c.valid || !(c.level_step_N > R(0.0))) return std::numeric_limits<Real>::quiet_NaN();
  const auto slope = [&](int j) {
    const auto i = static_cast<std::size_t>(j);
    const Real span = c.angle_rad[i + 1] - c.angle_rad[i];
    return span > R(0.0) ? c.level_step_N / span : std::numeric_limits<Real>::quiet_NaN();
  };
  // Segment j's slope belongs to its midpoint (j + 0.5) level_step_N.
  const Real x = force_N / c.level_step_N - R(0.5);
  constexpr int kLastSegment = ForceCurve::kLevels - 1;
  if (x <= R(0.0)) return slope(0);
  if (x < static_cast<Real>(kLastSegment)) {
    const int j = static_cast<int>(x);
    const Real frac = x - static_cast<Real>(j);
    return slope(j) + frac * (slope(j + 1) - slope(j));
  }
  const Real f_last = (kLastSegment + R(0.5)) * c.level_step_N;
  return slope(kLastSegment) * nominalStiffness_N_per_rad(s, force_N) / nominalStiffness_N_per_rad(s, f_last);
}

Real stiffnessRatio(const ForceScheduleParams& s, const supervisor::ForceCurve& curve, Real force_N) {
  if (!s.enabled || !std::isfinite(force_N) || !posFinite(s.reference_stiffness_N_per_rad)) return R(1.0);
  const Real k = learnedStiffness_N_per_rad(s, curve, std::max(force_N, R(0.0)));
  const Real r = k / s.reference_stiffness_N_per_rad;
  return std::isfinite(r) && r > R(0.0) ? r : R(1.0);
}

}  // namespace emb::node
