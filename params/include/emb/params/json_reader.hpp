#pragma once
// Strict reading of one JSON object: typed fields, finite numbers, unknown keys refused, and every
// error naming the dotted path of the field.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace emb::params {

class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string where);
  void number(const char* key, double& out);
  void integer(const char* key, int& out);
  void boolean(const char* key, bool& out);
  void text(const char* key, std::string& out);
  [[nodiscard]] const nlohmann::json* child(const char* key);  // nullptr when absent
  [[nodiscard]] bool has(const char* key) const { return j_.contains(key); }
  [[nodiscard]] std::string path(const char* key) const;
  void finish() const;  // throws on any key that no reader asked for

 private:
  const nlohmann::json& j_;
  std::string where_;
  std::set<std::string> seen_;
};

// Scenario and parameter files are a few KiB; 4 MiB leaves room for long generated scenarios.
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{4} * 1024 * 1024;

// Parses a whole JSON file (a regular file of at most kMaxJsonFileBytes); throws InputError
// "path: cannot open <what>", "path: not a regular file", "path: malformed JSON: ...", "path: a
// number out of range" or "path: duplicate key 'k'".
// `max_bytes`: a larger cap for the bench's own results read back (campaign shards: ~60 KiB per plant).
[[nodiscard]] nlohmann::json readJsonFile(const std::filesystem::path& path, const char* what,
                                          std::size_t max_bytes = kMaxJsonFileBytes);
// The cap for a campaign shard file: about 4000 plants at ~60 KiB (more: use more shards).
inline constexpr std::size_t kMaxShardFileBytes = std::size_t{256} * 1024 * 1024;
// The same checks on text already in memory (the fuzzers, built-in scenarios); `where` names it.
[[nodiscard]] nlohmann::json parseJsonText(const std::string& text, const std::string& where);

}  // namespace emb::params
