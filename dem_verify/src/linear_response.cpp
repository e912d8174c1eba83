#include "granmod/dem/linear_response.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "block_cg.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/voigt.hpp"
#include "network_blocks.hpp"
#include "prestressed_solver.hpp"

#include "linear_network.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

namespace {

using namespace detail;

// Global degrees of freedom: 3 or 6 per backbone particle; the first backbone particle's
// translations are held to remove the three rigid translations of the periodic packing.
struct DofMap {
  std::vector<std::int64_t> first;  // per particle: index of u_x, or -1 for a rattler
  std::int64_t held = -1;
  std::int64_t count = 0;
  int per_particle = 6;

  // Global index of component k (0..5) of a particle, or -1 when not a degree of freedom.
  std::int64_t index(std::uint32_t particle, int k) const {
    if (first[particle] < 0 || k >= per_particle) return -1;
    if (static_cast<std::int64_t>(particle) == held) return k < 3 ? -1 : first[particle] + k - 3;
    return first[particle] + k;
  }
};

DofMap dof_map(const Network& network) {
  DofMap map;
  map.per_particle = network.rotations ? 6 : 3;
  map.first.assign(network.particles(), -1);
  for (std::size_t i = 0; i < network.particles(); ++i) {
    if (network.rattler[i]) continue;
    map.first[i] = map.count;
    if (map.held < 0) {
      map.held = static_cast<std::int64_t>(i);
      map.count += map.per_particle - 3;
    } else {
      map.count += map.per_particle;
    }
  }
  if (map.held < 0) throw InvalidArgument("linear response: every particle is a rattler");
  return map;
}

Eigen::VectorXd global_load(const Network& network, const DofMap& map, const Matrix3& grad) {
  const auto f = network.loads(grad);
  Eigen::VectorXd load = Eigen::VectorXd::Zero(map.count);
  for (std::uint32_t i = 0; i < f.size(); ++i)
    for (int k = 0; k < 6; ++k) {
      const std::int64_t row = map.index(i, k);
      if (row >= 0) load[row] = f[i][k];
    }
  return load;
}

// The degrees of freedom of one particle: 6 (3 without rotations), 3 fewer for the held one.
int particle_dofs(const DofMap& map, std::uint32_t particle) {
  if (map.first[particle] < 0) return 0;
  return static_cast<std::int64_t>(particle) == map.held ? map.per_particle - 3 : map.per_particle;
}

// S = diag(K0 + G)^(-1/2), from the contacts' diagonal blocks: it makes the pivots of
// translations (N/m) and rotations (N m/rad) comparable.
Eigen::VectorXd diagonal_scale(const Network& network, const DofMap& map) {
  const int blocks = network.rotations ? 4 : 2;
  const auto n = static_cast<Eigen::Index>(map.count);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);
  for (const auto& c : network.contacts)
    for (int ai = 0; ai < blocks; ++ai) {
      const int a = network.rotations ? ai : 2 * ai;
      const Matrix3 k = c.spring_block(a, a) + c.prestress_block(a, a);
      for (int r = 0; r < 3; ++r) {
        const std::int64_t row = map.index(a < 2 ? c.i : c.j, 3 * (a % 2) + r);
        if (row >= 0) diagonal[row] += k(r, r);
      }
    }
  Eigen::VectorXd scale(n);
  for (Eigen::Index i = 0; i < n; ++i) scale[i] = diagonal[i] > 0 ? 1 / std::sqrt(diagonal[i]) : 1.0;
  return scale;
}

