// Extended XYZ: granmod's frames read back to the bit in a sheared triclinic cell, a frame
// written as ASE writes it (rows of Lattice, an Origin, unit style, extra columns), the last of
// several frames, and every kind of bad input refused with the file and line named.
#include <catch2/catch.hpp>

#include "granmod/base/errors.hpp"
#include "granmod/interop/detect.hpp"
#include "granmod/interop/extxyz.hpp"
#include "scratch_file.hpp"

using namespace granmod;
using namespace granmod::interop;
using Catch::Matchers::Contains;

namespace {

std::string frame_refusal(const std::string& text) {
  const std::string path = write_temporary("bad.xyz", text);
  try {
    read_extxyz(path, {});
  } catch (const InvalidArgument& error) {
    return error.what();
  }
  return "(accepted)";
}

// Two spheres in a cell whose b vector leans along a: a = (L, 0, 0), b = (L/2, L, 0), c = (0, 0, L).
dem::Scene sheared_pair() {
  const double edge = 1e-3;
  dem::Mat3 lattice{};  // columns a, b, c
  lattice.m[0][0] = lattice.m[1][1] = lattice.m[2][2] = edge;
  lattice.m[0][1] = edge / 2;
  dem::Scene scene;
  scene.cell = dem::Cell(lattice);
  scene.particles.resize(2);
  scene.particles.position = {{0.1e-3, 0.2e-3, 0.3e-3}, {1.2e-3 / 3, 0.7e-3, 0.9e-3}};
  scene.particles.radius = {1e-4, 1.3e-4 / 3};
  scene.particles.id = {7, 42};
  scene.particles.velocity = {{1e-3, -2e-3, 0.1}, {0, 0, 1.0 / 7}};
  scene.particles.angular_velocity = {{0, 3.0, 0}, {-1.0 / 3, 0, 0}};
  scene.contact.friction = 0.3;
  return scene;
}

}  // namespace

TEST_CASE("extxyz: a frame granmod writes reads back to the bit, the cell's vectors as rows", "[interop][extxyz]") {
  const dem::Scene scene = sheared_pair();
  const std::string text = extxyz_text(scene, std::vector<int>{0, 0});
  // ASE's row convention: the first three numbers of Lattice are a, the next three b.
  CHECK_THAT(text, Contains("Lattice=\"0.001 0 0 5e-04 0.001 0 0 0 0.001\""));
  CHECK_THAT(text, Contains("pbc=\"T T T\"") && Contains("friction=0.3") && Contains(":coordination:I:1"));
  const std::string path = write_temporary("pair.xyz", text);
  CHECK(detect_format(path) == ParticleFormat::extxyz);
  const ImportedParticles back = read_extxyz(path, {});
  CHECK(back.format == "extended XYZ");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) CHECK(back.cell.lattice().m[r][c] == scene.cell.lattice().m[r][c]);
  CHECK(back.particles.id == scene.particles.id);
  CHECK(back.particles.radius == scene.particles.radius);
  for (std::size_t i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) {
      CHECK(back.particles.position[i][k] == scene.particles.position[i][k]);
      CHECK(back.particles.velocity[i][k] == scene.particles.velocity[i][k]);
      CHECK(back.particles.angular_velocity[i][k] == scene.particles.angular_velocity[i][k]);
    }
  }
}

