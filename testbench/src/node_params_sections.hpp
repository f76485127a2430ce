#pragma once
// Readers, writers and derivations of the parameter file's controller sections (force-law gains,
// Fuzzy-PID / VUF-PID, supervisor), split from node_params.cpp; private to the test bench.
#include <string>

#include <nlohmann/json.hpp>

#include "emb/testbench/node_params.hpp"

namespace emb::testbench::params_detail {

using nlohmann::json;

// The longest timeouts a file may set or the derivation may produce (a slower screw is refused:
// an accepted file must also be writable and readable again, found by fuzz/fuzz_param_loader).
constexpr double kMaxCalibrationTimeout_s = 600.0;
constexpr double kMaxMotionTimeout_s = 60.0;

void readGains(const json& j, const std::string& where, controller::PidGains& g);
json gainsJson(const controller::PidGains& g);
void readFuzzySet(const json& j, const std::string& w, FuzzyPidSet& set, const ForcePidSet& pid);
json fuzzyJson(const controller::FuzzyPidParams& f);
void readSupervisor(const json& j, const std::string& w, NodeParams& p);
// The supervisor's thresholds that follow the node's nameplate (plant, sensors, cascade).
void deriveSupervisor(NodeParams& p);
json supervisorJson(const NodeParams& p);

}  // namespace emb::testbench::params_detail
