// granmod export-lammps: the same scene as a LAMMPS data file and input script, so one packing
// runs in both codes (same contact law, material and time step).
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/file_set.hpp"
#include "granmod/io/writable.hpp"

namespace granmod::cli {
namespace {

using namespace granmod::dem;

struct ExportArguments {
  std::string file;
  std::string out_dir;
  std::string dt;
  std::string steps = "1000";
  std::string style = "granular";
  std::string probe;
  std::string strain;
  std::string tolerance = "1e-4";
  std::string max_steps = "2e6";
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

// The strain probe (SPEC 5) as LAMMPS runs it: the deck relaxes the file's state at its cell
// (R), applies the increment to the box and every particle, relaxes (F), puts the box back,
// relaxes (B), and dumps each state for `granmod import-probe`.
struct ProbeDeck {
  std::string mode;  // volume or shear
  double strain;     // compression positive
  double tolerance;
  long long max_steps;
};

// The increment, applied to the box and every particle. Volume e: every edge and tilt scaled by
// 1 - e/3 with the particles remapped (an isotropic strain moves contact points along their
// normals only, so no tangential spring needs loading). Shear g: the simple shear x -> x - g y
// (granmod's symmetric shear plus a rotation by g/2) done as motion, over `shear_steps` steps of
// the affine velocity field with the box deformed alongside (fix deform remap v), because
// pair granular loads its tangential springs from relative velocities only: a remap would move
// the particles and leave the springs as they were. `undo` applies the opposite increment.
constexpr int shear_steps = 10;

std::string strain_increment(const LammpsFrame& f, const ProbeDeck& probe, double dt, bool undo) {
  std::ostringstream out;
  out << std::setprecision(17);
  if (probe.mode == "volume") {
    const double s = undo ? 1.0 : 1 - probe.strain / 3;
    out << "change_box all x final 0 " << s * f.lx << " y final 0 " << s * f.ly << " z final 0 " << s * f.lz
        << " xy final " << s * f.xy << " xz final " << s * f.xz << " yz final " << s * f.yz << " remap units box\n";
  } else {
    const double g = undo ? -probe.strain : probe.strain;
    out << "velocity all ramp vx 0 " << -g * f.ly / (shear_steps * dt) << " y 0 " << f.ly << " sum no units box\n"
        << "fix increment all deform 1 xy delta " << -g * f.ly << " xz delta " << -g * f.yz << " remap v\n"
        << "run " << shear_steps << "\nunfix increment\nvelocity all set 0 0 0\nset group all omega 0 0 0\n";
  }
  return out.str();
}

// One relaxation to balance and the state's dumps (written during a run of no steps: a local
// compute is current only within a run).
std::string relaxed_stage(const std::string& stage, const ProbeDeck& probe) {
  std::ostringstream out;
  out << std::setprecision(17) << "# state " << stage << "\n"
      << "fix halt all halt 50 v_unbalanced < " << 0.5 * probe.tolerance
      << " error continue  # half: the state once its velocities are zeroed\n"
      << "run " << probe.max_steps << "\n"
      << "unfix halt\n"
      << "velocity all set 0 0 0\nset group all omega 0 0 0\n"
      << "dump atoms_" << stage << " all custom 1 " << stage
      << "_atoms.dump id type x y z radius vx vy vz omegax omegay omegaz\n"
      << "dump_modify atoms_" << stage << " format float %.17g\n"
      << "dump contacts_" << stage << " all local 1 " << stage
      << "_contacts.dump c_ids[1] c_ids[2] c_forces[1] c_forces[2] c_forces[3] c_forces[4]\n"
      << "dump_modify contacts_" << stage << " format float %.17g\n"
      << "run 0\nundump atoms_" << stage << "\nundump contacts_" << stage << "\n"
      << "print \"" << stage << " $(step) $(v_unbalanced:%.6g)\" append probe_stages.txt screen yes\n";
  return out.str();
}

// The packing as a LAMMPS data file (atom_style sphere), in the frame LAMMPS's box needs.
std::string data_file_text(const Scene& scene, const LammpsFrame& frame, bool triclinic, const std::string& source) {
  const auto& p = scene.particles;
  std::ostringstream out;
  out << std::setprecision(17);
  out << "LAMMPS data file written by granmod " << GRANMOD_VERSION << " from " << source << "\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << 0.0 << " " << frame.lx << " xlo xhi\n"
      << 0.0 << " " << frame.ly << " ylo yhi\n"
      << 0.0 << " " << frame.lz << " zlo zhi\n";
  if (triclinic) out << frame.xy << " " << frame.xz << " " << frame.yz << " xy xz yz\n";
  out << "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = frame.rotation * scene.cell.wrap(p.position[i]);
    out << i + 1 << " 1 " << 2 * p.radius[i] << " " << scene.material.density << " " << x.x << " " << x.y << " " << x.z
        << "\n";
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 v = frame.rotation * p.velocity[i], w = frame.rotation * p.angular_velocity[i];
    out << i + 1 << " " << v.x << " " << v.y << " " << v.z << " " << w.x << " " << w.y << " " << w.z << "\n";
  }
  return out.str();
}

// The contact law's constants as LAMMPS takes them, and the engine's neighbour skin.
struct DeckConstants {
  double mu, nu, young, kn, kt, skin;
};
DeckConstants deck_constants(const Scene& scene) {
  const double mu = scene.material.elastic.shear_modulus(), nu = scene.material.elastic.poisson_ratio();
  // Identical spheres: E* = mu/(1-nu), G* = mu/(2(2-nu)) (SPEC 1), the same constants LAMMPS
  // derives from (E, nu) in hertz/material + mindlin; gran/hertz/history takes Kn = (4/3) E*
  // and Kt = 8 G* directly.
  return {mu,
          nu,
          2 * mu * (1 + nu),
          4.0 / 3.0 * mu / (1 - nu),
          8 * mu / (2 * (2 - nu)),
          EngineOptions{}.skin_fraction * 2 * scene.particles.radius[0]};
}

// in.granmod: plain dynamics of the same scene for `steps` steps of dt.
std::string run_deck_text(const Scene& scene, const std::string& style, double dt, double steps,
                          const std::string& source, const DeckConstants& c) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# LAMMPS input written by granmod " << GRANMOD_VERSION << " for " << source << "\n"
      << "# Same scene: Hertz normal force, incremental Mindlin tangential force capped by Coulomb\n"
      << "# friction mu_f, no damping, no gravity, periodic cell. LAMMPS starts with zero tangential\n"
      << "# springs: the packing file's spring history does not carry over.\n"
      << "units si\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
      << "read_data packing.data\n"
      << "neighbor " << c.skin << " bin\nneigh_modify delay 0 every 1 check yes\n";
  if (style == "granular") {
    out << "pair_style granular\n"
        << "pair_coeff * * hertz/material " << c.young << " 0.0 " << c.nu << " tangential mindlin/force NULL 0.0 "
        << scene.contact.friction << " damping viscoelastic\n";
  } else {
    out << "pair_style gran/hertz/history " << c.kn << " " << c.kt << " 0.0 0.0 " << scene.contact.friction << " 0\n"
        << "pair_coeff * *\n";
  }
  out << "fix integrate all nve/sphere\n"
      << "timestep " << dt << "\n"
      << "thermo_style custom step atoms ke press\nthermo " << static_cast<long long>(steps) << "\n"
      << "run " << static_cast<long long>(steps) << "\n";
  return out.str();
}

// in.probe: the strain probe as LAMMPS runs it (ProbeDeck).
std::string probe_deck_text(const LammpsFrame& frame, const ProbeDeck& probe, double dt, const std::string& source,
                            const DeckConstants& c) {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# LAMMPS probe deck written by granmod " << GRANMOD_VERSION << " for " << source << "\n"
      << "# The strain probe of granmod probe --mode " << probe.mode << " --strain " << probe.strain
      << " (SPEC 5): the file's state relaxed at its\n"
      << "# cell (R), the increment applied to the box and every particle, relaxed (F), the opposite\n"
      << "# increment, relaxed (B) (volume: change_box ... remap; shear: the simple shear x -> x - g y as\n"
      << "# motion, so that the tangential springs load). Nothing slides (mu_f 10, far above |T|/P). Each relaxation "
         "is damped dynamics\n"
      << "# (tsuji contact damping, restitution 0.2) until the largest net force, and torque / R, over the mean\n"
      << "# contact force is below " << probe.tolerance << ". LAMMPS starts with zero tangential springs, so R is "
      << "LAMMPS's own\n# balanced state next to the file's. Run: mpirun -np 4 lmp -in in.probe; then granmod "
      << "import-probe .\n"
      << "units si\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
      << "read_data packing.data\n"
      << "neighbor " << c.skin << " bin\nneigh_modify delay 0 every 1 check yes\n"
      << "pair_style granular\n"
      << "pair_coeff * * hertz/material " << c.young << " 0.2 " << c.nu
      << " tangential mindlin/force NULL 1.0 10 damping tsuji\n"
      << "fix integrate all nve/sphere\n"
      << "timestep " << dt << "\n"
      << "compute ids all property/local patom1 patom2\n"
      << "compute forces all pair/local force p1 p2 p3 cutoff radius\n"
      << "compute mean_force all reduce ave c_forces[1]\n"
      << "variable force atom sqrt(fx*fx+fy*fy+fz*fz)\n"
      << "compute spin all property/atom tqx tqy tqz radius\n"
      << "variable torque atom sqrt(c_spin[1]^2+c_spin[2]^2+c_spin[3]^2)/c_spin[4]\n"
      << "compute largest_force all reduce max v_force\n"
      << "compute largest_torque all reduce max v_torque\n"
      << "variable unbalanced equal "
         "(c_largest_force+c_largest_torque+abs(c_largest_force-c_largest_torque))/2/c_mean_force\n"
      << "thermo_style custom step ke press c_mean_force v_unbalanced\nthermo 10000\n"
      << "shell rm -f probe_stages.txt\n"
      << relaxed_stage("R", probe) << strain_increment(frame, probe, dt, false) << relaxed_stage("F", probe)
      << strain_increment(frame, probe, dt, true) << relaxed_stage("B", probe);
  return out.str();
}

// probe.json: what `granmod import-probe` needs to read the probe's dumps back.
std::string probe_json_text(const Scene& scene, const ProbeDeck& probe, const std::string& source) {
  std::ostringstream out;
  out << std::setprecision(17) << "{\"mode\": \"" << probe.mode << "\", \"strain\": " << probe.strain
      << ", \"tolerance\": " << probe.tolerance << ", \"shear_modulus\": " << scene.material.elastic.shear_modulus()
      << ", \"poisson\": " << scene.material.elastic.poisson_ratio() << ", \"density\": " << scene.material.density
      << ", \"source\": " << nlohmann::json(source).dump() << ", \"granmod_version\": \"" << GRANMOD_VERSION << "\"}\n";
  return out.str();
}

int run_export(const ExportArguments& a) {
  const std::string style = parse_choice("--style", a.style, {"granular", "gran/hertz/history"});
  std::optional<ProbeDeck> probe;
  if (!a.probe.empty()) {
    probe = ProbeDeck{parse_choice("--probe", a.probe, {"volume", "shear"}), 0.0,
                      parse_in_open_interval("--tolerance", a.tolerance, 0.0, 1.0, "(0, 1)"),
                      static_cast<long long>(parse_whole_number("--max-steps", a.max_steps, 1, 1e12))};
    if (!a.strain.empty()) {
      probe->strain = parse_number("--strain", a.strain);
      if (probe->strain == 0 || std::abs(probe->strain) >= 0.1) {
        throw UsageError("--strain: must be non-zero with |strain| < 0.1, got '" + a.strain + "'");
      }
    }
  } else if (!a.strain.empty()) {
    throw UsageError("--strain: only with --probe");
  }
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
  io::require_writable_folder("--out", a.out_dir);
  if (probe) {
    const ProbeMode mode = probe->mode == "volume" ? ProbeMode::volume : ProbeMode::shear;
    if (probe->strain == 0) {
      with_option(a.file, [&] { probe->strain = default_probe_strain(scene, mode); });
    } else {
      double floor = 0;
      with_option(a.file, [&] { floor = smallest_probe_strain(scene, mode); });
      if (std::abs(probe->strain) < floor) {
        throw UsageError("--strain: " + exact(probe->strain) + " is lost in the stress's round-off on " + a.file +
                         ": use |strain| >= " + exact(floor));
      }
    }
  }
  const LammpsFrame frame = lammps_frame(scene.cell);
  const bool triclinic = std::abs(frame.xy) + std::abs(frame.xz) + std::abs(frame.yz) > 1e-12 * frame.lx;
  const DeckConstants constants = deck_constants(scene);
  try {
    // One set: a deck without --probe removes an earlier run's probe files, so that in.probe
    // and probe.json never describe another packing than packing.data.
    io::FileSet set(a.out_dir, {"packing.data", "in.granmod", "in.probe", "probe.json"});
    set.add("packing.data", data_file_text(scene, frame, triclinic, a.file));
    set.add("in.granmod", run_deck_text(scene, style, dt, steps, a.file, constants));
    if (probe) {
      set.add("in.probe", probe_deck_text(frame, *probe, dt, a.file, constants));
      set.add("probe.json", probe_json_text(scene, *probe, a.file));
    }
    set.commit();
  } catch (const std::runtime_error& error) {
    throw UsageError(std::string("--out: ") + error.what());
  }
  std::cout << "wrote " << a.out_dir << "/packing.data and " << a.out_dir << "/in.granmod (" << style
            << ", dt = " << exact(dt) << " s, " << static_cast<long long>(steps) << " steps"
            << (triclinic ? ", triclinic cell" : "") << ")\n"
            << "run: cd " << a.out_dir << " && lmp -in in.granmod\n";
  if (probe) {
    std::cout << "probe deck: " << a.out_dir << "/in.probe (" << probe->mode << ", strain " << exact(probe->strain)
              << ", balance " << exact(probe->tolerance) << "); run: cd " << a.out_dir
              << " && mpirun -np 2 lmp -in in.probe, then granmod import-probe " << a.out_dir << "\n";
  }
  return 0;
}

}  // namespace

