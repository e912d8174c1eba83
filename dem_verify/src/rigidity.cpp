#include "granmod/dem/rigidity.hpp"

#include <SuiteSparseQR.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>

#include "granmod/base/errors.hpp"
#include "granmod/stats/coordination.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {

std::string to_string(ConstraintLaw law) {
  switch (law) {
    case ConstraintLaw::frictionless:
      return "frictionless";
    case ConstraintLaw::no_slip:
      return "no-slip";
  }
  return "unknown";
}

namespace {

// The columns of the particles taken: u (3) and, under the no-slip law, rho = R theta (3).
struct ColumnMap {
  std::vector<std::int64_t> first;  // -1: the particle is left out
  int per_particle = 3;
  std::int64_t count = 0;
};

ColumnMap column_map(const std::vector<bool>& taken, ConstraintLaw law) {
  ColumnMap map;
  map.per_particle = law == ConstraintLaw::no_slip ? 6 : 3;
  map.first.assign(taken.size(), -1);
  for (std::size_t p = 0; p < taken.size(); ++p)
    if (taken[p]) {
      map.first[p] = map.count;
      map.count += map.per_particle;
    }
  return map;
}

struct Entry {
  std::int64_t row, column;
  double value;
};

// N rho = n x rho, the rotation's part of the contact point's displacement (SPEC 10).
Eigen::Matrix3d cross_matrix(const Vec3& n) {
  Eigen::Matrix3d m;
  m << 0, -n.z, n.y, n.z, 0, -n.x, -n.y, n.x, 0;
  return m;
}

// The rows of one contact on its two particles' columns (first u column of each, -1 for a
// particle left out, which adds no entries; per_particle 3 or 6): D = u_j - u_i + n x rho_i +
// n x rho_j; the normal row n . D alone (frictionless, or sliding), which no rotation enters.
void contact_rows(const RigidityContact& c, std::int64_t i, std::int64_t j, int per_particle, std::int64_t& row,
                  std::vector<Entry>& entries) {
  auto add = [&](std::int64_t first, int k, double value) {
    if (first >= 0 && value != 0.0) entries.push_back({row, first + k, value});
  };
  const double n[3] = {c.normal.x, c.normal.y, c.normal.z};
  if (per_particle == 3 || c.sliding) {
    for (int k = 0; k < 3; ++k) {
      add(i, k, -n[k]);
      add(j, k, n[k]);
    }
    ++row;
    return;
  }
  const Eigen::Matrix3d rolling = cross_matrix(c.normal);
  for (int k = 0; k < 3; ++k, ++row) {
    add(i, k, -1.0);
    add(j, k, 1.0);
    for (int b = 0; b < 3; ++b) {
      add(i, 3 + b, rolling(k, b));
      add(j, 3 + b, rolling(k, b));
    }
  }
}

struct CholmodSession {
  cholmod_common common;
  CholmodSession() { cholmod_l_start(&common); }
  ~CholmodSession() { cholmod_l_finish(&common); }
  CholmodSession(const CholmodSession&) = delete;
  CholmodSession& operator=(const CholmodSession&) = delete;
};

struct SparseRank {
  std::size_t rank = 0;
  double tolerance = 0.0, smallest_pivot = std::numeric_limits<double>::infinity();
};

// The rank of the rows x columns matrix of `entries` by SuiteSparseQR's rank-revealing QR
// (Heath's method: a column whose remaining norm is at or below the tolerance is dependent).
SparseRank sparse_rank(std::int64_t rows, std::int64_t columns, const std::vector<Entry>& entries, double tolerance) {
  SparseRank result;
  if (entries.empty()) return result;
  CholmodSession session;
  cholmod_common* cc = &session.common;
  cholmod_triplet* triplet = cholmod_l_allocate_triplet(
      static_cast<std::size_t>(rows), static_cast<std::size_t>(columns), entries.size(), 0, CHOLMOD_REAL, cc);
  if (triplet == nullptr) throw InvalidArgument("rigidity: CHOLMOD could not allocate the rigidity matrix");
  auto* ti = static_cast<SuiteSparse_long*>(triplet->i);
  auto* tj = static_cast<SuiteSparse_long*>(triplet->j);
  auto* tx = static_cast<double*>(triplet->x);
  for (std::size_t e = 0; e < entries.size(); ++e) {
    ti[e] = entries[e].row;
    tj[e] = entries[e].column;
    tx[e] = entries[e].value;
  }
  triplet->nnz = entries.size();
  cholmod_sparse* a = cholmod_l_triplet_to_sparse(triplet, entries.size(), cc);
  cholmod_l_free_triplet(&triplet, cc);
  if (a == nullptr) throw InvalidArgument("rigidity: CHOLMOD could not build the rigidity matrix");
  cholmod_sparse* r = nullptr;
  SuiteSparse_long* permutation = nullptr;
  // METIS: 21 s for the two QRs of a 10,000-sphere packing's no-slip reading (the whole packing
  // and its backbone) against 49-50 s with COLAMD, AMD and SuiteSparseQR's default; the same rank.
  const SuiteSparse_long rank = SuiteSparseQR<double>(SPQR_ORDERING_METIS, tolerance > 0 ? tolerance : SPQR_DEFAULT_TOL,
                                                      static_cast<SuiteSparse_long>(columns), a, &r, &permutation, cc);
  cholmod_l_free_sparse(&a, cc);
  if (rank < 0 || r == nullptr)
    throw InvalidArgument("rigidity: SuiteSparseQR failed (status " + std::to_string(cc->status) + ")");
  result.rank = static_cast<std::size_t>(rank);
  result.tolerance = cc->SPQR_tol_used;
  // R's live columns come first, upper triangular: their diagonal is the pivot of each.
  const auto* rp = static_cast<const SuiteSparse_long*>(r->p);
  const auto* ri = static_cast<const SuiteSparse_long*>(r->i);
  const auto* rx = static_cast<const double*>(r->x);
  for (SuiteSparse_long k = 0; k < rank; ++k)
    for (SuiteSparse_long at = rp[k]; at < rp[k + 1]; ++at)
      if (ri[at] == k) result.smallest_pivot = std::min(result.smallest_pivot, std::abs(rx[at]));
  cholmod_l_free_sparse(&r, cc);
  if (permutation != nullptr)
    cholmod_l_free(static_cast<std::size_t>(columns), sizeof(SuiteSparse_long), permutation, cc);
  return result;
}

// The rows of the contacts among the particles `rows_of` (both ends), on the columns of the
// particles `columns_of`, and their counts (sliding: under the no-slip law).
struct RigidityMatrix {
  std::vector<Entry> entries;
  std::int64_t rows = 0, columns = 0;
  std::size_t contacts = 0, sliding = 0;
};

RigidityMatrix rigidity_matrix(const ContactGeometry& geometry, const std::vector<bool>& rows_of,
                               const std::vector<bool>& columns_of, const RigidityOptions& options,
                               bool only_touching_columns = false) {
  const ColumnMap map = column_map(columns_of, options.law);
  RigidityMatrix m;
  m.columns = map.count;
  for (const auto& c : geometry.contacts) {
    if (!rows_of[c.first] || !rows_of[c.second]) continue;
    if (only_touching_columns && !columns_of[c.first] && !columns_of[c.second]) continue;
    ++m.contacts;
    if (c.sliding && options.law == ConstraintLaw::no_slip) ++m.sliding;
    contact_rows(c, map.first[c.first], map.first[c.second], map.per_particle, m.rows, m.entries);
  }
  return m;
}

// `ranked` absent: the counts without the QR (RigidityCounts::ranked false).
RigidityCounts counts_from(const RigidityMatrix& m, std::size_t particles, const std::optional<SparseRank>& ranked) {
  const SparseRank rank = ranked.value_or(SparseRank{});
  RigidityCounts counts;
  counts.ranked = ranked.has_value();
  counts.particles = particles;
  counts.contacts = m.contacts;
  counts.sliding_contacts = m.sliding;
  counts.degrees_of_freedom = static_cast<std::size_t>(m.columns);
  counts.constraints = static_cast<std::size_t>(m.rows);
  counts.rank = rank.rank;
  counts.tolerance_used = rank.tolerance;
  counts.smallest_pivot = rank.smallest_pivot;
  const std::size_t translations = counts.particles > 0 ? 3 : 0;
  if (counts.ranked) {
    counts.mechanisms = counts.degrees_of_freedom - std::min(counts.degrees_of_freedom, counts.rank + translations);
    counts.self_stresses = counts.constraints - counts.rank;
  }
  counts.maxwell_count =
      static_cast<std::int64_t>(counts.degrees_of_freedom) - static_cast<std::int64_t>(counts.constraints);
  counts.z =
      counts.particles > 0 ? 2.0 * static_cast<double>(counts.contacts) / static_cast<double>(counts.particles) : 0.0;
  return counts;
}

std::size_t count_true(const std::vector<bool>& v) {
  return static_cast<std::size_t>(std::count(v.begin(), v.end(), true));
}

// The whole packing from its backbone's rank: with C = [C_bb 0; C_rb C_rr] (backbone rows and
// columns first, then the contacts that touch a rattler), rank C = rank C_bb + rows of C_rr
// when C_rr (those rows on the rattlers' columns alone) has full row rank, as a rattler's few
// contacts almost always do; else the whole matrix's own QR.
RigidityCounts whole_counts(const ContactGeometry& geometry, const std::vector<bool>& backbone,
                            const RigidityCounts& backbone_counts, const RigidityOptions& options) {
  const std::vector<bool> all(geometry.particles, true);
  std::vector<bool> rattlers(geometry.particles);
  for (std::size_t p = 0; p < geometry.particles; ++p) rattlers[p] = !backbone[p];
  const RigidityMatrix whole = rigidity_matrix(geometry, all, all, options);
  const RigidityMatrix rattler_rows = rigidity_matrix(geometry, all, rattlers, options, true);
  const SparseRank rattler_rank =
      sparse_rank(rattler_rows.rows, rattler_rows.columns, rattler_rows.entries, options.rank_tolerance);
  if (rattler_rank.rank == static_cast<std::size_t>(rattler_rows.rows) && backbone_counts.particles > 0) {
    SparseRank rank;
    rank.rank = backbone_counts.rank + rattler_rank.rank;
    rank.tolerance = backbone_counts.tolerance_used;
    rank.smallest_pivot = std::min(backbone_counts.smallest_pivot, rattler_rank.smallest_pivot);
    return counts_from(whole, geometry.particles, rank);
  }
  return counts_from(whole, geometry.particles,
                     sparse_rank(whole.rows, whole.columns, whole.entries, options.rank_tolerance));
}

// Mechanisms on one particle alone (its neighbours held): the null space of its own columns,
// rows of its contacts within the backbone. A dense rank, 3 or 6 columns.
void count_single_particle(const ContactGeometry& geometry, const std::vector<bool>& backbone,
                           const RigidityOptions& options, MechanismClasses& classes) {
  const bool rotations = options.law == ConstraintLaw::no_slip;
  const int columns = rotations ? 6 : 3;
  std::vector<std::vector<std::size_t>> touching(geometry.particles);
  for (std::size_t c = 0; c < geometry.contacts.size(); ++c) {
    const auto& contact = geometry.contacts[c];
    if (!backbone[contact.first] || !backbone[contact.second]) continue;
    touching[contact.first].push_back(c);
    touching[contact.second].push_back(c);
  }
  for (std::size_t p = 0; p < geometry.particles; ++p) {
    if (!backbone[p]) continue;
    // The rows of p's contacts on p's columns alone, as the rigidity matrix has them.
    std::vector<Entry> entries;
    std::int64_t row = 0;
    std::size_t sticking = 0;
    for (const std::size_t c : touching[p]) {
      const auto& contact = geometry.contacts[c];
      if (rotations && !contact.sliding) ++sticking;
      contact_rows(contact, contact.first == p ? 0 : -1, contact.second == p ? 0 : -1, columns, row, entries);
    }
    Eigen::MatrixXd block = Eigen::MatrixXd::Zero(row, columns);
    for (const auto& e : entries) block(e.row, e.column) += e.value;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(block);
    svd.setThreshold(1e-9);
    const auto nullity = static_cast<std::size_t>(columns - svd.rank());
    if (nullity == 0) continue;
    if (rotations && sticking == 2 && touching[p].size() == 2)
      classes.rollers += nullity;
    else
      classes.other_single_particle += nullity;
  }
}

void require_valid(const ContactGeometry& geometry) {
  if (geometry.particles == 0) throw InvalidArgument("rigidity: no particles");
  for (const auto& c : geometry.contacts) {
    if (c.first >= geometry.particles || c.second >= geometry.particles || c.first == c.second)
      throw InvalidArgument("rigidity: a contact's particle index is out of range or joins a particle to itself");
    const double length = norm(c.normal);
    if (!std::isfinite(length) || std::abs(length - 1.0) > 1e-9)
      throw InvalidArgument("rigidity: a contact normal is not a unit vector");
  }
}

}  // namespace

