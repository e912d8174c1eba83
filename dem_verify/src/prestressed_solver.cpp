#include "prestressed_solver.hpp"

#include <dlfcn.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "granmod/base/errors.hpp"
#include "sparse_lu.hpp"
#include "stopwatch.hpp"

namespace granmod::dem::detail {

namespace {

// The factor of a 10,000-sphere packing takes ~300 MB, and the page faults of first touching
// it in 4 KiB pages were a fifth of a one-thread profile. Blocks of 8 MiB and more are
// therefore asked for on 2 MiB boundaries and marked for transparent huge pages (where the
// kernel offers them; nothing changes elsewhere). The memory is ordinary: free() releases it.
void* huge_page_malloc(std::size_t bytes) {
  constexpr std::size_t huge = std::size_t{2} << 20;
  if (bytes < 4 * huge) return std::malloc(bytes);
  const std::size_t rounded = (bytes + huge - 1) / huge * huge;
  void* block = std::aligned_alloc(huge, rounded);
  if (block != nullptr) madvise(block, rounded, MADV_HUGEPAGE);
  return block;
}

void* huge_page_calloc(std::size_t count, std::size_t size) {
  if (size != 0 && count > std::numeric_limits<std::size_t>::max() / size) return nullptr;
  void* block = huge_page_malloc(count * size);
  if (block != nullptr) std::memset(block, 0, count * size);
  return block;
}

// CHOLMOD's supernodal LL^T with access to the diagonal of its factor.
class SupernodalFactor : public Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
 public:
  SupernodalFactor() {
    cholmod().print = 0;  // failures are reported by this module, not on stderr
    // SuiteSparse's allocator is one process-wide table; these two entries behave as malloc
    // and calloc do, so nothing else in the process sees a difference.
    static std::once_flag allocator;
    std::call_once(allocator, [] {
      SuiteSparse_config.malloc_func = huge_page_malloc;
      SuiteSparse_config.calloc_func = huge_page_calloc;
    });
  }

  // The pivots: squares of L's diagonal, in the factor's (permuted) order.
  std::vector<double> pivots() const {
    const cholmod_factor& f = *m_cholmodFactor;
    const auto* x = static_cast<const double*>(f.x);
    std::vector<double> d;
    d.reserve(f.n);
    if (f.is_super) {
      const auto* super = static_cast<const int*>(f.super);
      const auto* pi = static_cast<const int*>(f.pi);
      const auto* px = static_cast<const int*>(f.px);
      for (std::size_t s = 0; s < f.nsuper; ++s) {
        const int columns = super[s + 1] - super[s], rows = pi[s + 1] - pi[s];
        for (int k = 0; k < columns; ++k) d.push_back(x[px[s] + k * rows + k] * x[px[s] + k * rows + k]);
      }
    } else {
      const auto* p = static_cast<const int*>(f.p);
      for (std::size_t k = 0; k < f.n; ++k) d.push_back(f.is_ll ? x[p[k]] * x[p[k]] : x[p[k]]);
    }
    return d;
  }

  // The fill-reducing order: column k of the factor is column permutation()[k] of the matrix.
  std::vector<int> permutation() const {
    const cholmod_factor& f = *m_cholmodFactor;
    const auto* perm = static_cast<const int*>(f.Perm);
    return std::vector<int>(perm, perm + f.n);
  }

