// Claims between tasks that share a folder (issue 40): one holder at a time, threads of one
// process included; released by exit, a SIGKILL included; a removed claim file never leaves two
// holders.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "granmod/io/file_claim.hpp"

namespace fs = std::filesystem;
using granmod::io::FileClaim;

namespace {

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("granmod-claim-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

}  // namespace

TEST_CASE("a claim has one holder at a time, also between two threads of one process") {
  const fs::path folder = fresh_folder("one");
  const std::string path = (folder / "unit.claim").string();
  {
    auto first = FileClaim::try_claim(path);
    REQUIRE(first.has_value());
    CHECK_FALSE(FileClaim::try_claim(path).has_value());
    bool other_thread_got_it = true;
    std::thread other([&] { other_thread_got_it = FileClaim::try_claim(path).has_value(); });
    other.join();
    CHECK_FALSE(other_thread_got_it);
    // The file names its holder.
    std::ifstream holder(path);
    std::string tag;
    holder >> tag;
    CHECK(tag.rfind(std::to_string(::getpid()) + "@", 0) == 0);
  }
  CHECK(FileClaim::try_claim(path).has_value());  // let go at the end of its scope
  CHECK(fs::exists(path));                        // and the file stays
  fs::remove_all(folder);
}

TEST_CASE("a holder killed by SIGKILL lets its claim go") {
  const fs::path folder = fresh_folder("kill");
  const std::string path = (folder / "unit.claim").string();
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    auto claim = FileClaim::try_claim(path);
    const char byte = claim ? 'y' : 'n';
    [[maybe_unused]] const ssize_t n = ::write(ready[1], &byte, 1);
    ::pause();
    ::_exit(0);
  }
  char byte = 0;
  REQUIRE(::read(ready[0], &byte, 1) == 1);
  CHECK(byte == 'y');
  CHECK_FALSE(FileClaim::try_claim(path).has_value());
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  CHECK(FileClaim::try_claim(path).has_value());
  ::close(ready[0]);
  ::close(ready[1]);
  fs::remove_all(folder);
}

TEST_CASE("a claim file removed by its finished holder is claimed afresh, never twice") {
  const fs::path folder = fresh_folder("remove");
  const std::string path = (folder / "unit.claim").string();
  auto first = FileClaim::try_claim(path);
  REQUIRE(first.has_value());
  // A waiter that opened the file while the first held it gets the lock only after the file is
  // gone, and must then hold a claim on the name as it is now.
  std::optional<FileClaim> waited;
  std::thread waiter([&] { waited.emplace(FileClaim::wait_for(path)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  first->remove_and_release();
  waiter.join();
  REQUIRE(waited.has_value());
  CHECK(fs::exists(path));                              // the waiter made the name anew
  CHECK_FALSE(FileClaim::try_claim(path).has_value());  // and holds what it names
  fs::remove_all(folder);
}
