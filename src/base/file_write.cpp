#include "base/file_write.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "base/input_error.hpp"

namespace multigoal {

namespace fs = std::filesystem;

namespace {

// What `path` names once symbolic links are followed; `path` itself when it is absent.
std::string resolved(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(path, ec)) return path;
  const fs::path target = fs::weakly_canonical(path, ec);
  return ec ? path : target.string();
}

std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string kind_of(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "a device";
  if (S_ISFIFO(st.st_mode)) return "a pipe";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

// Throws unless `dir` is an existing folder in which a file can be created.
void check_folder_writable(const std::string& dir, const std::string& for_path) {
  struct stat st{};
  if (::stat(dir.c_str(), &st) != 0)
    throw InputError("cannot write '" + for_path + "': folder '" + dir + "' does not exist");
  if (!S_ISDIR(st.st_mode)) throw InputError("cannot write '" + for_path + "': '" + dir + "' is not a folder");
  // access() says yes to root on a read-only file system, so create a probe file.
  const std::string probe = (fs::path(dir) / (".multigoal-probe" + std::to_string(::getpid()))).string();
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr)
    throw InputError("cannot write '" + for_path + "': folder '" + dir + "' is not writable (" +
                     std::strerror(errno) + ")");
  std::fclose(f);
  std::remove(probe.c_str());
}

}  // namespace

void check_output_file(const std::string& path) {
  if (path.empty()) throw InputError("an output path is empty");
  const std::string target = resolved(path);
  struct stat st{};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError("cannot write '" + path + "': it is " + kind_of(st) + ", not a file; name a file");
  check_folder_writable(folder_of(target), path);
}

void check_output_dir(const std::string& dir) {
  if (dir.empty()) throw InputError("an output folder is empty");
  fs::path p = fs::absolute(dir);
  std::error_code ec;
  while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  struct stat st{};
  if (::stat(p.c_str(), &st) != 0) throw InputError("cannot write into '" + dir + "': no existing folder above it");
  if (!S_ISDIR(st.st_mode))
    throw InputError("cannot write into '" + dir + "': '" + p.string() + "' is " + kind_of(st) +
                     (S_ISREG(st.st_mode) ? " (a file)" : "") + ", not a folder");
  check_folder_writable(p.string(), dir);
}

void check_input_file(const std::string& path, const std::string& what) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError("cannot read " + what + " '" + path + "': " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError("cannot read " + what + " '" + path + "': it is a folder");
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + what + " '" + path + "': " + std::strerror(errno));
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string target = resolved(path);
  const std::string tmp = target + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError("cannot write to '" + path + "': " + std::strerror(errno));
    out << text;
    if (!out.flush()) {
      out.close();
      std::remove(tmp.c_str());
      throw InputError("writing '" + path + "' failed (disk full?)");
    }
  }
  // Checked again here, not only before the work: the path may have changed meanwhile.
  struct stat st{};
  if (::lstat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    std::remove(tmp.c_str());
    throw InputError("cannot write '" + path + "': it is " + kind_of(st) + ", not a file");
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InputError("cannot rename a finished write into '" + path + "': " + why);
  }
}

void write_file_or_rescue(const std::string& path, const std::string& text) {
  try {
    write_file_atomically(path, text);
    return;
  } catch (const InputError& first) {
    const std::string name = "multigoal-rescued-" + std::to_string(::getpid()) + "-" +
                             fs::path(path).filename().string();
    std::error_code ec;
    for (const fs::path& dir : {fs::current_path(ec), fs::temp_directory_path(ec)}) {
      if (dir.empty()) continue;
      const std::string rescue = (dir / name).string();
      try {
        write_file_atomically(rescue, text);
      } catch (const InputError&) {
        continue;
      }
      throw InputError(std::string(first.what()) + "; the output is kept in '" + rescue + "'");
    }
    throw InputError(std::string(first.what()) + "; no rescue file could be written either");
  }
}

}  // namespace multigoal
