// The readers on files written here: unit styles, boxes, tables, contact dumps, and every
// kind of bad input refused with the file, the line and the field named.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "granmod/base/errors.hpp"
#include "granmod/interop/import.hpp"
#include "granmod/interop/lammps.hpp"
#include "granmod/interop/text_table.hpp"
#include "scratch_file.hpp"

using namespace granmod;
using namespace granmod::interop;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

// Eight spheres of diameter D on a simple cubic lattice of spacing 2D in a cube of edge 4D.
std::string cube_atoms(double diameter, double density, const std::string& style = "# sphere") {
  std::string rows;
  int id = 1;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      for (int k = 0; k < 2; ++k) {
        rows += std::to_string(id++) + " 1 " + std::to_string(diameter) + " " + std::to_string(density) + " " +
                std::to_string((2 * i + 0.5) * diameter) + " " + std::to_string((2 * j + 0.5) * diameter) + " " +
                std::to_string((2 * k + 0.5) * diameter) + "\n";
      }
    }
  }
  return "\nAtoms " + style + "\n\n" + rows;
}

std::string cube_header(double edge, const std::string& title = "LAMMPS data file") {
  const std::string e = std::to_string(edge);
  return title + "\n\n8 atoms\n1 atom types\n\n0 " + e + " xlo xhi\n0 " + e + " ylo yhi\n0 " + e + " zlo zhi\n";
}

