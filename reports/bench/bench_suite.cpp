#include "reports/bench/bench_suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "base/known_keys.hpp"

namespace multigoal {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDefaultTimeLimit = 60.0;  // [s] per task, when neither method nor suite says

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw InputError(where + ": " + what); }

void check_keys(const json& object, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!object.is_object()) fail(where, "expected an object, got " + object.dump());
  reject_unknown_keys(object, allowed, where + ".");
}

std::string read_string(const json& v, const std::string& where) {
  if (!v.is_string() || v.get<std::string>().empty()) fail(where, "expected a non-empty string, got " + v.dump());
  return v.get<std::string>();
}

std::vector<std::string> read_strings(const json& v, const std::string& where) {
  if (!v.is_array() || v.empty()) fail(where, "expected a non-empty array of strings, got " + v.dump());
  std::vector<std::string> out;
  for (std::size_t k = 0; k < v.size(); ++k) out.push_back(read_string(v[k], where + "[" + std::to_string(k) + "]"));
  return out;
}

std::vector<std::uint64_t> read_seeds(const json& v, const std::string& where) {
  if (!v.is_array() || v.empty()) fail(where, "expected a non-empty array of seeds, got " + v.dump());
  std::vector<std::uint64_t> seeds;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!v[k].is_number_unsigned()) fail(where + "[" + std::to_string(k) + "]", "expected a non-negative integer");
    const std::uint64_t s = v[k].get<std::uint64_t>();
    if (std::find(seeds.begin(), seeds.end(), s) != seeds.end()) fail(where, "seed " + std::to_string(s) + " repeated");
    seeds.push_back(s);
  }
  return seeds;
}

double read_time_limit(const json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() <= 0.0)
    fail(where, "expected a number of seconds > 0, got " + v.dump());
  return v.get<double>();
}

// FNV-1a, 64 bit: enough to notice that a suite or one of its instances changed.
void hash_in(std::uint64_t& h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
}

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

void read_instances(const json& entry, const std::string& where, const std::string& base_dir,
                    std::vector<SuiteInstance>& out) {
  check_keys(entry, where, {"group", "file", "files", "generate", "seeds", "comment"});
  const int sources = entry.contains("file") + entry.contains("files") + entry.contains("generate");
  if (sources != 1) fail(where, "needs exactly one of \"file\", \"files\", \"generate\"");
  const std::string group = entry.contains("group") ? read_string(entry["group"], where + ".group") : "";

  if (entry.contains("generate")) {
    const FamilySpec base = family_spec_from_json(entry["generate"]);  // message names the key
    std::vector<std::uint64_t> seeds{base.seed};
    if (entry.contains("seeds")) seeds = read_seeds(entry["seeds"], where + ".seeds");
    for (std::uint64_t seed : seeds) {
      SuiteInstance s;
      s.generator = base;
      s.generator->seed = seed;
      try {
        s.instance = generate_instance(*s.generator);
      } catch (const InputError& e) {
        fail(where + ".generate (seed " + std::to_string(seed) + ")", e.what());
      }
      s.name = s.instance.name;
      s.group = group.empty() ? to_string(base.family) : group;
      out.push_back(std::move(s));
    }
    return;
  }
  if (entry.contains("seeds")) fail(where, "\"seeds\" only applies to \"generate\"");
  std::vector<std::string> files;
  if (entry.contains("file")) files.push_back(read_string(entry["file"], where + ".file"));
  else files = read_strings(entry["files"], where + ".files");
  for (const std::string& f : files) {
    SuiteInstance s;
    const fs::path p(f);
    s.file = (p.is_absolute() ? p : fs::path(base_dir) / p).lexically_normal().string();
    try {
      s.instance = load_instance(s.file);
    } catch (const InputError& e) {
      fail(where, e.what());
    }
    s.name = s.instance.name;
    s.group = group.empty() ? "files" : group;
    out.push_back(std::move(s));
  }
}

SuiteMethod read_method(const json& entry, const std::string& where, double suite_time_limit) {
  check_keys(entry, where, {"name", "command", "seeds", "time_limit_s", "groups", "comment"});
  if (!entry.contains("command")) fail(where, "\"command\" (the subcommand and its arguments) is required");
  SuiteMethod m;
  m.command = read_strings(entry["command"], where + ".command");
  for (const std::string& word : m.command)
    for (const char* reserved : {"--out", "--time-limit", "--seed"})
      if (word == reserved || word.rfind(std::string(reserved) + "=", 0) == 0)
        fail(where + ".command", std::string(reserved) +
                                     " is added by the runner (set \"time_limit_s\" and \"seeds\" instead)");
  for (const std::string& word : m.command) m.name += (m.name.empty() ? "" : " ") + word;
  if (entry.contains("name")) m.name = read_string(entry["name"], where + ".name");
  if (m.name.find('|') != std::string::npos) fail(where + ".name", "must not contain '|'");
  if (entry.contains("seeds")) m.seeds = read_seeds(entry["seeds"], where + ".seeds");
  m.time_limit_s = entry.contains("time_limit_s") ? read_time_limit(entry["time_limit_s"], where + ".time_limit_s")
                                                  : suite_time_limit;
  if (entry.contains("groups")) m.groups = read_strings(entry["groups"], where + ".groups");
  return m;
}

}  // namespace

