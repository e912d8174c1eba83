// ParaView files: the displacement fields a probe's states are drawn with, against a
// displacement made by hand, and the particle file's numbers read back exactly.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "granmod/interop/vtk.hpp"

using namespace granmod;
using namespace granmod::interop;

TEST_CASE("displacements: the part beyond the cell's affine map is what was added to it", "[interop][vtk]") {
  dem::Scene from;
  from.cell = dem::Cell::cube(1e-3);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  from.particles.resize(50);
  for (auto& x : from.particles.position) x = 1e-3 * dem::Vec3{unit(random), unit(random), unit(random)};
  for (auto& r : from.particles.radius) r = 5e-5;
  dem::Mat3 gradient{};  // a shear and a compression
  gradient.m[0][1] = 2e-4;
  gradient.m[2][2] = -1e-4;
  dem::Scene to = from;
  to.cell.deform(gradient);
  std::vector<dem::Vec3> added;
  for (auto& x : to.particles.position) {
    added.push_back(1e-7 * dem::Vec3{unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5});
    x = (dem::Mat3::identity() + gradient) * x + added.back();
  }
  // One particle crossed the cell's face: its image, not its jump, is the displacement.
  to.particles.position[3] = to.particles.position[3] + to.cell.to_cartesian({1, 0, 0});
  const auto d = displacements(from, to);
  for (std::size_t i = 0; i < added.size(); ++i) {
    CHECK(norm(d.non_affine[i] - added[i]) < 1e-18);
    CHECK(norm(d.total[i] - (gradient * from.particles.position[i] + added[i])) < 1e-18);
  }
}

TEST_CASE("a particle file holds the state's numbers exactly, with one vertex per particle", "[interop][vtk]") {
  dem::MeasuredScene state;
  state.scene.cell = dem::Cell::cube(1e-3);
  state.scene.particles.resize(2);
  state.scene.particles.position = {{1e-4, 2e-4, 3e-4}, {2.9e-4, 2e-4, 3e-4}};
  state.scene.particles.radius = {1.0 / 10000.0 + 1e-19, 1e-4};
  state.contacts.push_back({0, 1, {1.9e-4, 0, 0}, 1e-5, 0.25, {0.25, 0, 0}, {0, 0, 0}});
  const auto folder = std::filesystem::temp_directory_path() / ("granmod-vtk-" + std::to_string(getpid()));
  std::filesystem::create_directories(folder);
  granmod::io::FileSet set(folder.string());
  const auto files = add_vtk_state(set, {"two", &state, {}, {}, {}});
  set.commit();
  REQUIRE(files.size() == 3);
  std::ifstream in(folder / files[0]);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  CHECK(xml.find("NumberOfPoints=\"2\" NumberOfVerts=\"2\"") != std::string::npos);
  // The radius array, read back: the same doubles.
  const auto at = xml.find("Name=\"radius\"");
  REQUIRE(at != std::string::npos);
  std::istringstream values(xml.substr(xml.find('>', at) + 1));
  double r0 = 0, r1 = 0;
  values >> r0 >> r1;
  CHECK(r0 == state.scene.particles.radius[0]);
  CHECK(r1 == 1e-4);
  // Net force: the contact pushes the second particle by +0.25 N along x, the first by -0.25 N.
  const auto force = xml.find("Name=\"force\"");
  std::istringstream f(xml.substr(xml.find('>', force) + 1));
  double f0x = 0, f0y = 0, f0z = 0, f1x = 0;
  f >> f0x >> f0y >> f0z >> f1x;
  CHECK(f0x == -0.25);
  CHECK(f1x == 0.25);
  std::filesystem::remove_all(folder);
}

TEST_CASE("a file set moves in whole: the family's stale files go, the staging and marker leave no trace",
          "[interop][io]") {
  namespace fs = std::filesystem;
  const auto folder = fs::temp_directory_path() / ("granmod-set-" + std::to_string(getpid())) / "deck";
  fs::remove_all(folder.parent_path());
  {
    granmod::io::FileSet first(folder.string(), {"a.txt", "b.txt"});
    first.add("a.txt", "one a");
    first.add("b.txt", "one b");
    CHECK_FALSE(fs::exists(folder));  // nothing is made before the commit
    first.commit();
  }
  std::ofstream(folder / "mine.txt") << "the user's own file";
  granmod::io::FileSet second(folder.string(), {"a.txt", "b.txt"});
  second.add("a.txt", "two a");
  second.commit();
  auto read = [&](const char* name) {
    std::ifstream in(folder / name);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  CHECK(read("a.txt") == "two a");
  CHECK_FALSE(fs::exists(folder / "b.txt"));         // of the family, not rewritten: removed with the set
  CHECK(read("mine.txt") == "the user's own file");  // not of the family: kept
  CHECK_FALSE(granmod::io::holds_incomplete_set(folder.string()));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(folder)) ++entries;
  CHECK(entries == 2);
  std::ofstream(folder / granmod::io::incomplete_set_marker) << "stopped";
  CHECK(granmod::io::holds_incomplete_set(folder.string()));
  fs::remove_all(folder.parent_path());
}
