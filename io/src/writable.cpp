#include "granmod/io/writable.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "folder_of.hpp"

#include "granmod/base/errors.hpp"
#include "granmod/io/atomic_file.hpp"

namespace granmod::io {
namespace {

// Why new files cannot be made in `folder`, or empty. It makes one and removes it: the only
// test that read-only mounts, special file systems and root's rights all answer truthfully.
std::string folder_problem(const std::string& folder) {
  std::error_code error;
  if (!std::filesystem::exists(folder, error)) return "no folder " + folder;
  if (!std::filesystem::is_directory(folder, error)) return folder + " is not a folder";
  const std::string probe = (std::filesystem::path(folder) / (".granmod-write-check." + writer_tag())).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) return "cannot make files in " + folder + " (" + std::strerror(errno) + ")";
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace

void require_writable_file(const std::string& option, const std::string& path) {
  if (path.empty()) throw InputError(option + ": no file name given");
  if (path == "-") return;  // standard output
  std::error_code error;
  const auto status = std::filesystem::symlink_status(path, error);
  const std::string problem = std::filesystem::is_directory(status) ? "it is a folder; give a file name"
                              : std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)
                                  ? "it is not a regular file (a "
                                    "device, a pipe or a link); "
                                    "give a file's name"
                                  : folder_problem(detail::folder_of(path));
  if (!problem.empty()) throw InputError(option + ": cannot write " + path + ": " + problem);
}

void require_writable_folder(const std::string& option, const std::string& path) {
  if (path == "-") throw InputError(option + ": a folder of several files, not standard output ('-')");
  // Checked where it stands, made only when the files are written: a refused run leaves no
  // empty folder behind.
  std::filesystem::path existing = std::filesystem::absolute(path);
  std::error_code error;
  while (!std::filesystem::exists(existing, error) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!std::filesystem::is_directory(existing, error)) {
    throw InputError(option + ": cannot create the folder " + path + ": " + existing.string() + " is not a folder");
  }
  const std::string problem = folder_problem(existing.string());
  if (!problem.empty()) throw InputError(option + ": cannot write in " + path + ": " + problem);
}

}  // namespace granmod::io
