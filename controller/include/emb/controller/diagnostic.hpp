#pragma once
// A parameter error message in a fixed buffer: what the portable components (controller/,
// supervisor/, node/) return from validate() instead of std::string, so that none of their objects
// references operator new (issue 13 item 1; the link check in cmake/NoHeapCheck.cmake). Empty means
// "valid". Longer text is cut at kCapacity characters, never overflows.
#include <cmath>
#include <cstddef>
#include <cstring>

namespace emb::controller {

class Diagnostic {
 public:
  static constexpr std::size_t kCapacity = 240;
  Diagnostic() = default;
  // Implicit from a literal, so that `return "cascade.x: must be > 0";` reads as before.
  Diagnostic(const char* text) { append(text); }  // NOLINT(google-explicit-constructor)

  Diagnostic& append(const char* text) {
    if (text == nullptr) return *this;
    while (*text != '\0' && len_ < kCapacity) buf_[len_++] = *text++;
    buf_[len_] = '\0';
    return *this;
  }
  Diagnostic& append(const Diagnostic& d) { return append(d.c_str()); }
  // A number with `significant` digits (1-15), as printf's %.{significant}g prints it: fixed
  // notation from 1e-4 to below 10^significant, scientific outside, trailing zeros dropped, ties to
  // even. The same digits as printf up to 9 significant digits, and for whole numbers below 2^53 at
  // any precision; beyond, the scaling's rounding may change the last digit. Written
  // here rather than with snprintf because newlib's printf reaches malloc and, in newlib-nano,
  // prints no floating point at all: the node's messages must read the same on the target
  // (issue 17). A unit test checks it against snprintf on the host.
  Diagnostic& appendNumber(double v, int significant = 6) {
    if (std::isnan(v)) return append("nan");
    if (std::signbit(v)) append("-");
    v = std::fabs(v);
    if (std::isinf(v)) return append("inf");
    if (v == 0.0) return append("0");
    const int sig = significant < 1 ? 1 : (significant > 15 ? 15 : significant);
    // The decimal exponent from the binary one (log10(2) = 0.30103), then corrected against 10^e.
    int e2 = 0;
    (void)std::frexp(v, &e2);
    int e = static_cast<int>(std::floor((e2 - 1) * 0.30102999566398120));
    if (v >= tenTo(e + 1)) ++e;
    if (v < tenTo(e)) --e;
    double m = scaledDigits(v, sig - 1 - e);
    const double top = tenTo(sig);
    if (m >= top) {  // rounding carried into a new digit (9.995 -> 10.0)
      m = std::nearbyint(m / 10.0);
      ++e;
    } else if (m < top / 10.0) {  // the exponent was one too high
      m = scaledDigits(v, sig - e);
      --e;
    }
    char digits[16] = {};
    auto whole = static_cast<unsigned long long>(m);
    for (int i = sig - 1; i >= 0; --i, whole /= 10ULL)
      digits[i] = static_cast<char>('0' + static_cast<int>(whole % 10ULL));
    int last = sig - 1;  // drop trailing zeros of the digits (%g does)
    while (last > 0 && digits[last] == '0') --last;
    char out[40] = {};
    std::size_t n = 0;
    if (e < -4 || e >= sig) {  // d.ddde+XX
      out[n++] = digits[0];
      if (last > 0) out[n++] = '.';
      for (int i = 1; i <= last; ++i) out[n++] = digits[i];
      out[n++] = 'e';
      out[n++] = e < 0 ? '-' : '+';
      const int ae = e < 0 ? -e : e;
      if (ae >= 100) out[n++] = static_cast<char>('0' + ae / 100);
      out[n++] = static_cast<char>('0' + (ae / 10) % 10);
      out[n++] = static_cast<char>('0' + ae % 10);
    } else if (e >= 0) {  // ddd.ddd
      for (int i = 0; i <= e; ++i) out[n++] = digits[i];
      if (last > e) out[n++] = '.';
      for (int i = e + 1; i <= last; ++i) out[n++] = digits[i];
    } else {  // 0.000ddd
      out[n++] = '0';
      out[n++] = '.';
      for (int i = -1; i > e; --i) out[n++] = '0';
      for (int i = 0; i <= last; ++i) out[n++] = digits[i];
    }
    return append(out);
  }
  [[nodiscard]] bool empty() const { return len_ == 0; }
  [[nodiscard]] std::size_t size() const { return len_; }
  [[nodiscard]] const char* c_str() const { return buf_; }
  static constexpr std::size_t kNotFound = static_cast<std::size_t>(-1);
  // Position of `text` in the message, or kNotFound (the tests check which field a message names).
  [[nodiscard]] std::size_t find(const char* text) const {
    const char* at = std::strstr(buf_, text);
    return at == nullptr ? kNotFound : static_cast<std::size_t>(at - buf_);
  }

  friend Diagnostic operator+(const char* prefix, const Diagnostic& d) {
    Diagnostic r(prefix);
    r.append(d);
    return r;
  }
  friend Diagnostic operator+(Diagnostic d, const char* suffix) {
    d.append(suffix);
    return d;
  }
  friend bool operator==(const Diagnostic& a, const char* b) { return std::strcmp(a.c_str(), b) == 0; }

 private:
  // 10^k for k >= 0 from a table of the exact powers (1e0-1e22), not pow(): on the target pow and
  // log10 were 4.8 KiB of flash for these messages alone (issue 17). Exact up to 1e22, then one
  // rounding per further factor of 1e22 (at most 15: k is below 330 here).
  static double powerOfTen(int k) {
    static constexpr double kExact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                          1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    double r = 1.0;
    for (int i = 0; i < 16 && k > 22; ++i, k -= 22) r *= 1e22;
    return r * kExact[k > 22 ? 22 : k];
  }
  static double tenTo(int k) {
    if (k < -300) return 1e-300 / powerOfTen(-k - 300);  // 1 / 10^-k would overflow to 0 first
    return k >= 0 ? powerOfTen(k) : 1.0 / powerOfTen(-k);
  }
  // v * 10^k rounded to a whole number (ties to even, as printf): a multiplication by an exact power
  // for k >= 0, a division by one for k < 0 (one rounding, where multiplying by an inexact 10^-k
  // would make two), in two factors where 10^|k| alone would overflow.
  static double scaledDigits(double v, int k) {
    if (k > 300) return std::nearbyint(v * 1e300 * powerOfTen(k - 300));
    if (k >= 0) return std::nearbyint(v * powerOfTen(k));
    if (k < -300) return std::nearbyint(v / 1e300 / powerOfTen(-k - 300));
    return std::nearbyint(v / powerOfTen(-k));
  }

  char buf_[kCapacity + 1] = {};
  std::size_t len_ = 0;
};

}  // namespace emb::controller
