#include "granmod/dem/modes.hpp"

#include <Spectra/SymEigsShiftSolver.h>
#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <unordered_map>

#include "block_lanczos.hpp"
#include "dynamical_matrix.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/base/portable_random.hpp"
#include "linear_network.hpp"
#include "prestressed_solver.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

std::string to_string(ModeSolver solver) {
  switch (solver) {
    case ModeSolver::automatic:
      return "automatic";
    case ModeSolver::dense:
      return "dense";
    case ModeSolver::lanczos:
      return "lanczos";
  }
  return "unknown";
}

namespace {

using detail::BlockLanczos;
using detail::DynamicalMatrix;
using detail::MassWeighting;
using detail::Network;

// The automatic choice: dense up to this many degrees of freedom (Lanczos was 60x faster at
// 1,140), and where Lanczos refuses up to the second (about a minute dense).
constexpr std::size_t dense_automatic = 300, dense_fallback = 4000;

// (D - sigma I)^-1 with the translations projected out, for Lanczos: they are exact
// eigenvectors of D (eigenvalue 0), so the projection commutes with the inverse and leaves
// them at 0, the one value shift-invert Lanczos never selects. Two factor slots: a shift is
// tried in the spare one, so a failed try (sigma above the lowest eigenvalue: D - sigma I is
// not positive definite) leaves the last good factor in place.
class ProjectedShiftInverse {
 public:
  using Scalar = double;
  ProjectedShiftInverse(const Eigen::SparseMatrix<double>& d, const Eigen::MatrixXd& translations)
      : d_(d), translations_(translations) {
    for (auto& f : factors_) f.cholmod().print = 0;
    // Nested dissection, as the linear response's factor (prestressed_solver.cpp says why); one
    // analysis for both slots (0.28 s at 10,000 spheres).
    factors_[0].cholmod().nmethods = 1;
    factors_[0].cholmod().method[0].ordering = CHOLMOD_NESDIS;
    factors_[0].analyzePattern(d_);
    nonzeros_ = static_cast<double>(factors_[0].cholmod().lnz);
    factors_[1].copy_analysis(factors_[0]);
  }
  Eigen::Index rows() const { return d_.rows(); }
  Eigen::Index cols() const { return d_.cols(); }
  // Factorises D - sigma I; false (the current factor kept) where it is not positive definite.
  bool try_shift(double sigma) {
    Factor& spare = factors_[1 - current_];
    spare.setShift(-sigma);
    spare.factorize(d_);
    ++factorisations_;
    if (spare.info() != Eigen::Success) return false;
    current_ = 1 - current_;
    shift_ = sigma;
    return true;
  }
  // Spectra's call: the shift chosen beforehand is already factorised.
  void set_shift(double sigma) {
    if (sigma != shift_ && !try_shift(sigma))
      throw InvalidArgument("modes: CHOLMOD could not factorise the shifted dynamical matrix");
  }
  void perform_op(const double* x, double* y) const {
    Eigen::Map<Eigen::VectorXd>(y, rows()) = apply(Eigen::Map<const Eigen::VectorXd>(x, rows()));
  }
  // The same for a block of vectors, in one solve.
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const {
    applications_ += static_cast<std::size_t>(x.cols());
    return project(factors_[current_].solve(project(x)));
  }
  Eigen::MatrixXd project(const Eigen::MatrixXd& v) const {
    return v - translations_ * (translations_.transpose() * v);
  }
  double shift() const { return shift_; }
  std::size_t applications() const { return applications_; }
  std::size_t factorisations() const { return factorisations_; }
  double factor_nonzeros() const { return nonzeros_; }

 private:
  // Eigen's supernodal LL^T, which can start from another's symbolic analysis.
  class Factor : public Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
   public:
    void copy_analysis(const Factor& analysed) {
      m_cholmodFactor = cholmod_copy_factor(analysed.m_cholmodFactor, &cholmod());
      if (m_cholmodFactor == nullptr) throw InvalidArgument("modes: CHOLMOD could not copy its analysis");
      m_analysisIsOk = true;
      m_factorizationIsOk = false;
    }
  };
  const Eigen::SparseMatrix<double>& d_;
  const Eigen::MatrixXd& translations_;
  std::array<Factor, 2> factors_;
  int current_ = 0;
  double shift_ = std::numeric_limits<double>::quiet_NaN();
  double nonzeros_ = 0.0;
  std::size_t factorisations_ = 0;
  mutable std::size_t applications_ = 0;
};

