// The frictional course (SPEC 8): compress the gas in affine steps until it carries stress,
// then servo to p0 by fixed-cell relaxations and affine steps, with the stress-controlled
// relaxation where the servo falls short (preparation_context.hpp).
#include "preparation_context.hpp"

namespace granmod::dem {
namespace {

class FrictionalCourse : public PreparationContext<HertzMindlinCoulomb> {
 public:
  using PreparationContext::PreparationContext;

  PreparationResult run() {
    return run_course([this] {
      bool converged = false;
      // A resumed preparation skips the stages its checkpoint had finished.
      if (course_.stage == Stage::compress) {
        compress();
        enter(Stage::servo);
      }
      if (course_.stage == Stage::servo) {
        converged = servo();
        // What the servo could not reach, stress-controlled relaxation can; a fallback only,
        // so that packings the servo makes stay as they were (data/paper).
        if (!converged) enter(Stage::stress);
      }
      if (!converged) converged = relax_under_p0();
      return converged;
    });
  }

 private:
  void compress_by(double volumetric_strain) {
    engine_.deform(Mat3::diagonal(-volumetric_strain / 3, -volumetric_strain / 3, -volumetric_strain / 3));
  }

  // Stage 1 with friction: compress the gas in affine steps, each relaxed, until it carries
  // stress.
  void compress() {
    if (!course_.opened) {
      course_.compress_until = unjammed_pressure();
      relax(1e-2);
      course_.opened = true;
    }
    constexpr std::uint64_t compress_relaxation_cap = 5000;
    while (m_.pressure < course_.compress_until || m_.coordination.rattler_fraction >= 0.5) {
      const double phi = m_.solid_fraction;
      compress_by(phi < 0.5 ? 0.02 : (phi < 0.6 ? 0.005 : 0.001));
      // Near jamming an unjammed state relaxes very slowly and need not be finished: the next
      // compression step overtakes it.
      relax(1e-2, compress_relaxation_cap);
      report(Stage::compress);
      if (course_.steps >= options_.max_steps) break;
      checkpoint_if_due();
    }
  }

  // Stage 2 with friction: servo to p0 (SPEC 8): relax at fixed cell, then one affine step that
  // cancels the stress error, sized by the stiffness seen in the previous step.
  bool servo() {
    while (course_.steps < options_.max_steps && course_.outer < options_.max_servo_iterations) {
      ++course_.outer;
      if (meets_tolerances()) return true;
      servo_step();
      checkpoint_if_due();
    }
    return false;
  }

  // The volume step of the servo (compression positive), from the pressure error. p^(2/3) is
  // close to linear in the volume strain for Hertz contacts, so the step works on it.
  double servo_volume_step(double affine_bulk) {
    const auto& tol = options_.tolerances;
    const double pressure_error = (m_.pressure - p0()) / p0();
    const double p_now = std::max(m_.pressure, 0.0);
    double volume_step = 0.0;
    if (p_now < unjammed_pressure() || m_.coordination.rattler_fraction >= 0.5) {
      // Unjammed again (a frictional network can let go when unloaded): compress.
      course_.servo.unjammed_strain = course_.servo.strain;
      volume_step = 5e-4;
      course_.servo.strain += volume_step;
    } else if (std::abs(pressure_error) > 0.3 * tol.pressure) {
      double slope = course_.servo.volumetric_slope;
      const double affine_slope = 2.0 / 3.0 * affine_bulk / std::cbrt(p_now);
      if (!(slope > 0.05 * affine_slope && slope < 2 * affine_slope)) slope = affine_slope;
      volume_step = std::clamp((std::cbrt(p0() * p0()) - std::cbrt(p_now * p_now)) / slope, -2e-3, 2e-3);
      if (std::isfinite(course_.servo.unjammed_strain)) {
        volume_step = std::max(volume_step, 0.5 * (course_.servo.unjammed_strain - course_.servo.strain));
      }
      course_.servo.strain += volume_step;
    }
    return volume_step;
  }

  // The deviatoric step, if q/p calls for one: cancel s with the modulus seen last time (the
  // affine value to start).
  std::optional<Mat3> servo_deviator_step(double affine_bulk) const {
    const double g = course_.servo.shear_modulus > 0.0 ? course_.servo.shear_modulus : affine_bulk;
    if (!(m_.deviatoric_over_p > 0.3 * options_.tolerances.deviatoric && g > 0)) return std::nullopt;
    Mat3 step;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double s = m_.contact_stress.m[a][b] - (a == b ? m_.pressure : 0.0);
        // Compression positive: a positive stress excess is removed by extension.
        step.m[a][b] = std::clamp(s / (2 * g), -1e-3, 1e-3);
      }
    return step;
  }

  void servo_step() {
    const auto& tol = options_.tolerances;
    const double pressure_error = (m_.pressure - p0()) / p0();
    const double affine_bulk = affine_bulk_modulus(engine_);
    const double volume_step = servo_volume_step(affine_bulk);
    Mat3 gradient = Mat3::diagonal(-volume_step / 3, -volume_step / 3, -volume_step / 3);
    Mat3 deviator_step;
    if (const auto step = servo_deviator_step(affine_bulk)) {
      deviator_step = *step;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) gradient.m[a][b] += deviator_step.m[a][b];
    }
    const Mat3 stress_before = m_.contact_stress;
    const double p_before = std::max(m_.pressure, 0.0);
    engine_.deform(gradient);
    // Relax well enough that the stress read next is trustworthy at the size of its error.
    relax(std::max(tol.unbalanced, std::min(1e-3, 0.1 * std::max(std::abs(pressure_error), m_.deviatoric_over_p))));
    report(Stage::servo);
    if (volume_step != 0.0 && m_.pressure > unjammed_pressure() && p_before > unjammed_pressure()) {
      course_.servo.volumetric_slope =
          (std::cbrt(m_.pressure * m_.pressure) - std::cbrt(p_before * p_before)) / volume_step;
    }
    double ds_de = 0.0, de_de = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double ds = (m_.contact_stress.m[a][b] - (a == b ? m_.pressure : 0.0)) -
                          (stress_before.m[a][b] - (a == b ? p_before : 0.0));
        ds_de += -ds * deviator_step.m[a][b];
        de_de += deviator_step.m[a][b] * deviator_step.m[a][b];
      }
    // Keep the last believable estimate: near jamming G is tiny (SPEC 8) but never above affine.
    if (de_de > 0) {
      const double measured = ds_de / (2 * de_de);
      if (measured > 0.002 * affine_bulk && measured < 2 * affine_bulk) course_.servo.shear_modulus = measured;
    }
  }
};

}  // namespace

PreparationResult prepare_frictional(const PreparationOptions& options,
                                     const std::function<void(const PreparationProgress&)>& progress,
                                     const PreparationCheckpoints& checkpoints) {
  return FrictionalCourse(options, progress, checkpoints).run();
}

}  // namespace granmod::dem
