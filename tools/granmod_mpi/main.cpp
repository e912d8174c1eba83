// granmod-mpi: the exact rung (granmod probe FILE --linear) on PETSc over MPI ranks (issue 44):
//   mpirun -np K granmod-mpi FILE [--preconditioner mumps|gamg|gamg-asm] [--law no-slip|frictionless]
// PETSc's own options (-ksp_monitor, -pc_gamg_threshold ...) come through PETSC_OPTIONS.
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "granmod/base/errors.hpp"
#include "granmod/dem/packing_file.hpp"
#include "granmod/workflows/probe_reports.hpp"
#include "petsc_linear_response.hpp"

namespace {

using granmod::dem::PetscPreconditioner;
using nlohmann::ordered_json;

struct Arguments {
  std::string file, law = "no-slip", preconditioner = "mumps", format = "table";
  double residual = 1e-10;
  std::size_t subdomain_spheres = 250;
  int overlap = 1;
};

ordered_json report_json(const granmod::dem::PetscLinearResponse& r, const Arguments& a) {
  return {{"bulk", r.elastic.bulk},
          {"shear_iso", r.elastic.shear},
          {"shear_12", r.elastic.shear_12},
          {"stiffness_voigt", granmod::workflows::tensor_json(r.elastic)},
          {"voigt_order", granmod::workflows::voigt_order},
          {"solver", r.solver},
          {"degrees_of_freedom", r.degrees_of_freedom},
          {"contacts_used", r.contacts_used},
          {"rattlers_removed", r.rattlers},
          {"residual", r.residual},
          {"iterations", r.iterations},
          {"ranks", r.ranks},
          {"subdomains", r.subdomains},
          {"peak_memory_bytes_per_rank", r.peak_memory_bytes_per_rank},
          {"stage_seconds", {{"assemble", r.seconds_assemble}, {"setup", r.seconds_setup}, {"solve", r.seconds_solve}}},
          {"parameters",
           {{"file", a.file},
            {"law", a.law},
            {"preconditioner", a.preconditioner},
            {"residual", a.residual},
            {"subdomain_spheres", a.subdomain_spheres},
            {"overlap", a.overlap},
            {"granmod_version", GRANMOD_VERSION}}}};
}

int run(const Arguments& a, int rank) {
  granmod::dem::PetscLinearOptions options;
  options.rotations = a.law == "no-slip";
  options.preconditioner = a.preconditioner == "gamg"       ? PetscPreconditioner::gamg
                           : a.preconditioner == "gamg-asm" ? PetscPreconditioner::gamg_schwarz
                                                            : PetscPreconditioner::mumps;
  options.subdomain_spheres = a.subdomain_spheres;
  options.overlap = a.overlap;
  options.residual = a.residual;
  const granmod::dem::PackingData data = granmod::dem::read_packing(a.file);
  const auto r = granmod::dem::petsc_linear_response(data.scene, options, PETSC_COMM_WORLD);
  if (rank != 0) return 0;
  if (a.format == "json") {
    std::cout << report_json(r, a).dump(2) << '\n';
  } else {
    std::cout << "linear response of " << a.file << " on " << r.ranks << " rank(s): bulk " << r.elastic.bulk
              << " Pa, shear_iso " << r.elastic.shear << " Pa, shear_12 " << r.elastic.shear_12 << " Pa\n"
              << "  " << r.solver << "; " << r.degrees_of_freedom << " degrees of freedom, residual " << r.residual
              << ", iterations";
    for (const int i : r.iterations) std::cout << ' ' << i;
    std::cout << "\n  seconds: assemble " << r.seconds_assemble << ", setup " << r.seconds_setup << ", solve "
              << r.seconds_solve << "; peak memory per rank " << r.peak_memory_bytes_per_rank / 1e6 << " MB\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The exact linear response of a packing (granmod probe FILE --linear) on PETSc over MPI ranks: MINRES on\n"
      "K = K0 - G preconditioned by MUMPS's parallel Cholesky (exact), GAMG (algebraic multigrid, the particles'\n"
      "rigid motions as near null space) or that multigrid smoothed by additive Schwarz on its finest level (an\n"
      "exact Cholesky a block) of K0 + G. Run as mpirun -np K granmod-mpi FILE. PETSc's own options through the\n"
      "PETSC_OPTIONS environment variable.",
      "granmod-mpi"};
  Arguments a;
  app.add_option("FILE", a.file, "Packing file (granmod pack)")->required();
  app.add_option("--preconditioner", a.preconditioner,
                 "mumps (a factor of the whole: memory as N^1.3), gamg (O(N) memory; hundreds to thousands of "
                 "iterations near isostaticity) or gamg-asm (the same multigrid smoothed by additive Schwarz, an "
                 "exact factor a block: O(N) memory, tens to a hundred iterations; docs/mpi.md)")
      ->check(CLI::IsMember({"mumps", "gamg", "gamg-asm"}))
      ->capture_default_str();
  app.add_option(
         "--subdomain-spheres", a.subdomain_spheres,
         "gamg-asm: spheres per Schwarz block (about backbone / this blocks on the finest level, at least four a "
         "rank)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100'000'000}))
      ->capture_default_str();
  app.add_option("--overlap", a.overlap, "gamg-asm: layers of the matrix's graph each block is grown by")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app.add_option("--law", a.law, "no-slip (rotations, the paper's probe) or frictionless (translations only)")
      ->check(CLI::IsMember({"no-slip", "frictionless"}))
      ->capture_default_str();
  app.add_option("--residual", a.residual, "MINRES's relative residual per strain mode, in (0, 1)")
      ->check(CLI::Range(1e-16, 0.999))
      ->capture_default_str();
  app.add_option("--format", a.format, "table or json")->check(CLI::IsMember({"table", "json"}))->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (PetscInitialize(nullptr, nullptr, nullptr, nullptr) != 0) return 1;
  int rank = 0, status = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  try {
    status = run(a, rank);
  } catch (const granmod::InvalidArgument& e) {
    const std::string message = e.what();  // the packing's reader names the file itself
    if (rank == 0)
      std::cerr << "granmod-mpi: " << (message.rfind(a.file, 0) == 0 ? "" : a.file + ": ") << message << '\n';
    status = 2;
  } catch (const granmod::InputError& e) {
    if (rank == 0) std::cerr << "granmod-mpi: " << e.what() << '\n';
    status = 2;
  } catch (const std::exception& e) {
    std::cerr << "granmod-mpi (rank " << rank << "): " << e.what() << '\n';
    status = 1;
  }
  PetscFinalize();
  return status;
}
