#pragma once
// The soft vibrational modes of a packing (SPEC 10, issue 42): the lowest eigenpairs of its
// dynamical matrix M^(-1/2) H M^(-1/2), H the linear response's stiffness K0 - G (the contact
// springs less the prestress term, linear_response.hpp) on the backbone (rattlers removed), M
// the masses m for translations and (2/5) m R^2 for rotations. A negative eigenvalue beyond
// round-off is an instability: a motion along which the prestress does more work than the
// springs resist.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "granmod/dem/rigidity.hpp"
#include "granmod/dem/scene.hpp"
#include "granmod/dem/vec3.hpp"

namespace granmod::dem {

enum class ModeSolver {
  automatic,  // dense up to 300 degrees of freedom, Lanczos beyond (dense up to 4,000 where it refuses)
  dense,      // every eigenpair by Eigen's dense symmetric solver: exact, O(n^3)
  /// Shift-invert Lanczos on a CHOLMOD factor of D - sigma I, sigma below the spectrum: block
  /// Lanczos (blocks of 8-16 vectors, one solve each) for up to 100 modes, Spectra's restarted
  /// single-vector Lanczos beyond or where the block run's basis (400 vectors or 12 times the
  /// count) fills first; each pair's residual |D x - lambda x| checked. A Krylov space may miss
  /// copies of an eigenvalue more multiple than its block (a perfect crystal's; 1 for Spectra's);
  /// dense does not.
  lanczos,
};
std::string to_string(ModeSolver solver);

struct ModesOptions {
  /// frictionless: normal springs only, translations (K_T = 0); no_slip: the probe's law, with
  /// rotations (the linear response's two readings).
  ConstraintLaw law = ConstraintLaw::no_slip;
  std::size_t count = 20;  // the lowest modes wanted, the three rigid translations left out (all, if fewer)
  ModeSolver solver = ModeSolver::automatic;
  /// |omega^2| at or below this times the mean diagonal of the dynamical matrix is a zero mode.
  double zero_tolerance = 1e-9;
  /// Lanczos's relative tolerance: each Ritz pair's residual at most this times its
  /// shifted-inverted eigenvalue (Spectra's test, the block run's too).
  double lanczos_tolerance = 1e-10;
  int threads = 0;  // OpenBLAS threads for the factor (0: OpenBLAS's default)
  /// no_slip: the tangential forces turning with their contacts (LinearResponseOptions), whose
  /// non-symmetric stiffness enters by its symmetric part.
  bool tangential_turning = false;
};

/// One eigenpair. The shape is the mode's displacement per particle (u, m; theta, rad), scaled
/// so that the largest translation is 1 m; rattlers do not move.
struct Mode {
  double eigenvalue = 0.0;  // omega^2, rad^2/s^2
  double frequency = 0.0;   // omega, rad/s; -sqrt(-omega^2) for an unstable mode
  /// (sum_i |e_i|^2)^2 / (N sum_i |e_i|^4) of the mass-weighted eigenvector e over the backbone's
  /// N particles: 1 for a mode spread evenly, 1/N for a mode on one particle.
  double participation_ratio = 0.0;
  std::uint64_t largest_particle = 0;  // the id of the particle that carries most of |e|^2
  double largest_share = 0.0;          // its share of |e|^2
  std::size_t largest_particle_contacts = 0;
  std::vector<Vec3> translation, rotation;  // per particle of the scene, in its order
};

struct ModesReport {
  ConstraintLaw law;
  std::string solver;
  std::size_t particles = 0;  // on the backbone
  std::size_t rattlers = 0;
  std::size_t degrees_of_freedom = 0;
  std::size_t contacts = 0;
  double mean_diagonal = 0.0;             // of the dynamical matrix, rad^2/s^2: the scale of zero_tolerance
  double shift = 0.0;                     // sigma of the shift-invert Lanczos (0 dense), rad^2/s^2
  std::vector<Mode> modes;                // ascending eigenvalue
  std::size_t negative = 0, zero = 0;     // among `modes`
  std::size_t operator_applications = 0;  // Lanczos: solves with the factor
  std::size_t factorisations = 0;         // Lanczos: numeric factorisations tried for the shift
  double factor_nonzeros = 0.0;
  double seconds_assemble = 0.0, seconds_factor = 0.0, seconds_eigen = 0.0;
};

/// Throws granmod::InvalidArgument when no contact joins two non-rattlers, when count is 0, when
/// Lanczos is asked for more than about half the modes, or when it does not converge.
ModesReport soft_modes(const Scene& scene, const ModesOptions& options = {});

}  // namespace granmod::dem