// K0 and G in one pass, straight into the scaled S K S and S (K0 + G) S of the MINRES solver.
// Both share one block pattern: every degree of freedom of a particle has as rows the degrees
// of freedom of that particle and its contact neighbours, in order; no triplets to sort.
detail::PrestressedSystem assemble_prestressed(const Network& network, const DofMap& map) {
  const std::size_t particles = network.particles();
  const int blocks = network.rotations ? 4 : 2;
  auto block_particle = [](const LinearContact& c, int a) { return a < 2 ? c.i : c.j; };
  auto block_of = [&](int k) { return network.rotations ? k : 2 * k; };

  std::vector<std::vector<std::uint32_t>> neighbours(particles);
  for (std::uint32_t p = 0; p < particles; ++p)
    if (particle_dofs(map, p) > 0) neighbours[p].push_back(p);
  for (const auto& c : network.contacts) {
    neighbours[c.i].push_back(c.j);
    neighbours[c.j].push_back(c.i);
  }
  // Per particle: the offset of each neighbour's rows within its columns, and their count.
  std::vector<std::vector<int>> offsets(particles);
  for (std::uint32_t p = 0; p < particles; ++p) {
    auto& list = neighbours[p];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    offsets[p].resize(list.size() + 1, 0);
    for (std::size_t q = 0; q < list.size(); ++q) offsets[p][q + 1] = offsets[p][q] + particle_dofs(map, list[q]);
  }
  const auto n = static_cast<Eigen::Index>(map.count);
  std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
  for (std::uint32_t p = 0; p < particles; ++p)
    for (int k = 0; k < particle_dofs(map, p); ++k) {
      const auto column = static_cast<std::size_t>(map.first[p] + k);
      outer[column + 1] = outer[column] + offsets[p].back();
    }
  Eigen::SparseMatrix<double> stiffness(n, n);
  stiffness.resizeNonZeros(outer.back());
  std::copy(outer.begin(), outer.end(), stiffness.outerIndexPtr());
  int* inner = stiffness.innerIndexPtr();
  for (std::uint32_t p = 0; p < particles; ++p)
    for (int k = 0; k < particle_dofs(map, p); ++k) {
      int position = outer[static_cast<std::size_t>(map.first[p] + k)];
      for (const std::uint32_t q : neighbours[p])
        for (int r = 0; r < particle_dofs(map, q); ++r) inner[position++] = static_cast<int>(map.first[q] + r);
    }
  const Eigen::VectorXd scale = diagonal_scale(network, map);

  std::fill(stiffness.valuePtr(), stiffness.valuePtr() + outer.back(), 0.0);
  Eigen::SparseMatrix<double> resisting = stiffness;
  double* k_values = stiffness.valuePtr();
  double* m_values = resisting.valuePtr();
  for (const auto& c : network.contacts)
    for (int bi = 0; bi < blocks; ++bi) {
      const int b = block_of(bi);
      const std::uint32_t column_particle = block_particle(c, b);
      const auto& list = neighbours[column_particle];
      for (int ai = 0; ai < blocks; ++ai) {
        const int a = block_of(ai);
        const std::uint32_t row_particle = block_particle(c, a);
        const auto slot = std::lower_bound(list.begin(), list.end(), row_particle) - list.begin();
        const int block_offset = offsets[column_particle][static_cast<std::size_t>(slot)];
        const int held_shift = static_cast<std::int64_t>(row_particle) == map.held ? 3 : 0;
        const Matrix3 springs = c.spring_block(a, b), prestress = c.prestress_block(a, b);
        const Matrix3 turning = network.turning ? c.turning_block(a, b) : Matrix3::Zero();
        for (int s = 0; s < 3; ++s) {
          const std::int64_t column = map.index(column_particle, 3 * (b % 2) + s);
          if (column < 0) continue;
          for (int r = 0; r < 3; ++r) {
            const std::int64_t row = map.index(row_particle, 3 * (a % 2) + r);
            if (row < 0) continue;
            const std::size_t at = static_cast<std::size_t>(outer[static_cast<std::size_t>(column)] + block_offset +
                                                            3 * (a % 2) + r - held_shift);
            const double both = scale[row] * scale[column];
            k_values[at] += both * (springs(r, s) - prestress(r, s) + turning(r, s));
            m_values[at] += both * (springs(r, s) + prestress(r, s));
          }
        }
      }
    }
  return {std::move(stiffness), std::move(resisting), std::move(scale), !network.turning};
}

// The six affine loads as the columns of one matrix.
Eigen::MatrixXd global_loads(const Network& network, const DofMap& map) {
  Eigen::MatrixXd loads(map.count, 6);
  for (std::size_t mode = 0; mode < 6; ++mode)
    loads.col(static_cast<Eigen::Index>(mode)) = global_load(network, map, network.grads[mode]);
  return loads;
}

// The worst relative residual |r| / |f| over the columns, r = f - K q.
double worst_residual(const Eigen::MatrixXd& r, const Eigen::MatrixXd& loads) {
  double worst = 0.0;
  for (Eigen::Index c = 0; c < loads.cols(); ++c) {
    const double norm = loads.col(c).norm();
    if (norm > 0) worst = std::max(worst, r.col(c).norm() / norm);
  }
  return worst;
}

