#pragma once
// The exact rung on PETSc with MPI (issue 44): the linear response of linear_response.hpp, its
// matrix spread over the ranks by particles (each rank its own particles' block rows, from the
// contact blocks the serial solvers use), MINRES on the true K = K0 - G preconditioned by a
// parallel factor or a multigrid of K0 + G. Built only where PETSc is installed (Debian
// petsc-dev: Open MPI, MUMPS, hypre); the serial library and `granmod` do not link MPI.
#include <mpi.h>

#include <string>
#include <vector>

#include "granmod/dem/linear_response.hpp"
#include "granmod/dem/scene.hpp"

namespace granmod::dem {

enum class PetscPreconditioner {
  mumps,         // MUMPS's parallel Cholesky of K0 + G: exact, a few iterations, memory as the factor
  gamg,          // PETSc's algebraic multigrid of K0 + G, the particles' rigid motions as near null space
  gamg_schwarz,  // GAMG as above, its finest level smoothed by additive Schwarz: a Cholesky of K0 + G a block
};

struct PetscLinearOptions {
  bool rotations = true;  // false: frictionless (translations only, K_T = 0)
  PetscPreconditioner preconditioner = PetscPreconditioner::mumps;
  double residual = 1e-10;  // MINRES's relative (preconditioned) residual per strain mode
  std::size_t max_iterations = 10'000;
  /// gamg_schwarz: the finest level's rows cut into blocks of about this many spheres' rows (at least
  /// four a rank), each grown by `overlap` layers of the matrix's graph.
  std::size_t subdomain_spheres = 250;
  int overlap = 1;
};

struct PetscLinearResponse {
  ElasticTensor elastic{};
  std::size_t degrees_of_freedom = 0;  // as the serial solver counts them
  std::size_t contacts_used = 0;
  std::size_t rattlers = 0;
  int ranks = 1;
  std::size_t subdomains = 0;   // gamg_schwarz: the finest level's blocks, over all ranks
  std::vector<int> iterations;  // MINRES's, per strain mode
  double residual = 0;          // worst |f - K q| / |f| over the six loads
  std::string solver;
  double peak_memory_bytes_per_rank = 0;  // the largest rank's resident peak
  double seconds_assemble = 0, seconds_setup = 0, seconds_solve = 0;
};

/// Collective over `comm`: every rank passes the same scene (each linearises it; each inserts
/// only its own rows). Throws InvalidArgument as the serial solver does, std::runtime_error
/// when PETSc fails (its message kept).
PetscLinearResponse petsc_linear_response(const Scene& scene, const PetscLinearOptions& options, MPI_Comm comm);

}  // namespace granmod::dem
