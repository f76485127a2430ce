// Scenario files: reject (InputError) or accept, never crash; an accepted scenario round-trips
// through its JSON form to the same scenario.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "emb/testbench/params.hpp"
#include "emb/testbench/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  emb::testbench::Scenario s;
  try {
    s = emb::testbench::scenarioFromJson(j, "fuzz");
  } catch (const emb::testbench::InputError&) {
    return 0;  // a clear refusal is the right answer to bad input
  }
  const nlohmann::json once = emb::testbench::toJson(s);
  const emb::testbench::Scenario again = emb::testbench::scenarioFromJson(once, "round trip");  // must not throw
  if (emb::testbench::toJson(again) != once) std::abort();
  // The accepted scenario can be evaluated anywhere in time without NaN in the reference.
  for (double t : {0.0, s.duration_s * 0.5, s.duration_s}) {
    const double r = s.referenceAt(t);
    if (!(r >= 0.0 && r <= emb::testbench::kMaxCommandForce_N)) std::abort();
  }
  return 0;
}
