#pragma once
// Typed reads of a JSON object's fields for the readers of result files: a field that is
// absent leaves the value as it is, one of the wrong type is an InputError naming its path
// ("result: solver.mesh.tolerance must be a number, got \"x\"").

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace multigoal {

// A count written as any JSON number (Bonmin writes its node count as a double): the
// number truncated, or none when it is no number or outside [0, 9e18], where converting
// it would be undefined behaviour.
std::optional<long> json_count(const nlohmann::json& v);

class JsonFields {
 public:
  // `path` names the object in messages: "result: solver.mesh." Throws when j is no object.
  JsonFields(const nlohmann::json& j, std::string path);

  bool has(const char* key) const { return j_.contains(key); }
  // null reads as NaN: JSON has no NaN, and the writers write NaN as null.
  void get(const char* key, double& out) const;
  void get(const char* key, int& out) const;
  void get(const char* key, long& out) const;
  void get(const char* key, bool& out) const;
  void get(const char* key, std::string& out) const;
  void get(const char* key, std::vector<int>& out) const;
  // The field, which must be an object (or an array); a reader for an object field.
  const nlohmann::json& object(const char* key) const;
  const nlohmann::json& array(const char* key) const;
  JsonFields fields(const char* key) const { return JsonFields(object(key), path_ + key + "."); }
  const std::string& path() const { return path_; }
  // Refuses a key not in `keys`, naming the nearest one (known_keys.hpp).
  void known(std::initializer_list<const char*> keys) const;
  [[noreturn]] void wrong(const char* key, const char* expected) const;

 private:
  const nlohmann::json& j_;
  std::string path_;
};

}  // namespace multigoal
