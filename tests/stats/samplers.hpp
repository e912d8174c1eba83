#pragma once
// Seeded synthetic force samples for the stats tests, drawn with the standard library's
// distributions (independent of the code under test).
#include <cmath>
#include <random>
#include <vector>

namespace granmod::test {

template <class Distribution>
std::vector<double> draw(Distribution distribution, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::vector<double> values(n);
  for (auto& value : values) value = distribution(engine);
  return values;
}

// Mueth law a (1 - b e^(-f^2)) e^(-beta f), 0 <= b <= 1, by rejection from Exp(beta): accept
// with probability 1 - b e^(-f^2).
inline std::vector<double> draw_mueth(double b, double beta, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  std::exponential_distribution<double> proposal(beta);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> values;
  values.reserve(n);
  while (values.size() < n) {
    const double f = proposal(engine);
    if (uniform(engine) < 1.0 - b * std::exp(-f * f)) values.push_back(f);
  }
  return values;
}

// Simpson's rule on [lo, hi] with `intervals` (even) panels.
template <class F>
double simpson(F f, double lo, double hi, int intervals = 20000) {
  const double h = (hi - lo) / intervals;
  double sum = f(lo) + f(hi);
  for (int i = 1; i < intervals; ++i) sum += f(lo + i * h) * (i % 2 ? 4 : 2);
  return sum * h / 3;
}

}  // namespace granmod::test