// The block Lanczos run: blocks of 16 (CHOLMOD's solve per vector levels off there: 0.0077 s
// at 16, 0.0072 at 32, 0.034 alone at 10,000 spheres; 20 modes converged there in 288 vectors
// with 16, 320 with 20 and 264 with 12), 8 at least; the basis twice the count and two blocks,
// 400 vectors at least, restarted thick where it fills (240 or 320 vectors took as many solves
// or more on data/paper's mu_prep 1 packings and more at 10,000 spheres; 200 and 500 modes of
// 2,000 spheres took as many solves in a basis of 2 as of 3 to 12 times the count, and less
// time than Spectra's single-vector Lanczos in 4 times the count).
Eigen::Index block_size(Eigen::Index count) { return std::clamp<Eigen::Index>(count, 8, 16); }
Eigen::Index block_basis(Eigen::Index count, Eigen::Index rows) {
  return std::min<Eigen::Index>(rows - 3, std::max<Eigen::Index>(2 * count + 2 * block_size(count), 400));
}

struct Eigenpairs {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;  // mass-weighted, unit columns
};

Eigenpairs dense_eigenpairs(const DynamicalMatrix& m, const MassWeighting& w, std::size_t count) {
  // The translations moved far above the band (they are eigenvectors of D at 0), so the lowest
  // eigenpairs are the others'.
  const Eigen::MatrixXd d = Eigen::MatrixXd(m.d);
  const double lift = 10.0 * (m.row_sum_bound + 1.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(d + lift * w.translations * w.translations.transpose());
  if (solver.info() != Eigen::Success) throw InvalidArgument("modes: the dense eigensolver failed");
  const auto k = static_cast<Eigen::Index>(count);
  return {solver.eigenvalues().head(k), solver.eigenvectors().leftCols(k)};
}

// The largest residual |D x - lambda x| of the pairs, relative to max(|lambda|, 1e-3 of the
// mean diagonal): Lanczos's own test trusts its recurrence; this one trusts nothing.
double worst_residual(const Eigen::SparseMatrix<double>& d, const Eigenpairs& pairs, double mean_diagonal) {
  double worst = 0.0;
  for (Eigen::Index k = 0; k < pairs.values.size(); ++k) {
    const double scale = std::max(std::abs(pairs.values[k]), 1e-3 * std::abs(mean_diagonal));
    worst = std::max(worst, (d * pairs.vectors.col(k) - pairs.values[k] * pairs.vectors.col(k)).norm() / scale);
  }
  return worst;
}

// A seeded start, orthogonal to the translations: the same modes, bit for bit, every run.
Eigen::MatrixXd seeded_start(const ProjectedShiftInverse& op, Eigen::Index columns) {
  std::mt19937_64 random(1);
  Eigen::MatrixXd start(op.rows(), columns);
  for (Eigen::Index k = 0; k < start.size(); ++k) start.data()[k] = granmod::random::uniform(random, -0.5, 0.5);
  return op.project(start);
}

// Block shift-invert Lanczos (block_lanczos.hpp) on the factor `op` holds, restarted whenever
// the shift has changed since it began.
struct BlockRun {
  BlockRun(const ProjectedShiftInverse& shift_inverse, Eigen::Index block_size, Eigen::Index most_vectors)
      : op(shift_inverse), block(block_size), most(most_vectors) {}
  const ProjectedShiftInverse& op;
  Eigen::Index block, most;
  std::optional<BlockLanczos> lanczos;
  double shift = std::numeric_limits<double>::quiet_NaN();

  BlockLanczos& at_current_shift() {
    if (!lanczos || shift != op.shift()) {
      lanczos.emplace([this](const Eigen::MatrixXd& x) { return op.apply(x); }, seeded_start(op, block), most);
      shift = op.shift();
    }
    return *lanczos;
  }
  // An upper bound on the lowest eigenvalue from two blocks at the current shift (the one last
  // accepted): a Ritz value of the shift-inverted operator is at most its largest eigenvalue
  // 1/(lambda_1 - sigma). The run goes on from there where the shift stays.
  double lowest_at_most() {
    BlockLanczos& run = at_current_shift();
    while (run.multiplied() < 2 * block && run.extend()) {
    }
    return shift + 1.0 / run.ritz(1).values[0];
  }
  // The `count` largest Ritz pairs once each residual is within `tolerance` of its value, as
  // Spectra's test (from a block beyond the count on, or where the basis stops growing: full,
  // or an invariant subspace, whose pairs are exact); a full basis restarted, 30 times at most;
  // none where it stops on an invariant subspace first or runs out of restarts.
  std::optional<BlockLanczos::Ritz> converged(Eigen::Index count, double tolerance) {
    BlockLanczos& run = at_current_shift();
    for (;;) {
      const bool grew = run.extend();
      if (run.multiplied() >= count + block || (!grew && run.multiplied() >= count)) {
        BlockLanczos::Ritz ritz = run.ritz(count);
        if ((ritz.residuals.array() <= tolerance * ritz.values.array().abs()).all()) return ritz;
      }
      if (grew) continue;
      if (!run.full() || restarts == most_restarts) return std::nullopt;
      run.restart(kept(count, run.multiplied()));
      ++restarts;
    }
  }
  // A full basis of m keeps the count and half the rest (as ARPACK's implicit restart), so that
  // each cycle adds about (m - count) / 2 vectors.
  Eigen::Index kept(Eigen::Index count, Eigen::Index m) const { return std::min(count + (m - count) / 2, m - block); }
  int restarts = 0;
  static constexpr int most_restarts = 30;
};

// Spectra's restarted single-vector Lanczos on the factor `op` holds: where the block run cannot
// go on (a basis too small for the count and two blocks, an invariant subspace, its restarts spent).
Eigenpairs restarted_lanczos(ProjectedShiftInverse& op, Eigen::Index nev, double tolerance,
                             const Eigen::VectorXd& start) {
  const Eigen::Index ncv = std::min<Eigen::Index>(op.rows() - 3, std::max<Eigen::Index>(4 * nev + 1, nev + 20));
  Spectra::SymEigsShiftSolver<ProjectedShiftInverse> eigs(op, nev, ncv, op.shift());
  eigs.init(start.data());
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, tolerance, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw InvalidArgument("modes: shift-invert Lanczos did not converge in 1000 restarts; --solver dense is exact");
  return {eigs.eigenvalues(), eigs.eigenvectors()};
}

Eigenpairs lanczos_eigenpairs(const DynamicalMatrix& m, const MassWeighting& w, const ModesOptions& options,
                              ModesReport& report) {
  auto start = Clock::now();
  // On the scale of the mean diagonal, so that the shifted-inverted eigenvalues are O(1):
  // the convergence test floors them at eps^(2/3), which in rad^2/s^2 (1e13 and up) would
  // accept any Ritz pair.
  const double unit = report.mean_diagonal;
  const Eigen::SparseMatrix<double> scaled = m.d / unit;
  ProjectedShiftInverse op(scaled, w.translations);
  const auto nev = static_cast<Eigen::Index>(options.count);
  BlockRun block(op, block_size(nev), block_basis(nev, op.rows()));
  const bool use_block = block.most >= nev + 2 * block.block;
  // A shift just below the lowest eigenvalue: Lanczos converges as fast as the wanted eigenvalues
  // stand apart in 1/(lambda - sigma), which a far shift crowds together (the Gershgorin bound on
  // the prestress part was 120 times the lowest eigenvalue on a 10,000-sphere packing: 916 solves
  // for 20 modes there, 133 at a shift within 2 of it).
  const double sigma = detail::shift_below_spectrum(
      [&](double shift) { return op.try_shift(shift); }, -(1.05 * m.prestress_bound / unit + 1e-6), "modes",
      use_block ? std::function<double(double)>([&](double) { return block.lowest_at_most(); }) : nullptr);
  report.shift = sigma * unit;
  report.seconds_factor = seconds_since(start);
  report.factor_nonzeros = op.factor_nonzeros();
  report.factorisations = op.factorisations();
  start = Clock::now();
  Eigenpairs pairs;
  const auto ritz = use_block ? block.converged(nev, options.lanczos_tolerance) : std::nullopt;
  const std::string on_factor = " on a CHOLMOD supernodal factor of D - sigma I";
  if (ritz) {
    pairs.values = unit * (sigma + ritz->values.array().inverse());
    pairs.vectors = block.lanczos->vectors(*ritz);
    const std::string restarts = block.restarts == 0 ? "" : ", restarted " + std::to_string(block.restarts) + "x";
    report.solver = "block shift-invert Lanczos (blocks of " + std::to_string(block.block) + restarts + ")" + on_factor;
  } else {
    // Started from the sum of the block run's Ritz vectors where it ran: nearer the wanted
    // space than a random vector.
    const Eigen::VectorXd from = block.lanczos && block.lanczos->multiplied() >= nev
                                     ? Eigen::VectorXd(block.lanczos->vectors(block.lanczos->ritz(nev)).rowwise().sum())
                                     : Eigen::VectorXd(seeded_start(op, 1));
    pairs = restarted_lanczos(op, nev, options.lanczos_tolerance, from);
    pairs.values *= unit;
    report.solver = std::string(use_block ? "shift-invert Lanczos (Spectra), the block run stopped short,"
                                          : "shift-invert Lanczos (Spectra)") +
                    on_factor;
  }
  report.seconds_eigen = seconds_since(start);
  report.operator_applications = op.applications();
  const double worst = worst_residual(m.d, pairs, report.mean_diagonal);
  if (!(worst <= 1e-6))
    throw InvalidArgument("modes: shift-invert Lanczos returned pairs with a relative residual of " +
                          format_number(worst) + ", not eigenpairs; --solver dense is exact");
  return pairs;
}

Mode mode_of(const Network& network, const MassWeighting& w, double value, const Eigen::VectorXd& e,
             const std::vector<std::size_t>& contacts_of,
             const std::unordered_map<std::uint64_t, std::size_t>& index_of, std::size_t scene_particles) {
  Mode mode;
  mode.eigenvalue = value;
  mode.frequency = value < 0 ? -std::sqrt(-value) : std::sqrt(value);
  mode.translation.assign(scene_particles, {});
  mode.rotation.assign(scene_particles, {});
  double sum = 0.0, fourth = 0.0, largest_translation = 0.0;
  std::size_t backbone = 0;
  for (std::size_t p = 0; p < network.particles(); ++p) {
    if (w.first[p] < 0) continue;
    ++backbone;
    const auto at = w.first[p];
    const double share = e.segment(at, w.per_particle).squaredNorm();
    sum += share;
    fourth += share * share;
    if (share > mode.largest_share) {
      mode.largest_share = share;
      mode.largest_particle = network.id[p];
      mode.largest_particle_contacts = contacts_of[p];
    }
    const std::size_t s = index_of.at(network.id[p]);
    auto vec = [&](int k) {
      return Vec3{e[at + k] * w.inverse_sqrt_mass[at + k], e[at + k + 1] * w.inverse_sqrt_mass[at + k + 1],
                  e[at + k + 2] * w.inverse_sqrt_mass[at + k + 2]};
    };
    mode.translation[s] = vec(0);
    if (w.per_particle == 6) mode.rotation[s] = vec(3);
    largest_translation = std::max(largest_translation, norm(mode.translation[s]));
  }
  mode.largest_share /= sum;
  mode.participation_ratio = sum * sum / (static_cast<double>(backbone) * fourth);
  if (largest_translation > 0)
    for (std::size_t s = 0; s < scene_particles; ++s) {
      mode.translation[s] = (1 / largest_translation) * mode.translation[s];
      mode.rotation[s] = (1 / largest_translation) * mode.rotation[s];
    }
  return mode;
}

}  // namespace

