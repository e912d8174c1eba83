#pragma once
// The kinematic condition measured (SPEC 10, issue 42): the rigidity (compatibility) matrix of
// a contact network, its rank by a rank-revealing sparse QR, and what the rank counts:
// mechanisms (motions that change no contact), states of self-stress (contact forces in
// balance with no load) and Maxwell's count, on the whole packing and on its backbone, the
// mechanisms sorted by where they live.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "granmod/dem/contact_record.hpp"
#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

/// Which constraints a contact imposes (SPEC 10).
enum class ConstraintLaw {
  frictionless,  // n . D per contact, translations only: isostatic at Z = 6
  no_slip,       // the three components of D per sticking contact, with rotations: isostatic at Z = 4
};
std::string to_string(ConstraintLaw law);

/// One contact of the network: the unit normal from `first` to `second`, and whether it slides
/// (at the Coulomb limit: under the no-slip law it keeps only its normal row).
struct RigidityContact {
  std::uint32_t first;
  std::uint32_t second;
  Vec3 normal;
  bool sliding = false;
};

struct ContactGeometry {
  std::size_t particles = 0;
  std::vector<RigidityContact> contacts;
};

struct RigidityOptions {
  ConstraintLaw law = ConstraintLaw::no_slip;
  /// A column of the QR whose remaining 2-norm is at or below this is dependent. 0: SuiteSparseQR's
  /// default, 20 (m + n) eps times the largest column norm. C's entries are direction cosines
  /// (rotations enter as rho = R theta, a length), so a true dependency leaves a pivot at
  /// round-off, orders of magnitude under the smallest live pivot that the report gives beside it.
  double rank_tolerance = 0.0;
  /// A contact with |T| >= (1 - this) mu |P| is at the Coulomb limit (the preparation's mu, the
  /// scene's friction); with mu = 0 no contact is (the probe's law is then no slip everywhere).
  double mobilised_tolerance = 1e-6;
  /// false: no QR. The counts the rank gives (rank, mechanisms, self-stresses and the rattlers'
  /// and extended mechanisms) are left out, `ranked` false; the rest (contacts, Z, dofs,
  /// constraints, Maxwell's count, single-particle mechanisms, the isostatic Z) costs O(N), where
  /// the QR is the dearest step of all at 80,000 spheres (minutes, most of the memory).
  bool rank = true;
};

/// The counts of one network (SPEC 10): mechanisms = dofs - rank - 3 (the cell's three rigid
/// translations), self_stresses = constraints - rank, maxwell_count = dofs - constraints.
struct RigidityCounts {
  std::size_t particles = 0;
  std::size_t contacts = 0;
  std::size_t sliding_contacts = 0;  // rows kept: the normal only
  std::size_t degrees_of_freedom = 0;
  std::size_t constraints = 0;
  std::size_t rank = 0;
  std::size_t mechanisms = 0;
  std::size_t self_stresses = 0;
  std::int64_t maxwell_count = 0;
  double z = 0.0;               // 2 contacts / particles
  double tolerance_used = 0.0;  // the QR's column-norm tolerance
  double smallest_pivot = 0.0;  // the smallest |R_kk| of the live columns (inf for rank 0)
  bool ranked = true;           // false (RigidityOptions::rank): rank, mechanisms, self_stresses not known
};

/// The mechanisms of the whole packing by where they live: on the rattlers (the whole packing's
/// minus the backbone's), on single backbone particles (a sphere moving with its neighbours held:
/// rollers are those with two sticking contacts, each rolling along the chord between them), and
/// extended over several particles (the rest of the backbone's).
struct MechanismClasses {
  std::size_t on_rattlers = 0;  // on_rattlers and extended need the rank (0 without it)
  std::size_t rollers = 0;
  std::size_t other_single_particle = 0;
  std::size_t extended = 0;
};

struct RigidityReport {
  ConstraintLaw law;
  std::string sliding_rule;  // how contacts were read as sliding, in words
  RigidityCounts whole;      // every particle and contact
  RigidityCounts backbone;   // rattlers removed (fewer than 4 contacts frictionless, 2 no-slip, iteratively)
  MechanismClasses mechanism_classes;
  double isostatic_z = 0.0;  // Maxwell's Z on the backbone: 6, or 4 + (4/3) sliding / particles no-slip
  double seconds = 0.0;
};

/// The network of a measured state: its force-carrying contacts, sliding under the no-slip law
/// when at the Coulomb limit of the scene's friction (options.mobilised_tolerance).
ContactGeometry contact_geometry(const MeasuredScene& state, const RigidityOptions& options = {});

/// Throws granmod::InvalidArgument for no particles, a contact index out of range or a normal
/// that is not a finite unit vector, and when SuiteSparseQR fails.
RigidityReport rigidity(const ContactGeometry& geometry, const RigidityOptions& options = {});

/// The same on a measured state, the sliding rule stated in the report.
RigidityReport rigidity(const MeasuredScene& state, const RigidityOptions& options = {});

}  // namespace granmod::dem