std::string refusal(const std::function<void()>& read) {
  try {
    read();
  } catch (const InvalidArgument& error) {
    return error.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("unit styles convert to SI, and a file's own style is used or checked", "[interop][units]") {
  // cgs: cm, g/cm^3, cm/s, rad/s.
  const std::string velocities =
      "\nVelocities\n\n1 1 2 3 4 5 6\n2 0 0 0 0 0 0\n3 0 0 0 0 0 0\n4 0 0 0 0 0 0\n"
      "5 0 0 0 0 0 0\n6 0 0 0 0 0 0\n7 0 0 0 0 0 0\n8 0 0 0 0 0 0\n";
  const std::string cgs = write_temporary(
      "cgs.data", cube_header(0.08, "LAMMPS data file via write_data, version 2 Aug 2023, timestep = 0, units = cgs") +
                      cube_atoms(0.02, 2.5) + velocities);
  const auto p = read_lammps_data(cgs);
  CHECK(p.units == "cgs");
  CHECK_THAT(p.particles.radius[0], WithinRel(1e-4, 1e-12));
  CHECK_THAT(p.cell.volume(), WithinRel(std::pow(8e-4, 3), 1e-12));
  CHECK_THAT(p.density[0], WithinRel(2500.0, 1e-12));
  CHECK_THAT(p.particles.velocity[0].y, WithinRel(0.02, 1e-12));
  CHECK_THAT(p.particles.angular_velocity[0].z, WithinRel(6.0, 1e-12));
  CHECK_THAT(refusal([&] { read_lammps_data(cgs, {LammpsUnits::si}); }), Contains("the file says units cgs"));
  // micro: um and pg/um^3 (= 1000 kg/m^3), um/us = m/s, 1/us.
  const std::string micro = write_temporary("micro.data", cube_header(800) + cube_atoms(200, 2.5) + velocities);
  const auto q = read_lammps_data(micro, {LammpsUnits::micro});
  CHECK_THAT(q.particles.radius[0], WithinRel(1e-4, 1e-12));
  CHECK_THAT(q.density[0], WithinRel(2500.0, 1e-12));
  CHECK_THAT(q.particles.velocity[0].x, WithinRel(1.0, 1e-12));
  CHECK_THAT(q.particles.angular_velocity[0].x, WithinRel(4e6, 1e-12));
  CHECK_THAT(refusal([] { parse_lammps_units("lj", "--units"); }), Contains("lj"));
}

TEST_CASE("boxes: a general triclinic data file and a tilted dump give their lattices", "[interop][box]") {
  const std::string general = write_temporary(
      "general.data", std::string("LAMMPS data file\n\n8 atoms\n1 atom types\n\n") +
                          "0.0008 0 0 avec\n0.0001 0.0008 0 bvec\n0 0.0002 0.0008 cvec\n-0.001 0 0.001 abc origin\n" +
                          cube_atoms(0.0002, 2500));
  const auto g = read_lammps_data(general);
  CHECK(g.cell.lattice().m[0][1] == 0.0001);
  CHECK(g.cell.lattice().m[1][2] == 0.0002);
  CHECK_THAT(g.cell.volume(), WithinRel(std::pow(8e-4, 3), 1e-12));
  // Positions are taken relative to the origin, then wrapped: the first sphere sat at
  // (1e-4, 1e-4, 1e-4), origin (-1e-3, 0, 1e-3).
  const auto s = g.cell.to_fractional(g.particles.position[0]);
  CHECK(s.x >= 0);
  CHECK(s.x < 1);
  // A dump of a tilted box gives the bounds of its bounding box: xlo_bound = xlo + min(0, xy, xz, xy + xz).
  const std::string dump = write_temporary(
      "tilted.dump",
      "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
      "-0.0002 0.0011 -0.0002\n0 0.0011 0.0003\n0 0.001 0\nITEM: ATOMS id x y z radius\n1 0.0005 0.0005 0.0005 0.0001\n"
      "ITEM: TIMESTEP\n9\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n"
      "-0.0002 0.0011 -0.0002\n0 0.0011 0.0003\n0 0.001 0\nITEM: ATOMS id x y z radius\n1 0.0004 0.0005 0.0005 "
      "0.0001\n");
  const auto d = read_lammps_dump(dump, {}, 5);
  CHECK(d.timestep == 5);
  // xy = -2e-4, xz = 3e-4 (yz = 0): xlo = -2e-4 - (-2e-4) = 0, xhi = 1.1e-3 - 3e-4 = 8e-4.
  CHECK_THAT(d.cell.lattice().m[0][0], WithinRel(8e-4, 1e-12));
  CHECK(d.cell.lattice().m[0][1] == -0.0002);
  CHECK(d.cell.lattice().m[0][2] == 0.0003);
  CHECK_THAT(d.cell.lattice().m[1][1], WithinRel(1.1e-3, 1e-12));
  CHECK(read_lammps_dump(dump).timestep == 9);  // the last snapshot by default
  CHECK_THAT(refusal([&] { read_lammps_dump(dump, {}, 7); }), Contains("no snapshot at timestep 7"));
}

TEST_CASE("a plain x y z r table (YADE's export.text) with its cell given apart", "[interop][table]") {
  const std::string table =
      write_temporary("yade.txt",
                      "#format x_y_z_r\n0.0001 0.0001 0.0001 0.0001\n0.0003,0.0001,0.0001,0.0001\n"
                      "0.0011 0.0001 0.0001 0.0001\n");
  dem::Mat3 lattice{};
  lattice.m[0][0] = lattice.m[1][1] = lattice.m[2][2] = 0.001;
  const auto t = read_text_table(table, lattice, {0, 0, 0});
  REQUIRE(t.particles.size() == 3);
  CHECK(t.particles.id[2] == 3);
  CHECK_THAT(t.particles.position[2].x, WithinRel(0.0001, 1e-9));  // wrapped into the cell
  // Columns past r only where the file says what they are (YADE's textExt), never dropped unsaid.
  const auto ext = read_text_table(
      write_temporary("yade_ext.txt", "#format x_y_z_r_matId\n0.0001 0.0001 0.0001 0.0001 3\n"), lattice, {0, 0, 0});
  CHECK(ext.particles.size() == 1);
  CHECK_THAT(refusal([&] {
               read_text_table(write_temporary("five.txt", "0.0001 0.0001 0.0001 0.0001 3\n"), lattice, {0, 0, 0});
             }),
             Contains("five.txt:1: 5 columns"));
  const auto named = read_text_table(write_temporary("named.txt", "id x y z radius\n7 0.0002 0.0001 0.0001 0.0001\n"),
                                     lattice, {0, 0, 0});
  CHECK_THAT(named.particles.position[0].x, WithinRel(0.0002, 1e-9));
  dem::Mat3 lattice_mm{};  // a table in mm
  lattice_mm.m[0][0] = lattice_mm.m[1][1] = lattice_mm.m[2][2] = 1.0;
  const auto mm = read_text_table(write_temporary("mm.txt", "x y z r\n0.1 0.1 0.1 0.1\n"), lattice_mm, {0, 0, 0}, 1e-3);
  CHECK_THAT(mm.particles.radius[0], WithinRel(1e-4, 1e-12));
}

TEST_CASE("contact dumps: pairs not touching and pairs listed twice are counted, not used", "[interop][contacts]") {
  const std::string dump = write_temporary(
      "two.dump",
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS pp pp pp\n0 0.001\n0 0.001\n0 0.001\n"
      "ITEM: ATOMS id x y z radius\n1 0.0001 0.0001 0.0001 0.0001\n2 0.000299 0.0001 0.0001 0.0001\n"
      "3 0.0006 0.0006 0.0006 0.0001\n");
  auto scene = scene_from(read_lammps_dump(dump), {theory::Material::glass(), std::nullopt, 0.5});
  const std::string contacts = write_temporary(
      "two.contacts",
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS pp pp pp\n0 0.001\n0 0.001\n0 0.001\n"
      "ITEM: ENTRIES index c_1[1] c_1[2] c_2[1] c_2[2] c_2[3] c_2[4]\n1 1 2 0.01 0 0.002 0\n"
      "2 2 1 0.01 0 -0.002 0\n3 1 3 0 0 0 0\n");
  const auto read = read_lammps_contacts(contacts);
  REQUIRE(read.has_forces);
  const auto report = set_springs(scene, read);
  CHECK(report.touching == 1);
  CHECK(report.duplicates == 1);
  CHECK(report.not_touching == 1);
  REQUIRE(scene.history.size() == 1);
  // The spring is the force on the second by the first: the opposite of p1 p2 p3 on patom1.
  const auto& h = scene.history[0];
  const double sign = scene.particles.id[h.first] == 1 ? 1.0 : -1.0;
  CHECK(sign * h.tangential_force.y == -0.002);
  // The same pair again with another force is an error; so is an id not in the packing.
  const std::string conflicting =
      write_temporary("conflicting.contacts",
                      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n2\nITEM: ENTRIES a b f t1 t2 t3\n"
                      "1 2 0.01 0 0.002 0\n2 1 0.01 0 0.002 0\n");
  CHECK_THAT(refusal([&] { set_springs(scene, read_lammps_contacts(conflicting)); }),
             Contains("conflicting.contacts:7: the pair 2 1 again (first on line 6), with other forces"));
  const std::string stranger =
      write_temporary("stranger.contacts", "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n1\nITEM: ENTRIES a b\n1 9\n");
  CHECK_THAT(refusal([&] { set_springs(scene, read_lammps_contacts(stranger)); }),
             Contains("stranger.contacts:6: atom id 9 is not in the packing"));
  // Columns by name.
  const auto named = read_lammps_contacts(conflicting, {"b", "a"});
  CHECK(!named.has_forces);
  CHECK(named.contacts[0].first_id == 2);
}

TEST_CASE("bad files are refused naming the file, the line and the field", "[interop][bad]") {
  const std::string header = cube_header(0.0008);
  const std::string atoms = cube_atoms(0.0002, 2500);
  struct Case {
    const char* what;
    std::string text;
    std::string message;
  };
  const std::string d =
      "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 0.001\n0 0.001\n0 0.001\n";
  const std::vector<Case> data_cases{
      {"unknown atom style", header + cube_atoms(0.0002, 2500, "# atomic"), ":10: Atoms: atom style 'atomic'"},
      {"count mismatch", cube_header(0.0008).replace(cube_header(0.0008).find("8 atoms"), 7, "9 atoms") + atoms,
       ":10: Atoms: 8 rows, the header says 9 atoms"},
      {"missing column", header + atoms.substr(0, atoms.rfind("8 1")) + "8 1 0.0002 2500 0.0001 0.0001\n",
       ":19: Atoms: 6 columns; atom_style sphere has 7 or 10"},
      {"thin box", cube_header(0.0003) + atoms, "thinner than two diameters"},
      {"repeated id", header + atoms.substr(0, atoms.rfind("8 1")) + "7 1 0.0002 2500 0 0 0\n",
       ":19: atom id 7 given twice (first on line 18)"},
      {"not finite", header + atoms.substr(0, atoms.rfind("8 1")) + "8 1 0.0002 2500 nan 0 0\n",
       ":19: x: must be finite, got 'nan'"},
      {"not a number", header + atoms.substr(0, atoms.rfind("8 1")) + "8 1 0.0002 2500 0.1x 0 0\n",
       ":19: x: not a number: '0.1x'"},
      {"zero diameter", header + atoms.substr(0, atoms.rfind("8 1")) + "8 1 0 2500 0 0 0\n",
       ":19: diameter: must be > 0"},
      {"unknown header", "LAMMPS data file\n\n8 atoms\n8 marbles\n" + header.substr(header.find("1 atom")) + atoms,
       ":4: unknown header line '8 marbles'"},
      {"no atoms line", "LAMMPS data file\n\n0 0.001 xlo xhi\n", "no 'N atoms' line"},
      {"unknown section", header + atoms + "\nCharges\n\n1 0.5\n", "unknown section 'Charges'"},
      {"velocity of a stranger", header + atoms + "\nVelocities\n\n9 0 0 0 0 0 0\n", "Velocities: 1 rows for 8 atoms"},
      {"ellipsoids", "LAMMPS data file\n\n8 atoms\n8 ellipsoids\n", ":4: ellipsoids: granmod reads spheres only"},
  };
  for (const auto& c : data_cases) {
    INFO(c.what);
    const std::string path = write_temporary("bad.data", c.text);
    const std::string message = refusal([&] { read_lammps_data(path); });
    CHECK_THAT(message, Contains(path) && Contains(c.message));
  }
  const std::vector<Case> dump_cases{
      {"no radius", d + "ITEM: ATOMS id x y z\n1 0 0 0\n", ":9: no 'radius' or 'diameter' column"},
      {"no id", d + "ITEM: ATOMS x y z radius\n0 0 0 0.0001\n", ":9: no 'id' column"},
      {"half a position", d + "ITEM: ATOMS id x y radius\n1 0 0 0.0001\n", ":9: column 'x' without 'z'"},
      {"short row", d + "ITEM: ATOMS id x y z radius\n1 0 0 0.0001\n", ":10: 4 values for 5 columns"},
      {"walls",
       "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp ff pp\n0 1\n0 1\n0 1\n"
       "ITEM: ATOMS id x y z radius\n1 0 0 0 0.0001\n",
       ":5: box: granmod's cell is periodic in x, y and z (pp pp pp), the dump says 'pp ff pp'"},
      {"truncated", d + "ITEM: ATOMS id x y z radius\n", "the file ends before the 1 rows"},
      {"not a dump", "hello\n", ":1: expected an 'ITEM:' line"},
      {"lj units", "ITEM: UNITS\nlj\n" + d + "ITEM: ATOMS id x y z radius\n1 0 0 0 0.0001\n",
       ":2: units: unit style 'lj'"},
  };
  for (const auto& c : dump_cases) {
    INFO(c.what);
    const std::string path = write_temporary("bad.dump", c.text);
    CHECK_THAT(refusal([&] { read_lammps_dump(path); }), Contains(path) && Contains(c.message));
  }
  const std::string entries = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n1\nITEM: ENTRIES ";
  const std::vector<Case> contact_cases{
      {"three columns", entries + "a b c\n1 2 3\n", ":5: the columns 'a b c' are not 2"},
      {"self contact", entries + "a b\n2 2\n", ":6: a contact of atom 2 with itself"},
      {"fraction id", entries + "a b\n1.5 2\n", ":6: patom1: must be a whole number"},
  };
  for (const auto& c : contact_cases) {
    INFO(c.what);
    const std::string path = write_temporary("bad.contacts", c.text);
    CHECK_THAT(refusal([&] { read_lammps_contacts(path); }), Contains(path) && Contains(c.message));
  }
  CHECK_THAT(refusal([] { read_lammps_data("/nonexistent/granmod.data"); }), Contains("cannot read"));
  // Two densities in one file, and no --density.
  const std::string mixed =
      write_temporary("mixed.data", header + atoms.substr(0, atoms.rfind("8 1")) + "8 1 0.0002 2600 0 0 0\n");
  CHECK_THAT(refusal([&] { scene_from(read_lammps_data(mixed), {}); }), Contains("densities from 2500 to 2600"));
}
