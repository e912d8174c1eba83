#include "granmod/io/file_set.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "granmod/io/atomic_file.hpp"

namespace granmod::io {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, const std::error_code& error) {
  throw std::runtime_error(what + " " + path + ": " + error.message());
}

}  // namespace

FileSet::FileSet(std::string folder, std::vector<std::string> family)
    : folder_(std::move(folder)), family_(std::move(family)) {}

void FileSet::add(const std::string& name, std::string contents) {
  if (name.empty() || name.find('/') != std::string::npos) {
    throw std::invalid_argument("FileSet: a file name without '/', got '" + name + "'");
  }
  files_.emplace_back(name, std::move(contents));
}

void FileSet::commit() {
  const fs::path folder(folder_);
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) fail("cannot create the folder", folder_, error);
  remove_left_by_gone_writers(folder_, ".granmod-staging.");
  const fs::path staging = folder / (".granmod-staging." + writer_tag());
  fs::remove_all(staging, error);
  fs::create_directory(staging, error);
  if (error) fail("cannot create", staging.string(), error);
  try {
    for (const auto& [name, contents] : files_) write_file_atomically((staging / name).string(), contents);
  } catch (...) {
    fs::remove_all(staging, error);
    throw;
  }
  const std::string marker = (folder / incomplete_set_marker).string();
  write_file_atomically(marker,
                        "a set of files is being moved into this folder; if this file stays, the writer "
                        "was stopped: write the set again\n");
  for (const auto& name : family_) {
    const bool rewritten = std::any_of(files_.begin(), files_.end(), [&](const auto& f) { return f.first == name; });
    if (!rewritten) fs::remove(folder / name, error);
  }
  for (const auto& [name, contents] : files_) {
    fs::rename(staging / name, folder / name, error);
    if (error) fail("cannot move a file into", (folder / name).string(), error);
  }
  fs::remove_all(staging, error);
  if (std::remove(marker.c_str()) != 0) {
    throw std::runtime_error("cannot remove " + marker + ": " + std::strerror(errno));
  }
}

bool holds_incomplete_set(const std::string& folder) {
  std::error_code error;
  return fs::exists(fs::path(folder) / incomplete_set_marker, error);
}

}  // namespace granmod::io
