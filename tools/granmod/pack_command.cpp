// granmod pack: make an isotropic packing at p0 with preparation friction mu_prep (SPEC 5, 8);
// granmod advance: plain dynamics from a packing, for throughput comparisons.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "granmod/base/errors.hpp"
#include "granmod/dem/materials.hpp"
#include "granmod/dem/measure.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/dem/prepare.hpp"
#include "granmod/dem/relax.hpp"
#include "granmod/io/atomic_file.hpp"
#include "granmod/io/read_file.hpp"
#include "granmod/io/writable.hpp"
#include "granmod/workflows/make_packing.hpp"
#include "granmod/workflows/preparation_flags.hpp"
#include "preparation_progress.hpp"
#include "scene_flags.hpp"

namespace granmod::cli {
namespace {

using nlohmann::ordered_json;
using namespace granmod::dem;

// Defaults as text, from the library's (preparation_options.hpp).
struct PackArguments {
  const PreparationOptions defaults;
  std::string scene_file;  // --scene or --config, for the provenance
  std::string particles = std::to_string(defaults.particles);
  std::string pressure = exact(defaults.pressure);
  std::string friction;
  std::string solid_fraction = exact(defaults.initial_solid_fraction);
  std::string seed = std::to_string(defaults.seed);
  std::string threads = std::to_string(defaults.threads);
  std::string pressure_tolerance = exact(defaults.tolerances.pressure);
  std::string deviatoric_tolerance = exact(defaults.tolerances.deviatoric);
  std::string unbalanced_tolerance = exact(defaults.tolerances.unbalanced);
  std::string max_steps = std::to_string(defaults.max_steps);
  std::string out;
  std::string format = "table";
  std::string checkpoint_steps = "0";
  std::string checkpoint_seconds = "300";
  bool resume = false;
  bool quiet = false;
  bool progress = false;  // progress lines even when stderr is not a terminal
  std::string from;       // a packing to start from instead of the gas
  SceneArguments scene;
};

// The checkpoint beside OUT, or nothing when there is none. One that is there but cannot be
// read is refused (and kept): resuming is asked for, and starting over would lose it.
std::optional<std::string> read_checkpoint(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, error))) return std::nullopt;
  std::string state;
  try {
    state = io::read_file(path);
  } catch (const std::runtime_error& what) {
    throw UsageError(std::string("--resume: ") + what.what() + " (the checkpoint is kept)");
  }
  if (state.empty()) throw UsageError("--resume: " + path + " is empty: not a checkpoint (it is kept)");
  return state;
}

// --checkpoint-steps, --checkpoint-seconds and --resume as the preparation takes them. `ours`:
// whether this run consumes or writes OUT.checkpoint, and so removes it at its end.
PreparationCheckpoints pack_checkpoints(const PackArguments& a, const PreparationOptions& options, bool& ours) {
  PreparationCheckpoints checkpoints;
  checkpoints.every_steps = parse_whole_number("--checkpoint-steps", a.checkpoint_steps, 0, 1e15);
  checkpoints.every_seconds = parse_number("--checkpoint-seconds", a.checkpoint_seconds);
  if (!(checkpoints.every_seconds >= 0 && checkpoints.every_seconds <= 1e9)) {
    throw UsageError("--checkpoint-seconds: must be in [0, 1e9] s (0: not by time), got '" + a.checkpoint_seconds +
                     "'");
  }
  const std::string checkpoint_path = a.out + ".checkpoint";
  if (a.out == "-") {  // standard output: no OUT.checkpoint beside it
    if (checkpoints.every_steps > 0 || a.resume)
      throw UsageError("--out -: standard output has no checkpoints; name a file to checkpoint or resume");
    checkpoints.every_seconds = 0;
  }
  if (a.from.empty() && (checkpoints.every_steps > 0 || checkpoints.every_seconds > 0)) {
    io::require_writable_file("--out (its checkpoint)", checkpoint_path);
    checkpoints.save = [checkpoint_path](const std::string& state) {
      io::write_file_atomically(checkpoint_path, state);
    };
  }
  std::error_code exists_error;
  const bool checkpoint_there = std::filesystem::exists(std::filesystem::symlink_status(checkpoint_path, exists_error));
  if (a.resume) {
    const auto state = read_checkpoint(checkpoint_path);
    checkpoints.resume_source = checkpoint_path;
    if (!state) {
      std::cerr << "granmod pack: no checkpoint " << checkpoint_path << " to resume from; starting from the gas\n";
    } else {
      checkpoints.resume_from = *state;
      try {
        const auto step = check_checkpoint(checkpoints.resume_from, checkpoint_path, options);
        std::cerr << "granmod pack: resuming from " << checkpoint_path << " at step " << step << '\n';
      } catch (const InvalidArgument& error) {
        throw UsageError(std::string("--resume: ") + error.what() + " (the checkpoint is kept)");
      }
    }
  } else if (checkpoint_there && checkpoints.save) {
    // This run's checkpoints would overwrite another run's: never without being asked.
    throw UsageError("--out: " + checkpoint_path +
                     " is there from an earlier run: pass --resume to continue it, or "
                     "remove it to start over");
  }
  // Only a checkpoint this run consumed or wrote is removed at its end.
  ours = !checkpoints.resume_from.empty() || static_cast<bool>(checkpoints.save);
  return checkpoints;
}