TEST_CASE("extxyz: ASE's frame, with an origin, a unit style and columns granmod leaves out", "[interop][extxyz]") {
  // As ase.io.write writes it: species first, fixed-point numbers, an info key of its own.
  const std::string path = write_temporary("ase.xyz",
                                           "2\n"
                                           "Lattice=\"1000.0 0.0 0.0 0.0 1000.0 0.0 0.0 0.0 1000.0\" "
                                           "Properties=species:S:1:pos:R:3:radius:R:1:charge:R:1 Origin=\"-500 0 0\" "
                                           "units=micro energy=1.5 pbc=\"T T T\"\n"
                                           "Si   -400.00000000  100.00000000  100.00000000  100.00000000 0.0\n"
                                           "Si    400.00000000  500.00000000  900.00000000   50.00000000 0.0\n");
  CHECK(detect_format(path) == ParticleFormat::extxyz);
  const ImportedParticles p = read_extxyz(path, {});
  CHECK(p.units == "micro");
  CHECK(p.particles.id == std::vector<std::uint64_t>{1, 2});
  CHECK(p.particles.radius[0] == Approx(1e-4).epsilon(1e-15));
  // Positions from the origin, in metres.
  CHECK(p.particles.position[0].x == Approx(1e-4).epsilon(1e-12));
  CHECK(p.particles.position[1].x == Approx(9e-4).epsilon(1e-12));
  CHECK(p.particles.position[1].z == Approx(9e-4).epsilon(1e-12));
  CHECK(p.cell.volume() == Approx(1e-9).epsilon(1e-12));
  CHECK_FALSE(p.has_velocities);
}

TEST_CASE("extxyz: the last frame of a trajectory, and a diameter for a file without radii", "[interop][extxyz]") {
  const std::string frame = "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3\nX 0.1 0.2 0.3\n";
  const std::string moved = "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3\nX 0.5 0.2 0.3\n";
  const std::string path = write_temporary("trajectory.xyz", frame + moved);
  CHECK_THAT(frame_refusal(frame + moved),
             Contains("bad.xyz:5: Properties: no radius:R:1 column; give every sphere's diameter"));
  const ImportedParticles p = read_extxyz(path, {}, 0.2);
  CHECK(p.particles.position[0].x == 0.5);
  CHECK(p.particles.radius[0] == 0.1);
}

TEST_CASE("extxyz: bad input is refused naming the file and line", "[interop][extxyz]") {
  const std::string head = "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1";
  CHECK_THAT(frame_refusal("1\nProperties=species:S:1:pos:R:3:radius:R:1\nX 0.1 0.1 0.1 0.1\n"),
             Contains("bad.xyz:2: no Lattice="));
  CHECK_THAT(frame_refusal(head + " pbc=\"T T F\"\nX 0.1 0.1 0.1 0.1\n"),
             Contains("bad.xyz:2: pbc=\"T T F\": granmod's cells are periodic in all three directions"));
  CHECK_THAT(frame_refusal(head + "\nX 0.1 0.1 0.1\n"), Contains("bad.xyz:3: 4 words; Properties announce 5"));
  CHECK_THAT(frame_refusal(head + "\nX 0.1 0.1 zero 0.1\n"), Contains("bad.xyz:3:"));
  CHECK_THAT(frame_refusal(head + "\nX 0.1 0.1 0.1 -0.1\n"), Contains("bad.xyz:3: radius: must be > 0"));
  CHECK_THAT(frame_refusal("3\nLattice=\"1 0 0 0 1 0 0 0 1\"\nX 0.1 0.1 0.1\n"),
             Contains("bad.xyz:1: the frame announces 3 particles"));
  CHECK_THAT(frame_refusal("1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=pos:R:2:radius:R:1\n0.1 0.1 0.1\n"),
             Contains("bad.xyz:2: Properties: no pos:R:3 column"));
  CHECK_THAT(frame_refusal("1\nLattice=\"1 0 0 0 1 0\" Properties=species:S:1:pos:R:3:radius:R:1\nX 0.1 0.1 0.1 0.1\n"),
             Contains("bad.xyz:2: Lattice: 9 numbers"));
  CHECK_THAT(frame_refusal("1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:Q:1\nX 0 0 0 0.1\n"),
             Contains("not S, R, I or L"));
  CHECK_THAT(frame_refusal(head + " units=lj\nX 0.1 0.1 0.1 0.1\n"), Contains("bad.xyz:2:"));
  CHECK_THAT(frame_refusal("two\n"), Contains("bad.xyz:1: a frame starts with its particle count"));
}
