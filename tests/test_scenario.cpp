#include <catch2/catch.hpp>

#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

using namespace emb::testbench;
using nlohmann::json;

namespace {
std::string errorOf(const std::string& text) {
  try {
    (void)scenarioFromJson(json::parse(text), "s");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
std::string paramErrorOf(const std::string& text) {
  try {
    BrakeParams p;
    applyOverrides(p, json::parse(text), "p");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Every built-in scenario round-trips through its JSON form", "[scenario]") {
  for (const auto& name : builtinScenarioNames()) {
    const Scenario s = builtinScenario(name);
    const Scenario back = scenarioFromJson(toJson(s), name);
    CHECK(toJson(back) == toJson(s));
  }
}

TEST_CASE("Scenario errors name the field and the problem", "[scenario]") {
  CHECK(errorOf(R"({"segments": []})") == "s.duration_s: missing");
  CHECK(errorOf(R"({"duration_s": 1, "segments": []})") == "s.segments: must be a non-empty array");
  CHECK(errorOf(R"({"duration_s": 1, "segments": [{"t_s": -1, "type": "hold", "force_N": 1}]})") ==
        "s.segments[0].t_s: must be >= 0");
  CHECK(errorOf(R"({"duration_s": 1, "segments": [{"t_s": 0, "type": "hold", "force_N": 70000}]})") ==
        "s.segments[0].force_N: above the 60 kN maximum clamping force");
  CHECK(errorOf(R"({"duration_s": 1, "segments": [{"t_s": 0, "type": "hold", "force_N": -5}]})") ==
        "s.segments[0].force_N: must be >= 0 N");
  CHECK(errorOf(R"({"duration_s": 1, "segments": [{"t_s": 0, "type": "brake"}]})").find("unknown segment type") !=
        std::string::npos);
  CHECK(errorOf(R"({"duration_s": 1, "segmnts": []})") == "s.segments: missing");
  CHECK(errorOf(R"({"duration_s": 1, "color": 1, "segments": [{"t_s": 0, "type": "release"}]})") ==
        "s.color: unknown field");
  CHECK(errorOf(R"({"duration_s": "1", "segments": [{"t_s": 0, "type": "release"}]})") ==
        "s.duration_s: must be a number");
  CHECK(
      errorOf(R"({"duration_s": 1, "segments": [{"t_s": 0.5, "type": "release"}, {"t_s": 0.2, "type": "release"}]})") ==
      "s.segments[1].t_s: segments must be in time order");
  CHECK(errorOf(R"({"duration_s": 1, "segments": [{"t_s": 0, "type": "release"}],
                   "overrides": {"plant": {"motor": {"resistance_ohm": -2}}}})") ==
        "s.overrides: plant.motor.resistance_ohm: must be finite and > 0");
}

TEST_CASE("Parameter-file errors name the field", "[scenario][params]") {
  CHECK(paramErrorOf(R"({"plant": {"motor": {"inductance_d_H": 0}}})") ==
        "p: plant.motor.inductance_d_H: must be finite and > 0");
  CHECK(paramErrorOf(R"({"plant": {"motr": {}}})") == "p.plant.motr: unknown field");
  CHECK(paramErrorOf(R"({"cascade": {"current_limit_A": 1e9}})") == "p: cascade.current_limit_A: must be in (0, 1000]");
  CHECK(paramErrorOf(R"({"force_pid": {"multi": {"kp": "fast"}}})") == "p.force_pid.multi.kp: must be a number");
  CHECK(paramErrorOf(R"({"plant": {"substeps": 0}})") == "p: plant.substeps: must be in 1..64");
}

TEST_CASE("Named parameter sets load and a parameter file round-trips", "[params]") {
  for (const char* name : {"table5", "calibrated"}) {
    const BrakeParams p = loadNamedParams(name);
    CHECK(p.name == name);
    BrakeParams q;
    applyOverrides(q, toJson(p), "roundtrip");
    CHECK(toJson(q) == toJson(p));
  }
  CHECK_THROWS_AS(loadNamedParams("../etc/passwd"), InputError);
  CHECK_THROWS_AS(loadNamedParams("nosuchset"), InputError);
}

TEST_CASE("Reference of ramp, sine and release segments", "[scenario]") {
  const Scenario s = scenarioFromJson(json::parse(R"({"duration_s": 3, "segments": [
      {"t_s": 0, "type": "hold", "force_N": 1000},
      {"t_s": 1, "type": "ramp", "force_N": 3000, "ramp_s": 0.5},
      {"t_s": 2, "type": "sine", "amplitude_N": 1000, "frequency_hz": 1},
      {"t_s": 2.9, "type": "release"}]})"),
                                      "s");
  CHECK(s.referenceAt(0.5) == 1000.0);
  CHECK(s.referenceAt(1.25) == Approx(2000.0));
  CHECK(s.referenceAt(1.75) == Approx(3000.0));
  CHECK(s.referenceAt(2.25) == Approx(1000.0));
  CHECK_FALSE(s.requestAt(2.95).apply);
}
