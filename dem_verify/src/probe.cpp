#include "granmod/dem/probe.hpp"

#include <chrono>
#include <unordered_map>

#include "granmod/dem/relax.hpp"
#include "granmod/dem/voigt.hpp"
#include "granmod/theory/errors.hpp"

namespace granmod::dem {
namespace {

using Clock = std::chrono::steady_clock;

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
  for (const auto& c : engine.contacts()) {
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
    throw InvalidArgument("probe strain must be non-zero and |strain| < 0.1, got " + format_number(strain));
  }
  return strain;
}

// About 1 % of p (SPEC 5), sized with the affine moduli, which bound the true ones from above:
// Theta_affine = sum K_N l^2 / (9 V); G / Theta is 0.6 + 0.9 K_T/K_N in the average-strain
// theory (SPEC 2); a uniaxial strain meets Theta + 4 G / 3.
template <class Model>
double default_strain(const Engine<Model>& engine, const Measurement& r, StrainKind kind) {
  const double theta = affine_bulk_modulus(engine);
  const double ratio = theory::tangential_to_normal_stiffness_ratio(engine.scene().material.elastic.poisson_ratio());
  const double shear = theta * (0.6 + 0.9 * ratio);
  const double modulus = kind == StrainKind::volume  ? theta
                         : kind == StrainKind::shear ? shear
                                                     : theta + 4.0 / 3.0 * shear;
  return 0.01 * r.pressure / modulus;
}

RelaxOptions relax_options(const ProbeOptions& options) {
  require_positive("probe unbalanced tolerance", options.unbalanced_tolerance);
  RelaxOptions relax;
  relax.tolerance = options.unbalanced_tolerance;
  relax.max_steps = options.max_steps_per_stage;
  return relax;
}

template <class Model>
ProbeStage relaxed_stage(Engine<Model>& engine, const Mat3& gradient, const RelaxOptions& relax) {
  const auto start = Clock::now();
  engine.deform(gradient);
  const FireResult fire = relax_to_balance(engine, relax);
  return ProbeStage{engine.contact_stress(), fire.steps, std::chrono::duration<double>(Clock::now() - start).count(),
                    fire.converged};
}

// Voigt component k of a compression-positive strain of size e as a displacement gradient.
Mat3 voigt_gradient(int component, double strain) { return (-strain) * voigt_unit_strain(component); }

constexpr const char* no_slip_model = "no sliding: Hertz-Mindlin without the Coulomb cap (infinite friction)";

}  // namespace

double default_probe_strain(const Scene& scene, ProbeMode mode) {
  Engine<HertzMindlinNoSlip> engine(scene, {});
  const Measurement r = measure(engine);
  if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
  return default_strain(engine, r, mode == ProbeMode::volume ? StrainKind::volume : StrainKind::shear);
}

ProbeResult run_probe(const Scene& reference_scene, const ProbeOptions& options) {
  EngineOptions engine_options;
  engine_options.threads = options.threads;
  // SPEC 5: friction high enough that nothing slides. The no-slip law drops the Coulomb check.
  Engine<HertzMindlinNoSlip> engine(reference_scene, engine_options);
  engine.zero_velocities();
  const Measurement r = measure(engine);
  if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");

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
  result.friction_model = no_slip_model;
  result.reference = {r.contact_stress, 0, 0.0, true};
  std::unordered_map<std::uint64_t, ReferenceContact> geometry;
  const auto states_r = contact_states(engine, geometry, true);
  const Scene at_reference = engine.snapshot();
  const Mat3 forward = displacement_gradient(options.mode, strain);
  if (options.keep_states) result.states = ProbeStates{{at_reference, engine.contacts()}, {}, {}, forward};
  result.forward = stage(forward);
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
  result.irreversibility = stats::irreversibility(states_r, states_f, states_b, irreversibility_options);
  result.modulus = modulus_of(options.mode, difference(result.forward.stress, result.reference.stress), strain);

  if (options.central_difference) {
    // -strain from R, on a fresh engine at the reference state (its springs included).
    Engine<HertzMindlinNoSlip> reverse_engine(at_reference, engine_options);
    result.reverse = relaxed_stage(reverse_engine, displacement_gradient(options.mode, -strain), relax);
    result.central_modulus =
        modulus_of(options.mode, difference(result.forward.stress, result.reverse->stress), 2 * strain);
  }
  return result;
}

TensorProbeResult run_tensor_probe(const Scene& reference_scene, const ProbeOptions& options) {
  const auto start = Clock::now();
  const RelaxOptions relax = relax_options(options);
  EngineOptions engine_options;
  engine_options.threads = options.threads;
  Scene at_reference = [&] {
    Engine<HertzMindlinNoSlip> engine(reference_scene, engine_options);
    engine.zero_velocities();
    return engine.snapshot();
  }();
  TensorProbeResult result{};
  result.friction_model = no_slip_model;
  result.converged = true;
  std::array<std::array<double, 6>, 6> columns{};
  for (int k = 0; k < 6; ++k) {
    Engine<HertzMindlinNoSlip> engine(at_reference, engine_options);
    const Measurement r = measure(engine);
    if (r.contacts == 0 || !(r.pressure > 0)) throw InvalidArgument("probe: the packing carries no stress");
    if (k == 0) result.reference_measurement = r;
    const auto uk = static_cast<std::size_t>(k);
    const double strain = options.strain ? checked_strain(*options.strain)
                                         : default_strain(engine, r, k < 3 ? StrainKind::normal : StrainKind::shear);
    result.strain[uk] = strain;
    result.forward[uk] = relaxed_stage(engine, voigt_gradient(k, strain), relax);
    auto column = voigt_components(difference(result.forward[uk].stress, r.contact_stress));
    double span = strain;
    if (options.central_difference) {
      Engine<HertzMindlinNoSlip> reverse_engine(at_reference, engine_options);
      result.reverse[uk] = relaxed_stage(reverse_engine, voigt_gradient(k, -strain), relax);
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

}  // namespace granmod::dem
