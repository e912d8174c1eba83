// Benchmark (not a test): every force-law family fitted to 10^6 gamma-distributed forces on one
// core, with and without goodness of fit (KS, AIC, BIC). Prints the median of --repeats runs.
//   build/release/bench/granmod_bench_fit [n=1000000] [repeats=5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "granmod/stats/goodness.hpp"

namespace {

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

template <class F>
double seconds(F&& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace granmod::stats;
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  std::mt19937_64 engine(2026);
  std::gamma_distribution<double> gamma(2.0, 1e-3);
  std::vector<double> forces(n);
  for (auto& f : forces) f = gamma(engine);

  std::vector<double> sample_times, family_times[5], all_times;
  for (int r = 0; r < repeats; ++r) {
    sample_times.push_back(seconds([&] { ForceSample sample(forces); }));
    const ForceSample sample(forces);
    for (int k = 0; k < 5; ++k) {
      family_times[k].push_back(seconds([&] { (void)fit(all_families[k], sample); }));
    }
    all_times.push_back(seconds([&] {
      const ForceSample s(forces);
      (void)fit_models(s, all_families);
    }));
  }
  std::printf("n = %zu forces, median of %d runs, one thread\n", n, repeats);
  std::printf("  %-34s %8.3f s\n", "validate + normalise + sort", median(sample_times));
  for (int k = 0; k < 5; ++k) {
    std::printf("  fit %-30s %8.3f s\n", std::string(to_string(all_families[k])).c_str(), median(family_times[k]));
  }
  std::printf("  %-34s %8.3f s\n", "all five: sample + fits + KS/AIC/BIC", median(all_times));
  return 0;
}
