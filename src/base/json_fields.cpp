#include "base/json_fields.hpp"

#include <climits>
#include <cmath>

#include "base/input_error.hpp"
#include "base/known_keys.hpp"

namespace multigoal {

using nlohmann::json;

namespace {
// An integer in [lo, hi]: nlohmann converts any number, and a double out of range is
// undefined behaviour when converted.
bool integer_in(const json& v, double lo, double hi) {
  if (!v.is_number_integer()) return false;
  const double d = v.get<double>();
  return d >= lo && d <= hi;
}
}  // namespace

JsonFields::JsonFields(const json& j, std::string path) : j_(j), path_(std::move(path)) {
  if (!j_.is_object()) {
    const std::string name = !path_.empty() && path_.back() == '.' ? path_.substr(0, path_.size() - 1) : path_;
    throw InputError(name + " must be an object, got " + j_.dump());
  }
}

void JsonFields::wrong(const char* key, const char* expected) const {
  throw InputError(path_ + key + " must be " + expected + ", got " + j_.at(key).dump());
}

void JsonFields::get(const char* key, double& out) const {
  if (!has(key)) return;
  const json& v = j_.at(key);
  if (v.is_null()) out = std::nan("");
  else if (v.is_number()) out = v.get<double>();
  else wrong(key, "a number");
}

void JsonFields::get(const char* key, int& out) const {
  if (!has(key)) return;
  if (!integer_in(j_.at(key), INT_MIN, INT_MAX)) wrong(key, "an integer");
  out = j_.at(key).get<int>();
}

std::optional<long> json_count(const nlohmann::json& v) {
  if (!v.is_number()) return std::nullopt;
  const double d = v.get<double>();
  if (!(d >= 0.0 && d <= 9e18)) return std::nullopt;
  return static_cast<long>(d);
}

void JsonFields::get(const char* key, long& out) const {
  if (!has(key)) return;
  if (!integer_in(j_.at(key), -9e18, 9e18)) wrong(key, "an integer");
  out = j_.at(key).get<long>();
}

void JsonFields::get(const char* key, bool& out) const {
  if (!has(key)) return;
  if (!j_.at(key).is_boolean()) wrong(key, "true or false");
  out = j_.at(key).get<bool>();
}

void JsonFields::get(const char* key, std::string& out) const {
  if (!has(key)) return;
  if (!j_.at(key).is_string()) wrong(key, "a string");
  out = j_.at(key).get<std::string>();
}

void JsonFields::get(const char* key, std::vector<int>& out) const {
  if (!has(key)) return;
  const json& v = j_.at(key);
  if (!v.is_array()) wrong(key, "an array of integers");
  out.clear();
  for (const json& x : v) {
    if (!integer_in(x, INT_MIN, INT_MAX)) wrong(key, "an array of integers");
    out.push_back(x.get<int>());
  }
}

const json& JsonFields::object(const char* key) const {
  if (!j_.at(key).is_object()) wrong(key, "an object");
  return j_.at(key);
}

const json& JsonFields::array(const char* key) const {
  if (!j_.at(key).is_array()) wrong(key, "an array");
  return j_.at(key);
}

void JsonFields::known(std::initializer_list<const char*> keys) const { reject_unknown_keys(j_, keys, path_); }

}  // namespace multigoal
