#pragma once
// Linear response of the contact network as it stands (issue 5): the exact elastic answer that
// the theories of SPEC 2-4 approximate. Assembles the packing's stiffness matrix (3 or 6 degrees
// of freedom per particle), loads it with each of the six unit strains, solves for the
// non-affine fluctuations and reads the Cauchy stress change.
#include <array>
#include <cstddef>
#include <string>

#include "granmod/dem/scene.hpp"

namespace granmod::dem {

struct LinearResponseOptions {
  bool rotations = true;  // false: frictionless contacts (K_T = 0), translations only
  double floppy_pivot = 1e-10;  // an LDL^T pivot below this times the largest counts as floppy
};

struct LinearResponse {
  /// 6x6 elastic tensor in Voigt order (11, 22, 33, 23, 13, 12), compression positive, with
  /// engineering shear strains: dsigma_a = C_ab deps_b (Pa).
  std::array<std::array<double, 6>, 6> stiffness;
  double bulk;           // Voigt average (C11+C22+C33 + 2(C12+C13+C23)) / 9 = (dsigma_kk/3)/de
  double shear;          // Voigt average (C11+C22+C33 - C12-C13-C23 + 3(C44+C55+C66)) / 15
  double shear_12;       // C66 = dsigma_12 / dgamma_12, what the shear probe measures
  std::size_t degrees_of_freedom;
  std::size_t contacts_used;   // between non-rattlers
  std::size_t rattlers;        // removed with their contacts
  std::size_t floppy_modes;    // pivots below floppy_pivot x the largest
  double condition_estimate;   // largest / smallest pivot of the factorisation
  std::string solver;
};

/// Kept: the normal and tangential contact stiffnesses K_N(delta), K_T(delta) acting on the
/// relative displacement of the contact points (translations and rotations), and the prestress
/// term (P/l) of the normal force turning with the branch vector; the stress change includes
/// the change of the branch vectors and of the volume (the O(p) terms of SPEC 7). Left out:
/// the turning of the tangential forces already carried and the change of the lever arms, both
/// O(|T| / (K_T l)). Rattlers (stats/ rule) and their contacts are removed; the three rigid
/// translations are removed by holding one particle; the solver is Eigen's SimplicialLDLT.
/// Throws granmod::InvalidArgument when nothing is left to solve.
LinearResponse linear_response(const Scene& scene, const LinearResponseOptions& options = {});

}  // namespace granmod::dem