  std::string ordering() {
    const int used = cholmod().method[cholmod().selected].ordering;
    const std::pair<int, const char*> names[] = {{CHOLMOD_NATURAL, "natural"},
                                                 {CHOLMOD_AMD, "AMD"},
                                                 {CHOLMOD_METIS, "METIS"},
                                                 {CHOLMOD_NESDIS, "nested dissection"},
                                                 {CHOLMOD_COLAMD, "COLAMD"}};
    for (const auto& [id, name] : names)
      if (id == used) return name;
    return "other";
  }
};

// One load's MINRES recursion (Paige and Saunders 1975, preconditioned form), kept apart so
// that the six loads advance in lockstep and share each multi-column preconditioner solve.
struct MinresColumn {
  double beta1 = 0, beta = 0, old_beta = 0, dbar = 0, epsilon = 0, phibar = 0, cs = -1, sn = 0;
  bool active = false;
  std::size_t iterations = 0;
  std::vector<double> alpha, offdiagonal;  // the Lanczos tridiagonal of the preconditioned K
};

// The work f.q = beta1^2 e1' T^-1 e1 split over T's eigenvalues (Ritz values of the
// preconditioned K): the negative ones are negative modes of K that the load reaches, and their
// part of the work is what they add to the modulus (times 1 / V).
struct NegativeModes {
  std::size_t excited = 0;
  double work_fraction = 0.0;
};

NegativeModes negative_modes(const MinresColumn& column, double reference_work, double excited_share) {
  const std::size_t k = column.alpha.size();
  if (k == 0 || !(reference_work > 0)) return {};
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
  for (std::size_t a = 0; a < k; ++a) {
    t(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)) = column.alpha[a];
    if (a + 1 < k) {
      t(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a + 1)) = column.offdiagonal[a];
      t(static_cast<Eigen::Index>(a + 1), static_cast<Eigen::Index>(a)) = column.offdiagonal[a];
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(t);
  const Eigen::VectorXd& theta = eigen.eigenvalues();
  const Eigen::VectorXd first = eigen.eigenvectors().row(0).transpose();
  // Ritz values within round-off of zero carry the (consistent) null space, not a negative mode.
  const double zero = 1e-8 * theta.cwiseAbs().maxCoeff();
  NegativeModes modes;
  for (Eigen::Index j = 0; j < theta.size(); ++j) {
    if (theta[j] >= -zero) continue;
    const double share = column.beta1 * column.beta1 * first[j] * first[j] / -theta[j] / reference_work;
    modes.work_fraction += share;
    if (share > excited_share) ++modes.excited;
  }
  return modes;
}

std::vector<Eigen::Index> active_columns(const std::vector<MinresColumn>& columns) {
  std::vector<Eigen::Index> active;
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c].active) active.push_back(static_cast<Eigen::Index>(c));
  return active;
}

// r' M^-1 r for y = M^-1 r: never negative for a positive definite M, except by round-off once
// r itself has vanished against the start (`start` = sqrt(b' M^-1 b)), which counts as zero.
template <class R, class Y>
double preconditioned_norm2(const R& r, const Y& y, double start) {
  const double ry = r.dot(y);
  if (ry >= 0) return ry;
  if (-ry <= 1e-24 * start * start) return 0.0;
  throw InvalidArgument("linear response: the preconditioner is not positive definite");
}

