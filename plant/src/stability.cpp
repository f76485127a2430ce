#include "emb/plant/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "emb/plant/plant.hpp"

namespace emb::plant {

namespace {

// The Jacobian of the plant's right-hand side by central differences, at state x with the pads
// deformed to force_N (the contact angle is placed so), zero voltage.
Eigen::Matrix4d jacobian(const PlantModel& model, const Eigen::Vector4d& x, double contact_angle_rad) {
  Eigen::Matrix4d J;
  for (int k = 0; k < 4; ++k) {
    const double step = 1e-6 * std::max(1.0, std::abs(x[k]));
    Eigen::Vector4d xp = x;
    Eigen::Vector4d xm = x;
    xp[k] += step;
    xm[k] -= step;
    J.col(k) = (model.derivative(xp, 0.0, 0.0, contact_angle_rad, false) -
                model.derivative(xm, 0.0, 0.0, contact_angle_rad, false)) /
               (2.0 * step);
  }
  return J;
}

template <class... A>
std::string format(const char* f, A... a) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}

}  // namespace

StiffnessReport plantStiffness(const PlantParams& params, double dt_s, double max_force_N) {
  StiffnessReport r;
  const double h = dt_s / static_cast<double>(std::max(1, params.substeps));
  const auto& m = params.motor;
  r.electrical_lambda_h = std::max(m.resistance_ohm / m.inductance_d_H, m.resistance_ohm / m.inductance_q_H) * h;
  const PlantModel model(params);
  const double travel_mm = params.transmission.travelPerRad_m() * 1000.0;
  for (const double force : {0.0, 0.5 * max_force_N, max_force_N}) {
    const double s_mm = params.pads.deformationAtForce_mm(force);
    const double theta = 100.0;  // any angle; the contact angle sets the deformation
    const double contact = theta - s_mm / travel_mm;
    for (const double omega : {0.0, 100.0, -100.0, 1000.0}) {
      const Eigen::Vector4d x(0.0, 0.0, omega, theta);
      const Eigen::Matrix4d J = jacobian(model, x, force > 0.0 ? contact : theta + 1.0);
      if (!J.allFinite()) {
        r.worst_lambda_h = std::numeric_limits<double>::infinity();
        r.force_N = force;
        r.omega_rad_s = omega;
        return r;
      }
      const Eigen::EigenSolver<Eigen::Matrix4d> es(J, false);
      const double rho = es.eigenvalues().cwiseAbs().maxCoeff() * h;
      if (!(rho <= r.worst_lambda_h)) {
        r.worst_lambda_h = rho;
        r.force_N = force;
        r.omega_rad_s = omega;
      }
    }
  }
  return r;
}

std::string validateStepStability(const PlantParams& params, double dt_s, double max_force_N) {
  const StiffnessReport r = plantStiffness(params, dt_s, max_force_N);
  const double h = dt_s / static_cast<double>(std::max(1, params.substeps));
  if (!(r.electrical_lambda_h <= kRk4StableLambdaH))
    return format(
        "plant.motor: the winding's time constant L/R = %.3g s is too short for the plant step %.3g s "
        "(RK4 needs R/L h <= %.1f; here %.3g): check resistance_ohm and inductance_*_H, or raise plant.substeps",
        std::min(params.motor.inductance_d_H, params.motor.inductance_q_H) / params.motor.resistance_ohm, h,
        kRk4StableLambdaH, r.electrical_lambda_h);
  if (!(r.worst_lambda_h <= kRk4StableLambdaH))
    return format(
        "plant: the actuator is too stiff for the plant step %.3g s (|lambda| h = %.3g at %.0f N and %.0f rad/s; "
        "RK4 needs <= %.1f): check motor.inertia_kg_m2, viscous_N_m_s_rad, torque_constant_N_m_A, the pad curve "
        "pads.a1..a3 and transmission.efficiency_blend_rad_s, or raise plant.substeps",
        h, r.worst_lambda_h, r.force_N, r.omega_rad_s, kRk4StableLambdaH);
  return {};
}

}  // namespace emb::plant
