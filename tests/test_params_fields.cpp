// The parameter reference's ranges hold: for every field the reference documents with a numeric
// bound (docs/parameters.md, declared once in params/src/fields.hpp), a value just outside that bound
// is refused by the loader, naming the field. So the documented range and the enforced rule cannot
// drift apart (issue 13 item 2). Bounds given by another field ("< position_max_rad") are rules that
// join fields; validate() holds them and tests/test_*_rejects.cpp test them.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

#include "emb/testbench/params.hpp"

namespace {

struct Bound {
  double value;
  bool inclusive;
};
struct Interval {
  std::optional<Bound> lo, hi;
};

std::optional<double> number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) return std::nullopt;
  while (*end == ' ') ++end;
  if (*end != '\0') return std::nullopt;
  return v;
}

// "> 0", ">= 0 (note)", "(0, 1]", "[0, 0.01)", "1..50", "(0, 60000], more": the leading interval.
Interval parse(const std::string& range) {
  Interval r;
  if (range.rfind(">= ", 0) == 0 || range.rfind("> ", 0) == 0) {
    const bool incl = range[1] == '=';
    const std::string rest = range.substr(incl ? 3 : 2);
    const auto v = number(rest.substr(0, rest.find_first_of(" ,(")));
    if (v) r.lo = Bound{*v, incl};
    return r;
  }
  if (const auto dots = range.find(".."); dots != std::string::npos && range[0] != '(' && range[0] != '[') {
    const auto lo = number(range.substr(0, dots));
    const auto hi = number(range.substr(dots + 2, range.find_first_of(" ,", dots) - dots - 2));
    if (lo) r.lo = Bound{*lo, true};
    if (hi) r.hi = Bound{*hi, true};
    return r;
  }
  if (range[0] == '(' || range[0] == '[') {
    const auto comma = range.find(',');
    const auto close = range.find_first_of(")]");
    if (comma == std::string::npos || close == std::string::npos || close < comma) return r;
    if (const auto lo = number(range.substr(1, comma - 1))) r.lo = Bound{*lo, range[0] == '['};
    if (const auto hi = number(range.substr(comma + 2, close - comma - 2))) r.hi = Bound{*hi, range[close] == ']'};
  }
  return r;
}

nlohmann::json at(const std::string& key, const nlohmann::json& v) {
  const auto dot = key.find('.');
  if (dot == std::string::npos) return {{key, v}};
  return {{key.substr(0, dot), at(key.substr(dot + 1), v)}};
}

}  // namespace

TEST_CASE("Every documented parameter range is enforced: just outside it is refused, naming the field",
          "[params][CTL-003][TOOL-001]") {
  const auto base = emb::testbench::loadNamedParams("calibrated");
  int bounds = 0;
  for (const auto& f : emb::params::parameterFields()) {
    const Interval r = parse(f.range);
    const std::string field = f.key.substr(f.key.rfind('.') + 1);
    const auto outside = [&](const Bound& b, double dir) {
      const double step = f.integer ? 1.0 : std::max(std::abs(b.value) * 1e-6, 1e-9);
      return b.inclusive ? b.value + dir * step : b.value;
    };
    for (const auto& [bound, dir] : {std::pair{r.lo, -1.0}, std::pair{r.hi, 1.0}}) {
      if (!bound) continue;
      ++bounds;
      const double v = outside(*bound, dir);
      const nlohmann::json value = f.integer ? nlohmann::json(static_cast<long long>(v)) : nlohmann::json(v);
      INFO(f.key << " = " << value.dump() << " (documented " << f.range << ")");
      auto p = base;
      try {
        emb::testbench::applyOverrides(p, at(f.key, value), "t");
        FAIL("accepted");
      } catch (const emb::testbench::InputError& e) {
        INFO(e.what());
        CHECK(std::string(e.what()).find(field) != std::string::npos);
      }
    }
  }
  CHECK(bounds > 100);  // the reference documents numeric bounds for most fields
}