// Runs preconditioned MINRES on a x = b for each column of b, from x = 0, until each column's
// preconditioned residual estimate falls below `tolerance` times its start.
template <class Apply, class Precondition>
Eigen::MatrixXd minres(const Apply& apply, const Precondition& precondition, const Eigen::MatrixXd& b, double tolerance,
                       std::size_t max_iterations, std::vector<MinresColumn>& columns) {
  const Eigen::Index n = b.rows(), m = b.cols();
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, m), r1 = b, r2 = b, y = precondition(b);
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(n, m), w = v, w1 = v, w2 = v;
  columns.assign(static_cast<std::size_t>(m), {});
  for (Eigen::Index c = 0; c < m; ++c) {
    auto& col = columns[static_cast<std::size_t>(c)];
    const double by = preconditioned_norm2(b.col(c), y.col(c), 0.0);
    col.beta1 = col.beta = col.phibar = std::sqrt(by);
    col.active = col.beta1 > 0;
  }
  for (std::size_t iteration = 1; iteration <= max_iterations; ++iteration) {
    const auto active = active_columns(columns);
    if (active.empty()) break;
    for (const Eigen::Index c : active) v.col(c) = y.col(c) / columns[static_cast<std::size_t>(c)].beta;
    const Eigen::MatrixXd applied = apply(v(Eigen::all, active));
    for (std::size_t a = 0; a < active.size(); ++a) {
      const Eigen::Index c = active[a];
      auto& col = columns[static_cast<std::size_t>(c)];
      y.col(c) = applied.col(static_cast<Eigen::Index>(a));
      if (iteration >= 2) y.col(c) -= (col.beta / col.old_beta) * r1.col(c);
      const double alpha = v.col(c).dot(y.col(c));
      y.col(c) -= (alpha / col.beta) * r2.col(c);
      r1.col(c) = r2.col(c);
      r2.col(c) = y.col(c);
      col.alpha.push_back(alpha);
    }
    const Eigen::MatrixXd preconditioned = precondition(r2(Eigen::all, active));
    for (std::size_t a = 0; a < active.size(); ++a) {
      const Eigen::Index c = active[a];
      auto& col = columns[static_cast<std::size_t>(c)];
      y.col(c) = preconditioned.col(static_cast<Eigen::Index>(a));
      const double ry = preconditioned_norm2(r2.col(c), y.col(c), col.beta1);
      col.old_beta = col.beta;
      col.beta = std::sqrt(ry);
      col.offdiagonal.push_back(col.beta);
      const double alpha = col.alpha.back();
      const double old_epsilon = col.epsilon;
      const double delta = col.cs * col.dbar + col.sn * alpha;
      const double gbar = col.sn * col.dbar - col.cs * alpha;
      col.epsilon = col.sn * col.beta;
      col.dbar = -col.cs * col.beta;
      const double gamma = std::max(std::hypot(gbar, col.beta), std::numeric_limits<double>::min());
      col.cs = gbar / gamma;
      col.sn = col.beta / gamma;
      const double phi = col.cs * col.phibar;
      col.phibar *= col.sn;
      w1.col(c) = w2.col(c);
      w2.col(c) = w.col(c);
      w.col(c) = (v.col(c) - old_epsilon * w1.col(c) - delta * w2.col(c)) / gamma;
      x.col(c) += phi * w.col(c);
      ++col.iterations;
      if (col.phibar <= tolerance * col.beta1 || col.beta == 0.0) col.active = false;
    }
  }
  return x;
}

// One column's restart cycle of GMRES: its Arnoldi basis, the Hessenberg matrix reduced by
// Givens rotations as it grows, and the rotated right-hand side (its last entry the residual).
struct GmresColumn {
  Eigen::MatrixXd v;
  Eigen::MatrixXd h;
  Eigen::VectorXd g, cs, sn;
  Eigen::Index used = 0;
  bool active = false;

  // A cycle from the residual r, with room for `restart` steps.
  void start(const Eigen::VectorXd& r, Eigen::Index restart) {
    v.resize(r.size(), restart + 1);
    h = Eigen::MatrixXd::Zero(restart + 1, restart);
    g = Eigen::VectorXd::Zero(restart + 1);
    cs.resize(restart);
    sn.resize(restart);
    g[0] = r.norm();
    v.col(0) = r / g[0];
    used = 0;
    active = true;
  }

  // Step j of Arnoldi with the preconditioned operator's image `w` of v_j: h's column j, reduced
  // by the rotations so far and a new one; true if the Krylov space is invariant (x is exact).
  bool extend(Eigen::VectorXd w, Eigen::Index j) {
    for (int pass = 0; pass < 2; ++pass)  // Gram-Schmidt twice: orthogonal to rounding
      for (Eigen::Index i = 0; i <= j; ++i) {
        const double d = v.col(i).dot(w);
        h(i, j) += d;
        w -= d * v.col(i);
      }
    const double next = w.norm();
    h(j + 1, j) = next;
    if (next > 0) v.col(j + 1) = w / next;
    for (Eigen::Index i = 0; i < j; ++i) {
      const double t = cs[i] * h(i, j) + sn[i] * h(i + 1, j);
      h(i + 1, j) = -sn[i] * h(i, j) + cs[i] * h(i + 1, j);
      h(i, j) = t;
    }
    const double rho = std::hypot(h(j, j), next);
    cs[j] = rho > 0 ? h(j, j) / rho : 1.0;
    sn[j] = rho > 0 ? next / rho : 0.0;
    h(j, j) = rho;
    h(j + 1, j) = 0.0;
    g[j + 1] = -sn[j] * g[j];
    g[j] *= cs[j];
    used = j + 1;
    return next == 0.0 || rho == 0.0;
  }
};