// The six loads' displacements q (a column each) and, where a solver stops at a loose residual,
// Q^T R (R = F - K Q, the residuals' columns), for the moduli's variational correction.
struct Displacements {
  Eigen::MatrixXd q;
  Matrix6 residual_work = Matrix6::Zero();
};

// MINRES on K preconditioned by the supernodal Cholesky of K0 + G (prestressed_solver.hpp).
Eigen::MatrixXd solve_cholmod_minres(const Network& network, const DofMap& map, const Eigen::MatrixXd& loads,
                                     const LinearResponseOptions& options, LinearResponse& result) {
  auto start = Clock::now();
  const detail::PrestressedSystem system = assemble_prestressed(network, map);
  result.stages.assemble = seconds_since(start);
  detail::PrestressedSolveOptions solve;
  solve.residual = options.residual;
  solve.floppy_pivot = options.floppy_pivot;
  detail::set_blas_threads(options.threads);
  // Each strain's affine energy (V times its affine modulus) is the scale for what the negative
  // modes add to it.
  const ElasticTensor affine_tensor = affine(network);
  Eigen::VectorXd reference_work(6);
  for (std::size_t mode = 0; mode < 6; ++mode)
    reference_work[static_cast<Eigen::Index>(mode)] = network.volume * std::abs(affine_tensor.stiffness[mode][mode]);
  const detail::PrestressedSolve s = detail::solve_prestressed(system, loads, reference_work, solve);
  result.stages.order = s.seconds_order;
  result.stages.factor = s.seconds_factor;
  result.stages.solve = s.seconds_solve;
  result.residual = s.residual;
  result.floppy_modes = s.floppy_modes;
  result.negative_modes_excited = s.negative_modes_excited;
  result.negative_work_fraction = s.negative_work_fraction;
  result.condition_estimate = s.condition_estimate;
  result.iterations = s.iterations;
  result.refinements = s.refinements;
  result.factor_nonzeros = s.factor_nonzeros;
  result.factor_flops = s.factor_flops;
  result.factor_peak_bytes = s.factor_peak_bytes;
  result.preconditioner_shift = s.shift;
  result.ordering = s.ordering;
  if (network.turning) {
    result.lu_nonzeros = s.lu_nonzeros;
    result.lu_flops = s.lu_flops;
  }
  result.solver = network.turning
                      ? "GMRES(300) preconditioned by UMFPACK's LU of K in the " + s.ordering +
                            " order of CHOLMOD's LL^T of K0 + G (K not symmetric with the tangential turning, "
                            "negative modes not counted)"
                      : "MINRES preconditioned by CHOLMOD supernodal LL^T of K0 + G (" + s.ordering + " ordering)";
  if (s.negative_modes_excited > 0) {
    result.unstable = true;
    result.warnings.push_back("the strain loads excite " + std::to_string(s.negative_modes_excited) +
                              " negative mode(s) of the linearised stiffness matrix K0 - G (they change a modulus by " +
                              format_number(s.negative_work_fraction) +
                              " of its affine value): under this linearisation the state is unstable, a saddle point, "
                              "and the moduli are those of the saddle; compare the nonlinear probe");
  }
  return s.solution;
}

