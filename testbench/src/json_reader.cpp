#include "emb/testbench/json_reader.hpp"

#include <cmath>
#include <fstream>

#include "emb/testbench/node_params.hpp"

namespace emb::testbench {

ObjectReader::ObjectReader(const nlohmann::json& j, std::string where)
    : j_(j), where_(std::move(where)) {
  if (!j_.is_object()) throw InputError(where_ + ": must be a JSON object");
}

std::string ObjectReader::path(const char* key) const {
  return where_.empty() ? std::string(key) : where_ + "." + key;
}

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

nlohmann::json readJsonFile(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open " + what);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": malformed JSON: " + e.what());
  }
}

void ObjectReader::finish() const {
  for (const auto& [key, value] : j_.items()) {
    if (seen_.count(key) == 0) throw InputError(path(key.c_str()) + ": unknown field");
  }
}

}  // namespace emb::testbench
