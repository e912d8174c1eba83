#pragma once
// The folder a file's path lies in ("." for a bare name): where its temporary goes and where
// writing is checked.
#include <filesystem>
#include <string>

namespace granmod::io::detail {

inline std::string folder_of(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace granmod::io::detail
