#pragma once
// A parameter error message in a fixed buffer: what the portable components (controller/,
// supervisor/, node/) return from validate() instead of std::string, so that none of their objects
// references operator new (issue 13 item 1; the link check in cmake/NoHeapCheck.cmake). Empty means
// "valid". Longer text is cut at kCapacity characters, never overflows.
#include <cstddef>
#include <cstdio>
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
  // printf-style, for the few messages that echo a number (snprintf formats into the stack buffer).
  template <class... A>
  Diagnostic& appendf(const char* fmt, A... a) {
    char tmp[kCapacity + 1];
    const int n = std::snprintf(tmp, sizeof tmp, fmt, a...);  // NOLINT(cppcoreguidelines-pro-type-vararg)
    if (n > 0) append(tmp);
    return *this;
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
  char buf_[kCapacity + 1] = {};
  std::size_t len_ = 0;
};

}  // namespace emb::controller