std::string task_key(const std::string& instance, const SuiteMethod& method, std::optional<std::uint64_t> seed) {
  std::string command;
  for (const std::string& word : method.command) command += (command.empty() ? "" : " ") + word;
  return instance + "|" + method.name + "|seed=" + (seed ? std::to_string(*seed) : "-") + "|" + command +
         "|limit=" + number_text(method.time_limit_s);
}

std::string resolve_suite_path(const std::string& name_or_path, const std::string& suite_dir) {
  if (name_or_path.empty()) throw InputError("--suite: no suite given");
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  const fs::path candidate = fs::path(suite_dir) / (name_or_path + ".json");
  if (fs::is_regular_file(candidate, ec)) return candidate.string();
  throw InputError("--suite: no suite '" + name_or_path + "': neither a file nor '" + candidate.string() +
                   "' (see --suite-dir)");
}

BenchSuite suite_from_json(const json& j, const std::string& base_dir, const std::string& text) {
  check_keys(j, "suite", {"name", "description", "time_limit_s", "instances", "methods", "comment"});
  BenchSuite suite;
  if (!j.contains("name")) fail("suite", "\"name\" is required");
  suite.name = read_string(j["name"], "suite.name");
  if (j.contains("description")) suite.description = read_string(j["description"], "suite.description");
  const double time_limit =
      j.contains("time_limit_s") ? read_time_limit(j["time_limit_s"], "suite.time_limit_s") : kDefaultTimeLimit;
  for (const char* key : {"instances", "methods"})
    if (!j.contains(key) || !j[key].is_array() || j[key].empty())
      fail("suite", std::string("\"") + key + "\" must be a non-empty array");

  for (std::size_t k = 0; k < j["instances"].size(); ++k)
    read_instances(j["instances"][k], "suite.instances[" + std::to_string(k) + "]", base_dir, suite.instances);
  std::set<std::string> names, groups;
  for (const auto& s : suite.instances) {
    if (!names.insert(s.name).second)
      fail("suite.instances", "two instances are named '" + s.name +
                                  "' (task keys would collide; give one a \"name\" in its generator)");
    if (s.name.find('|') != std::string::npos) fail("suite.instances", "instance name '" + s.name + "' contains '|'");
    groups.insert(s.group);
  }
  std::set<std::string> method_names;
  for (std::size_t k = 0; k < j["methods"].size(); ++k) {
    const std::string where = "suite.methods[" + std::to_string(k) + "]";
    SuiteMethod m = read_method(j["methods"][k], where, time_limit);
    if (!method_names.insert(m.name).second) fail(where, "method name '" + m.name + "' repeated");
    for (const std::string& g : m.groups)
      if (!groups.count(g)) {
        std::string known;
        for (const auto& name : groups) known += (known.empty() ? "" : ", ") + name;
        fail(where + ".groups", "no instance is in group '" + g + "' (groups: " + known + ")");
      }
    suite.methods.push_back(std::move(m));
  }

  std::uint64_t h = 0xcbf29ce484222325ull;
  hash_in(h, text);
  for (const auto& s : suite.instances) hash_in(h, instance_to_json(s.instance).dump());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  suite.hash = hex;

  for (std::size_t i = 0; i < suite.instances.size(); ++i)
    for (std::size_t m = 0; m < suite.methods.size(); ++m) {
      const SuiteMethod& method = suite.methods[m];
      const auto& g = method.groups;
      if (!g.empty() && std::find(g.begin(), g.end(), suite.instances[i].group) == g.end()) continue;
      std::vector<std::optional<std::uint64_t>> seeds;
      for (std::uint64_t s : method.seeds) seeds.emplace_back(s);
      if (seeds.empty()) seeds.emplace_back(std::nullopt);
      for (const auto& seed : seeds)
        suite.tasks.push_back(
            {task_key(suite.instances[i].name, method, seed), static_cast<int>(i), static_cast<int>(m), seed});
    }
  return suite;
}

BenchSuite load_suite(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open suite file '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("suite file '" + path + "' is not valid JSON: " + e.what());
  }
  try {
    BenchSuite suite = suite_from_json(j, fs::path(path).parent_path().string(), text);
    suite.file = path;
    return suite;
  } catch (const InputError& e) {
    throw InputError("suite file '" + path + "': " + e.what());
  }
}

}  // namespace multigoal