// The grains as the table shows them: "glass (mu 29 GPa, nu 0.2, 2500 kg/m^3), d 0.2 mm" or
// "..., d 0.14 to 0.28 mm, mean 0.2 mm".
std::string scene_summary(const Scene& scene) {
  const GrainMaterial& m = scene.material;
  const auto name = preset_name_of(m);
  double smallest = scene.particles.radius.front(), largest = smallest, sum = 0.0;
  for (const double r : scene.particles.radius) {
    smallest = std::min(smallest, r);
    largest = std::max(largest, r);
    sum += r;
  }
  const double mean = 2 * sum / static_cast<double>(scene.particles.size());
  std::string text = (name ? *name : std::string("custom")) + " (mu " + rounded(m.elastic.shear_modulus() / 1e9, 4) +
                     " GPa, nu " + rounded(m.elastic.poisson_ratio(), 4) + ", " + rounded(m.density, 5) +
                     " kg/m^3), d ";
  if (smallest == largest) return text + rounded(2e3 * smallest, 5) + " mm";
  return text + rounded(2e3 * smallest, 4) + " to " + rounded(2e3 * largest, 4) + " mm, mean " +
         rounded(1e3 * mean, 5) + " mm";
}

// pack's summary as a table (--format table).
void print_pack_table(const PreparationResult& result, const PackArguments& a, const PreparationOptions& options) {
  const Measurement& m = result.measurement;
  std::cout << "packing written to " << a.out << (result.converged ? "" : " (NOT converged)") << "\n"
            << "  n = " << options.particles << ", mu_prep = " << exact(options.preparation_friction)
            << (options.start ? ", from " + a.from : ", seed " + std::to_string(options.seed)) << ", law "
            << to_string(result.contact_law) << "\n"
            << "  " << scene_summary(result.scene) << "\n"
            << "  p = " << rounded(m.pressure, 7) << " Pa (target " << exact(options.pressure)
            << "), q/p = " << rounded(m.deviatoric_over_p, 3) << ", unbalanced force ratio "
            << rounded(m.unbalanced_force_ratio, 3) << " (torque " << rounded(m.unbalanced_torque_ratio, 3) << ")\n"
            << "  phi = " << rounded(m.solid_fraction, 6) << ", Z = " << rounded(m.coordination.z, 5)
            << ", Z* = " << rounded(m.coordination.z_star, 5) << ", rattlers "
            << rounded(m.coordination.rattler_fraction, 4) << "\n  " << result.steps << " steps, "
            << result.force_evaluations << " force evaluations, " << rounded(result.wall_seconds, 4) << " s, "
            << result.outer_iterations << " servo iterations (stress-controlled: stretches of up to "
            << options.stress_controlled_stretch << " steps)\n";
}