Command export_lammps_command() {
  auto a = std::make_shared<ExportArguments>();
  Command command("export-lammps",
                  "Write a packing as a LAMMPS data file (atom_style sphere, full precision; a triclinic box\n"
                  "when the cell is sheared) and an input script for the same scene, contact law, material\n"
                  "and time step. The tangential spring history is not carried over.");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--out", a->out_dir, "Directory to write packing.data and in.granmod into").required();
  command.option("--dt", a->dt, "Time step in s; default 0.2 sqrt(m*/K_N) of the stiffest contact");
  command.option("--steps", a->steps, "Steps in the input script's run").show_default();
  command.option("--style", a->style, "granular (hertz/material + mindlin/force) or gran/hertz/history").show_default();
  command.option("--probe", a->probe,
                 "Also write in.probe and probe.json: the strain probe (volume or shear) run by LAMMPS, its\n"
                 "states R, F, B dumped for granmod import-probe");
  command.option("--strain", a->strain,
                 "The probe's compression-positive strain; default the size that changes the stress by about 1 % of p");
  command
      .option("--tolerance", a->tolerance,
              "The probe's balance: largest net force (and torque / R) / mean contact force")
      .show_default();
  command.option("--max-steps", a->max_steps, "Steps allowed per relaxation in the probe deck").show_default();
  command.run = [a] { return run_export(*a); };
  return command;
}

}  // namespace granmod::cli
