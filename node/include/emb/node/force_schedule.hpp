#pragma once
// The stiffness ratio r = k(F) / k_ref that schedules the force law's gains
// (controller/force_schedule.hpp has the control law and its derivation; this is where r comes from).
//
// k(F) = dF/dtheta at the measured (tared) force, read off the curve the node learned at calibration
// (eq. 18, ForceCurve: 32 levels up to calibration_force_N): the slopes of its segments, linearly
// interpolated between the segments' midpoints. Above the learned range the curve's last slope is
// carried on with the shape of the nameplate's pad curve (eq. 10): k(F) = k_last k_nom(F) / k_nom(F_last).
// k_ref is the nameplate curve's stiffness at reference_force_N: the force at which the family's
// base gains K0 act unchanged. Because k(F) is learned and k_ref is not, a plant 30 % stiffer than
// its nameplate gets gains 30 % lower at every force, which is what keeps its loop gain the same.
#include <array>
#include <limits>

#include "emb/controller/diagnostic.hpp"
#include "emb/controller/real.hpp"
#include "emb/supervisor/contact_calibration.hpp"

namespace emb::node {

struct ActuatorNameplate;

struct ForceScheduleParams {
  // false: the paper's fixed-gain laws (r = 1 always), kept so that they stay reproducible.
  bool enabled = true;
  // K0 (every family's base gains) are the gains at this force; 15 kN is the paper's step15k
  // (section 4 (1)), where the force PID of calibrated.json was tuned.
  Real reference_force_N = R(15000.0);
  // Derived by deriveNodeParams from the nameplate (do not set): k_ref, and k_nom at
  // kNominalPoints forces evenly spaced over [0, force_range_N], both in N per rad of motor angle.
  static constexpr int kNominalPoints = 33;
  Real reference_stiffness_N_per_rad = std::numeric_limits<Real>::quiet_NaN();
  std::array<Real, kNominalPoints> nominal_stiffness_N_per_rad{};
  Real nominal_step_N = R(0.0);
  [[nodiscard]] controller::Diagnostic validate(Real force_range_N) const;
};

// The derived part of `s` from the nameplate (pad curve and transmission). Empty on success.
[[nodiscard]] controller::Diagnostic deriveForceSchedule(const ActuatorNameplate& n, ForceScheduleParams& s);

// The nameplate's stiffness at force_N, interpolated in the derived table (N/rad).
[[nodiscard]] Real nominalStiffness_N_per_rad(const ForceScheduleParams& s, Real force_N);

// k(F) from the learned curve (N/rad); NaN when the curve is not valid.
[[nodiscard]] Real learnedStiffness_N_per_rad(const ForceScheduleParams& s, const supervisor::ForceCurve& curve,
                                              Real force_N);

// r = k(F) / k_ref; 1 when the schedule is off, the curve not learned or the force not finite.
[[nodiscard]] Real stiffnessRatio(const ForceScheduleParams& s, const supervisor::ForceCurve& curve, Real force_N);

}  // namespace emb::node