// Restarted GMRES with right preconditioning (Saad and Schultz 1986) on a x = b for a K that is
// not symmetric: it minimises the true residual of the scaled system, and with the factor of
// K0 + G as the preconditioner the Krylov space stays small. The columns advance in lockstep, as
// MINRES's do, sharing each multi-column preconditioner solve; each runs until its residual is
// below its `targets` entry (absolute), or a restart gains less than a tenth (rounding's floor).
// Returns x; each column's iterations in `iterations`.
template <class Apply, class Precondition>
Eigen::MatrixXd gmres(const Apply& apply, const Precondition& precondition, const Eigen::MatrixXd& b,
                      const Eigen::VectorXd& targets, std::size_t max_iterations,
                      std::vector<std::size_t>& iterations) {
  constexpr Eigen::Index restart = 300;
  const Eigen::Index n = b.rows(), m = b.cols();
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, m), r = b;
  iterations.assign(static_cast<std::size_t>(m), 0);
  std::vector<GmresColumn> columns(static_cast<std::size_t>(m));
  Eigen::VectorXd before = Eigen::VectorXd::Constant(m, INFINITY);
  while (true) {
    std::vector<Eigen::Index> cycle;
    for (Eigen::Index c = 0; c < m; ++c) {
      const double norm = r.col(c).norm();
      if (norm <= targets[c] || norm >= 0.9 * before[c] || iterations[static_cast<std::size_t>(c)] >= max_iterations)
        continue;
      before[c] = norm;
      columns[static_cast<std::size_t>(c)].start(r.col(c), restart);
      cycle.push_back(c);
    }
    if (cycle.empty()) break;
    for (Eigen::Index j = 0; j < restart; ++j) {
      std::vector<Eigen::Index> active;
      for (const Eigen::Index c : cycle)
        if (columns[static_cast<std::size_t>(c)].active) active.push_back(c);
      if (active.empty()) break;
      Eigen::MatrixXd basis(n, static_cast<Eigen::Index>(active.size()));
      for (std::size_t a = 0; a < active.size(); ++a)
        basis.col(static_cast<Eigen::Index>(a)) = columns[static_cast<std::size_t>(active[a])].v.col(j);
      const Eigen::MatrixXd applied = apply(precondition(basis));
      for (std::size_t a = 0; a < active.size(); ++a) {
        const Eigen::Index c = active[a];
        GmresColumn& col = columns[static_cast<std::size_t>(c)];
        const bool invariant = col.extend(applied.col(static_cast<Eigen::Index>(a)), j);
        std::size_t& count = iterations[static_cast<std::size_t>(c)];
        ++count;
        if (std::abs(col.g[j + 1]) <= targets[c] || invariant || count >= max_iterations) col.active = false;
      }
    }
    // x += M^-1 V y for each column of the cycle, in one preconditioner solve.
    Eigen::MatrixXd combined = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(cycle.size()));
    for (std::size_t a = 0; a < cycle.size(); ++a) {
      const GmresColumn& col = columns[static_cast<std::size_t>(cycle[a])];
      const Eigen::VectorXd y =
          col.h.topLeftCorner(col.used, col.used).triangularView<Eigen::Upper>().solve(col.g.head(col.used));
      combined.col(static_cast<Eigen::Index>(a)) = col.v.leftCols(col.used) * y;
    }
    const Eigen::MatrixXd step = precondition(combined);
    for (std::size_t a = 0; a < cycle.size(); ++a) x.col(cycle[a]) += step.col(static_cast<Eigen::Index>(a));
    const Eigen::MatrixXd updated = b(Eigen::all, cycle) - apply(x(Eigen::all, cycle));
    for (std::size_t a = 0; a < cycle.size(); ++a) r.col(cycle[a]) = updated.col(static_cast<Eigen::Index>(a));
  }
  return x;
}

}  // namespace

void set_blas_threads(int threads) {
  using Setter = void (*)(int);
  if (threads <= 0) return;
  if (auto* setter = reinterpret_cast<Setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) setter(threads);
}

double peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);  // Linux reports kilobytes
}

