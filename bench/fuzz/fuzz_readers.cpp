// libFuzzer harness for the readers of files a user hands granmod: the packing file, the force
// column reader of fit-forces, and the LAMMPS, table and extended XYZ readers of import. Each input is
// written to a file and read back by the reader the first byte picks. A refusal must be the
// reader's own error (granmod::InvalidArgument, or granmod::InputError), which the
// tool turns into status 2 with one line; anything else escaping, a crash, a hang or a
// sanitizer report is a finding. Built by bench/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/interop/extxyz.hpp"
#include "granmod/interop/force_column.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/interop/text_table.hpp"

namespace {

std::string scratch_path() {
  static const std::string path = "/tmp/granmod-fuzz-" + std::to_string(::getpid());
  return path;
}

void read_with(std::uint8_t reader, const std::string& path) {
  using namespace granmod;
  switch (reader % 7) {
    case 0:
      dem::read_packing(path);
      break;
    case 1:
      interop::read_force_column(path, "");
      break;
    case 2:
      interop::read_lammps_data(path);
      break;
    case 3:
      interop::read_lammps_dump(path);
      break;
    case 4:
      interop::read_lammps_contacts(path);
      break;
    case 6:
      interop::read_extxyz(path, {});
      break;
    default: {
      dem::Mat3 cell{};
      cell.m[0][0] = cell.m[1][1] = cell.m[2][2] = 1.0;
      interop::read_text_table(path, cell, {0, 0, 0});
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path = scratch_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    read_with(data[0], path);
  } catch (const granmod::InvalidArgument&) {
  } catch (const granmod::InputError&) {
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fuzz_readers: reader %d let through: %s\n", data[0] % 7, error.what());
    std::abort();
  }
  return 0;
}