// Sparse LDL^T of the scaled K: the matrix is symmetric; near isostaticity it is singular or
// indefinite, which LDL^T (unlike LL^T) factorises, and by Sylvester's law of inertia its
// pivots count the negative modes.
Eigen::MatrixXd solve_ldlt(const Network& network, const DofMap& map, const Eigen::MatrixXd& loads,
                           const LinearResponseOptions& options, LinearResponse& result) {
  auto start = Clock::now();
  // The same scaled S K S as the MINRES solver's, so both count modes on one scale.
  const detail::PrestressedSystem system = assemble_prestressed(network, map);
  const Eigen::VectorXd& scale = system.scale;
  // A degree of freedom that no contact touches (a sphere spinning about the axis of its only
  // contacts) has an empty row: floppy by inspection, and an exact zero pivot LDL^T cannot take.
  std::vector<Eigen::Triplet<double>> kept;
  const Eigen::VectorXd diagonal = system.resisting.diagonal();
  for (Eigen::Index i = 0; i < diagonal.size(); ++i)
    if (diagonal[i] > 0) kept.emplace_back(static_cast<int>(kept.size()), static_cast<int>(i), 1.0);
  Eigen::SparseMatrix<double> select(static_cast<Eigen::Index>(kept.size()), diagonal.size());
  select.setFromTriplets(kept.begin(), kept.end());
  const Eigen::SparseMatrix<double> scaled = select * system.stiffness * select.transpose();
  result.stages.assemble = seconds_since(start);
  start = Clock::now();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  solver.analyzePattern(scaled);
  result.stages.order = seconds_since(start);
  start = Clock::now();
  solver.factorize(scaled);
  if (solver.info() != Eigen::Success)
    throw InvalidArgument("linear response: the stiffness matrix could not be factorised");
  result.stages.factor = seconds_since(start);
  const Eigen::VectorXd pivots = solver.vectorD();
  std::size_t floppy = static_cast<std::size_t>(diagonal.size() - scaled.rows()), negative = 0;
  double largest = 0, smallest = INFINITY;
  for (Eigen::Index i = 0; i < pivots.size(); ++i) {
    const double magnitude = std::abs(pivots[i]);
    if (magnitude <= options.floppy_pivot) {
      ++floppy;
    } else {
      largest = std::max(largest, magnitude);
      smallest = std::min(smallest, magnitude);
      if (pivots[i] < 0) ++negative;
    }
  }
  result.floppy_modes = floppy;
  result.negative_modes = negative;
  result.condition_estimate = largest / smallest;
  result.factor_nonzeros =
      static_cast<double>(solver.matrixL().nestedExpression().nonZeros()) + static_cast<double>(pivots.size());
  start = Clock::now();
  const Eigen::MatrixXd scaled_loads = scale.asDiagonal() * loads;
  const Eigen::MatrixXd y = select.transpose() * Eigen::MatrixXd(solver.solve(select * scaled_loads));
  result.stages.solve = seconds_since(start);
  // f - K q = S^-1 (S f - S K S y), q = S y.
  result.residual = worst_residual(scale.cwiseInverse().asDiagonal() * (scaled_loads - system.stiffness * y), loads);
  const Eigen::MatrixXd q = scale.asDiagonal() * y;
  result.solver = "Eigen SimplicialLDLT (sparse LDL^T of the scaled matrix, AMD ordering)";
  return q;
}

// Conjugate gradients need only a consistent right-hand side, which the affine load is (a
// floppy mode moves no contact, so it does no work against the load). The six loads in
// lockstep (block_cg.hpp) on K in one block per particle, Jacobi-preconditioned; none where
// they give up under `cg` (the caller then refuses or, automatic, factorises).
std::optional<Displacements> solve_conjugate_gradient(const Network& network, const DofMap& map,
                                                      const Eigen::MatrixXd& loads, const BlockCgOptions& cg,
                                                      LinearResponse& result, std::string& stopped) {
  auto start = Clock::now();
  const NetworkBlocks blocks = network_blocks(network, static_cast<std::uint32_t>(map.held));
  // The loads from the factor's numbering into the blocks' (the held translations' rows zero).
  const int size = blocks.k.block;
  Eigen::MatrixXd block_loads = Eigen::MatrixXd::Zero(blocks.k.rows(), loads.cols());
  auto each_dof = [&](auto&& visit) {
    for (std::uint32_t p = 0; p < network.particles(); ++p)
      for (int k = 0; k < size && blocks.block_of[p] >= 0; ++k)
        if (const std::int64_t index = map.index(p, k); index >= 0) visit(blocks.block_of[p] * size + k, index);
  };
  each_dof([&](std::int64_t row, std::int64_t index) { block_loads.row(row) = loads.row(index); });
  result.stages.assemble = seconds_since(start);
  start = Clock::now();
  BlockCgResult solved = block_conjugate_gradient(blocks.k, block_loads, cg);
  result.stages.solve = seconds_since(start);
  result.iterations = solved.iterations;
  if (!solved.converged) {
    stopped = solved.stopped;
    return std::nullopt;
  }
  LoadBlock product(blocks.k.rows(), 6);
  blocks.k.multiply(solved.solution, product, cg.threads);
  const Eigen::MatrixXd residuals = block_loads - product;
  result.residual = worst_residual(residuals, block_loads);
  result.solver = "conjugate gradients, the six loads in lockstep (Jacobi preconditioner)";
  Displacements d{Eigen::MatrixXd::Zero(map.count, loads.cols()), solved.solution.transpose() * residuals};
  each_dof([&](std::int64_t row, std::int64_t index) { d.q.row(index) = solved.solution.row(row); });
  return d;
}

