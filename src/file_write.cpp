#include "file_write.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "instance.hpp"

namespace multigoal {

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError("cannot write to '" + path + "'");
    out << text;
    if (!out.flush()) {
      out.close();
      std::remove(tmp.c_str());
      throw InputError("writing '" + path + "' failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("cannot rename a finished write into '" + path + "'");
  }
}

}  // namespace multigoal
