// Strict reading of the project's JSON files (plan truth, parsed schemas): every object's keys are
// checked against the expected set, every value's type is checked, and each failure is a wf::InputError
// "<source>: <path>: <what was expected>" naming the JSON path, e.g. "plan_truth.json: rooms[3].door_id:
// expected an integer". Header-only: nlohmann/json and Eigen are header-only too.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/error.h"

namespace wf {

class StrictJson {
 public:
  using json = nlohmann::json;
  explicit StrictJson(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& expected) const {
    throw InputError(source_ + ": " + path + ": " + expected);
  }
  // `obj` must be an object holding every key of `required`, and no key outside required + optional.
  void Keys(const json& obj, const std::string& path, const std::set<std::string>& required,
            const std::set<std::string>& optional = {}) const {
    if (!obj.is_object()) Fail(path, "expected an object");
    for (const auto& [k, v] : obj.items()) {
      if (!required.count(k) && !optional.count(k)) Fail(path + "." + k, "unknown key");
    }
    for (const std::string& k : required) {
      if (!obj.contains(k)) Fail(path + "." + k, "missing");
    }
  }
  const json& Field(const json& obj, const std::string& path, const char* key) const {
    if (!obj.contains(key)) Fail(path + "." + key, "missing");
    return obj.at(key);
  }
  const json& Array(const json& v, const std::string& path) const {
    if (!v.is_array()) Fail(path, "expected a list");
    return v;
  }
  const json& Array(const json& obj, const std::string& path, const char* key) const {
    return Array(Field(obj, path, key), path + "." + key);
  }
  double Number(const json& v, const std::string& path) const {
    if (!v.is_number()) Fail(path, "expected a number");
    return v.get<double>();
  }
  // An integer that fits an int (a larger one would wrap silently in get<int>()).
  int Int(const json& v, const std::string& path) const {
    if (!v.is_number_integer()) Fail(path, "expected an integer");
    const bool fits = v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<int>::max())
                                             : v.get<int64_t>() >= std::numeric_limits<int>::min() &&
                                                   v.get<int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) Fail(path, "expected an integer in [-2147483648, 2147483647]");
    return v.get<int>();
  }
  bool Bool(const json& v, const std::string& path) const {
    if (!v.is_boolean()) Fail(path, "expected true or false");
    return v.get<bool>();
  }
  std::string String(const json& v, const std::string& path) const {
    if (!v.is_string()) Fail(path, "expected a string");
    return v.get<std::string>();
  }
  Eigen::Vector2d Point(const json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) Fail(path, "expected [x, y]");
    return {v[0].get<double>(), v[1].get<double>()};
  }
  // null reads as no point.
  std::optional<Eigen::Vector2d> OptPoint(const json& v, const std::string& path) const {
    if (v.is_null()) return std::nullopt;
    return Point(v, path);
  }
  std::vector<Eigen::Vector2d> Polygon(const json& v, const std::string& path) const {
    if (!v.is_array()) Fail(path, "expected a list of [x, y]");
    std::vector<Eigen::Vector2d> out;
    for (size_t i = 0; i < v.size(); ++i) out.push_back(Point(v[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }

 private:
  std::string source_;
};

}  // namespace wf
