// Checkpointed preparation (prepare.hpp): a preparation resumed from any of its checkpoints
// ends bit for bit where the uninterrupted one does, with one thread and with two; a
// checkpoint of other options, or a damaged one, is refused with the option or the damage named.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/prepare.hpp"

using namespace granmod::dem;

namespace {

PreparationOptions small_preparation(double friction) {
  PreparationOptions options;
  options.particles = 200;
  options.pressure = 1e5;
  options.preparation_friction = friction;
  options.seed = 5;
  // Short stretches, so that the frictionless run too has several points to checkpoint at.
  options.stress_controlled_stretch = 300;
  return options;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// Everything of the final state and its counts, compared bit for bit (wall time aside).
void require_same_end(const PreparationResult& a, const PreparationResult& b) {
  REQUIRE(a.converged == b.converged);
  CHECK(a.steps == b.steps);
  CHECK(a.outer_iterations == b.outer_iterations);
  CHECK(a.force_evaluations == b.force_evaluations);
  CHECK(a.scene.particles.id == b.scene.particles.id);
  CHECK(same_bits(a.scene.particles.position, b.scene.particles.position));
  CHECK(same_bits(a.scene.particles.angular_velocity, b.scene.particles.angular_velocity));
  CHECK(std::memcmp(&a.scene.cell, &b.scene.cell, sizeof(Cell)) == 0);
  REQUIRE(a.scene.history.size() == b.scene.history.size());
  for (std::size_t k = 0; k < a.scene.history.size(); ++k) {
    CHECK(a.scene.history[k].first == b.scene.history[k].first);
    CHECK(a.scene.history[k].second == b.scene.history[k].second);
    CHECK(std::memcmp(&a.scene.history[k].tangential_force, &b.scene.history[k].tangential_force, sizeof(Vec3)) == 0);
  }
  CHECK(std::bit_cast<std::uint64_t>(a.measurement.pressure) == std::bit_cast<std::uint64_t>(b.measurement.pressure));
}

}  // namespace

TEST_CASE("a preparation resumed from a checkpoint ends bit for bit where the whole one does", "[dem][checkpoint]") {
  const double friction = GENERATE(0.0, 0.3);
  const PreparationOptions options = small_preparation(friction);
  std::vector<std::string> saved;
  PreparationCheckpoints every;
  every.every_steps = 1;  // at every point between relaxations
  every.save = [&](const std::string& state) { saved.push_back(state); };
  const PreparationResult whole = prepare_packing(options, {}, every);
  REQUIRE(whole.converged);
  REQUIRE(saved.size() >= 3);
  // Checkpointing leaves the run as it was.
  require_same_end(whole, prepare_packing(options));

  for (const std::size_t k : {std::size_t{0}, saved.size() / 2, saved.size() - 1}) {
    INFO("mu_prep " << friction << ", checkpoint " << k << " of " << saved.size());
    PreparationCheckpoints resume;
    resume.resume_from = saved[k];
    const std::uint64_t step = check_checkpoint(saved[k], "checkpoint", options);
    CHECK(step > 0);
    CHECK(step <= whole.steps);
    const PreparationResult resumed = prepare_packing(options, {}, resume);
    CHECK(resumed.resumed_at_step == step);
    require_same_end(whole, resumed);
  }
  // With two threads from the middle one (results do not depend on the thread count).
  PreparationOptions two_threads = options;
  two_threads.threads = 2;
  PreparationCheckpoints resume;
  resume.resume_from = saved[saved.size() / 2];
  require_same_end(whole, prepare_packing(two_threads, {}, resume));
}

TEST_CASE("a checkpoint of other options or a damaged one is refused, naming it", "[dem][checkpoint]") {
  const PreparationOptions options = small_preparation(0.3);
  std::string first;
  PreparationCheckpoints once;
  once.every_steps = 1;
  once.save = [&](const std::string& state) {
    if (first.empty()) first = state;
  };
  prepare_packing(options, {}, once);
  REQUIRE(!first.empty());

  PreparationOptions other = options;
  other.pressure = 2e5;
  CHECK_THROWS_WITH(check_checkpoint(first, "run.ckpt", other),
                    Catch::Contains("run.ckpt") && Catch::Contains("p0 (Pa) 1e+05, not 2e+05"));
  other = options;
  other.seed = 6;
  CHECK_THROWS_WITH(check_checkpoint(first, "run.ckpt", other), Catch::Contains("seed 5, not 6"));
  other = options;
  other.threads = 2;  // threads may differ
  CHECK_NOTHROW(check_checkpoint(first, "run.ckpt", other));

  std::string damaged = first;
  damaged[damaged.size() / 2] ^= 1;
  CHECK_THROWS_WITH(check_checkpoint(damaged, "run.ckpt", options), Catch::Contains("run.ckpt: is damaged"));
  CHECK_THROWS_AS(check_checkpoint(first.substr(0, first.size() / 3), "run.ckpt", options), granmod::InvalidArgument);
  CHECK_THROWS_AS(check_checkpoint("", "run.ckpt", options), granmod::InvalidArgument);
  PreparationCheckpoints resume;
  resume.resume_from = damaged;
  resume.resume_source = "run.ckpt";
  CHECK_THROWS_WITH(prepare_packing(options, {}, resume), Catch::Contains("run.ckpt"));
}

TEST_CASE("a frictionless preparation checkpointed inside its minimisations resumes bit for bit from any stage",
          "[dem][checkpoint]") {
  // The default stretch (20,000 evaluations, more than any stage here takes): every checkpoint
  // but the ones between stages falls inside a minimisation, with its L-BFGS memory.
  PreparationOptions options;
  options.particles = 100;
  options.pressure = 1e4;
  options.preparation_friction = 0.0;
  options.seed = 3;
  std::vector<std::string> saved;
  PreparationCheckpoints every;
  every.every_steps = 250;
  every.save = [&](const std::string& state) { saved.push_back(state); };
  // Each balanced stage above p0 ends with a "compress" report: the last one is where the
  // relaxation under p0 begins.
  std::uint64_t stress_from = 0;
  const auto progress = [&](const PreparationProgress& report) {
    if (report.stage == PreparationStage::compress) stress_from = report.steps;
  };
  const PreparationResult whole = prepare_packing(options, progress, every);
  REQUIRE(whole.converged);
  require_same_end(whole, prepare_packing(options));
  std::vector<std::uint64_t> steps;
  for (const auto& state : saved) steps.push_back(check_checkpoint(state, "checkpoint", options));
  const auto in_stress = static_cast<std::size_t>(
      std::count_if(steps.begin(), steps.end(), [&](std::uint64_t s) { return s > stress_from; }));
  INFO(saved.size() << " checkpoints over " << whole.steps << " steps, under p0 from step " << stress_from);
  REQUIRE(saved.size() - in_stress >= 2);  // the collapse and the stages down to 10 p0
  REQUIRE(in_stress >= 1);
  // Checkpoints picked at seeded random points, as kills would fall, and each stage's last.
  std::mt19937 random(11);
  std::vector<std::size_t> picks{saved.size() - 1};
  for (int k = 0; k < 3; ++k) picks.push_back(std::uniform_int_distribution<std::size_t>(0, saved.size() - 1)(random));
  for (std::size_t k = 0; k + 1 < saved.size(); ++k) {
    if (steps[k] <= stress_from && steps[k + 1] > stress_from) picks.push_back(k);  // the last above p0
  }
  for (const std::size_t k : picks) {
    INFO("checkpoint " << k << " of " << saved.size() << ", at step " << steps[k]);
    PreparationCheckpoints resume;
    resume.resume_from = saved[k];
    CHECK(steps[k] <= whole.steps);
    const PreparationResult resumed = prepare_packing(options, {}, resume);
    CHECK(resumed.resumed_at_step == steps[k]);
    require_same_end(whole, resumed);
  }
}
