#pragma once
// The vehicle report (issue 20 item 5): the stop matrix (7 m/s and 20 mph, level and 1:7 down, empty
// and laden; EMB with each force law against the THB; every single failure at a front and a rear
// wheel; slip control on mud against no slip control and against locked wheels; a hold on the ramp),
// as vehicle.json and vehicle.md, with traces for the plots (testbench/report_vehicle.py).
#include <filesystem>
#include <nlohmann/json.hpp>

#include "emb/testbench/vehicle_stop.hpp"

namespace emb::testbench {

// MSHA 30 CFR 57.14101 Table M-1: the service brake's largest stopping distance from 20 mph for
// machines up to 36,000 lb (issue 20); the table's other rows are not in this repository.
inline constexpr double kMsha20MphSpeed_m_s = 8.9408;
inline constexpr double kMsha20MphDistance_m = 27.13;  // 89 ft
// The paper's claim: 0.18 s faster than the THB, so 1.26 m shorter at 7 m/s (section 5).
inline constexpr double kPaperGain_m = 1.26;

nlohmann::json stopJson(const StopResult& r, bool with_trace);
// The locked-wheel reference: every wheel locked from the demand (the largest disc torque), no nodes.
[[nodiscard]] StopResult lockedWheelStop(const VehicleBench& bench, const StopCase& c);

struct VehicleReportConfig {
  std::filesystem::path out;
  bool quick = false;  // 7 m/s laden only: the ctest smoke run
  bool plots = true;
};
// Runs the matrix, writes vehicle.json and vehicle.md under cfg.out (and the plots); returns the JSON.
nlohmann::json vehicleReport(const VehicleBench& bench, const VehicleReportConfig& cfg);

}  // namespace emb::testbench
