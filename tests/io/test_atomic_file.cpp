// Temporaries on a folder that several machines share (issue 40): each host judges only its own
// writers, since a pid means nothing on another machine.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "granmod/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {

std::string host() {
  char name[256] = {};
  REQUIRE(::gethostname(name, sizeof name - 1) == 0);
  return name;
}

void touch(const fs::path& path) { std::ofstream(path) << "half\n"; }

}  // namespace

TEST_CASE("the writer's tag is its pid and its host") {
  CHECK(granmod::io::writer_tag() == std::to_string(::getpid()) + "@" + host());
}

TEST_CASE("a write removes only the temporaries of gone writers of this host") {
  const fs::path folder = fs::temp_directory_path() / ("granmod-atomic-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path target = folder / "point.json";
  // pid 999999999 runs nowhere: gone here; on another host only that host may say so.
  const fs::path gone_here = folder / ("point.json.tmp.999999999@" + host());
  const fs::path gone_legacy = folder / "point.json.tmp.999999999";
  const fs::path other_host = folder / "point.json.tmp.999999999@not-this-host.example";
  for (const auto& p : {gone_here, gone_legacy, other_host}) touch(p);
  granmod::io::write_file_atomically(target.string(), "{}\n");
  CHECK(fs::exists(target));
  CHECK_FALSE(fs::exists(gone_here));
  CHECK_FALSE(fs::exists(gone_legacy));
  CHECK(fs::exists(other_host));
  fs::remove_all(folder);
}

TEST_CASE("a folder's sweep removes every gone writer's temporary of this host, whatever its file") {
  const fs::path folder = fs::temp_directory_path() / ("granmod-sweep-tmp-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  const fs::path gone_here = folder / ("a.json.tmp.999999999@" + host());
  const fs::path gone_legacy = folder / "b.json.tmp.999999999";
  const fs::path other_host = folder / "c.json.tmp.999999999@not-this-host.example";
  const fs::path running_here = folder / ("d.json.tmp." + granmod::io::writer_tag());
  const fs::path result = folder / "e.json";
  for (const auto& p : {gone_here, gone_legacy, other_host, running_here, result}) touch(p);
  granmod::io::remove_temporaries_of_gone_writers(folder.string());
  CHECK_FALSE(fs::exists(gone_here));
  CHECK_FALSE(fs::exists(gone_legacy));
  CHECK(fs::exists(other_host));
  CHECK(fs::exists(running_here));
  CHECK(fs::exists(result));
  fs::remove_all(folder);
}
