#pragma once
// ParaView's files: VTK XML PolyData (.vtp, ASCII or base64 binary) for a packing's particles, its contacts as
// line cells and its periodic cell as a box, and a .pvd collection for a sequence of states.
#include <string>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/io/file_set.hpp"

namespace granmod::interop {

/// A vector per particle, indexed like the scene, written as point data under `name`.
struct NamedVectors {
  std::string name;
  std::vector<dem::Vec3> values;
};

/// How the arrays are written: ASCII text (the shortest exact digits), or "binary": base64 of
/// the raw values after a UInt64 byte count (byte_order native; about 0.6 of ASCII's bytes for
/// contacts, VTK reads both exactly).
enum class VtkEncoding { ascii, binary };

/// One state to draw. `displacement` and `non_affine_displacement`, when not empty, are per
/// particle (m), indexed like the scene; `more` are further point vectors (a mode's shape).
struct VtkState {
  std::string name;  // file stem: NAME_particles.vtp, NAME_contacts.vtp, NAME_cell.vtp
  const dem::MeasuredScene* state = nullptr;
  std::vector<dem::Vec3> displacement;
  std::vector<dem::Vec3> non_affine_displacement;
  std::vector<NamedVectors> more;
  VtkEncoding encoding = VtkEncoding::ascii;
};

/// The file names added to `set` (written when the caller commits it), particles first.
///   particles: points at the wrapped centres, one vertex cell each; point data id, radius,
///     velocity, angular_velocity, force (net contact force), coordination (force-carrying
///     contacts), rattler (1 for a rattler: fewer than 2 such contacts with friction, 4 without,
///     removed iteratively), the displacements when given and the further vectors;
///   contacts: a line from each first particle's centre along the branch vector (so no line
///     spans the cell), cell data normal_force, tangential_force, tangential_force_magnitude,
///     force, overlap, first_id, second_id;
///   cell: the 12 edges of the periodic cell.
std::vector<std::string> add_vtk_state(io::FileSet& set, const VtkState& state);

/// Each particle's displacement from `from` to `to` (the same particles in the same order, as a
/// probe's states are), and its part beyond the cells' affine map: x_to - H_to H_from^-1 x_from,
/// both by the minimum image in `to`'s cell.
struct Displacements {
  std::vector<dem::Vec3> total, non_affine;
};
Displacements displacements(const dem::Scene& from, const dem::Scene& to);

/// A ParaView collection NAME (a .pvd) added to `set`: `steps[k]` are the files of step k, each
/// its own part.
void add_vtk_collection(io::FileSet& set, const std::string& name, const std::vector<std::vector<std::string>>& steps);

}  // namespace granmod::interop