namespace {

// Orders and factorises the scaled K0 + G (the preconditioner) into `factor`, with its shift,
// pivots, floppy modes, sizes and times in `result`.
void factorise(SupernodalFactor& factor, const Eigen::SparseMatrix<double>& m, const PrestressedSolveOptions& options,
               PrestressedSolve& result) {
  auto start = Clock::now();
  // CHOLMOD's nested dissection (METIS bisection, CAMD on the parts): on a 10,000-sphere
  // packing it gave the least fill of AMD, METIS and itself (37.2, 61.3 and 38.1 million
  // non-zeros) in the least time of the two METIS orderings, where trying AMD and METIS in turn
  // (CHOLMOD's default) costs both.
  factor.cholmod().nmethods = 1;
  factor.cholmod().method[0].ordering = CHOLMOD_NESDIS;
  factor.analyzePattern(m);
  if (factor.info() != Eigen::Success) {
    throw InvalidArgument(
        factor.cholmod().status == CHOLMOD_OUT_OF_MEMORY
            ? "linear response: out of memory ordering the stiffness matrix; --solver cg needs no factor"
            : "linear response: CHOLMOD could not order the stiffness matrix");
  }
  result.seconds_order = seconds_since(start);
  result.ordering = factor.ordering();
  result.factor_nonzeros = factor.cholmod().lnz;
  result.factor_flops = factor.cholmod().fl;

  // K0 + G is singular exactly along the floppy modes (which move no contact and load nothing);
  // a shift far below every resisted pivot makes it definite without changing what it does to
  // the rest. The preconditioner only steers MINRES: the answer is that of the unshifted K.
  start = Clock::now();
  for (double shift = 1e-12;; shift *= 100) {
    factor.setShift(shift);
    factor.factorize(m);
    if (factor.info() == Eigen::Success) {
      result.shift = shift;
      break;
    }
    if (factor.cholmod().status == CHOLMOD_OUT_OF_MEMORY) {
      throw InvalidArgument("linear response: out of memory for the factor (" + format_number(result.factor_nonzeros) +
                            " non-zeros, about " + format_number(8e-9 * result.factor_nonzeros) +
                            " GB); --solver cg needs no factor");
    }
    if (shift > 1e-6)
      throw InvalidArgument("linear response: the scaled K0 + G could not be factorised even shifted by 1e-6");
  }
  result.seconds_factor = seconds_since(start);
  result.factor_peak_bytes = static_cast<double>(factor.cholmod().memory_usage);
  const std::vector<double> pivots = factor.pivots();
  double largest = 0, smallest = INFINITY;
  for (const double d : pivots) {
    if (d <= options.floppy_pivot) {
      ++result.floppy_modes;
    } else {
      largest = std::max(largest, d);
      smallest = std::min(smallest, d);
    }
  }
  result.condition_estimate = largest / smallest;
}

// With the turning: the LU of the scaled K itself, in the Cholesky factor's order and from its
// shift (sparse_lu.hpp); its time is the factorisation's.
std::unique_ptr<SparseLu> turned_lu(const Eigen::SparseMatrix<double>& k, const SupernodalFactor& factor,
                                    PrestressedSolve& result) {
  const auto start = Clock::now();
  auto lu = std::make_unique<SparseLu>(k, factor.permutation(), result.shift);
  result.lu_nonzeros = lu->nonzeros();
  result.lu_flops = lu->flops();
  result.seconds_factor += seconds_since(start);
  return lu;
}

}  // namespace

