// Diagnostic::appendNumber: the node's own %g (issue 17: newlib's printf reaches malloc and, in
// newlib-nano, prints no floating point), checked against the host C library's snprintf.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "emb/controller/diagnostic.hpp"

using emb::controller::Diagnostic;

namespace {

std::string viaPrintf(double v, int sig) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", sig, v);
  return buf;
}

std::string viaDiagnostic(double v, int sig) { return Diagnostic().appendNumber(v, sig).c_str(); }

}  // namespace

TEST_CASE("Diagnostic::appendNumber prints what %g prints", "[diagnostic]") {
  const double fixed[] = {0.0,
                          1.0,
                          -1.0,
                          0.1,
                          0.001,
                          1e-4,
                          9.9999e-5,
                          0.00123456,
                          9.995,
                          9.9949999,
                          99.95,
                          999.5,
                          1000.0,
                          123456.0,
                          1234567.0,
                          4294967295.0,
                          1e15,
                          1e-300,
                          1e300,
                          2.4e-5,
                          0.5,
                          1.5,
                          2.5,
                          1e-3 / 3.0,
                          1.0 / 3,
                          2.0 / 3,
                          65535.0,
                          1e5 + 0.5,
                          6.02e23,
                          0.000099996,
                          1e-10,
                          std::numeric_limits<double>::max(),
                          std::numeric_limits<double>::min(),
                          std::numeric_limits<double>::denorm_min(),
                          3e-310};
  for (const int sig : {1, 3, 6, 9}) {
    for (const double v : fixed) {
      INFO("value " << viaPrintf(v, 17) << " at " << sig << " digits");
      CHECK(viaDiagnostic(v, sig) == viaPrintf(v, sig));
      CHECK(viaDiagnostic(-v, sig) == viaPrintf(-v, sig));
    }
  }
  // A deterministic sweep over 60 decades of mantissas (xorshift: no library randomness).
  std::uint64_t x = 88172645463325252ULL;
  int mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    x ^= x << 13U;
    x ^= x >> 7U;
    x ^= x << 17U;
    const double mantissa = 1.0 + static_cast<double>(x % 1000000007ULL) / 1000000007.0 * 9.0;
    const double v = mantissa * std::pow(10.0, static_cast<int>(x % 61ULL) - 30);
    const int sig = static_cast<int>(x % 9ULL) + 1;  // the digits it matches printf to (diagnostic.hpp)
    if (viaDiagnostic(v, sig) != viaPrintf(v, sig)) {
      ++mismatches;
      UNSCOPED_INFO(viaPrintf(v, 17) << " at " << sig << ": " << viaDiagnostic(v, sig) << " vs " << viaPrintf(v, sig));
    }
  }
  CHECK(mismatches == 0);
  // Whole numbers (cycle counts, rates) at 15 digits: what timings.cpp prints.
  for (const double v : {0.0, 7.0, 1000.0, 10000.0, 65535.0, 4294967295.0, 1e14 + 1.0, 999999999999999.0})
    CHECK(viaDiagnostic(v, 15) == viaPrintf(v, 15));
  CHECK(viaDiagnostic(std::numeric_limits<double>::quiet_NaN(), 6) == "nan");
  CHECK(viaDiagnostic(std::numeric_limits<double>::infinity(), 6) == "inf");
  CHECK(viaDiagnostic(-std::numeric_limits<double>::infinity(), 6) == "-inf");
}
