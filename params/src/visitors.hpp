#pragma once
// The three visitors of fields.hpp: read a JSON object strictly, write one, and list every field
// for docs/parameters.md. Private to the params library.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "emb/params/json_reader.hpp"
#include "fields.hpp"

namespace emb::params::detail {

class JsonReadVisitor {
 public:
  explicit JsonReadVisitor(ObjectReader& r) : r_(r) {}
  void number(const char* key, double& out, const Doc& /*doc*/, bool* present = nullptr) {
    if (present != nullptr && r_.has(key)) *present = true;
    r_.number(key, out);
  }
  void integer(const char* key, int& out, const Doc& /*doc*/) { r_.integer(key, out); }
  void boolean(const char* key, bool& out, const Doc& /*doc*/) { r_.boolean(key, out); }
  template <class F>
  void section(const char* key, F&& f, bool* present = nullptr) {
    const auto* child = r_.child(key);
    if (child == nullptr) return;
    if (present != nullptr) *present = true;
    ObjectReader sub(*child, r_.path(key));
    JsonReadVisitor v(sub);
    f(v);
    sub.finish();
  }
  void marker(const char* key, double& out, const Doc& /*doc*/) {
    if (r_.has(key)) r_.number(key, out);
  }
  // Times stay in seconds (SupervisorTimings); node::deriveNodeParams converts them at the base tick
  // in one place (timingsToCycles), where a value that does not fit its counter is refused.
  void seconds(const char* key, double& out, double max_s, const Doc& /*doc*/, double* marker) {
    if (!r_.has(key)) return;
    double v = 0.0;
    r_.number(key, v);
    if (!(std::isfinite(v) && v >= 0.0 && v <= max_s))
      throw InputError(r_.path(key) + ": must be in [0, " + fmt::format("{:g}", max_s) + "] s");
    out = v;
    if (marker != nullptr) *marker = v;
  }
  template <class F>
  void fuzzy(const char* key, controller::FuzzyPidParams& f, bool& set, const controller::PidGains& pid, F&& visit) {
    if (!r_.has(key)) return;
    if (!set) f = controller::paperTable4(pid);  // a structure first set here starts from Table 4
    section(key, visit);
    set = true;
  }

 private:
  ObjectReader& r_;
};

class JsonWriteVisitor {
 public:
  explicit JsonWriteVisitor(nlohmann::json& j) : j_(j) {}
  void number(const char* key, double& v, const Doc& /*doc*/, bool* /*present*/ = nullptr) { j_[key] = v; }
  void integer(const char* key, int& v, const Doc& /*doc*/) { j_[key] = v; }
  void boolean(const char* key, bool& v, const Doc& /*doc*/) { j_[key] = v; }
  template <class F>
  void section(const char* key, F&& f, bool* /*present*/ = nullptr) {
    nlohmann::json child = nlohmann::json::object();
    JsonWriteVisitor v(child);
    f(v);
    j_[key] = child;
  }
  void marker(const char* key, double& v, const Doc& /*doc*/) {
    if (!std::isnan(v)) j_[key] = v;  // derived unless set: written only when set
  }
  void seconds(const char* key, double& v, double /*max_s*/, const Doc& /*doc*/, double* /*marker*/) { j_[key] = v; }
  template <class F>
  void fuzzy(const char* key, controller::FuzzyPidParams& /*f*/, bool& /*set*/, const controller::PidGains& /*pid*/,
             F&& visit) {
    section(key, visit);
  }

 private:
  nlohmann::json& j_;
};

using DocRow = ParameterField;

class DocVisitor {
 public:
  DocVisitor(std::vector<DocRow>& rows, std::string prefix) : rows_(rows), prefix_(std::move(prefix)) {}
  void number(const char* key, double& v, const Doc& d, bool* /*present*/ = nullptr) {
    add(key, fmt::format("{:g}", v), d);
  }
  void integer(const char* key, int& v, const Doc& d) {
    add(key, std::to_string(v), d);
    rows_.back().integer = true;
  }
  void boolean(const char* key, bool& v, const Doc& d) { add(key, v ? "true" : "false", d); }
  template <class F>
  void section(const char* key, F&& f, bool* /*present*/ = nullptr) {
    DocVisitor v(rows_, path(key));
    f(v);
  }
  void marker(const char* key, double& v, const Doc& d) {
    add(key, std::isnan(v) ? "derived" : fmt::format("{:g}", v), d);
  }
  void seconds(const char* key, double& v, double /*max_s*/, const Doc& d, double* marker) {
    add(key, fmt::format("{:g}", v) + (marker != nullptr ? " (derived unless set)" : ""), d);
  }
  template <class F>
  void fuzzy(const char* key, controller::FuzzyPidParams& /*f*/, bool& /*set*/, const controller::PidGains& /*pid*/,
             F&& visit) {
    section(key, visit);
  }

 private:
  [[nodiscard]] std::string path(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  void add(const char* key, std::string value, const Doc& d) {
    rows_.push_back({path(key), d.unit, std::move(value), d.range, d.source, false});
  }
  std::vector<DocRow>& rows_;
  std::string prefix_;
};

}  // namespace emb::params::detail
