#pragma once
// What LAMMPS reads to run a granmod packing: the data file (atom_style sphere, in the frame
// LAMMPS's box needs), an input script of plain dynamics with the same contact law, material
// and time step, and the strain probe (SPEC 5) as a deck whose dumps `granmod import-probe`
// reads back. The readers of what LAMMPS writes are lammps.hpp.
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/cell.hpp"
#include "granmod/dem/probe.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/io/file_set.hpp"

namespace granmod::interop {

/// LAMMPS wants a = (lx,0,0), b = (xy,ly,0), c = (xz,yz,lz): the cell in that frame and the
/// rotation into it (a QR decomposition of the lattice).
struct LammpsFrame {
  dem::Mat3 rotation;  // rows: the new axes
  double lx, ly, lz, xy, xz, yz;

  /// Whether the box has tilts (above 1e-12 of lx): a triclinic box.
  bool triclinic() const;
};

LammpsFrame lammps_frame(const dem::Cell& cell);

/// The two pair styles the run deck may use: `granular` (hertz/material + mindlin/force) or
/// `gran/hertz/history` (Kn = (4/3) E*, Kt = 8 G* given directly).
enum class LammpsPairStyle { granular, gran_hertz_history };
/// "granular" or "gran/hertz/history", as LAMMPS spells them.
std::string to_string(LammpsPairStyle style);

/// The strain probe as LAMMPS runs it: the deck relaxes the file's state at its cell (R),
/// applies the increment to the box and every particle, relaxes (F), puts the box back, relaxes
/// (B), and dumps each state for `granmod import-probe`.
struct LammpsProbeDeck {
  dem::ProbeMode mode = dem::ProbeMode::volume;
  double strain = 0.0;            // compression positive
  double tolerance = 1e-4;        // largest net force (and torque / R) over the mean contact force
  long long max_steps = 2000000;  // per relaxation
};

/// What every file names as its writer and its source ("granmod 0.1.0", the packing's path).
struct LammpsProvenance {
  std::string writer_version;
  std::string source;
};

/// packing.data: the scene's particles (wrapped, rotated into `frame`), diameters, density and
/// velocities, full precision.
std::string lammps_data_file(const dem::Scene& scene, const LammpsFrame& frame, const LammpsProvenance& provenance);
/// packing.dump: the same state as a LAMMPS `dump custom` snapshot (timestep 0, ITEM: UNITS si,
/// a triclinic box's bounds as LAMMPS writes them; id, type, x y z, radius, mass, vx vy vz,
/// omegax omegay omegaz), for OVITO, `read_dump` and `granmod import`; ids as packing.data's
/// (a particle's place in the packing file, from 1), so `read_dump ... replace yes` matches them.
std::string lammps_dump_file(const dem::Scene& scene, const LammpsFrame& frame);
/// in.granmod: plain dynamics of the same scene for `steps` steps of `dt` seconds.
std::string lammps_run_deck(const dem::Scene& scene, LammpsPairStyle style, double dt, long long steps,
                            const LammpsProvenance& provenance);
/// in.probe: the strain probe of `probe` (LammpsProbeDeck) at time step `dt` seconds.
std::string lammps_probe_deck(const dem::Scene& scene, const LammpsFrame& frame, const LammpsProbeDeck& probe,
                              double dt, const LammpsProvenance& provenance);
/// probe.json: what `granmod import-probe` needs to read the probe's dumps back.
std::string lammps_probe_json(const dem::Scene& scene, const LammpsProbeDeck& probe,
                              const LammpsProvenance& provenance);

/// The files of `export-lammps`, every one a set for them may hold (a set without the probe
/// deck removes an earlier one's, so that in.probe never describes another packing).
inline const std::vector<std::string> lammps_files{"packing.data", "packing.dump", "in.granmod", "in.probe",
                                                   "probe.json"};
/// Adds packing.data, packing.dump and in.granmod of `scene` to `set` (a FileSet over
/// lammps_files), and with `probe` in.probe and probe.json.
void add_lammps_files(io::FileSet& set, const dem::Scene& scene, LammpsPairStyle style, double dt, long long steps,
                      const std::optional<LammpsProbeDeck>& probe, const LammpsProvenance& provenance);

}  // namespace granmod::interop
