#pragma once
// CLI11 validators shared by emb-bench and emb-node (header only: the params library itself does
// not link CLI11).
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <string>

namespace emb::params {

// A seed is a decimal integer in 0..2^64-1. CLI11's own conversion took "-1" as 2^64-1 and let
// 2^64 wrap (issue 12 item 9).
inline CLI::Validator seedValidator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::uint64_t v = 0;
        const char* end = s.data() + s.size();
        const auto r = std::from_chars(s.data(), end, v);
        if (s.empty() || r.ec != std::errc{} || r.ptr != end) return "must be an integer in 0..18446744073709551615";
        return {};
      },
      "UINT64");
}

}  // namespace emb::params
