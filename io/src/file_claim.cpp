#include "granmod/io/file_claim.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "granmod/io/atomic_file.hpp"

namespace granmod::io {
namespace {

[[noreturn]] void fail_claim(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

// The whole file, write-locked on this open file description; false with errno on failure.
bool lock(int fd, bool wait) {
  struct flock region {};
  region.l_type = F_WRLCK;
  region.l_whence = SEEK_SET;
  while (::fcntl(fd, wait ? F_OFD_SETLKW : F_OFD_SETLK, &region) != 0) {
    if (errno != EINTR) return false;
  }
  return true;
}

// Whether `path` still names the file open on `fd`: a holder that finished may have removed it
// between our open and our lock, and a lock on a removed file claims nothing.
bool still_named(int fd, const std::string& path) {
  struct stat held {
  }, named{};
  if (::fstat(fd, &held) != 0) return false;
  if (::stat(path.c_str(), &named) != 0) return false;
  return held.st_dev == named.st_dev && held.st_ino == named.st_ino;
}

// Opens and locks `path` until the lock holds on the file the name leads to; -1 if another
// holder has it and we do not wait.
int claim(const std::string& path, bool wait) {
  while (true) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) fail_claim("cannot open the claim file", path);
    if (!lock(fd, wait)) {
      const int reason = errno;
      ::close(fd);
      if (!wait && (reason == EAGAIN || reason == EACCES)) return -1;
      errno = reason;
      fail_claim("cannot lock the claim file", path);
    }
    if (still_named(fd, path)) {
      const std::string holder = writer_tag() + "\n";
      if (::ftruncate(fd, 0) == 0) {
        [[maybe_unused]] const ssize_t n = ::pwrite(fd, holder.data(), holder.size(), 0);
      }
      return fd;
    }
    ::close(fd);
  }
}

}  // namespace

std::optional<FileClaim> FileClaim::try_claim(const std::string& path) {
  const int fd = claim(path, false);
  if (fd < 0) return std::nullopt;
  return FileClaim(fd, path);
}

FileClaim FileClaim::wait_for(const std::string& path) { return FileClaim(claim(path, true), path); }

FileClaim::FileClaim(FileClaim&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) { other.fd_ = -1; }

FileClaim& FileClaim::operator=(FileClaim&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    other.fd_ = -1;
  }
  return *this;
}

FileClaim::~FileClaim() {
  if (fd_ >= 0) ::close(fd_);
}

void FileClaim::remove_and_release() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

}  // namespace granmod::io
