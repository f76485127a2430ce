#pragma once
// The three visitors of fields.hpp: read a JSON object strictly, write one, and list every field
// for docs/parameters.md. Private to the params library.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "emb/params/json_reader.hpp"
#include "fields.hpp"

namespace emb::params::detail {

class JsonReadVisitor {
 public:
  explicit JsonReadVisitor(ObjectReader& r) : r_(r) {}
  // T: double, or emb::Real where that is float (the float32 build): the file's value is read
  // as double and rounded once into the node's field.
  template <class T>
  void number(const char* key, T& out, const Doc& /*doc*/, bool* present = nullptr) {
    if (present != nullptr && r_.has(key)) *present = true;
    double v = out;
    r_.number(key, v);
    out = narrow<T>(key, v);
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
  template <class T>
  void marker(const char* key, T& out, const Doc& /*doc*/) {
    if (!r_.has(key)) return;
    double v = out;
    r_.number(key, v);
    out = narrow<T>(key, v);
  }
  // Times stay in seconds (SupervisorTimings); node::deriveNodeParams converts them at the base tick
  // in one place (timingsToCycles), where a value that does not fit its counter is refused.
  template <class T>
  void seconds(const char* key, T& out, double max_s, const Doc& /*doc*/, std::type_identity_t<T>* marker) {
    if (!r_.has(key)) return;
    double v = 0.0;
    r_.number(key, v);
    if (!(std::isfinite(v) && v >= 0.0 && v <= max_s))
      throw InputError(r_.path(key) + ": must be in [0, " + fmt::format("{:g}", max_s) + "] s");
    out = narrow<T>(key, v);
    if (marker != nullptr) *marker = out;
  }
  template <class F>
  void fuzzy(const char* key, controller::FuzzyPidParams& f, bool& set, const controller::PidGains& pid, F&& visit) {
    if (!r_.has(key)) return;
    if (!set) f = controller::paperTable4(pid);  // a structure first set here starts from Table 4
    section(key, visit);
    set = true;
  }

 private:
  // A finite double beyond float's range would become inf (or undefined behaviour) in a float field.
  template <class T>
  T narrow(const char* key, double v) {
    if constexpr (!std::is_same_v<T, double>) {
      if (std::abs(v) > static_cast<double>(std::numeric_limits<T>::max()))
        throw InputError(r_.path(key) + ": beyond the range of this build's float");
    }
    return static_cast<T>(v);
  }
  ObjectReader& r_;
};

class JsonWriteVisitor {
 public:
  explicit JsonWriteVisitor(nlohmann::json& j) : j_(j) {}
  template <class T>
  void number(const char* key, T& v, const Doc& /*doc*/, bool* /*present*/ = nullptr) {
    j_[key] = static_cast<double>(v);
  }
  void integer(const char* key, int& v, const Doc& /*doc*/) { j_[key] = v; }
  void boolean(const char* key, bool& v, const Doc& /*doc*/) { j_[key] = v; }
  template <class F>
  void section(const char* key, F&& f, bool* /*present*/ = nullptr) {
    nlohmann::json child = nlohmann::json::object();
    JsonWriteVisitor v(child);
    f(v);
    j_[key] = child;
  }
  template <class T>
  void marker(const char* key, T& v, const Doc& /*doc*/) {
    if (!std::isnan(v)) j_[key] = static_cast<double>(v);  // derived unless set: written only when set
  }
  template <class T>
  void seconds(const char* key, T& v, double /*max_s*/, const Doc& /*doc*/, std::type_identity_t<T>* /*marker*/) {
    j_[key] = static_cast<double>(v);
  }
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
  template <class T>
  void number(const char* key, T& v, const Doc& d, bool* /*present*/ = nullptr) {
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
  template <class T>
  void marker(const char* key, T& v, const Doc& d) {
    add(key, std::isnan(v) ? "derived" : fmt::format("{:g}", v), d);
  }
  template <class T>
  void seconds(const char* key, T& v, double /*max_s*/, const Doc& d, std::type_identity_t<T>* marker) {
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
