#include "granmod/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "folder_of.hpp"

namespace granmod::io {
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

// The temporary name write_file_atomically uses for `path` in this process.
std::string temporary_name(const std::string& path) { return path + ".tmp." + writer_tag(); }

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "localhost";
  return name;
}

// Whether `tag` ("<pid>@<host>" or "<pid>") names a process of this host that no longer runs;
// another host's processes only that host can judge.
bool gone_writer_here(std::string tag, const std::string& this_host) {
  if (const auto at = tag.find('@'); at != std::string::npos) {
    if (tag.substr(at + 1) != this_host) return false;
    tag.resize(at);
  }
  if (tag.empty() || tag.size() > 9 || tag.find_first_not_of("0123456789") != std::string::npos) return false;
  const auto pid = static_cast<pid_t>(std::stol(tag));
  return pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH;
}

// Temporaries of `path` that a killed writer of this host left behind (`path.tmp.<pid>@<host>` of
// a process that no longer runs): never a result, so the next writer of `path` removes them.
void remove_orphaned_temporaries(const std::string& path) {
  remove_left_by_gone_writers(detail::folder_of(path), std::filesystem::path(path).filename().string() + ".tmp.");
}

}  // namespace

std::string writer_tag() { return std::to_string(::getpid()) + "@" + host_name(); }

void remove_left_by_gone_writers(const std::string& folder, const std::string& prefix) {
  std::error_code error;
  const std::string this_host = host_name();
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && gone_writer_here(name.substr(prefix.size()), this_host)) {
      std::filesystem::remove_all(entry.path(), error);
    }
  }
}

void remove_temporaries_of_gone_writers(const std::string& folder) {
  std::error_code error;
  const std::string this_host = host_name();
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    const auto mark = name.rfind(".tmp.");
    if (mark != std::string::npos && gone_writer_here(name.substr(mark + 5), this_host)) {
      std::filesystem::remove(entry.path(), error);
    }
  }
}

void publish_file(const std::string& temporary, const std::string& path) {
  sync_path(temporary, O_RDONLY);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename " + temporary + " to", path);
  // The rename is durable only once the folder's entry is.
  sync_path(detail::folder_of(path), O_RDONLY | O_DIRECTORY);
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  if (path == "-") {  // standard output, written whole
    std::size_t written = 0;
    while (written < contents.size()) {
      const ssize_t n = ::write(STDOUT_FILENO, contents.data() + written, contents.size() - written);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw std::runtime_error(std::string("cannot write to standard output: ") + std::strerror(errno));
      written += static_cast<std::size_t>(n);
    }
    return;
  }
  // A rename over a device, a pipe or a socket would replace it (as root, /dev/full itself)
  // and report success: a file written whole can only take the place of a file.
  std::error_code error;
  const auto status = std::filesystem::symlink_status(path, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw std::runtime_error("cannot write " + path + ": it is there and not a regular file (a device, a pipe, a " +
                             "folder or a link); give a file's name");
  }
  remove_orphaned_temporaries(path);
  const std::string temporary = temporary_name(path);
  int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fail("cannot create", temporary);
  try {
    std::size_t written = 0;
    while (written < contents.size()) {
      const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("cannot write", temporary);
      }
      written += static_cast<std::size_t>(n);
    }
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) fail("cannot close", temporary);
    publish_file(temporary, path);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
}

}  // namespace granmod::io