ModesReport soft_modes(const Scene& scene, const ModesOptions& options) {
  auto start = Clock::now();
  const Network network = detail::linearise(scene, options.law == ConstraintLaw::no_slip, options.tangential_turning);
  const MassWeighting w = detail::mass_weighting(network, scene.material.density);
  const DynamicalMatrix m = detail::dynamical_matrix(network, w);
  ModesReport report{};
  report.law = options.law;
  report.degrees_of_freedom = static_cast<std::size_t>(m.d.rows());
  report.particles = network.particles() - network.rattlers;
  report.rattlers = network.rattlers;
  report.contacts = network.contacts.size();
  report.mean_diagonal = m.d.diagonal().mean();
  if (options.count == 0) throw InvalidArgument("modes: the count must be at least 1");
  // A small backbone has fewer modes than asked for: all of them, the translations left out.
  ModesOptions wanted = options;
  wanted.count =
      std::min(options.count, report.degrees_of_freedom - std::min<std::size_t>(3, report.degrees_of_freedom));
  if (wanted.count == 0) throw InvalidArgument("modes: the backbone has no modes beyond its translations");
  // Lanczos's Krylov space (4 count + 1, at most the degrees of freedom less the translations)
  // needs room beyond the modes wanted.
  const bool lanczos_fits = 2 * (wanted.count + 3) <= report.degrees_of_freedom;
  if (wanted.solver == ModeSolver::lanczos && !lanczos_fits)
    throw InvalidArgument("modes: Lanczos needs at least twice count + 3 degrees of freedom (" +
                          std::to_string(report.degrees_of_freedom) + " here); the dense solver takes any count");
  report.seconds_assemble = seconds_since(start);
  const bool dense =
      wanted.solver == ModeSolver::dense ||
      (wanted.solver == ModeSolver::automatic && (report.degrees_of_freedom <= dense_automatic || !lanczos_fits));
  Eigenpairs pairs;
  bool solved = false;
  if (!dense) {
    detail::set_blas_threads(wanted.threads);
    try {
      pairs = lanczos_eigenpairs(m, w, wanted, report);
      solved = true;
    } catch (const InvalidArgument& failed) {
      if (wanted.solver == ModeSolver::lanczos || report.degrees_of_freedom > dense_fallback) throw;
      // The dense solver answers instead; the shift, factorisations and solves in the report are
      // what the failed Lanczos spent, and the solver's name says so.
      report.solver = std::string("dense (Eigen SelfAdjointEigenSolver), after shift-invert Lanczos failed (") +
                      failed.what() + ")";
    }
  }
  if (!solved) {
    start = Clock::now();
    pairs = dense_eigenpairs(m, w, wanted.count);
    report.seconds_eigen += seconds_since(start);
    if (dense) report.solver = "dense (Eigen SelfAdjointEigenSolver)";
  }
  std::vector<std::size_t> contacts_of(network.particles(), 0);
  for (const auto& c : network.contacts) {
    ++contacts_of[c.i];
    ++contacts_of[c.j];
  }
  std::unordered_map<std::uint64_t, std::size_t> index_of;
  const auto& ids = scene.particles.id;  // empty in a scene built by hand: ids 0..n-1, as the engine's
  for (std::size_t s = 0; s < scene.particles.size(); ++s) index_of[ids.empty() ? s : ids[s]] = s;
  const double zero = options.zero_tolerance * std::abs(report.mean_diagonal);
  for (Eigen::Index k = 0; k < pairs.values.size(); ++k) {
    const double value = pairs.values[k];
    report.modes.push_back(
        mode_of(network, w, value, pairs.vectors.col(k), contacts_of, index_of, scene.particles.size()));
    if (value < -zero)
      ++report.negative;
    else if (value <= zero)
      ++report.zero;
  }
  return report;
}

}  // namespace granmod::dem
