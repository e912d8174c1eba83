#include "granmod/dem/probe.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "granmod/base/errors.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/dem/voigt.hpp"
#include "stopwatch.hpp"

namespace granmod::dem {
namespace {

// Compression-positive strain -> displacement gradient (x -> (I + grad) x).
Mat3 displacement_gradient(ProbeMode mode, double strain) {
  Mat3 grad;
  if (mode == ProbeMode::volume) {
    grad = Mat3::diagonal(-strain / 3, -strain / 3, -strain / 3);
  } else {
    grad = (-strain) * voigt_unit_strain(5);
  }
  return grad;
}

// The modulus that a stress change reads in this mode (SPEC 2): bulk (dsigma_kk/3)/de, shear
// dsigma_12/dgamma_12, both compression positive.
double modulus_of(ProbeMode mode, const Mat3& change, double strain) {
  return mode == ProbeMode::volume ? change.trace() / 3 / strain : change.m[0][1] / strain;
}

Mat3 difference(const Mat3& a, const Mat3& b) { return a + (-1.0) * b; }

// Where each contact of R was: its normal and the arms R - delta/2 from each centre, so that the
// contact displacements of later states are measured on the same material points.
struct ReferenceContact {
  Vec3 normal;
  double arm_first;
  double arm_second;
};

std::uint64_t pair_key(std::uint64_t a, std::uint64_t b) { return a < b ? (a << 32) | b : (b << 32) | a; }

template <class Model>
std::vector<stats::ContactState> contact_states(const Engine<Model>& engine,
                                                std::unordered_map<std::uint64_t, ReferenceContact>& reference,
                                                bool record_reference) {
  const auto& ids = engine.particles().id;
  const auto& radius = engine.particles().radius;
  const auto& theta = engine.rotations();
  std::vector<stats::ContactState> states;
  for (const auto& c : contacts(engine)) {
    const std::uint64_t key = pair_key(ids[c.first], ids[c.second]);
    const Vec3 n = (1.0 / norm(c.branch)) * c.branch;
    if (record_reference) reference[key] = {n, radius[c.first] - 0.5 * c.overlap, radius[c.second] - 0.5 * c.overlap};
    const auto it = reference.find(key);
    const ReferenceContact geometry =
        it != reference.end() ? it->second : ReferenceContact{n, radius[c.first], radius[c.second]};
    // Relative displacement of the two contact points: centres plus rotations (SPEC 5).
    const Vec3 u =
        c.branch - cross(geometry.arm_first * theta[c.first] + geometry.arm_second * theta[c.second], geometry.normal);
    states.push_back({static_cast<std::size_t>(ids[c.first]),
                      static_cast<std::size_t>(ids[c.second]),
                      {u.x, u.y, u.z},
                      {c.force.x, c.force.y, c.force.z}});
  }
  return states;
}

enum class StrainKind { volume, normal, shear };

double checked_strain(double strain) {
  require_finite("probe strain", strain);
  if (strain == 0.0 || std::abs(strain) >= 0.1) {
    throw StrainOutOfRange("probe strain must be non-zero and |strain| < 0.1, got " + format_number(strain));
  }
  return strain;
}

// About 1 % of p (SPEC 5), sized with the affine moduli, which bound the true ones from above:
// Theta_affine = sum K_N l^2 / (9 V); G / Theta is 0.6 + 0.9 K_T/K_N in the average-strain
// theory (SPEC 2); a uniaxial strain meets Theta + 4 G / 3.
template <class Model>
double default_strain(const Engine<Model>& engine, const Measurement& r, StrainKind kind) {
  const double theta = affine_bulk_modulus(engine);
  // Without tangential springs the average-strain shear modulus is 0.6 Theta (K_T = 0).
  const double ratio =
      Model::tangential ? theory::tangential_to_normal_stiffness_ratio(engine.scene().material.elastic.poisson_ratio())
                        : 0.0;
  const double shear = theta * (0.6 + 0.9 * ratio);
  const double modulus = kind == StrainKind::volume  ? theta
                         : kind == StrainKind::shear ? shear
                                                     : theta + 4.0 / 3.0 * shear;
  return 0.01 * r.pressure / modulus;
}

RelaxOptions relax_options(const ProbeOptions& options) {
  require_positive("probe unbalanced tolerance", options.unbalanced_tolerance);
  RelaxOptions relax;
  relax.tolerances.unbalanced = options.unbalanced_tolerance;
  relax.max_steps = options.max_steps_per_stage;
  relax.check_interrupt = options.check_interrupt;
  return relax;
}

// Each particle's net force and torque / R.
template <class Model>
std::vector<Vec3> net_loads(const Engine<Model>& engine) {
  std::vector<Vec3> loads;
  for (std::size_t i = 0; i < engine.forces().size(); ++i) {
    loads.push_back(engine.forces()[i]);
    loads.push_back((1.0 / engine.particles().radius[i]) * engine.torques()[i]);
  }
  return loads;
}

// The largest change of a net force (or torque / R) since `before`, over the mean contact force.
template <class Model>
double imbalance_made(const Engine<Model>& engine, const std::vector<Vec3>& before) {
  const auto after = net_loads(engine);
  double worst = 0.0;
  for (std::size_t k = 0; k < after.size(); ++k) worst = std::max(worst, norm(after[k] - before[k]));
  return worst / balance(engine).mean_normal_force;
}

// The relaxation after an increment stops once the imbalance is below the tolerance, and it
// also relaxes whatever imbalance the state R had left, so the stress it reaches is off by about
// max(tolerance, R's imbalance) / (the imbalance the increment made) of the change (SPEC 5): an
// increment must unbalance the packing by this many times that, or the modulus measures the
// tolerance or R's residue. 200 glass spheres at 100 kPa, R balanced to 1e-4: at 20 x the bulk
// modulus is within 0.2 % of the linear response; strains of 3e-7, 1e-7, 1e-8 relaxed to 1e-5,
// 1e-6, 1e-7 gave -2 %, -6 %, -66 % (R's residue); at 1e-15 the relaxation does not start and
// the affine modulus comes out, 30 % high.
constexpr double smallest_imbalance_over_tolerance = 20.0;

std::string three_digits(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

// What an increment of `strain` must satisfy before its relaxation is worth running.
struct StrainCheck {
  double strain;
  double suggestion;  // the default strain, offered when this one is lost in round-off
  /// With central differences R's residue shifts the stresses at +e and -e alike and cancels;
  /// only the tolerance then bounds the strain from below.
  bool residue_cancels = false;
};

// The imbalance round-off alone makes: positions carry eps x (cell edge) of absolute error,
// overlaps the same, Hertz forces 1.5 P / delta times it (SPEC 1), over the mean force.
template <class Model>
double round_off_imbalance(const Engine<Model>& engine) {
  double overlap = 0.0;
  const auto contacts = dem::contacts(engine);
  for (const auto& c : contacts) overlap += c.overlap / static_cast<double>(contacts.size());
  const double edge = std::cbrt(engine.scene().cell.volume());
  return 1.5 * std::numeric_limits<double>::epsilon() * edge / overlap;
}

template <class Model>
ProbeStage relaxed_stage(Engine<Model>& engine, const Mat3& gradient, const RelaxOptions& relax,
                         std::optional<StrainCheck> check = std::nullopt) {
  const auto start = Clock::now();
  const std::vector<Vec3> before = check ? net_loads(engine) : std::vector<Vec3>{};
  const double round_off = check ? round_off_imbalance(engine) : 0.0;
  double residue = 0.0;  // R's own imbalance, on its backbone
  Mat3 stress_before{};
  if (check) {
    const Measurement m = measure(engine);
    residue = std::max(m.unbalanced_force_ratio, m.unbalanced_torque_ratio);
    stress_before = m.contact_stress;
  }
  engine.deform(gradient);
  if (check) {
    const auto refuse = [&](const std::string& why, const std::string& use) {
      throw StrainOutOfRange("probe strain " + format_number(check->strain) + " " + why + ": use |strain| >= " + use);
    };
    // The affine stress change must stand clear of the stress's own round-off.
    const Mat3 change = contact_stress(engine) + (-1.0) * stress_before;
    double size = 0.0;
    for (const auto& row : change.m)
      for (double v : row) size = std::max(size, std::abs(v));
    const double pressure = stress_before.trace() / 3;
    if (!(size >= 1000 * round_off * pressure)) {
      refuse("changes the stress by " + three_digits(size / pressure) +
                 " of p, within a thousand times its round-off (" + three_digits(round_off) + ")",
             three_digits(std::abs(check->suggestion)) + " (the default)");
    }
    // An imbalance above round-off that the relaxation would barely act on. (A crystal's affine
    // increment leaves it balanced: nothing to relax, nothing lost.)
    const double made = imbalance_made(engine, before);
    if (check->residue_cancels) residue = 0.0;
    const double floor = std::max(relax.tolerances.unbalanced, residue);
    const double needed = smallest_imbalance_over_tolerance * floor;
    if (made > 100 * round_off && made < needed) {
      const bool by_residue = residue > relax.tolerances.unbalanced;
      refuse("unbalances the packing by " + three_digits(made) + " of the mean contact force, below " +
                 three_digits(smallest_imbalance_over_tolerance) + " x " +
                 (by_residue ? "the imbalance the packing already has, " + three_digits(residue)
                             : "the relaxation tolerance " + three_digits(relax.tolerances.unbalanced)) +
                 ", so the modulus would be the " + (by_residue ? "residue's" : "tolerance's"),
             three_digits(std::abs(check->strain) * needed / made) + (by_residue ? "" : ", or a smaller tolerance"));
    }
  }
  const FireResult fire = relax_to_balance(engine, relax);
  return ProbeStage{contact_stress(engine), fire.steps, std::chrono::duration<double>(Clock::now() - start).count(),
                    fire.converged};
}

// Voigt component k of a compression-positive strain of size e as a displacement gradient.
Mat3 voigt_gradient(int component, double strain) { return (-strain) * voigt_unit_strain(component); }

// What each law probes with, as the results name it.
template <class Model>
const char* probe_model() {
  if constexpr (Model::tangential) {
    return "no sliding: Hertz-Mindlin without the Coulomb cap (infinite friction)";
  } else {
    return "frictionless: normal Hertz forces only (no tangential springs, no rotations)";
  }
}

// A frictional packing probed without friction is not a state of balance: its tangential
// forces held it, and the probe's relaxations would rearrange it instead of measuring it.
template <class Model>
void require_balanced_under_law(const Measurement& r, double tolerance) {
  if constexpr (!Model::tangential) {
    // Over every particle: read frictionless, most of a frictional packing's spheres have too
    // few contacts to count as its backbone.
    const double largest = std::max(1e-3, 100 * tolerance);
    const double unbalanced = std::max(r.unbalanced_force_ratio, r.rattler_unbalanced_ratio);
    if (unbalanced > largest) {
      throw InvalidArgument(
          "probe --law frictionless: the packing is not balanced without its tangential forces "
          "(largest unbalanced force " +
          format_number(unbalanced) +
          " of the mean contact force): a packing made with friction needs the no-slip law, or "
          "relax it frictionless first (import --friction 0 --p0 P)");
    }
  }
}

// Runs `probe` with the engine of the law asked for.
template <class Probe>
auto with_probe_law(ProbeLaw law, const Probe& probe) {
  return law == ProbeLaw::frictionless ? probe(FrictionlessHertz{}) : probe(HertzMindlinNoSlip{});
}

}  // namespace

double default_probe_strain(const Scene& scene, ProbeMode mode) {
  Engine<HertzMindlinNoSlip> engine(scene, {});
  const Measurement r = measure(engine);
  if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
  return default_strain(engine, r, mode == ProbeMode::volume ? StrainKind::volume : StrainKind::shear);
}

double smallest_probe_strain(const Scene& scene, ProbeMode mode) {
  Engine<HertzMindlinNoSlip> engine(scene, {});
  const Measurement r = measure(engine);
  if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
  const double typical = default_strain(engine, r, mode == ProbeMode::volume ? StrainKind::volume : StrainKind::shear);
  // default_strain changes the stress by about 1 % of p; the check wants 1000 x round-off.
  return typical * 1000 * round_off_imbalance(engine) / 0.01;
}

const char* to_string(ProbeLaw law) { return law == ProbeLaw::frictionless ? "frictionless" : "no-slip"; }

namespace {

template <class Model>
ProbeResult probe_with(const Scene& reference_scene, const ProbeOptions& options) {
  if (options.gradient && !options.strain) throw InvalidArgument("probe: a given gradient needs its strain");
  EngineOptions engine_options;
  engine_options.threads = options.threads;
  // SPEC 5: friction high enough that nothing slides. The no-slip law drops the Coulomb check;
  // the frictionless one has no springs to slide.
  Engine<Model> engine(reference_scene, engine_options);
  engine.zero_velocities();
  const Measurement r = measure(engine);
  if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
  require_balanced_under_law<Model>(r, options.unbalanced_tolerance);

  const double strain =
      options.strain
          ? checked_strain(*options.strain)
          : default_strain(engine, r, options.mode == ProbeMode::volume ? StrainKind::volume : StrainKind::shear);
  const RelaxOptions relax = relax_options(options);
  auto stage = [&](const Mat3& gradient) { return relaxed_stage(engine, gradient, relax); };

  ProbeResult result{};
  result.mode = options.mode;
  result.strain = strain;
  result.reference_measurement = r;
  result.friction_model = probe_model<Model>();
  result.reference = {r.contact_stress, 0, 0.0, true};
  std::unordered_map<std::uint64_t, ReferenceContact> geometry;
  const auto states_r = contact_states(engine, geometry, true);
  const Scene at_reference = engine.snapshot();
  const Mat3 forward = options.gradient ? *options.gradient : displacement_gradient(options.mode, strain);
  if (options.keep_states) result.states = ProbeStates{{at_reference, contacts(engine)}, {}, {}, forward};
  const double suggestion =
      default_strain(engine, r, options.mode == ProbeMode::volume ? StrainKind::volume : StrainKind::shear);
  result.forward = relaxed_stage(engine, forward, relax, StrainCheck{strain, suggestion, options.central_difference});
  const auto states_f = contact_states(engine, geometry, false);
  if (options.keep_states) result.states->forward = measured(engine);
  // The backward increment undoes the forward one exactly: (I + b)(I + f) = I needs b = -f (I+f)^-1.
  Mat3 undo = inverse(Mat3::identity() + forward);
  undo = undo + (-1.0) * Mat3::identity();
  result.backward = stage(undo);
  const auto states_b = contact_states(engine, geometry, false);
  if (options.keep_states) result.states->backward = measured(engine);
  stats::IrreversibilityOptions irreversibility_options;
  irreversibility_options.relative_floor = options.relative_floor;
  irreversibility_options.per_contact = options.per_contact;
  try {
    result.irreversibility = stats::irreversibility(states_r, states_f, states_b, irreversibility_options);
  } catch (const stats::NoPersistentContact& error) {
    throw StrainOutOfRange("probe strain " + format_number(strain) + " is too large: " + error.what() +
                           " (the increment and its reversal changed every contact); use a smaller |strain|");
  }
  result.modulus = modulus_of(options.mode, difference(result.forward.stress, result.reference.stress), strain);

  if (options.central_difference) {
    // -strain from R, on a fresh engine at the reference state (its springs included).
    Engine<Model> reverse_engine(at_reference, engine_options);
    const Mat3 reverse = options.gradient ? (-1.0) * *options.gradient : displacement_gradient(options.mode, -strain);
    result.reverse = relaxed_stage(reverse_engine, reverse, relax, StrainCheck{-strain, suggestion, true});
    result.central_modulus =
        modulus_of(options.mode, difference(result.forward.stress, result.reverse->stress), 2 * strain);
  }
  return result;
}

template <class Model>
TensorProbeResult tensor_probe_with(const Scene& reference_scene, const ProbeOptions& options) {
  const auto start = Clock::now();
  const RelaxOptions relax = relax_options(options);
  EngineOptions engine_options;
  engine_options.threads = options.threads;
  Scene at_reference = [&] {
    Engine<Model> engine(reference_scene, engine_options);
    engine.zero_velocities();
    return engine.snapshot();
  }();
  TensorProbeResult result{};
  result.friction_model = probe_model<Model>();
  result.converged = true;
  std::array<std::array<double, 6>, 6> columns{};
  for (int k = 0; k < 6; ++k) {
    Engine<Model> engine(at_reference, engine_options);
    const Measurement r = measure(engine);
    if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
    if (k == 0) require_balanced_under_law<Model>(r, options.unbalanced_tolerance);
    if (k == 0) result.reference_measurement = r;
    const auto uk = static_cast<std::size_t>(k);
    const double suggestion = default_strain(engine, r, k < 3 ? StrainKind::normal : StrainKind::shear);
    const double strain = options.strain ? checked_strain(*options.strain) : suggestion;
    result.strain[uk] = strain;
    result.forward[uk] = relaxed_stage(engine, voigt_gradient(k, strain), relax,
                                       StrainCheck{strain, suggestion, options.central_difference});
    auto column = voigt_components(difference(result.forward[uk].stress, r.contact_stress));
    double span = strain;
    if (options.central_difference) {
      Engine<Model> reverse_engine(at_reference, engine_options);
      result.reverse[uk] =
          relaxed_stage(reverse_engine, voigt_gradient(k, -strain), relax, StrainCheck{-strain, suggestion, true});
      column = voigt_components(difference(result.forward[uk].stress, result.reverse[uk]->stress));
      span = 2 * strain;
      result.converged = result.converged && result.reverse[uk]->converged;
    }
    result.converged = result.converged && result.forward[uk].converged;
    for (std::size_t a = 0; a < 6; ++a) columns[a][uk] = column[a] / span;
  }
  result.elastic = ElasticTensor::from_stiffness(columns);
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace

ProbeResult run_probe(const Scene& reference, const ProbeOptions& options) {
  return with_probe_law(options.law, [&](auto model) { return probe_with<decltype(model)>(reference, options); });
}

TensorProbeResult run_tensor_probe(const Scene& reference, const ProbeOptions& options) {
  return with_probe_law(options.law,
                        [&](auto model) { return tensor_probe_with<decltype(model)>(reference, options); });
}

}  // namespace granmod::dem
