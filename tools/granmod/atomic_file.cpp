#include "atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "cli_support.hpp"

namespace granmod::cli {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

void sync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) fail("cannot open", path);
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("cannot sync", path);
  }
  ::close(fd);
}

std::string folder_of(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// Why new files cannot be made in `folder`, or empty. It makes one and removes it: the only
// test that read-only mounts, special file systems and root's rights all answer truthfully.
std::string folder_problem(const std::string& folder) {
  std::error_code error;
  if (!std::filesystem::exists(folder, error)) return "no folder " + folder;
  if (!std::filesystem::is_directory(folder, error)) return folder + " is not a folder";
  const std::string probe = (std::filesystem::path(folder) / (".granmod-write-check." + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) return "cannot make files in " + folder + " (" + std::strerror(errno) + ")";
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace

void publish_file(const std::string& temporary, const std::string& path) {
  sync_path(temporary, O_RDONLY);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename " + temporary + " to", path);
  sync_path(folder_of(path), O_RDONLY | O_DIRECTORY);
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fail("cannot create", temporary);
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail("cannot write", temporary);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail("cannot close", temporary);
  publish_file(temporary, path);
}

void require_writable_file(const std::string& option, const std::string& path) {
  std::error_code error;
  const std::string problem = std::filesystem::is_directory(path, error) ? "it is a folder; give a file name" : folder_problem(folder_of(path));
  if (!problem.empty()) throw UsageError(option + ": cannot write " + path + ": " + problem);
}

void require_writable_folder(const std::string& option, const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) throw UsageError(option + ": cannot create the folder " + path + ": " + error.message());
  const std::string problem = folder_problem(path);
  if (!problem.empty()) throw UsageError(option + ": cannot write in " + path + ": " + problem);
}

}  // namespace granmod::cli
