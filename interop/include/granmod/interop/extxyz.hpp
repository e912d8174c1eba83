#pragma once
// Extended XYZ (ASE's and OVITO's particle format): a count line, a comment line of key=value
// pairs naming the cell (Lattice="ax ay az bx by bz cx cy cz", the vectors as rows) and the
// columns (Properties=name:type:count:...), then one line per particle.
#include <optional>
#include <string>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/interop/imported.hpp"

namespace granmod::interop {

/// The scene as one extended XYZ frame: species X (no element), pos (m), radius (m), id,
/// velo (m/s), angular_velocity (rad/s), and `coordination` (contacts per particle) where
/// `coordination` is not empty; the comment line carries Lattice (rows a, b, c), Origin
/// "0 0 0", pbc "T T T", units=si and the material's and contacts' constants
/// (shear_modulus Pa, poisson, density kg/m^3, friction). Numbers in their shortest exact form,
/// so that they read back to the bit. The springs are not in it (per contact: the packing file's).
std::string extxyz_text(const dem::Scene& scene, const std::vector<int>& coordination = {});
/// The same with each particle's coordination from `state` = measure_scene(scene) (matched by
/// id: the engine keeps its own order), the positions `scene`'s to the bit.
std::string extxyz_text(const dem::Scene& scene, const dem::MeasuredScene& state);

/// The last frame of an extended XYZ file (what ASE's read gives by default), in SI through
/// `units` (the file's units= key, else si): positions from pos, radii from a radius (or
/// radii) column, else `diameter` / 2; ids from id, else 1..N; velocities from velo (or
/// velocities), angular velocities from angular_velocity (or omega); other columns left out.
/// Refuses a frame without Lattice, one not periodic in all three directions (pbc), and bad
/// counts or numbers, naming the file and line.
ImportedParticles read_extxyz(const std::string& path, const UnitsChoice& units,
                              const std::optional<double>& diameter = std::nullopt);

}  // namespace granmod::interop
