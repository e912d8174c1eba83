#include "granmod/io/read_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "granmod/base/errors.hpp"

namespace granmod::io {

namespace {

// Reads from `fd` until its end or past `stop` bytes; past `limit` it refuses. Closes it.
std::string read_descriptor(int fd, const std::string& path, std::uintmax_t stop, std::uintmax_t limit, bool text);

// Standard input, read whole the first time it is asked for and kept: a pipe can be read once,
// and a reader may look at a file's head (its format) before reading it.
const std::string& standard_input(std::uintmax_t limit, bool text) {
  static const std::string contents = read_descriptor(::dup(STDIN_FILENO), "-", limit, limit, text);
  return contents;
}

// Reads `path` ("-": standard input) until its end or past `stop` bytes; past `limit` it refuses.
std::string read_checked(const std::string& path, std::uintmax_t stop, std::uintmax_t limit, bool text) {
  if (path == "-") {
    const std::string& all = standard_input(largest_input_bytes, text);
    if (all.size() > limit) throw std::runtime_error("-: larger than " + std::to_string(limit) + " bytes");
    return all;
  }
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw std::runtime_error(path + ": a folder, not a file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
  return read_descriptor(fd, path, stop, limit, text);
}

std::string read_descriptor(int fd, const std::string& path, std::uintmax_t stop, std::uintmax_t limit, bool text) {
  if (fd < 0) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
  std::string contents;
  constexpr std::size_t chunk = std::size_t{1} << 20;
  try {
    while (true) {
      const std::size_t before = contents.size();
      contents.resize(before + chunk);
      const ssize_t n = ::read(fd, contents.data() + before, chunk);
      if (n < 0) {
        contents.resize(before);
        if (errno == EINTR) continue;
        throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
      }
      contents.resize(before + static_cast<std::size_t>(n));
      if (n == 0) break;
      if (const void* nul = text ? std::memchr(contents.data() + before, '\0', static_cast<std::size_t>(n)) : nullptr) {
        const auto at = static_cast<const char*>(nul) - contents.data();
        throw std::runtime_error(path + ": holds a NUL byte at byte " + std::to_string(at) + ": not a text file");
      }
      if (contents.size() > limit) {
        throw std::runtime_error(path + ": larger than " + std::to_string(limit) +
                                 " bytes, the most granmod reads from one file");
      }
      if (contents.size() > stop) break;
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return contents;
}

}  // namespace

std::string read_text_file(const std::string& path, std::uintmax_t limit) {
  return read_checked(path, limit, limit, true);
}

std::string read_file(const std::string& path, std::uintmax_t limit) { return read_checked(path, limit, limit, false); }

std::string read_text_head(const std::string& path, std::size_t bytes) {
  std::string head = read_checked(path, bytes, largest_input_bytes, true);
  if (head.size() > bytes) head.resize(bytes);
  return head;
}

std::string read_input_file(const std::string& path, const std::string& prefix) {
  try {
    return read_text_file(path);
  } catch (const std::runtime_error& error) {
    throw InputError(prefix + error.what());
  }
}

}  // namespace granmod::io
