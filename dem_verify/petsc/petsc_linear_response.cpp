#include "petsc_linear_response.hpp"

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "granmod/base/errors.hpp"
#include "linear_network.hpp"
#include "network_blocks.hpp"
#include "prestressed_solver.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

namespace {

using namespace detail;

void check(PetscErrorCode code, const char* what) {
  if (code == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  throw std::runtime_error(std::string("PETSc, ") + what + ": " + (text ? text : "error " + std::to_string(code)));
}

// Owners of PETSc objects, destroyed with their scope.
struct OwnedMat {
  Mat m = nullptr;
  ~OwnedMat() { MatDestroy(&m); }
};
struct OwnedVec {
  Vec v = nullptr;
  ~OwnedVec() { VecDestroy(&v); }
};
struct OwnedKsp {
  KSP k = nullptr;
  ~OwnedKsp() { KSPDestroy(&k); }
};

// The block rows [first, last) this rank owns: an even split of the particles.
struct Ownership {
  PetscInt first = 0, last = 0;
};

Ownership own_rows(PetscInt block_rows, int rank, int ranks) {
  return {block_rows * rank / ranks, block_rows * (rank + 1) / ranks};
}

// S = diag(K0 + G)^(-1/2), as the serial solver scales (prestressed_solver.hpp); a degree of
// freedom no contact touches (diagonal 0: its row is zero in both matrices) keeps 1 and is
// given a unit pivot below, decoupled, under a zero load.
Eigen::VectorXd unit_diagonal_scale(const BlockSparseMatrix& resisting) {
  Eigen::VectorXd scale = resisting.diagonal();
  for (Eigen::Index i = 0; i < scale.size(); ++i) scale[i] = scale[i] > 0 ? 1 / std::sqrt(scale[i]) : 1.0;
  return scale;
}

// The scaled S M S of `blocks` (this rank's block rows), plus `shift` on its diagonal and a unit
// pivot where K0 + G's row is empty (`resisting_diagonal` 0).
void fill_matrix(Mat m, const BlockSparseMatrix& blocks, const Eigen::VectorXd& scale,
                 const Eigen::VectorXd& resisting_diagonal, const Ownership& own, double shift) {
  const int size = blocks.block;
  const Eigen::VectorXd& diagonal = resisting_diagonal;
  std::vector<PetscScalar> piece(static_cast<std::size_t>(size * size));
  for (PetscInt row = own.first; row < own.last; ++row) {
    for (int at = blocks.outer[static_cast<std::size_t>(row)]; at < blocks.outer[static_cast<std::size_t>(row) + 1];
         ++at) {
      const PetscInt column = blocks.inner[static_cast<std::size_t>(at)];
      for (int r = 0; r < size; ++r)
        for (int s = 0; s < size; ++s) {
          const Eigen::Index i = row * size + r, j = column * size + s;
          double value = scale[i] * scale[j] * blocks.values[static_cast<std::size_t>(at * size * size + r * size + s)];
          if (i == j) value = diagonal[i] > 0 ? value + shift : 1.0;
          piece[static_cast<std::size_t>(r * size + s)] = value;
        }
      check(MatSetValuesBlocked(m, 1, &row, 1, &column, piece.data(), INSERT_VALUES), "MatSetValuesBlocked");
    }
  }
  check(MatAssemblyBegin(m, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(m, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
}

// An AIJ matrix with the blocks' size and this rank's pattern preallocated.
void create_matrix(OwnedMat& out, const BlockSparseMatrix& blocks, const Ownership& own, MPI_Comm comm) {
  const PetscInt size = blocks.block, local = (own.last - own.first) * size;
  check(MatCreate(comm, &out.m), "MatCreate");
  check(MatSetSizes(out.m, local, local, PETSC_DETERMINE, PETSC_DETERMINE), "MatSetSizes");
  check(MatSetType(out.m, MATAIJ), "MatSetType");
  check(MatSetBlockSize(out.m, size), "MatSetBlockSize");
  std::vector<PetscInt> inside, outside;  // per block row: its blocks in this rank's columns, and the others
  for (PetscInt row = own.first; row < own.last; ++row) {
    PetscInt in = 0, out_count = 0;
    for (int at = blocks.outer[static_cast<std::size_t>(row)]; at < blocks.outer[static_cast<std::size_t>(row) + 1];
         ++at) {
      const PetscInt column = blocks.inner[static_cast<std::size_t>(at)];
      (column >= own.first && column < own.last ? in : out_count) += 1;
    }
    inside.push_back(in);
    outside.push_back(out_count);
  }
  check(MatXAIJSetPreallocation(out.m, size, inside.data(), outside.data(), nullptr, nullptr),
        "MatXAIJSetPreallocation");
  check(MatSetOption(out.m, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
}

// The rigid motions of each particle's neighbourhood, translations and rotations about the
// origin (u = w x X, theta = w), in the scaled unknowns y = S^-1 q: GAMG's near null space.
void set_rigid_motions(Mat m, const Network& network, const NetworkBlocks& blocks, const Scene& scene,
                       const Eigen::VectorXd& scale, const Ownership& own, MPI_Comm comm) {
  const int size = blocks.k.block, count = size == 6 ? 6 : 3;
  std::vector<Vec> motions(static_cast<std::size_t>(count));
  std::unordered_map<std::uint64_t, Vec3> by_id;
  for (std::size_t p = 0; p < scene.particles.size(); ++p) by_id[scene.particles.id[p]] = scene.particles.position[p];
  std::vector<Vec3> position(network.particles());
  for (std::size_t q = 0; q < network.particles(); ++q) position[q] = by_id.at(network.id[q]);
  for (int k = 0; k < count; ++k) {
    check(MatCreateVecs(m, &motions[static_cast<std::size_t>(k)], nullptr), "MatCreateVecs");
    PetscScalar* values = nullptr;
    check(VecGetArray(motions[static_cast<std::size_t>(k)], &values), "VecGetArray");
    for (std::uint32_t p = 0; p < network.particles(); ++p) {
      const auto row = blocks.block_of[p];
      if (row < own.first || row >= own.last) continue;
      Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
      if (k < 3) {
        q[k] = 1;
      } else {
        const Eigen::Vector3d w = Eigen::Vector3d::Unit(k - 3);
        const Eigen::Vector3d x(position[p].x, position[p].y, position[p].z);
        q.head<3>() = w.cross(x);
        q.tail<3>() = w;
      }
      for (int r = 0; r < size; ++r) values[(row - own.first) * size + r] = q[r] / scale[row * size + r];
    }
    check(VecRestoreArray(motions[static_cast<std::size_t>(k)], &values), "VecRestoreArray");
    // MatNullSpaceCreate takes orthonormal vectors: Gram-Schmidt.
    for (int j = 0; j < k; ++j) {
      PetscScalar dot = 0;
      check(VecDot(motions[static_cast<std::size_t>(k)], motions[static_cast<std::size_t>(j)], &dot), "VecDot");
      check(VecAXPY(motions[static_cast<std::size_t>(k)], -dot, motions[static_cast<std::size_t>(j)]), "VecAXPY");
    }
    check(VecNormalize(motions[static_cast<std::size_t>(k)], nullptr), "VecNormalize");
  }
  MatNullSpace space = nullptr;
  check(MatNullSpaceCreate(comm, PETSC_FALSE, count, motions.data(), &space), "MatNullSpaceCreate");
  check(MatSetNearNullSpace(m, space), "MatSetNearNullSpace");
  MatNullSpaceDestroy(&space);
  for (auto& v : motions) VecDestroy(&v);
}

// This rank's part of the scaled load S f of strain `mode` (the held translations zero).
void fill_load(Vec load, const Network& network, const NetworkBlocks& blocks, const Eigen::VectorXd& scale,
               const Ownership& own, std::size_t mode, std::uint32_t held) {
  const int size = blocks.k.block;
  const auto forces = network.loads(network.grads[mode]);
  PetscScalar* values = nullptr;
  check(VecGetArray(load, &values), "VecGetArray");
  for (std::uint32_t p = 0; p < network.particles(); ++p) {
    const auto row = blocks.block_of[p];
    if (row < own.first || row >= own.last) continue;
    for (int r = 0; r < size; ++r)
      values[(row - own.first) * size + r] = p == held && r < 3 ? 0.0 : scale[row * size + r] * forces[p][r];
  }
  check(VecRestoreArray(load, &values), "VecRestoreArray");
}

// |S^-1 r| / |S^-1 f| over the ranks, for r and f in the scaled unknowns.
double unscaled_ratio(Vec r, Vec f, const Eigen::VectorXd& scale, const Ownership& own, int size) {
  const PetscScalar *rs = nullptr, *fs = nullptr;
  check(VecGetArrayRead(r, &rs), "VecGetArrayRead");
  check(VecGetArrayRead(f, &fs), "VecGetArrayRead");
  double sums[2] = {0, 0};
  for (PetscInt i = 0; i < (own.last - own.first) * size; ++i) {
    const double s = scale[own.first * size + i];
    sums[0] += (rs[i] / s) * (rs[i] / s);
    sums[1] += (fs[i] / s) * (fs[i] / s);
  }
  VecRestoreArrayRead(r, &rs);
  VecRestoreArrayRead(f, &fs);
  MPI_Comm comm = MPI_COMM_NULL;
  check(PetscObjectGetComm(reinterpret_cast<PetscObject>(r), &comm), "PetscObjectGetComm");
  MPI_Allreduce(MPI_IN_PLACE, sums, 2, MPI_DOUBLE, MPI_SUM, comm);
  return sums[1] > 0 ? std::sqrt(sums[0] / sums[1]) : 0.0;
}

// MINRES on the six scaled loads in turn: their iterations and worst residual into `result`,
// the six displacements q = S y gathered on every rank, and q_b . r_a (the variational form's
// correction) into `residual_work`.
Eigen::MatrixXd solve_loads(KSP ksp, Mat k, const Network& network, const NetworkBlocks& blocks,
                            const Eigen::VectorXd& scale, const Ownership& own, std::uint32_t held,
                            PetscLinearResponse& result, Matrix6& residual_work) {
  const int size = blocks.k.block;
  std::vector<OwnedVec> solutions(6), residuals(6);
  OwnedVec load;
  check(MatCreateVecs(k, &load.v, nullptr), "MatCreateVecs");
  for (std::size_t mode = 0; mode < 6; ++mode) {
    check(MatCreateVecs(k, &solutions[mode].v, &residuals[mode].v), "MatCreateVecs");
    fill_load(load.v, network, blocks, scale, own, mode, held);
    check(KSPSolve(ksp, load.v, solutions[mode].v), "KSPSolve");
    KSPConvergedReason reason;
    PetscInt iterations = 0;
    check(KSPGetConvergedReason(ksp, &reason), "KSPGetConvergedReason");
    check(KSPGetIterationNumber(ksp, &iterations), "KSPGetIterationNumber");
    if (reason < 0)
      throw InvalidArgument(std::string("linear response (PETSc): MINRES did not converge: ") +
                            KSPConvergedReasons[reason] + " after " + std::to_string(iterations) + " iterations");
    result.iterations.push_back(static_cast<int>(iterations));
    // The true residual r = S f - S K S y (scaled); |f - K q| / |f| = |S^-1 r| / |S^-1 S f|.
    check(MatMult(k, solutions[mode].v, residuals[mode].v), "MatMult");
    check(VecAYPX(residuals[mode].v, -1.0, load.v), "VecAYPX");
    result.residual = std::max(result.residual, unscaled_ratio(residuals[mode].v, load.v, scale, own, size));
  }
  // q_b . r_a (unscaled) = y_b . r_a (scaled).
  for (std::size_t b = 0; b < 6; ++b)
    for (std::size_t a = 0; a < 6; ++a) {
      PetscScalar dot = 0;
      check(VecDot(solutions[b].v, residuals[a].v, &dot), "VecDot");
      residual_work(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(a)) = dot;
    }
  // Every rank gathers the six solutions for the moduli (cheap beside the solve).
  Eigen::MatrixXd q(scale.size(), 6);
  for (std::size_t mode = 0; mode < 6; ++mode) {
    VecScatter gather = nullptr;
    Vec whole = nullptr;
    check(VecScatterCreateToAll(solutions[mode].v, &gather, &whole), "VecScatterCreateToAll");
    check(VecScatterBegin(gather, solutions[mode].v, whole, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(gather, solutions[mode].v, whole, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* y = nullptr;
    check(VecGetArrayRead(whole, &y), "VecGetArrayRead");
    for (Eigen::Index i = 0; i < q.rows(); ++i) q(i, static_cast<Eigen::Index>(mode)) = scale[i] * y[i];
    VecRestoreArrayRead(whole, &y);
    VecScatterDestroy(&gather);
    VecDestroy(&whole);
  }
  return q;
}

// The finest level's smoother of the multigrid set up on `ksp` made additive Schwarz
// (symmetric, PCASM basic: MINRES needs a symmetric preconditioner) over `blocks` contiguous
// blocks of its rows (in the engine's spatial order, which the linearised network keeps:
// ribbons of the cell; near-cubic boxes needed more iterations, 102-108 against 79-81 on a
// Z* 4.30 packing of 10,000 spheres), each grown by `overlap` layers of the matrix's graph, an
// exact Cholesky factor (nested dissection order) on each; two Chebyshev steps as before. The
// coarser levels keep GAMG's own smoothers (the same blocks on their denser matrices ran out of
// memory at 80,000 spheres). Set through PETSc's options database under the level's prefix,
// where PETSC_OPTIONS has not set them (and cleared again), and the hierarchy built again.
// False, doing nothing, where PETSC_OPTIONS chose another preconditioner than GAMG.
bool schwarz_on_finest_level(KSP ksp, Mat k, Mat m, std::size_t blocks, int overlap) {
  PC pc = nullptr;
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  PetscBool multigrid = PETSC_FALSE;
  check(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(pc), PCGAMG, &multigrid), "PetscObjectTypeCompare");
  if (!multigrid) return false;
  PetscInt levels = 0;
  check(PCMGGetLevels(pc, &levels), "PCMGGetLevels");
  const std::string level = "-mg_levels_" + std::to_string(levels - 1) + "_";
  const std::pair<std::string, std::string> defaults[] = {
      {"pc_type", "asm"},
      {"pc_asm_type", "basic"},
      {"pc_asm_blocks", std::to_string(blocks)},
      {"pc_asm_overlap", std::to_string(overlap)},
      {"sub_pc_type", "cholesky"},
      {"sub_pc_factor_mat_ordering_type", "nd"},
      // Chebyshev's upper bound 1.5x its estimate of the largest eigenvalue (PETSc's 1.1 left
      // the smoother amplifying some modes under overlapping blocks: MINRES took 50-1,908
      // iterations on a 2,000-sphere packing on one rank, 45-55 with 1.5).
      {"ksp_chebyshev_esteig", "0,0.1,0,1.5"}};
  std::vector<std::string> set;
  for (const auto& [key, value] : defaults) {
    const std::string name = level + key;
    PetscBool given = PETSC_FALSE;
    check(PetscOptionsHasName(nullptr, nullptr, name.c_str(), &given), "PetscOptionsHasName");
    if (given) continue;
    check(PetscOptionsSetValue(nullptr, name.c_str(), value.c_str()), "PetscOptionsSetValue");
    set.push_back(name);
  }
  check(PCReset(pc), "PCReset");
  check(KSPSetOperators(ksp, k, m), "KSPSetOperators");  // the reset let them go
  check(KSPSetFromOptions(ksp), "KSPSetFromOptions");
  check(KSPSetUp(ksp), "KSPSetUp (the multigrid with its Schwarz smoother)");
  for (const std::string& name : set) PetscOptionsClearValue(nullptr, name.c_str());
  return true;
}

void configure(KSP ksp, const PetscLinearOptions& options) {
  check(KSPSetType(ksp, KSPMINRES), "KSPSetType");
  check(KSPSetTolerances(ksp, options.residual, 0.0, PETSC_DEFAULT, static_cast<PetscInt>(options.max_iterations)),
        "KSPSetTolerances");
  PC pc = nullptr;
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  if (options.preconditioner == PetscPreconditioner::mumps) {
    check(PCSetType(pc, PCCHOLESKY), "PCSetType");
    check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
  } else {
    check(PCSetType(pc, PCGAMG), "PCSetType");
  }
}

}  // namespace

PetscLinearResponse petsc_linear_response(const Scene& scene, const PetscLinearOptions& options, MPI_Comm comm) {
  auto start = Clock::now();
  PetscLinearResponse result;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &result.ranks);
  const Network network = linearise(scene, options.rotations, false);
  const auto held = static_cast<std::uint32_t>(std::find(network.rattler.begin(), network.rattler.end(), false) -
                                               network.rattler.begin());
  const NetworkBlocks stiffness = network_blocks(network, held, NetworkPart::stiffness);
  const NetworkBlocks resisting = network_blocks(network, held, NetworkPart::resisting);
  const Eigen::VectorXd scale = unit_diagonal_scale(resisting.k);
  const int size = stiffness.k.block;
  const auto block_rows = static_cast<PetscInt>(stiffness.k.outer.size() - 1);
  const Ownership own = own_rows(block_rows, rank, result.ranks);
  result.degrees_of_freedom = static_cast<std::size_t>(block_rows * size - 3);
  result.contacts_used = network.contacts.size();
  result.rattlers = network.rattlers;

  OwnedMat k, m;
  create_matrix(k, stiffness.k, own, comm);
  create_matrix(m, resisting.k, own, comm);
  const Eigen::VectorXd resisting_diagonal = resisting.k.diagonal();
  fill_matrix(k.m, stiffness.k, scale, resisting_diagonal, own, 0.0);
  fill_matrix(m.m, resisting.k, scale, resisting_diagonal, own, 1e-12);  // the serial solver's shift
  if (options.preconditioner != PetscPreconditioner::mumps)
    set_rigid_motions(m.m, network, stiffness, scene, scale, own, comm);
  result.seconds_assemble = seconds_since(start);

  start = Clock::now();
  OwnedKsp ksp;
  check(KSPCreate(comm, &ksp.k), "KSPCreate");
  check(KSPSetOperators(ksp.k, k.m, m.m), "KSPSetOperators");
  configure(ksp.k, options);
  check(KSPSetFromOptions(ksp.k), "KSPSetFromOptions");  // -ksp_* and -pc_* refine it
  check(KSPSetUp(ksp.k), "KSPSetUp (the preconditioner)");
  if (options.preconditioner == PetscPreconditioner::gamg_schwarz) {
    // At least four blocks a rank: with one, the smoother is nearly the level's inverse and
    // Chebyshev's eigenvalue estimates go astray (82-597 iterations on 2,000 spheres, 2 ranks,
    // with every level so smoothed).
    const std::size_t backbone = network.particles() - network.rattlers;
    const std::size_t blocks = std::max<std::size_t>(4 * static_cast<std::size_t>(result.ranks),
                                                     backbone / std::max<std::size_t>(1, options.subdomain_spheres));
    if (schwarz_on_finest_level(ksp.k, k.m, m.m, blocks, options.overlap)) result.subdomains = blocks;
  }
  result.seconds_setup = seconds_since(start);

  start = Clock::now();
  Matrix6 residual_work;
  const Eigen::MatrixXd q = solve_loads(ksp.k, k.m, network, stiffness, scale, own, held, result, residual_work);
  result.seconds_solve = seconds_since(start);
  result.elastic = tensor_from_displacements(
      network,
      [&](std::uint32_t particle, std::size_t mode) {
        Vector6 v = Vector6::Zero();
        const auto row = stiffness.block_of[particle];
        if (row < 0) return v;
        for (int r = 0; r < size; ++r) v[r] = q(row * size + r, static_cast<Eigen::Index>(mode));
        return v;
      },
      residual_work);
  const std::string multigrid = "GAMG (rigid motions as near null space)";
  result.solver =
      std::string("PETSc MINRES preconditioned by ") +
      (options.preconditioner == PetscPreconditioner::mumps ? std::string("MUMPS's parallel Cholesky")
       : options.preconditioner == PetscPreconditioner::gamg
           ? multigrid
           : multigrid + ", its finest level smoothed by additive Schwarz over " + std::to_string(result.subdomains) +
                 " blocks (overlap " + std::to_string(options.overlap) + ", a Cholesky factor on each)") +
      " of K0 + G, " + std::to_string(result.ranks) + " rank(s)";
  double peak = detail::peak_resident_bytes();
  MPI_Allreduce(MPI_IN_PLACE, &peak, 1, MPI_DOUBLE, MPI_MAX, comm);
  result.peak_memory_bytes_per_rank = peak;
  return result;
}

}  // namespace granmod::dem
