// Reading LAMMPS's files (tests/interop/data, written by LAMMPS itself with make_fixture.lmp):
// the packing granmod reads has the stress, the per-particle forces and the contact forces that
// LAMMPS computed for it, and the data file, the dump and the scaled dump describe one packing.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/interop/import.hpp"
#include "granmod/interop/lammps.hpp"

using namespace granmod;
using namespace granmod::interop;

namespace {

std::string fixture(const std::string& name) { return std::string(GRANMOD_INTEROP_DATA) + "/" + name; }

// The last row of LAMMPS's thermo output: step, ke, the virial pressure and its components xx yy
// zz xy xz yz, volume.
std::vector<double> lammps_thermo() {
  std::ifstream in(fixture("lammps_thermo.txt"));
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  std::istringstream words(row);
  std::vector<double> v;
  for (double x; words >> x;) v.push_back(x);
  REQUIRE(v.size() == 10);
  return v;
}

// id -> (fx, fy, fz) as LAMMPS dumped them.
std::map<std::uint64_t, dem::Vec3> lammps_forces() {
  std::ifstream in(fixture("lammps_atoms.dump"));
  std::string line;
  std::vector<std::string> columns;
  while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
  }
  std::istringstream header(line.substr(11));
  for (std::string w; header >> w;) columns.push_back(w);
  const auto at = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  std::map<std::uint64_t, dem::Vec3> out;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<double> v;
    for (double x; words >> x;) v.push_back(x);
    out[static_cast<std::uint64_t>(v[at("id")])] = {v[at("fx")], v[at("fy")], v[at("fz")]};
  }
  return out;
}

dem::Scene lammps_scene(ImportedParticles particles, double friction = 0.3) {
  SceneChoices choices;
  choices.friction = friction;
  return scene_from(particles, choices);
}

}  // namespace

TEST_CASE("a LAMMPS dump and its contacts give LAMMPS's stress, particle forces and contact forces",
          "[interop][lammps]") {
  const auto particles = read_lammps_dump(fixture("lammps_atoms.dump"));
  REQUIRE(particles.particles.size() == 343);
  CHECK(particles.timestep == 272600);
  CHECK(particles.has_velocities);
  CHECK(particles.has_angular_velocities);
  dem::Scene scene = lammps_scene(particles);
  const auto contacts = read_lammps_contacts(fixture("lammps_contacts.dump"));
  REQUIRE(contacts.has_forces);
  const SpringReport report = set_springs(scene, contacts);
  CHECK(report.entries == contacts.contacts.size());
  CHECK(report.touching == report.entries);  // compute pair/local ... cutoff radius: touching pairs only
  CHECK(report.springs == report.touching);
  CHECK(report.beyond_coulomb == 0);
  // The same Hertz law and material (E = 69.6 GPa, nu = 0.2 is the paper's glass).
  CHECK(report.largest_normal_force_difference < 1e-10);

  const dem::Engine<dem::HertzMindlinCoulomb> engine(scene, {});
  CHECK(contact_count(engine) == report.touching);
  const auto thermo = lammps_thermo();
  const double p = thermo[2];
  const dem::Mat3 stress = contact_stress(engine);
  CHECK_THAT(stress.trace() / 3, Catch::Matchers::WithinRel(p, 1e-10));
  // LAMMPS's box is the cell as it is (restricted triclinic), so the components compare as they
  // are: its virial (compute pressure NULL virial) xx yy zz xy xz yz, each sum del_a f_b over the
  // pairs, is granmod's (1/V) sum f_b l_a, stress.m[b][a] (not symmetric before balance).
  const int component[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int k = 0; k < 6; ++k) {
    const int a = component[k][0], b = component[k][1];
    INFO("component " << a << b);
    CHECK(std::abs(stress.m[b][a] - thermo[3 + k]) < 1e-10 * p);
  }
  // Net force on each particle: normal and tangential parts of every contact, with LAMMPS's
  // sign of the tangential force (on patom1) carried into granmod's springs.
  const auto forces = lammps_forces();
  const double mean = dem::measure(engine).mean_normal_force;
  double worst = 0.0;
  for (std::size_t i = 0; i < engine.particles().size(); ++i) {
    worst = std::max(worst, norm(engine.forces()[i] - forces.at(engine.particles().id[i])));
  }
  CHECK(worst < 1e-9 * mean);
}

TEST_CASE("the data file, the dump and the scaled dump of one state are one packing", "[interop][lammps]") {
  const auto data = read_lammps_data(fixture("lammps_packing.data"));
  const auto dump = read_lammps_dump(fixture("lammps_atoms.dump"));
  const auto scaled = read_lammps_dump(fixture("lammps_scaled.dump"));
  CHECK(data.format == "LAMMPS data file");
  CHECK(scaled.units == "si");  // ITEM: UNITS si
  REQUIRE(data.particles.size() == dump.particles.size());
  REQUIRE(scaled.particles.size() == dump.particles.size());
  const double edge = std::cbrt(dump.cell.volume());
  for (const auto* other : {&data, &scaled}) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b)
        CHECK(std::abs(other->cell.lattice().m[a][b] - dump.cell.lattice().m[a][b]) < 1e-15 * edge);
    }
    std::map<std::uint64_t, std::size_t> at;
    for (std::size_t k = 0; k < other->particles.size(); ++k) at[other->particles.id[k]] = k;
    double worst = 0.0;
    for (std::size_t k = 0; k < dump.particles.size(); ++k) {
      const std::size_t j = at.at(dump.particles.id[k]);
      worst = std::max(worst, norm(dump.cell.minimum_image(other->particles.position[j] - dump.particles.position[k])));
      CHECK(other->particles.radius[j] == dump.particles.radius[k]);
    }
    CHECK(worst < 1e-13 * edge);
  }
  // Densities: the data file's column, and mass / volume from the scaled dump's masses.
  REQUIRE(data.density.size() == 343);
  CHECK(data.density[0] == 2500.0);
  REQUIRE(scaled.density.size() == 343);
  CHECK_THAT(scaled.density[7], Catch::Matchers::WithinRel(2500.0, 1e-12));
  CHECK(data.cell.lattice().m[0][1] > 0);  // the tilt survived
  CHECK(data.atom_types == 1);
}
