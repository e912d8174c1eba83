// granmod export-lammps: the same scene as a LAMMPS data file and input script, so one packing
// runs in both codes (same contact law, material and time step).
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "atomic_file.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

struct ExportArguments {
  std::string file;
  std::string out_dir;
  std::string dt;
  std::string steps = "1000";
  std::string style = "granular";
};

// LAMMPS wants a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz): rotate the cell and every vector
// into that frame (a QR decomposition of the lattice).
struct LammpsFrame {
  Mat3 rotation;  // rows: the new axes
  double lx, ly, lz, xy, xz, yz;
};

LammpsFrame lammps_frame(const Cell& cell) {
  const Mat3& h = cell.lattice();
  const Vec3 a{h.m[0][0], h.m[1][0], h.m[2][0]}, b{h.m[0][1], h.m[1][1], h.m[2][1]}, c{h.m[0][2], h.m[1][2], h.m[2][2]};
  LammpsFrame f{};
  f.lx = norm(a);
  const Vec3 e1 = (1.0 / f.lx) * a;
  f.xy = dot(b, e1);
  const Vec3 b_perp = b - f.xy * e1;
  f.ly = norm(b_perp);
  const Vec3 e2 = (1.0 / f.ly) * b_perp;
  const Vec3 e3 = cross(e1, e2);
  f.xz = dot(c, e1);
  f.yz = dot(c, e2);
  f.lz = dot(c, e3);
  for (int k = 0; k < 3; ++k) {
    f.rotation.m[0][k] = e1[k];
    f.rotation.m[1][k] = e2[k];
    f.rotation.m[2][k] = e3[k];
  }
  return f;
}

int run_export(const ExportArguments& a) {
  const std::string style = parse_choice("--style", a.style, {"granular", "gran/hertz/history"});
  const double steps = parse_number("--steps", a.steps);
  if (steps < 1 || steps != std::floor(steps))
    throw UsageError("--steps: must be a whole number >= 1, got '" + a.steps + "'");
  PackingData data;
  as_usage_error([&] { data = read_packing(a.file); });  // its errors name the file
  const Scene& scene = data.scene;
  double dt = 0.0;
  if (a.dt.empty()) {
    dt = 0.2 * Engine<FrictionlessHertz>(scene, {}).critical_time_step();
    if (!std::isfinite(dt)) throw UsageError("--dt: the packing has no contacts to set a time step from; give --dt");
  } else {
    dt = parse_number("--dt", a.dt);
    if (!(dt > 0)) throw UsageError("--dt: must be > 0 s, got '" + a.dt + "'");
  }
  require_writable_folder("--out", a.out_dir);
  const LammpsFrame frame = lammps_frame(scene.cell);
  const bool triclinic = std::abs(frame.xy) + std::abs(frame.xz) + std::abs(frame.yz) > 1e-12 * frame.lx;
  const auto& p = scene.particles;
  std::ostringstream data_file, deck;
  {
    std::ostringstream& out = data_file;
    out << std::setprecision(17);
    out << "LAMMPS data file written by granmod " << GRANMOD_VERSION << " from " << a.file << "\n\n"
        << p.size() << " atoms\n1 atom types\n\n"
        << 0.0 << " " << frame.lx << " xlo xhi\n"
        << 0.0 << " " << frame.ly << " ylo yhi\n"
        << 0.0 << " " << frame.lz << " zlo zhi\n";
    if (triclinic) out << frame.xy << " " << frame.xz << " " << frame.yz << " xy xz yz\n";
    out << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 x = frame.rotation * scene.cell.wrap(p.position[i]);
      out << i + 1 << " 1 " << 2 * p.radius[i] << " " << scene.material.density << " " << x.x << " " << x.y << " "
          << x.z << "\n";
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 v = frame.rotation * p.velocity[i], w = frame.rotation * p.angular_velocity[i];
      out << i + 1 << " " << v.x << " " << v.y << " " << v.z << " " << w.x << " " << w.y << " " << w.z << "\n";
    }
  }
  const double mu = scene.material.elastic.shear_modulus(), nu = scene.material.elastic.poisson_ratio();
  const double young = 2 * mu * (1 + nu);
  // Identical spheres: E* = mu/(1-nu), G* = mu/(2(2-nu)) (SPEC 1), the same constants LAMMPS
  // derives from (E, nu) in hertz/material + mindlin; gran/hertz/history takes Kn = (4/3) E*
  // and Kt = 8 G* directly.
  const double kn = 4.0 / 3.0 * mu / (1 - nu), kt = 8 * mu / (2 * (2 - nu));
  const double skin = EngineOptions{}.skin_fraction * 2 * p.radius[0];  // the engine's own skin
  {
    std::ostringstream& out = deck;
    out << std::setprecision(17);
    out << "# LAMMPS input written by granmod " << GRANMOD_VERSION << " for " << a.file << "\n"
        << "# Same scene: Hertz normal force, incremental Mindlin tangential force capped by Coulomb\n"
        << "# friction mu_f, no damping, no gravity, periodic cell. LAMMPS starts with zero tangential\n"
        << "# springs: the packing file's spring history does not carry over.\n"
        << "units si\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
        << "read_data packing.data\n"
        << "neighbor " << skin << " bin\nneigh_modify delay 0 every 1 check yes\n";
    if (style == "granular") {
      out << "pair_style granular\n"
          << "pair_coeff * * hertz/material " << young << " 0.0 " << nu << " tangential mindlin/force NULL 0.0 "
          << scene.contact.friction << " damping viscoelastic\n";
    } else {
      out << "pair_style gran/hertz/history " << kn << " " << kt << " 0.0 0.0 " << scene.contact.friction << " 0\n"
          << "pair_coeff * *\n";
    }
    out << "fix integrate all nve/sphere\n"
        << "timestep " << dt << "\n"
        << "thermo_style custom step atoms ke press\nthermo " << static_cast<long long>(steps) << "\n"
        << "run " << static_cast<long long>(steps) << "\n";
  }
  try {
    io::write_file_atomically(a.out_dir + "/packing.data", data_file.str());
    io::write_file_atomically(a.out_dir + "/in.granmod", deck.str());
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  std::cout << "wrote " << a.out_dir << "/packing.data and " << a.out_dir << "/in.granmod (" << style
            << ", dt = " << exact(dt) << " s, " << static_cast<long long>(steps) << " steps"
            << (triclinic ? ", triclinic cell" : "") << ")\n"
            << "run: cd " << a.out_dir << " && lmp -in in.granmod\n";
  return 0;
}

}  // namespace

Command add_export_lammps_command(CLI::App& parent) {
  auto a = std::make_shared<ExportArguments>();
  CLI::App* app = parent.add_subcommand(
      "export-lammps",
      "Write a packing as a LAMMPS data file (atom_style sphere, full precision; a triclinic box\n"
      "when the cell is sheared) and an input script for the same scene, contact law, material\n"
      "and time step. The tangential spring history is not carried over.");
  app->add_option("FILE", a->file, "Packing file")->required();
  app->add_option("--out", a->out_dir, "Directory to write packing.data and in.granmod into")->required();
  app->add_option("--dt", a->dt, "Time step in s; default 0.2 sqrt(m*/K_N) of the stiffest contact");
  app->add_option("--steps", a->steps, "Steps in the input script's run")->capture_default_str();
  app->add_option("--style", a->style, "granular (hertz/material + mindlin/force) or gran/hertz/history")
      ->capture_default_str();
  return {app, [a] { return run_export(*a); }};
}

}  // namespace granmod::cli