// The automatic choice (linear_response.hpp): conjugate gradients where the network stands
// well above its isostatic Z and they promise to finish in fewer than dof / 50 iterations (400
// at least: a small system costs little either way)
// (about what costs a factor, on packings of 2,000 and 10,000 spheres: bench/README.md, "The
// exact rung chosen by the network"); the factor otherwise, or when they give up.
Displacements solve_automatic(const Network& network, const DofMap& map, const Eigen::MatrixXd& loads,
                              const LinearResponseOptions& options, LinearResponse& result) {
  const double backbone = static_cast<double>(network.particles() - network.rattlers);
  const double margin = 2.0 * static_cast<double>(network.contacts.size()) / backbone - (network.rotations ? 4 : 6);
  std::string stopped = "Z* is within 1 of the isostatic Z (" + format_number(margin) + " above)";
  if (margin >= 1.0 && !options.tangential_turning) {
    BlockCgOptions cg;
    cg.tolerance = options.automatic_cg_tolerance;
    cg.threads = options.threads;
    cg.max_iterations = std::max<std::size_t>(400, static_cast<std::size_t>(map.count) / 50);
    cg.predict_at = std::max<std::size_t>(20, cg.max_iterations / 10);
    if (auto solved = solve_conjugate_gradient(network, map, loads, cg, result, stopped)) {
      result.solver = "automatic: " + result.solver + ", Z* " + format_number(margin) + " above isostatic";
      return std::move(*solved);
    }
  }
  const double tried = result.stages.assemble + result.stages.solve;
  Displacements factored{solve_cholmod_minres(network, map, loads, options, result), Matrix6::Zero()};
  result.stages.solve += tried;  // conjugate gradients' try, if any, counts
  result.solver = "automatic: " + result.solver + " (conjugate gradients not taken: " + stopped + ")";
  return factored;
}

Displacements solve(const Network& network, const DofMap& map, const Eigen::MatrixXd& loads,
                    const LinearResponseOptions& options, LinearResponse& result) {
  switch (options.solver) {
    case LinearSolver::automatic:
      return solve_automatic(network, map, loads, options, result);
    case LinearSolver::cholmod_minres:
      return {solve_cholmod_minres(network, map, loads, options, result), Matrix6::Zero()};
    case LinearSolver::ldlt:
      return {solve_ldlt(network, map, loads, options, result), Matrix6::Zero()};
    case LinearSolver::conjugate_gradient:
      break;
  }
  std::string stopped;
  auto solved = solve_conjugate_gradient(network, map, loads,
                                         {options.cg_tolerance, options.cg_max_iterations, 0, false, options.threads},
                                         result, stopped);
  if (!solved) {
    throw InvalidArgument("linear response: conjugate gradients gave up (" + stopped + ") after " +
                          std::to_string(*result.iterations) +
                          " iterations; the network is close to floppy: use the cholmod-minres solver");
  }
  return std::move(*solved);
}

}  // namespace

LinearResponse linear_response(const Scene& scene, const LinearResponseOptions& options) {
  auto start = Clock::now();
  if (options.tangential_turning && !options.rotations) {
    throw InvalidArgument("linear response: the tangential forces' turning needs the no-slip law (rotations)");
  }
  if (options.tangential_turning &&
      (options.solver == LinearSolver::ldlt || options.solver == LinearSolver::conjugate_gradient)) {
    throw InvalidArgument(
        "linear response: with the tangential forces' turning K is not symmetric; only the "
        "cholmod-minres solver takes it");
  }
  const Network network = linearise(scene, options.rotations, options.tangential_turning);
  const DofMap map = dof_map(network);
  const Eigen::MatrixXd loads = global_loads(network, map);
  const double linearise_seconds = seconds_since(start);

  LinearResponse result{};
  result.degrees_of_freedom = static_cast<std::size_t>(map.count);
  result.contacts_used = network.contacts.size();
  result.rattlers = network.rattlers;
  const Displacements solved = solve(network, map, loads, options, result);
  result.stages.assemble += linearise_seconds;
  result.elastic = tensor_from_displacements(
      network,
      [&](std::uint32_t particle, std::size_t mode) {
        Vector6 v = Vector6::Zero();
        for (int k = 0; k < 6; ++k)
          if (const std::int64_t index = map.index(particle, k); index >= 0)
            v[k] = solved.q(index, static_cast<Eigen::Index>(mode));
        return v;
      },
      solved.residual_work);
  result.peak_memory_bytes = detail::peak_resident_bytes();
  return result;
}

}  // namespace granmod::dem