ContactGeometry contact_geometry(const MeasuredScene& state, const RigidityOptions& options) {
  ContactGeometry geometry;
  geometry.particles = state.scene.particles.size();
  const double mu = state.scene.contact.friction;
  for (const auto& record : state.contacts) {
    if (!(record.normal_force > 0.0)) continue;
    const bool sliding =
        options.law == ConstraintLaw::no_slip && mu > 0.0 &&
        norm(record.tangential_force) >= (1.0 - options.mobilised_tolerance) * mu * record.normal_force;
    geometry.contacts.push_back({record.first, record.second, (1.0 / norm(record.branch)) * record.branch, sliding});
  }
  return geometry;
}

RigidityReport rigidity(const ContactGeometry& geometry, const RigidityOptions& options) {
  const auto start = Clock::now();
  require_valid(geometry);
  RigidityReport report{};
  report.law = options.law;
  report.sliding_rule = "as given";
  std::vector<stats::ContactPair> pairs;
  for (const auto& c : geometry.contacts) pairs.push_back({c.first, c.second, 1.0});
  stats::CoordinationOptions coordination;
  coordination.friction =
      options.law == ConstraintLaw::no_slip ? stats::ContactFriction::frictional : stats::ContactFriction::frictionless;
  const auto stats = stats::coordination(geometry.particles, pairs, coordination);
  std::vector<bool> backbone(geometry.particles);
  for (std::size_t p = 0; p < geometry.particles; ++p) backbone[p] = !stats.is_rattler[p];
  const RigidityMatrix backbone_matrix = rigidity_matrix(geometry, backbone, backbone, options);
  MechanismClasses& classes = report.mechanism_classes;
  count_single_particle(geometry, backbone, options, classes);
  if (!options.rank) {
    report.backbone = counts_from(backbone_matrix, count_true(backbone), std::nullopt);
    const std::vector<bool> all(geometry.particles, true);
    report.whole = counts_from(rigidity_matrix(geometry, all, all, options), geometry.particles, std::nullopt);
  } else {
    report.backbone = counts_from(
        backbone_matrix, count_true(backbone),
        sparse_rank(backbone_matrix.rows, backbone_matrix.columns, backbone_matrix.entries, options.rank_tolerance));
    report.whole = whole_counts(geometry, backbone, report.backbone, options);
    classes.on_rattlers = report.whole.mechanisms - std::min(report.whole.mechanisms, report.backbone.mechanisms);
    const std::size_t single = classes.rollers + classes.other_single_particle;
    classes.extended = report.backbone.mechanisms - std::min(report.backbone.mechanisms, single);
  }
  // Maxwell's balance 3 (contacts - sliding) + sliding = 6 particles under the no-slip law
  // (the generalised isostaticity of frictional packings): Z = 4 + (4/3) sliding / particles.
  const auto& b = report.backbone;
  if (options.law == ConstraintLaw::frictionless)
    report.isostatic_z = 6.0;
  else
    report.isostatic_z =
        4.0 + (b.particles > 0 ? 4.0 / 3.0 * static_cast<double>(b.sliding_contacts) / static_cast<double>(b.particles)
                               : 0.0);
  report.seconds = seconds_since(start);
  return report;
}

RigidityReport rigidity(const MeasuredScene& state, const RigidityOptions& options) {
  RigidityReport report = rigidity(contact_geometry(state, options), options);
  if (options.law == ConstraintLaw::frictionless)
    report.sliding_rule = "none (normal rows only)";
  else if (state.scene.contact.friction > 0.0)
    report.sliding_rule = "sliding where |T| >= (1 - " + format_number(options.mobilised_tolerance) +
                          ") mu P, mu = " + format_number(state.scene.contact.friction) + ": the normal row only";
  else
    report.sliding_rule = "none (the scene has no friction: no slip everywhere, as the probe)";
  return report;
}

}  // namespace granmod::dem
