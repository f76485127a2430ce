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

TEST_CASE("Force gain and drift faults: limits named, accepted at their bounds, round-trip", "[scenario]") {
  const auto with = [](const std::string& fault) {
    return R"({"duration_s": 2, "segments": [{"t_s": 0, "type": "hold", "force_N": 10000}], "faults": [)" + fault +
           "]}";
  };
  CHECK(errorOf(with(R"({"type": "force_gain", "t_s": 1})")) == "s.faults[0].scale: missing");
  for (const char* bad : {"0.49", "2.01", "1", "-1"})
    CHECK(errorOf(with(std::string(R"({"type": "force_gain", "t_s": 1, "scale": )") + bad + "}")) ==
          "s.faults[0].scale: must be in [0.5, 2] and not 1 for force_gain");
  CHECK(errorOf(with(R"({"type": "force_drift", "t_s": 1})")) == "s.faults[0].rate_N_per_s: missing");
  for (const char* bad : {"0", "60001", "-60001"})
    CHECK(errorOf(with(std::string(R"({"type": "force_drift", "t_s": 1, "rate_N_per_s": )") + bad + "}")) ==
          "s.faults[0].rate_N_per_s: must be non-zero and within +/-60 kN/s");
  CHECK(errorOf(with(R"({"type": "force_drift", "t_s": 1, "rate_N_per_s": 100, "scale": 2})")) ==
        "s.faults[0].scale: unknown field");
  for (const char* ok :
       {R"({"type": "force_gain", "t_s": 1, "scale": 0.5})", R"({"type": "force_gain", "t_s": 1, "scale": 2})",
        R"({"type": "force_drift", "t_s": 1, "rate_N_per_s": 60000})",
        R"({"type": "force_drift", "t_s": 1, "rate_N_per_s": -60000})"}) {
    INFO(ok);
    const Scenario s = scenarioFromJson(json::parse(with(ok)), "s");
    CHECK(toJson(scenarioFromJson(toJson(s), "s")) == toJson(s));
  }
  // The drift is an offset growing from the onset; the gain multiplies the reading.
  const Scenario d =
      scenarioFromJson(json::parse(with(R"({"type": "force_drift", "t_s": 1, "rate_N_per_s": -500})")), "s");
  CHECK(d.faultsAt(0.5).sensors.force_offset_N == 0.0);
  CHECK(d.faultsAt(1.5).sensors.force_offset_N == Approx(-250.0));
  const Scenario g = scenarioFromJson(json::parse(with(R"({"type": "force_gain", "t_s": 1, "scale": 0.9})")), "s");
  CHECK(g.faultsAt(0.5).sensors.force_gain == 1.0);
  CHECK(g.faultsAt(1.5).sensors.force_gain == 0.9);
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