PrestressedSolve solve_prestressed(const PrestressedSystem& system, const Eigen::MatrixXd& loads,
                                   const Eigen::VectorXd& reference_work, const PrestressedSolveOptions& options) {
  PrestressedSolve result;
  const Eigen::SparseMatrix<double>& k = system.stiffness;
  const Eigen::SparseMatrix<double>& m = system.resisting;
  const Eigen::VectorXd& scale = system.scale;
  SupernodalFactor factor;
  factorise(factor, m, options, result);
  const bool symmetric = system.symmetric;
  const std::unique_ptr<SparseLu> lu = symmetric ? nullptr : turned_lu(k, factor, result);
  const auto start = Clock::now();
  const Eigen::MatrixXd scaled_loads = scale.asDiagonal() * loads;
  const auto apply = [&](const Eigen::MatrixXd& v) -> Eigen::MatrixXd { return k * v; };
  const auto precondition = [&](const Eigen::MatrixXd& r) -> Eigen::MatrixXd {
    return lu ? lu->solve(r) : Eigen::MatrixXd(factor.solve(r));
  };
  // The inner tolerance is tighter than the target: MINRES's estimate is a preconditioned norm,
  // and each refinement pass starts again from the true residual of the unscaled system.
  const double inner = options.residual;
  std::vector<MinresColumn> columns;
  std::vector<std::size_t> iterations(static_cast<std::size_t>(loads.cols()), 0), refinements(iterations.size(), 0);
  // (K not symmetric: GMRES, whose Hessenberg matrix gives no Ritz values of a symmetric K.)
  // GMRES works to a hundredth of the target on the scaled loads, so that the unscaled residual
  // meets it without a pass more.
  const Eigen::VectorXd gmres_targets = 0.01 * options.residual * scaled_loads.colwise().norm().transpose();
  Eigen::MatrixXd y = symmetric
                          ? minres(apply, precondition, scaled_loads, inner, options.max_iterations, columns)
                          : gmres(apply, precondition, scaled_loads, gmres_targets, options.max_iterations, iterations);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    iterations[c] = columns[c].iterations;
    const NegativeModes modes =
        negative_modes(columns[c], reference_work[static_cast<Eigen::Index>(c)], options.excited_share);
    result.negative_modes_excited = std::max(result.negative_modes_excited, modes.excited);
    result.negative_work_fraction = std::max(result.negative_work_fraction, modes.work_fraction);
  }
  const Eigen::VectorXd load_norms = loads.colwise().norm().transpose();
  auto residuals = [&] {
    const Eigen::MatrixXd r = (scale.cwiseInverse().asDiagonal() * (scaled_loads - k * y));
    Eigen::VectorXd relative(r.cols());
    for (Eigen::Index c = 0; c < r.cols(); ++c) relative[c] = load_norms[c] > 0 ? r.col(c).norm() / load_norms[c] : 0.0;
    return relative;
  };
  Eigen::VectorXd relative = residuals();
  for (std::size_t pass = 0; pass < options.max_refinements && relative.maxCoeff() > options.residual; ++pass) {
    std::vector<Eigen::Index> unmet;
    for (Eigen::Index c = 0; c < relative.size(); ++c)
      if (relative[c] > options.residual) unmet.push_back(c);
    const Eigen::MatrixXd remaining = scaled_loads(Eigen::all, unmet) - k * y(Eigen::all, unmet);
    std::vector<MinresColumn> refinement;
    std::vector<std::size_t> more(unmet.size(), 0);
    const Eigen::MatrixXd correction =
        symmetric ? minres(apply, precondition, remaining, inner, options.max_iterations, refinement)
                  : gmres(apply, precondition, remaining, gmres_targets(unmet), options.max_iterations, more);
    for (std::size_t a = 0; a < unmet.size(); ++a) {
      const auto c = static_cast<std::size_t>(unmet[a]);
      y.col(unmet[a]) += correction.col(static_cast<Eigen::Index>(a));
      iterations[c] += symmetric ? refinement[a].iterations : more[a];
      ++refinements[c];
    }
    relative = residuals();
  }
  result.seconds_solve = seconds_since(start);
  result.residual = relative.size() > 0 ? relative.maxCoeff() : 0.0;
  result.iterations = *std::max_element(iterations.begin(), iterations.end());
  result.refinements = *std::max_element(refinements.begin(), refinements.end());
  if (!(result.residual <= options.residual)) {
    throw InvalidArgument(std::string("linear response: ") + (symmetric ? "MINRES" : "GMRES") +
                          " reached relative residual " + format_number(result.residual) + " (target " +
                          format_number(options.residual) + ") after " + std::to_string(result.iterations) +
                          " iterations");
  }
  result.solution = scale.asDiagonal() * y;
  return result;
}

}  // namespace granmod::dem::detail