int run_pack(const PackArguments& a) {
  // Read here, checked once where the library checks every preparation (validate_preparation).
  PreparationOptions options;
  options.particles = parse_count("--n", a.particles);
  options.pressure = parse_number("--p0", a.pressure);
  options.scene_source = a.scene_file;
  if (a.friction.empty()) throw UsageError("--mu-prep: required (preparation friction, >= 0)");
  options.preparation_friction = parse_number("--mu-prep", a.friction);
  options.initial_solid_fraction = parse_number("--phi0", a.solid_fraction);
  options.seed = parse_seed("--seed", a.seed);
  options.threads = parse_thread_count("--threads", a.threads);
  options.tolerances.pressure = parse_number("--pressure-tolerance", a.pressure_tolerance);
  options.tolerances.deviatoric = parse_number("--deviatoric-tolerance", a.deviatoric_tolerance);
  options.tolerances.unbalanced = parse_number("--unbalanced-tolerance", a.unbalanced_tolerance);
  options.max_steps = parse_count("--max-steps", a.max_steps);
  apply_scene_flags(a.scene, options, a.particles != std::to_string(a.defaults.particles));
  const std::string format = parse_choice("--format", a.format, {"table", "json"});
  if (a.out.empty()) throw UsageError("--out: required (the packing file to write)");
  io::require_writable_file("--out", a.out);
  if (!a.from.empty()) {
    if (a.resume) throw UsageError("--resume: a preparation --from a packing takes no checkpoints");
    if (a.scene.sizes != "identical" || !a.scene.radii.empty() || !a.scene.diameter.empty()) {
      throw UsageError("--from: the packing's own sizes are used; --sizes, --diameter and --radii do not go with it");
    }
    as_input_error([&] { options.start = read_packing(a.from).scene; });  // its errors name the file
    options.particles = options.start->particles.size();
    options.start_source = a.from;
  }
  workflows::validate_preparation(options);
  bool checkpoint_is_ours = false;
  const PreparationCheckpoints checkpoints = pack_checkpoints(a, options, checkpoint_is_ours);
  const std::string checkpoint_path = a.out + ".checkpoint";

  const bool terminal = isatty(STDERR_FILENO);
  const bool show_progress = !a.quiet && (terminal || a.progress);
  const auto progress = preparation_progress(show_progress, "", !terminal);
  const bool end_line = show_progress && terminal;  // the rewritten line is left open

  workflows::MadePacking made;
  try {
    made = workflows::make_packing(options, a.out, progress, checkpoints);
  } catch (...) {
    if (end_line) std::cerr << '\n';
    throw;
  }
  if (end_line) std::cerr << '\n';
  if (checkpoint_is_ours) std::remove(checkpoint_path.c_str());  // the run ended: nothing left to resume
  if (format == "json") {
    std::cout << workflows::to_json(made).dump(2) << '\n';
  } else {
    print_pack_table(made.result, a, options);
  }
  if (!made.result.converged) {
    std::cerr << "granmod pack: did not reach the tolerances within --max-steps or " << options.max_servo_iterations
              << " servo iterations (each kind); the state reached is in " << a.out << '\n';
    return 1;
  }
  return 0;
}

struct AdvanceArguments {
  std::string file;
  std::string steps;
  std::string dt;
  std::string threads = "1";
  std::string out;
  std::string format = "table";
  std::string law = "file";
  bool quiet = false;
};

