#include "emb/params/json_reader.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <vector>

#include "emb/params/brake_params.hpp"

namespace emb::params {

std::string escapeControl(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  static const char* const kHex = "0123456789ABCDEF";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n')
      out += "\\n";
    else if (ch == '\r')
      out += "\\r";
    else if (ch == '\t')
      out += "\\t";
    else if (u < 0x20U || u == 0x7FU) {
      out += "\\x";
      out += kHex[u >> 4U];
      out += kHex[u & 0xFU];
    } else {
      out += ch;
    }
  }
  return out;
}

ObjectReader::ObjectReader(const nlohmann::json& j, std::string where) : j_(j), where_(std::move(where)) {
  if (!j_.is_object()) throw InputError(where_ + ": must be a JSON object");
}

std::string ObjectReader::path(const char* key) const { return where_.empty() ? std::string(key) : where_ + "." + key; }

void ObjectReader::number(const char* key, double& out) {
  if (!j_.contains(key)) return;
  seen_.insert(key);
  const auto& v = j_.at(key);
  if (!v.is_number()) throw InputError(path(key) + ": must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(path(key) + ": must be finite");
  out = d;
}

void ObjectReader::integer(const char* key, int& out) {
  if (!j_.contains(key)) return;
  seen_.insert(key);
  const auto& v = j_.at(key);
  if (!v.is_number_integer()) throw InputError(path(key) + ": must be an integer");
  const auto i = v.get<long long>();
  if (i < -1000000000LL || i > 1000000000LL) throw InputError(path(key) + ": out of range");
  out = static_cast<int>(i);
}

void ObjectReader::boolean(const char* key, bool& out) {
  if (!j_.contains(key)) return;
  seen_.insert(key);
  if (!j_.at(key).is_boolean()) throw InputError(path(key) + ": must be true or false");
  out = j_.at(key).get<bool>();
}

void ObjectReader::text(const char* key, std::string& out) {
  if (!j_.contains(key)) return;
  seen_.insert(key);
  if (!j_.at(key).is_string()) throw InputError(path(key) + ": must be a string");
  out = j_.at(key).get<std::string>();
}

const nlohmann::json* ObjectReader::child(const char* key) {
  if (!j_.contains(key)) return nullptr;
  seen_.insert(key);
  return &j_.at(key);
}

nlohmann::json readJsonFile(const std::filesystem::path& path, const char* what, std::size_t max_bytes) {
  // A regular file of bounded size, read whole before parsing: a folder or a device is refused by
  // name, and a 200 MB file is refused before it costs gigabytes (issue 12 items 6 and 8).
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path.string() + ": cannot open " + what);
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path.string() + ": not a regular file (" + what + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open " + what);
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw InputError(path.string() + ": larger than " + std::to_string(max_bytes / 1024) + " KiB (" + what + ")");
  }
  if (in.bad()) throw InputError(path.string() + ": read error (" + what + ")");
  return parseJsonText(text, path.string());
}

nlohmann::json parseJsonText(const std::string& text, const std::string& where) {
  // Duplicate keys: nlohmann keeps the last silently; a parameter given twice is a mistake to name.
  // The callback sees every key with its depth; one key set per open object.
  std::vector<std::set<std::string>> open;
  std::string duplicate;
  const nlohmann::json::parser_callback_t cb = [&](int /*depth*/, nlohmann::json::parse_event_t ev,
                                                   nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (ev == E::object_start) open.emplace_back();
    if (ev == E::object_end && !open.empty()) open.pop_back();
    if (ev == E::key && !open.empty() && duplicate.empty() && parsed.is_string()) {
      if (!open.back().insert(parsed.get<std::string>()).second) duplicate = parsed.get<std::string>();
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, cb);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(where + ": malformed JSON: " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {  // 1e309 and the like
    throw InputError(where + ": a number out of range: " + e.what());
  }
  if (!duplicate.empty()) throw InputError(where + ": duplicate key '" + duplicate + "'");
  return j;
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : j_.items()) {
    if (seen_.count(key) == 0) throw InputError(path(key.c_str()) + ": unknown field");
  }
}

}  // namespace emb::params
