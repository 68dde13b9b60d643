#include "base/option_table.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "base/input_error.hpp"
#include "base/number_format.hpp"

namespace multigoal {

std::string OptionSpec::range_text() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  std::string text;
  if (has_min && has_max)
    text = std::string(min_open ? "(" : "[") + format_number(min, 10) + ", " + format_number(max, 10) +
           (max_open ? ")" : "]");
  else if (has_min)
    text = std::string(min_open ? "> " : ">= ") + format_number(min, 10);
  else if (has_max)
    text = std::string(max_open ? "< " : "<= ") + format_number(max, 10);
  if (!zero_means.empty()) text += (text.empty() ? "" : "; ") + std::string("0: ") + zero_means;
  return text;
}

std::string OptionSpec::first_flag() const {
  std::string name = flag.substr(0, flag.find(','));
  if (!name.empty() && name[0] == '!') name.erase(0, 1);
  return name;
}

std::string OptionSpec::display_name() const {
  const std::string f = first_flag();
  return f.empty() ? key : key + " (" + f + ")";
}

void check_number(const OptionSpec& spec, double value) {
  if (value == 0.0 && !spec.zero_means.empty()) return;
  const bool ok = std::isfinite(value) && (spec.min_open ? value > spec.min : value >= spec.min) &&
                  (spec.max_open ? value < spec.max : value <= spec.max);
  const bool interval = std::isfinite(spec.min) && std::isfinite(spec.max);
  if (!ok)
    throw InputError(spec.display_name() + " must be " + (interval ? "in " : "") + spec.range_text() + ", got " +
                     format_number(value, 10));
}

void check_choice(const OptionSpec& spec, const std::string& value) {
  if (spec.choices.empty()) return;
  for (const auto& c : spec.choices)
    if (c == value) return;
  option_table_detail::throw_unknown_choice(spec.display_name(), value, spec.choices);
}

namespace option_table_detail {

void throw_unknown_choice(const std::string& option, const std::string& text, const std::vector<std::string>& choices) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  throw InputError(option + " must be one of " + list + ", got '" + text + "'");
}

void check(const OptionSpec& spec, const FieldRef& field) {
  std::visit(
      [&](const auto& ref) {
        using T = std::decay_t<decltype(ref)>;
        if constexpr (std::is_same_v<T, bool*> || std::is_same_v<T, std::uint64_t*>) {
          // any flag, any seed
        } else if constexpr (std::is_same_v<T, std::string*>) {
          check_choice(spec, *ref);
        } else if constexpr (std::is_same_v<T, TextField>) {
          check_choice(spec, ref.get());
        } else {
          check_number(spec, static_cast<double>(*ref));
        }
      },
      field);
}

nlohmann::json value_json(const FieldRef& field) {
  return std::visit(
      [](const auto& ref) -> nlohmann::json {
        using T = std::decay_t<decltype(ref)>;
        if constexpr (std::is_same_v<T, TextField>) return ref.get();
        else return *ref;
      },
      field);
}

void put(nlohmann::json& j, const std::string& dotted_key, nlohmann::json value) {
  const auto dot = dotted_key.find('.');
  if (dot == std::string::npos) {
    j[dotted_key] = std::move(value);
    return;
  }
  nlohmann::json& inner = j[dotted_key.substr(0, dot)];
  if (!inner.is_object()) inner = nlohmann::json::object();
  put(inner, dotted_key.substr(dot + 1), std::move(value));
}

const nlohmann::json* find(const nlohmann::json& j, const std::string& dotted_key) {
  const auto dot = dotted_key.find('.');
  const auto it = j.find(dotted_key.substr(0, dot));
  if (it == j.end()) return nullptr;
  if (dot == std::string::npos) return &*it;
  return it->is_object() ? find(*it, dotted_key.substr(dot + 1)) : nullptr;
}

void set(const OptionSpec& spec, const FieldRef& field, const nlohmann::json& value) {
  std::visit(
      [&](const auto& ref) {
        using T = std::decay_t<decltype(ref)>;
        if constexpr (std::is_same_v<T, TextField>) {
          if (!value.is_string()) throw InputError(spec.display_name() + ": expected a string, got " + value.dump());
          ref.set(value.get<std::string>());
        } else if constexpr (std::is_same_v<T, std::string*>) {
          if (!value.is_string()) throw InputError(spec.display_name() + ": expected a string, got " + value.dump());
          *ref = value.get<std::string>();
        } else if constexpr (std::is_same_v<T, bool*>) {
          if (!value.is_boolean()) throw InputError(spec.display_name() + ": expected true or false, got " + value.dump());
          *ref = value.get<bool>();
        } else {
          using V = std::remove_pointer_t<T>;
          const bool whole = value.is_number_integer() || value.is_number_unsigned();
          if (!(std::is_floating_point_v<V> ? value.is_number() : whole))
            throw InputError(spec.display_name() + ": expected " + (std::is_floating_point_v<V> ? "a number" : "a whole number") +
                             ", got " + value.dump());
          if constexpr (std::is_same_v<V, std::uint64_t>) {
            if (value.is_number_integer() && value.get<long long>() < 0)
              throw InputError(spec.display_name() + ": expected a whole number >= 0, got " + value.dump());
          }
          *ref = value.get<V>();
        }
      },
      field);
}

namespace {
void collect_leaf_keys(const nlohmann::json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : j.items()) {
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object()) collect_leaf_keys(v, key, out);
    else out.push_back(key);
  }
}
}  // namespace

void check_keys(const nlohmann::json& j, const std::vector<std::string>& keys) {
  if (!j.is_object()) throw InputError("options: expected a JSON object, got " + j.dump());
  std::vector<std::string> leaves;
  collect_leaf_keys(j, "", leaves);
  for (const std::string& leaf : leaves)
    if (std::find(keys.begin(), keys.end(), leaf) == keys.end()) throw InputError("options: unknown key '" + leaf + "'");
}

}  // namespace option_table_detail
}  // namespace multigoal
