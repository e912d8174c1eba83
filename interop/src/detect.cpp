#include "granmod/interop/detect.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "granmod/theory/errors.hpp"

namespace granmod::interop {

std::string detect_format(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidArgument(path + ": cannot read: " + std::strerror(errno));
  std::string line;
  for (int k = 0; k < 50 && std::getline(in, line); ++k) {
    if (line.rfind("ITEM:", 0) == 0) return "lammps-dump";
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (k == 0 && (line.find("LAMMPS") != std::string::npos || line.find("LIGGGHTS") != std::string::npos)) {
      return "lammps-data";
    }
    if (line.find(" atoms") != std::string::npos || line.find("xlo xhi") != std::string::npos) return "lammps-data";
  }
  return "table";
}

}  // namespace granmod::interop
