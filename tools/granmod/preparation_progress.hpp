#pragma once
// The preparation's progress line on a terminal, shared by `pack` and `sweep`.
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "granmod/dem/prepare.hpp"

namespace granmod::cli {

/// A callback for prepare_packing that rewrites one stderr line at most twice a second (stage,
/// servo iteration, pressure, phi, Z, unbalanced force, steps, steps/s); it does nothing when
/// `show` is false. `indent` goes before the line. With `lines` (a batch log rather than a
/// terminal) it writes a whole line instead, the first report and then at most one every 10 s.
inline std::function<void(const dem::PreparationProgress&)> preparation_progress(bool show, std::string indent = "",
                                                                                 bool lines = false) {
  if (!show) return [](const dem::PreparationProgress&) {};
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  return [last_print, indent, lines](const dem::PreparationProgress& p) mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print < (lines ? std::chrono::milliseconds(10'000) : std::chrono::milliseconds(500))) return;
    last_print = now;
    std::fprintf(stderr,
                 "%s%s%-8s it %3d  p %10.4g Pa  phi %.5f  Z %5.3f  unbalanced %9.3g  steps %10llu  %8.3g steps/s%s",
                 lines ? "" : "\r", indent.c_str(), dem::to_string(p.stage), p.outer_iteration, p.pressure,
                 p.solid_fraction, p.coordination, p.unbalanced_force_ratio, static_cast<unsigned long long>(p.steps),
                 p.steps_per_second, lines ? "\n" : " ");
  };
}

}  // namespace granmod::cli