template <class Model>
int advance(const PackingData& data, const AdvanceArguments& a, std::size_t steps, int threads) {
  EngineOptions options;
  options.threads = threads;
  Engine<Model> engine(data.scene, options);
  const double dt =
      a.dt.empty() ? 0.2 * engine.critical_time_step() : parse_in_open_interval("--dt", a.dt, 0.0, 1.0, "(0, 1) s");
  if (!std::isfinite(dt)) throw UsageError("--dt: the packing has no contacts to set a time step from; give --dt");
  const auto start = std::chrono::steady_clock::now();
  // A blow-up stops the run; the state of the last thousandth step is saved beside the output.
  Scene last_good = engine.snapshot();
  std::size_t last_good_step = 0;
  constexpr std::size_t save_every = 1000;
  const bool show_progress = !a.quiet && isatty(STDERR_FILENO);
  auto last_print = start;
  auto end_progress_line = [&] {  // after a progress line, before what comes next
    if (show_progress && last_print != start) std::cerr << '\n';
  };
  try {
    for (std::size_t done = 0; done < steps;) {
      const std::size_t chunk = std::min(save_every, steps - done);
      engine.advance(dt, chunk);
      done += chunk;
      if (chunk == save_every && done < steps) {  // after the last chunk nothing can blow up
        engine.snapshot(last_good);
        last_good_step = done;
      }
      if (show_progress && std::chrono::steady_clock::now() - last_print >= std::chrono::milliseconds(500)) {
        last_print = std::chrono::steady_clock::now();
        const double seconds = seconds_since(start);
        std::fprintf(
            stderr,
            "\rstep %zu of %zu (%.1f %%)  %.4g particle-steps/s  largest overlap %.3g of R_i + R_j  %.0f s left ", done,
            steps, 100.0 * static_cast<double>(done) / static_cast<double>(steps),
            static_cast<double>(done) * static_cast<double>(engine.particles().size()) / seconds,
            engine.max_overlap_ratio(), seconds * static_cast<double>(steps - done) / static_cast<double>(done));
      }
    }
    end_progress_line();
  } catch (const BlowUp& error) {
    end_progress_line();
    const std::string saved = (a.out.empty() ? a.file : a.out) + ".last-good.json";
    write_packing(
        saved, measure_scene(last_good),
        ordered_json{{"command", "advance"}, {"source", a.file}, {"step", last_good_step}, {"blow_up", error.what()}}
            .dump());
    throw std::runtime_error(std::string("blow-up: ") + error.what() + "; the state at step " +
                             std::to_string(last_good_step) + " is saved to " + saved);
  }
  const double seconds = seconds_since(start);
  const Measurement m = measure(engine);
  const double rate = static_cast<double>(steps) * static_cast<double>(engine.particles().size()) / seconds;
  ordered_json out = workflows::measurement_json(m);
  out["steps"] = steps;
  out["dt"] = dt;
  out["threads"] = threads;
  out["contact_law"] = Model::name;
  out["wall_seconds"] = seconds;
  out["particle_steps_per_second"] = rate;
  out["neighbour_builds"] = engine.neighbour_builds();
  if (!a.out.empty()) {
    write_packing(a.out, measured(engine),
                  ordered_json{{"command", "advance"}, {"source", a.file}, {"result", out}}.dump());
  }
  if (a.format == "json") {
    std::cout << out.dump(2) << '\n';
  } else {
    std::cout << steps << " steps of " << rounded(dt, 4) << " s on " << engine.particles().size() << " particles ("
              << Model::name << ", " << threads << " thread" << (threads > 1 ? "s" : "") << "): " << rounded(seconds, 4)
              << " s, " << rounded(rate, 4) << " particle-steps/s\n";
  }
  return 0;
}

int run_advance(const AdvanceArguments& a) {
  if (a.steps.empty()) throw UsageError("--steps: required");
  const std::size_t steps = parse_whole_number("--steps", a.steps, 1, 1e12);
  const int threads = parse_thread_count("--threads", a.threads);
  parse_choice("--format", a.format, {"table", "json"});
  const std::string law = parse_choice("--law", a.law, {"file", "frictionless", "frictional", "no-slip"});
  if (!a.out.empty()) io::require_writable_file("--out", a.out);
  PackingData data;
  as_input_error([&] { data = read_packing(a.file); });  // its errors name the file
  // "file": the law the scene's own friction implies.
  const ContactLaw chosen = law == "file"           ? law_for_friction(data.scene.contact.friction)
                            : law == "frictionless" ? ContactLaw::frictionless_hertz
                            : law == "no-slip"      ? ContactLaw::hertz_mindlin_no_slip
                                                    : ContactLaw::hertz_mindlin_coulomb;
  return with_law(chosen, [&](auto model) { return advance<decltype(model)>(data, a, steps, threads); });
}

}  // namespace

