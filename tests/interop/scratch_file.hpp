#pragma once
// The readers' tests write their inputs here: a file NAME holding TEXT in this process's own
// folder under the system's temporary directory.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

inline std::string write_temporary(const std::string& name, const std::string& text) {
  const auto folder = std::filesystem::temp_directory_path() / ("granmod-interop-" + std::to_string(getpid()));
  std::filesystem::create_directories(folder);
  const std::string path = (folder / name).string();
  std::ofstream(path) << text;
  return path;
}
