#include "granmod/interop/lammps_deck.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "granmod/dem/engine.hpp"

namespace granmod::interop {

using namespace granmod::dem;

namespace {

const char* mode_name(ProbeMode mode) { return mode == ProbeMode::volume ? "volume" : "shear"; }

}  // namespace

bool LammpsFrame::triclinic() const { return std::abs(xy) + std::abs(xz) + std::abs(yz) > 1e-12 * lx; }

std::string to_string(LammpsPairStyle style) {
  return style == LammpsPairStyle::granular ? "granular" : "gran/hertz/history";
}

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

namespace {

// The increment, applied to the box and every particle. Volume e: every edge and tilt scaled by
// 1 - e/3 with the particles remapped (an isotropic strain moves contact points along their
// normals only, so no tangential spring needs loading). Shear g: the simple shear x -> x - g y
// (granmod's symmetric shear plus a rotation by g/2) done as motion, over `shear_steps` steps of
// the affine velocity field with the box deformed alongside (fix deform remap v), because
// pair granular loads its tangential springs from relative velocities only: a remap would move
// the particles and leave the springs as they were. `undo` applies the opposite increment.
constexpr int shear_steps = 10;

std::string strain_increment(const LammpsFrame& f, const LammpsProbeDeck& probe, double dt, bool undo) {
  std::ostringstream out;
  out << std::setprecision(17);
  if (probe.mode == ProbeMode::volume) {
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
// compute is current only within a run). The relaxation runs in rounds, each ended by the halt
// (at half the tolerance) and quenched (velocities zeroed, forces evaluated again by a run of no
// steps), until the quenched state is balanced or the stage's steps are spent: a slow creep
// along a soft mode can pass the halt's test with damping forces in f that vanish once it
// stops (measured: 7e-8 of the mean force after a halt at 5e-10).
std::string relaxed_stage(const std::string& stage, const LammpsProbeDeck& probe) {
  std::ostringstream out;
  const std::string left = "steps_left_" + stage;
  out << std::setprecision(17) << "# state " << stage << "\n"
      << "variable start_" << stage << " equal $(step)\n"
      << "variable " << left << " equal " << probe.max_steps << "-(step-v_start_" << stage << ")\n"
      << "label relax_" << stage << "\n"
      << "fix halt all halt 50 v_unbalanced < " << 0.5 * probe.tolerance << " error continue\n"
      << "run ${" << left << "}\n"
      << "unfix halt\n"
      << "velocity all set 0 0 0\nset group all omega 0 0 0\nrun 0\n"
      << "if \"${unbalanced} < " << probe.tolerance << " || ${" << left << "} <= 0\" then \"jump SELF balanced_"
      << stage << "\"\n"
      << "jump SELF relax_" << stage << "\n"
      << "label balanced_" << stage << "\n"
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

}  // namespace

std::string lammps_data_file(const Scene& scene, const LammpsFrame& frame, const LammpsProvenance& provenance) {
  const auto& p = scene.particles;
  std::ostringstream out;
  out << std::setprecision(17);
  out << "LAMMPS data file written by granmod " << provenance.writer_version << " from " << provenance.source << "\n\n"
      << p.size() << " atoms\n1 atom types\n\n"
      << 0.0 << " " << frame.lx << " xlo xhi\n"
      << 0.0 << " " << frame.ly << " ylo yhi\n"
      << 0.0 << " " << frame.lz << " zlo zhi\n";
  if (frame.triclinic()) out << frame.xy << " " << frame.xz << " " << frame.yz << " xy xz yz\n";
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

void add_lammps_files(io::FileSet& set, const Scene& scene, LammpsPairStyle style, double dt, long long steps,
                      const std::optional<LammpsProbeDeck>& probe, const LammpsProvenance& provenance) {
  const LammpsFrame frame = lammps_frame(scene.cell);
  set.add("packing.data", lammps_data_file(scene, frame, provenance));
  set.add("packing.dump", lammps_dump_file(scene, frame));
  set.add("in.granmod", lammps_run_deck(scene, style, dt, steps, provenance));
  if (probe) {
    set.add("in.probe", lammps_probe_deck(scene, frame, *probe, dt, provenance));
    set.add("probe.json", lammps_probe_json(scene, *probe, provenance));
  }
}

std::string lammps_dump_file(const Scene& scene, const LammpsFrame& frame) {
  const auto& p = scene.particles;
  std::ostringstream out;
  out << std::setprecision(17);
  out << "ITEM: UNITS\nsi\nITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n" << p.size() << "\n";
  if (frame.triclinic()) {
    // LAMMPS's bounds of a tilted box: the extent of its corners along x and y.
    const double x_low = std::min({0.0, frame.xy, frame.xz, frame.xy + frame.xz});
    const double x_high = std::max({0.0, frame.xy, frame.xz, frame.xy + frame.xz});
    out << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
        << x_low << " " << frame.lx + x_high << " " << frame.xy << "\n"
        << std::min(0.0, frame.yz) << " " << frame.ly + std::max(0.0, frame.yz) << " " << frame.xz << "\n"
        << 0.0 << " " << frame.lz << " " << frame.yz << "\n";
  } else {
    out << "ITEM: BOX BOUNDS pp pp pp\n0 " << frame.lx << "\n0 " << frame.ly << "\n0 " << frame.lz << "\n";
  }
  out << "ITEM: ATOMS id type x y z radius mass vx vy vz omegax omegay omegaz\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = frame.rotation * scene.cell.wrap(p.position[i]);
    const Vec3 v = frame.rotation * p.velocity[i], w = frame.rotation * p.angular_velocity[i];
    const double r = p.radius[i];
    const double mass = scene.material.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    out << i + 1 << " 1 " << x.x << " " << x.y << " " << x.z << " " << r << " " << mass << " " << v.x << " " << v.y
        << " " << v.z << " " << w.x << " " << w.y << " " << w.z << "\n";
  }
  return out.str();
}

namespace {

// The contact law's constants as LAMMPS takes them, and the engine's neighbour skin.
struct DeckConstants {
  double mu, nu, young, kn, kt, skin;
};
DeckConstants deck_constants(const Scene& scene) {
  const double mu = scene.material.elastic.shear_modulus(), nu = scene.material.elastic.poisson_ratio();
  // One material: E* = mu/(1-nu), G* = mu/(2(2-nu)) (SPEC 1, 9), the same constants LAMMPS
  // derives from (E, nu) in hertz/material + mindlin; gran/hertz/history takes Kn = (4/3) E*
  // and Kt = 8 G* directly. The skin is the engine's: a share of the mean diameter.
  double diameter_sum = 0.0;
  for (const double r : scene.particles.radius) diameter_sum += 2 * r;
  return {mu,
          nu,
          2 * mu * (1 + nu),
          4.0 / 3.0 * mu / (1 - nu),
          8 * mu / (2 * (2 - nu)),
          EngineOptions{}.skin_fraction * diameter_sum / static_cast<double>(scene.particles.size())};
}

}  // namespace

std::string lammps_run_deck(const Scene& scene, LammpsPairStyle style, double dt, long long steps,
                            const LammpsProvenance& provenance) {
  const DeckConstants c = deck_constants(scene);
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# LAMMPS input written by granmod " << provenance.writer_version << " for " << provenance.source << "\n"
      << "# Same scene: Hertz normal force, incremental Mindlin tangential force capped by Coulomb\n"
      << "# friction mu_f, no damping, no gravity, periodic cell. LAMMPS starts with zero tangential\n"
      << "# springs: the packing file's spring history does not carry over.\n"
      << "units si\natom_style sphere\nboundary p p p\nnewton off\ncomm_modify vel yes\n"
      << "read_data packing.data\n"
      << "neighbor " << c.skin << " bin\nneigh_modify delay 0 every 1 check yes\n";
  if (style == LammpsPairStyle::granular) {
    out << "pair_style granular\n"
        << "pair_coeff * * hertz/material " << c.young << " 0.0 " << c.nu << " tangential mindlin/force NULL 0.0 "
        << scene.contact.friction << " damping viscoelastic\n";
  } else {
    out << "pair_style gran/hertz/history " << c.kn << " " << c.kt << " 0.0 0.0 " << scene.contact.friction << " 0\n"
        << "pair_coeff * *\n";
  }
  out << "fix integrate all nve/sphere\n"
      << "timestep " << dt << "\n"
      << "thermo_style custom step atoms ke press\nthermo " << steps << "\n"
      << "run " << steps << "\n";
  return out.str();
}

std::string lammps_probe_deck(const Scene& scene, const LammpsFrame& frame, const LammpsProbeDeck& probe, double dt,
                              const LammpsProvenance& provenance) {
  const DeckConstants c = deck_constants(scene);
  std::ostringstream out;
  out << std::setprecision(17);
  out << "# LAMMPS probe deck written by granmod " << provenance.writer_version << " for " << provenance.source << "\n"
      << "# The strain probe of granmod probe --mode " << mode_name(probe.mode) << " --strain " << probe.strain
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
      << "timestep " << dt
      << "\n"
      // Both with `cutoff radius`: for unequal spheres the pair style's type cutoff (the largest
      // pair's) lists non-touching pairs, and the two computes' rows must match one for one.
      << "compute ids all property/local patom1 patom2 cutoff radius\n"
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

std::string lammps_probe_json(const Scene& scene, const LammpsProbeDeck& probe, const LammpsProvenance& provenance) {
  std::ostringstream out;
  out << std::setprecision(17) << "{\"mode\": \"" << mode_name(probe.mode) << "\", \"strain\": " << probe.strain
      << ", \"tolerance\": " << probe.tolerance << ", \"shear_modulus\": " << scene.material.elastic.shear_modulus()
      << ", \"poisson\": " << scene.material.elastic.poisson_ratio() << ", \"density\": " << scene.material.density
      << ", \"source\": " << nlohmann::json(provenance.source).dump()
      << ", \"granmod_version\": " << nlohmann::json(provenance.writer_version).dump() << "}\n";
  return out.str();
}

}  // namespace granmod::interop