Command pack_command() {
  auto a = std::make_shared<PackArguments>();
  Command command("pack",
                  "Make an isotropic packing of N spheres (by default the paper's identical glass spheres,\n"
                  "d = 0.2 mm, mu = 29 GPa, nu = 0.2, rho = 2500 kg/m^3; --material and --sizes for others) in\n"
                  "a periodic cube: a random gas at phi0 brought to p0 (SPEC 5, 8) with\n"
                  "Coulomb friction mu_prep (0: frictionless Hertz): frictionless by minimising the enthalpy\n"
                  "U + p0 V over the particles and the cell (L-BFGS), the gas under 8.26 MPa, then in steps of\n"
                  "at most a factor 20 to 10 p0, then under p0; with\n"
                  "friction compressed in affine steps relaxed by FIRE, then a servo of fixed-cell\n"
                  "relaxations and affine steps (and FIRE with the cell relaxed under p0 where that falls\n"
                  "short). Equilibrium: |p - p0|/p0, q/p and the largest unbalanced\n"
                  "force on the force-carrying backbone over the mean contact force all within their\n"
                  "tolerances (rattlers are reported apart). Writes the packing file (dem_verify/README.md);\n"
                  "exit 1 if the tolerances were not met.");
  command
      .option("--n", a->particles,
              "Number of particles, in [" + std::to_string(smallest_packing) +
                  ", 1e8] (fewer do not fit the periodic cell)")
      .show_default();
  command
      .option("--p0", a->pressure,
              "Target pressure in Pa, in " + workflows::pressure_range() +
                  ": above, Hertz overlaps near the\n"
                  "blow-up limit. Tested from 10 Pa up to it")
      .show_default();
  command.option("--mu-prep", a->friction, "Preparation friction coefficient, in [0, 100] (required)");
  command.option("--phi0", a->solid_fraction, "Solid fraction of the initial gas, in (0, 0.45)").show_default();
  command.option("--seed", a->seed, "Seed of the random gas").show_default();
  command.option("--threads", a->threads, "OpenMP threads (results are identical for any count)").show_default();
  command.option("--pressure-tolerance", a->pressure_tolerance, "|p - p0| / p0").show_default();
  command.option("--deviatoric-tolerance", a->deviatoric_tolerance, "q / p, q = sqrt(3/2 s:s)").show_default();
  command
      .option("--unbalanced-tolerance", a->unbalanced_tolerance,
              "Largest net force (and torque / R) on a backbone particle over the mean contact force")
      .show_default();
  command.option("--max-steps", a->max_steps, "Time steps allowed in all").show_default();
  command.option("--out", a->out, "Packing file to write (required)");
  command.option("--format", a->format, "table or json (one object on stdout)").show_default();
  command
      .option("--checkpoint-steps", a->checkpoint_steps,
              "Write the whole state to OUT.checkpoint this many steps after the last one (0: not by steps): "
              "frictionless at the minimiser's next step, with friction at the next point between relaxations")
      .show_default();
  command
      .option(
          "--checkpoint-seconds", a->checkpoint_seconds,
          "The same after this many seconds (0: not by time); the checkpoint is removed once the packing is written")
      .show_default();
  command.flag("--resume", a->resume,
               "Continue from OUT.checkpoint (same options; threads may differ): the packing is bit for bit "
               "the one an uninterrupted run writes. An empty or damaged checkpoint is refused and kept; without "
               "--resume, a run that would overwrite one is refused");
  command.option("--from", a->from,
                 "Start from this packing file instead of a gas, as a laboratory loads a sample further: its "
                 "particles, cell and springs brought to --p0 with --mu-prep (frictionless by the enthalpy minimised "
                 "under p0, with friction by the servo); --n, --phi0 and --seed are not used, nor checkpoints");
  add_scene_flags(command, a->scene);
  command.takes_scene_file(a->scene_file);
  command.flag("--progress", a->progress,
               "Progress on stderr even when it is not a terminal (batch logs): a line at the first report, then "
               "at most one every 10 s");
  command.flag("--quiet", a->quiet, "No progress on stderr (progress shows only on a terminal, or with --progress)");
  command.run = [a] { return run_pack(*a); };
  return command;
}

Command advance_command() {
  auto a = std::make_shared<AdvanceArguments>();
  Command command("advance",
                  "Plain velocity-Verlet dynamics for K steps from a packing file (no relaxation, no damping\n"
                  "beyond the file's), with the file's friction: what a throughput comparison runs.");
  command.option("FILE", a->file, "Packing file").required();
  command.option("--steps", a->steps, "Number of time steps (required)");
  command.option("--dt", a->dt, "Time step in s; default 0.2 sqrt(m*/K_N) of the stiffest contact");
  command.option("--threads", a->threads, "OpenMP threads").show_default();
  command.option("--out", a->out, "Write the final state as a packing file");
  command.option("--format", a->format, "table or json").show_default();
  command.flag("--quiet", a->quiet, "No progress on stderr (progress shows only on a terminal anyway)");
  command
      .option("--law", a->law,
              "Contact law compiled in: file (sliding friction if the file has friction, else "
              "frictionless), frictionless, frictional, or no-slip (Mindlin without the Coulomb check)")
      .show_default();
  command.run = [a] { return run_advance(*a); };
  return command;
}

}  // namespace granmod::cli
