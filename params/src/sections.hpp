#pragma once
// Readers and writers of the parameter file's controller sections (force-law gains, Fuzzy-PID /
// VUF-PID, supervisor), split from brake_params.cpp; private to the params library. The derivation
// of the thresholds from the nameplate is the node's (node/src/node_params.cpp).
#include <nlohmann/json.hpp>
#include <string>

#include "emb/params/brake_params.hpp"

namespace emb::params::detail {

using nlohmann::json;

// The longest timeouts a file may set (node_params.hpp; an accepted file must also be writable and
// readable again, found by fuzz/fuzz_param_loader).
using node::ForcePidSet;
using node::FuzzyPidSet;
using node::kMaxCalibrationTimeout_s;
using node::kMaxMotionTimeout_s;

void readGains(const json& j, const std::string& where, controller::PidGains& g);
json gainsJson(const controller::PidGains& g);
void readFuzzySet(const json& j, const std::string& w, FuzzyPidSet& set, const ForcePidSet& pid);
json fuzzyJson(const controller::FuzzyPidParams& f);
void readSupervisor(const json& j, const std::string& w, BrakeParams& p);
json supervisorJson(const BrakeParams& p);

}  // namespace emb::params::detail
