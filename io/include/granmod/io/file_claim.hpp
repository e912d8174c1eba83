#pragma once
// Claims between processes that share a folder, on one machine or on many (a cluster's shared
// file system): a write lock on a claim file, taken on the open file description (fcntl
// F_OFD_SETLK), so that two claims conflict whether they come from two processes or two threads
// of one, and the kernel (or the NFS server) drops the lock when its holder exits, killed or not.
// A claim is therefore never left stale by a task the scheduler killed.
#include <optional>
#include <string>

namespace granmod::io {

class FileClaim {
 public:
  /// Claims `path` (creating it) without waiting; nullopt while another holder has it. The file
  /// then names this holder (host and process) for whoever looks.
  static std::optional<FileClaim> try_claim(const std::string& path);
  /// Claims `path`, waiting for the holder before, if any, to let it go.
  static FileClaim wait_for(const std::string& path);

  FileClaim(FileClaim&& other) noexcept;
  FileClaim& operator=(FileClaim&& other) noexcept;
  FileClaim(const FileClaim&) = delete;
  FileClaim& operator=(const FileClaim&) = delete;
  /// Lets the claim go; the file stays.
  ~FileClaim();

  /// Removes the claim file, then lets the claim go: for a claim whose work is done. A process
  /// that opened the file before it went finds, once it holds the lock, that the name no longer
  /// leads to it, and claims afresh.
  void remove_and_release();

 private:
  FileClaim(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

}  // namespace granmod::io
