#include "emb/vehicle/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace emb::vehicle {

namespace {

constexpr int kN = 2 + kWheels + 4;  // x, v, omega[4], the ledger's four integrals
using Vec = std::array<double, kN>;

Vec axpy(const Vec& x, double a, const Vec& y) {
  Vec r{};
  for (int i = 0; i < kN; ++i)
    r[static_cast<std::size_t>(i)] = x[static_cast<std::size_t>(i)] + a * y[static_cast<std::size_t>(i)];
  return r;
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

const char* VehicleParams::validate() const {
  for (const LoadCase* l : {&empty, &laden}) {
    if (!positive(l->mass_kg)) return "vehicle load case mass_kg: must be finite and > 0";
    if (!(positive(l->cg_to_front_axle_m) && l->cg_to_front_axle_m < wheelbase_m))
      return "vehicle load case cg_to_front_axle_m: must be in (0, wheelbase_m)";
    if (!positive(l->cg_height_m)) return "vehicle load case cg_height_m: must be finite and > 0";
  }
  if (!positive(wheelbase_m)) return "vehicle.wheelbase_m: must be finite and > 0";
  if (!positive(wheel_radius_m)) return "vehicle.wheel_radius_m: must be finite and > 0";
  if (!positive(wheel_inertia_kg_m2)) return "vehicle.wheel_inertia_kg_m2: must be finite and > 0";
  if (!(std::isfinite(rolling_resistance) && rolling_resistance >= 0.0 && rolling_resistance < 0.2))
    return "vehicle.rolling_resistance: must be in [0, 0.2)";
  if (!(std::isfinite(drag_area_m2) && drag_area_m2 >= 0.0)) return "vehicle.drag_area_m2: must be finite and >= 0";
  if (!(std::isfinite(air_density_kg_m3) && air_density_kg_m3 >= 0.0))
    return "vehicle.air_density_kg_m3: must be finite and >= 0";
  if (!positive(slip_min_speed_m_s)) return "vehicle.slip_min_speed_m_s: must be finite and > 0";
  if (!positive(brake_lock_speed_rad_s)) return "vehicle.brake_lock_speed_rad_s: must be finite and > 0";
  if (substeps < 1 || substeps > 64) return "vehicle.substeps: must be in 1..64";
  // RK4 is stable for lambda h < 2.78 on a real pole; 1.0 keeps the locked wheel well damped.
  if (!(positive(max_brake_capacity_N_m) &&
        max_brake_capacity_N_m / (brake_lock_speed_rad_s * wheel_inertia_kg_m2) * (1e-4 / substeps) <= 1.0))
    return "vehicle.max_brake_capacity_N_m: too stiff a locked wheel for the substeps at a 100 us tick "
           "(capacity / (brake_lock_speed_rad_s x wheel_inertia_kg_m2) x 1e-4 / substeps must be <= 1)";
  return "";
}

VehicleModel::VehicleModel(const VehicleParams& params, const LoadCase& load, const Surface& surface)
    : p_(params), load_(load), surface_(surface) {}

VehicleState VehicleModel::initialState(double speed_m_s) const {
  VehicleState s;
  s.v_m_s = speed_m_s;
  s.omega_rad_s.fill(speed_m_s / p_.wheel_radius_m);
  return s;
}

std::array<double, kWheels> VehicleModel::normalLoads_N(double decel_m_s2, double grade) const {
  const double c = 1.0 / std::sqrt(1.0 + grade * grade);
  const double sn = grade * c;
  const double m = load_.mass_kg;
  const double l = p_.wheelbase_m;
  const double lf = load_.cg_to_front_axle_m;
  // Static share by the centre of gravity; the transfer to the front of the slope's and the braking's
  // forces acting at its height (both point forward in the vehicle's frame when going down and braking).
  const double transfer = m * (kGravity_m_s2 * sn + decel_m_s2) * load_.cg_height_m / l;
  const double front = std::clamp(m * kGravity_m_s2 * c * (l - lf) / l + transfer, 0.0, m * kGravity_m_s2 * c);
  const double rear = m * kGravity_m_s2 * c - front;
  return {0.5 * front, 0.5 * front, 0.5 * rear, 0.5 * rear};
}

std::array<WheelOutputs, kWheels> VehicleModel::wheels(const VehicleState& s, const VehicleInput& in) const {
  const auto n = normalLoads_N(-s.accel_m_s2, in.grade);
  const double v_den = std::max(std::abs(s.v_m_s), p_.slip_min_speed_m_s);
  std::array<WheelOutputs, kWheels> w{};
  for (std::size_t i = 0; i < kWheels; ++i) {
    w[i].normal_N = n[i];
    w[i].slip = (s.v_m_s - s.omega_rad_s[i] * p_.wheel_radius_m) / v_den;
    w[i].tyre_force_N = surface_.mu(w[i].slip) * n[i];
    // Coulomb friction of the disc, regularised: tanh reaches the capacity within a fraction of a
    // rad/s, so a wheel whose tyre pulls less than the capacity stays (nearly) still: locked.
    const double cap = std::isfinite(in.brake_capacity_N_m[i])
                           ? std::clamp(in.brake_capacity_N_m[i], 0.0, p_.max_brake_capacity_N_m)
                           : 0.0;
    // A stuck wheel: static friction balances the tyre's torque exactly (within the capacity: step()
    // releases the wheel when the tyre pulls more).
    w[i].brake_torque_N_m = s.stuck[i] ? std::clamp(w[i].tyre_force_N * p_.wheel_radius_m, -cap, cap)
                                       : cap * std::tanh(s.omega_rad_s[i] / p_.brake_lock_speed_rad_s);
  }
  return w;
}

// A wheel sticks below this many lock speeds (tanh(4) = 0.9993: the regularised friction would creep
// there, at ls atanh(T / capacity), never reaching 0 while the tyre pulls close to the capacity).
constexpr double kStickLockSpeeds = 4.0;

struct VehicleModel::Derivative {
  Vec d{};
};

VehicleModel::Derivative VehicleModel::derivative(const VehicleState& s, const VehicleInput& in) const {
  const auto w = wheels(s, in);
  const double c = 1.0 / std::sqrt(1.0 + in.grade * in.grade);
  const double sn = in.grade * c;
  const double m = load_.mass_kg;
  const double v = s.v_m_s;
  Derivative out;
  double tyre_sum = 0.0;
  for (std::size_t i = 0; i < kWheels; ++i) {
    tyre_sum += w[i].tyre_force_N;
    out.d[2 + i] =
        s.stuck[i] ? 0.0 : (w[i].tyre_force_N * p_.wheel_radius_m - w[i].brake_torque_N_m) / p_.wheel_inertia_kg_m2;
    out.d[6] += w[i].brake_torque_N_m * s.omega_rad_s[i];
    out.d[7] += w[i].tyre_force_N * (v - s.omega_rad_s[i] * p_.wheel_radius_m);
  }
  // Rolling resistance against the motion, its sign smoothed over 1 cm/s.
  const double rolling = p_.rolling_resistance * m * kGravity_m_s2 * c * v / std::sqrt(v * v + 1e-4);
  const double air = 0.5 * p_.air_density_kg_m3 * p_.drag_area_m2 * v * std::abs(v);
  out.d[0] = v;
  out.d[1] = (m * kGravity_m_s2 * sn - tyre_sum - rolling - air) / m;
  out.d[8] = rolling * v;
  out.d[9] = air * v;
  return out;
}

VehicleState VehicleModel::step(const VehicleState& s, const VehicleInput& in, double dt_s) const {
  const int n = p_.substeps;
  const double h = dt_s / static_cast<double>(n);
  const auto pack = [](const VehicleState& st) {
    Vec x{st.x_m,
          st.v_m_s,
          st.omega_rad_s[0],
          st.omega_rad_s[1],
          st.omega_rad_s[2],
          st.omega_rad_s[3],
          st.losses.brake_J,
          st.losses.tyre_slip_J,
          st.losses.rolling_J,
          st.losses.air_J};
    return x;
  };
  VehicleState cur = s;
  const auto eval = [&](const Vec& x) {
    VehicleState st = cur;  // the load transfer's acceleration is the substep's start value
    st.x_m = x[0];
    st.v_m_s = x[1];
    for (std::size_t i = 0; i < kWheels; ++i) st.omega_rad_s[i] = x[2 + i];
    return derivative(st, in).d;
  };
  for (int k = 0; k < n; ++k) {
    const Vec x = pack(cur);
    const Vec k1 = eval(x);
    const Vec k2 = eval(axpy(x, 0.5 * h, k1));
    const Vec k3 = eval(axpy(x, 0.5 * h, k2));
    const Vec k4 = eval(axpy(x, h, k3));
    Vec next{};
    for (std::size_t i = 0; i < kN; ++i) next[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    cur.accel_m_s2 = (next[1] - x[1]) / h;
    cur.x_m = next[0];
    cur.v_m_s = next[1];
    for (std::size_t i = 0; i < kWheels; ++i) cur.omega_rad_s[i] = next[2 + i];
    cur.losses = {next[6], next[7], next[8], next[9]};
    // Static friction: a wheel slower than the lock speed whose tyre pulls less than the capacity
    // sticks (its last 1/2 I omega^2 goes into the disc's work, so the ledger stays exact); a stuck
    // wheel whose tyre pulls more than the capacity slips again.
    const auto w = wheels(cur, in);
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double cap = std::isfinite(in.brake_capacity_N_m[i])
                             ? std::clamp(in.brake_capacity_N_m[i], 0.0, p_.max_brake_capacity_N_m)
                             : 0.0;
      const bool holds = std::abs(w[i].tyre_force_N * p_.wheel_radius_m) < cap;
      if (cur.stuck[i] && !holds) {
        cur.stuck[i] = false;
      } else if (!cur.stuck[i] && holds &&
                 std::abs(cur.omega_rad_s[i]) < kStickLockSpeeds * p_.brake_lock_speed_rad_s) {
        cur.losses.brake_J += 0.5 * p_.wheel_inertia_kg_m2 * cur.omega_rad_s[i] * cur.omega_rad_s[i];
        cur.omega_rad_s[i] = 0.0;
        cur.stuck[i] = true;
      }
    }
  }
  return cur;
}

double VehicleModel::kineticEnergy_J(const VehicleState& s) const {
  double e = 0.5 * load_.mass_kg * s.v_m_s * s.v_m_s;
  for (const double w : s.omega_rad_s) e += 0.5 * p_.wheel_inertia_kg_m2 * w * w;
  return e;
}

double VehicleModel::potentialEnergy_J(const VehicleState& s, double grade) const {
  return -load_.mass_kg * kGravity_m_s2 * grade / std::sqrt(1.0 + grade * grade) * s.x_m;
}

}  // namespace emb::vehicle
