// The frictionless course (SPEC 8): the packing approached from above p0 by minimising the
// enthalpy with the cell under a stress, stage by stage down to p0 (preparation_context.hpp).
#include "preparation_context.hpp"

namespace granmod::dem {
namespace {

class FrictionlessCourse : public PreparationContext<FrictionlessHertz> {
 public:
  using PreparationContext::PreparationContext;

  PreparationResult run() {
    return run_course([this] {
      // A resumed preparation skips the stages its checkpoint had finished.
      if (course_.stage == Stage::compress) {
        course_.compress_until = gas_compression_pressure();
        balance_under(course_.compress_until);
        enter(Stage::above_p0);
        course_.compress_until = pressure_after(course_.compress_until);
        // Between stages too: a stage balanced in its first stretch asks nowhere else, and
        // each relaxation starts afresh, so a checkpoint here changes nothing of the course.
        checkpoint_if_due();
      }
      // course_.compress_until: the pressure being balanced under (0 when the stages above p0 are done).
      if (course_.stage == Stage::above_p0) {
        while (course_.compress_until > 0) {
          balance_under(course_.compress_until);
          course_.stretch = 0;
          course_.compress_until = pressure_after(course_.compress_until);
          checkpoint_if_due();
        }
        enter(Stage::stress);
        checkpoint_if_due();
      }
      return relax_under_p0();
    });
  }

 private:
  // Frictionless, stages 1 and 2: the packing is approached from above (SPEC 8): the enthalpy
  // minimised with the cell under a stress well above p0 until it carries that stress
  // balanced, then under 10 p0 and under p0 (relax_under_p0). Servoed from below, or
  // compressed in affine steps, it sits under its static jamming density and creeps towards
  // it, or unjams, when relaxed; with the cell free under a stress it follows that creep, a
  // compaction of the collapsed gas by rearrangements (phi 0.63 to 0.64) that takes fewer
  // steps the higher the stress: 2,000 spheres for 50 kPa, seeds 1-12, median 41,000 steps
  // under 0.5 MPa, 26,600 under 1 MPa, 11,400 under 8 MPa (bench/README.md, "Preparation cost").
  //
  // The gas collapses under gas_compression_share of the largest p0, whatever p0 (no step
  // closes a contact past the blow-up limit: enthalpy_minimiser.cpp); from there the cell goes
  // up in one stage to the over-compression pressure, or down to it in stages of at most
  // decompression_ratio (the landscape is softer the lower the stress, and a balanced packing
  // let down by a small factor only relaxes).
  static constexpr double gas_compression_share = 1.0 / 5.0;  // 8.26 MPa for glass, d = 0.2 mm
  static constexpr double decompression_ratio = 20.0;
  double gas_compression_pressure() const { return gas_compression_share * largest_preparation_pressure(options_); }
  // 10 p0, or as far as the overlaps allow; never below p0.
  double over_compression_pressure() const {
    return std::max(p0(), std::min(10 * p0(), largest_mean_overlap_share * largest_preparation_pressure(options_)));
  }
  // The stage after the one balanced under `pressure`: the over-compression pressure, or on the
  // way down to it an equal ratio of at most decompression_ratio a stage; 0 once there.
  double pressure_after(double pressure) const {
    const double over = over_compression_pressure();
    if (pressure == over) return 0.0;
    if (pressure < over) return over;
    // ceil with a margin: the stages left from each stage's own pressure stay the same count.
    const double stages = std::ceil(std::log(pressure / over) / std::log(decompression_ratio) - 1e-9);
    return stages <= 1 ? over : pressure * std::pow(over / pressure, 1.0 / stages);
  }
  // Balanced well enough to come down from: the final tolerance is met under p0.
  static constexpr double over_compressed_balance = 1e-3;

  void balance_under(double pressure) {
    const double tolerance = options_.tolerances.pressure * pressure;
    while (course_.stretch < options_.max_servo_iterations && course_.steps < options_.max_steps) {
      relax(over_compressed_balance, options_.stress_controlled_stretch, pressure);
      report(Stage::compress);
      ++course_.stretch;
      if (std::abs(m_.pressure - pressure) <= tolerance && backbone_balanced(m_, over_compressed_balance)) return;
      checkpoint_if_due();
    }
  }
};

}  // namespace

PreparationResult prepare_frictionless(const PreparationOptions& options,
                                       const std::function<void(const PreparationProgress&)>& progress,
                                       const PreparationCheckpoints& checkpoints) {
  return FrictionlessCourse(options, progress, checkpoints).run();
}

}  // namespace granmod::dem
