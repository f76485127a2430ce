// Parameter files: reject (InputError) or accept, never crash; an accepted set round-trips
// through its JSON form, and the accepted set passes its own validation.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "emb/testbench/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  emb::testbench::BrakeParams p;
  try {
    emb::testbench::applyOverrides(p, j, "fuzz");
  } catch (const emb::testbench::InputError&) {
    return 0;
  }
  if (!p.validate().empty()) std::abort();  // accepted means valid
  const nlohmann::json once = emb::testbench::toJson(p);
  emb::testbench::BrakeParams q;
  emb::testbench::applyOverrides(q, once, "round trip");  // must not throw
  if (emb::testbench::toJson(q) != once) std::abort();
  return 0;
}
