#include "minlp/shared_incumbent.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/file_write.hpp"

namespace multigoal {

std::optional<SharedIncumbent> read_shared_incumbent(const std::string& path, const Instance& instance) {
  std::ifstream in(path);
  if (!in) {
    if (errno == ENOENT) return std::nullopt;
    throw InputError("incumbent file '" + path + "': " + std::strerror(errno));
  }
  std::stringstream text;
  text << in.rdbuf();
  try {
    const nlohmann::json j = nlohmann::json::parse(text.str());
    for (const auto& [key, value] : j.items())
      if (key != "instance_fingerprint" && key != "order" && key != "energy")
        throw InputError("unknown key '" + key + "'");
    if (j.at("instance_fingerprint").get<std::string>() != instance_fingerprint(instance))
      throw InputError("it holds an order of another instance than '" + instance.name + "'");
    SharedIncumbent s{j.at("order").get<std::vector<int>>(), j.at("energy").get<double>()};
    check_visit_order(instance, s.order);
    if (!std::isfinite(s.energy) || s.energy < 0) throw InputError("energy " + j.at("energy").dump() + " is not an energy");
    return s;
  } catch (const InputError& e) {
    throw InputError("incumbent file '" + path + "': " + e.what());
  } catch (const std::exception& e) {
    throw InputError("incumbent file '" + path + "' is malformed: " + e.what());
  }
}

bool offer_shared_incumbent(const std::string& path, const Instance& instance, const SharedIncumbent& candidate) {
  const std::string lock_path = path + ".lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("incumbent file: cannot open the lock '" + lock_path + "': " + std::strerror(errno));
  while (::flock(fd, LOCK_EX) != 0)
    if (errno != EINTR) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw InputError("incumbent file: cannot lock '" + lock_path + "': " + why);
    }
  bool written = false;
  try {
    const std::optional<SharedIncumbent> current = read_shared_incumbent(path, instance);
    if (!current || candidate.energy < current->energy) {
      const nlohmann::json j = {{"instance_fingerprint", instance_fingerprint(instance)},
                                {"order", candidate.order},
                                {"energy", candidate.energy}};
      write_file_atomically(path, j.dump() + "\n");
      written = true;
    }
  } catch (...) {
    ::close(fd);  // releases the lock
    throw;
  }
  ::close(fd);
  return written;
}

}  // namespace multigoal
