#pragma once
// Several doubles side by side (the GCC/Clang vector extension), so that the force kernel runs
// several contacts at once: their long chains of dependent square roots and divisions overlap,
// and the vector units do the arithmetic (two SSE2 registers per Lanes in the baseline
// version, one AVX register in the AVX2 one). Every operation is element-wise IEEE arithmetic, so a
// contact gets exactly the bits the scalar code would give it, whichever lane it sits in and
// whichever contacts share its Lanes: results stay reproducible and thread-count independent.
#include <cmath>
#include <cstdint>
#include <utility>

namespace granmod::dem {

inline constexpr int lane_count = 4;

// For the engine's contact loop (gather, contact laws, scatter): on plain x86-64 builds it is
// compiled twice, for AVX2 and for the baseline, and the loader picks the one this processor
// runs (GCC function multiversioning; `flatten` inlines everything it calls into each
// version). AVX2 holds a Lanes in one register instead of two and gathers with fewer
// instructions. Neither version contracts into fused multiply-adds (-ffp-contract=off), so
// both give the same bits. Sanitizer builds keep one version: their run-time would start after
// the loader ran the version resolvers.
#if defined(__x86_64__) && !defined(__AVX2__) && !defined(GRANMOD_NO_KERNEL_CLONES)
#define GRANMOD_KERNEL_CLONES __attribute__((target_clones("avx2", "default"), flatten))
#else
#define GRANMOD_KERNEL_CLONES __attribute__((flatten))
#endif

struct Lanes {
  using Raw = double __attribute__((vector_size(lane_count * sizeof(double))));
  Raw v;

  Lanes() : v(Raw{}) {}
  /// Broadcast; implicit, so the theory's `Real(4) / Real(3)` and `0.5 * x` work unchanged.
  Lanes(double s) : v(Raw{} + s) {}  // NOLINT(google-explicit-constructor)
  explicit Lanes(Raw raw) : v(raw) {}

  double operator[](int k) const { return v[k]; }
  void set(int k, double value) { v[k] = value; }

  Lanes& operator+=(Lanes o) {
    v += o.v;
    return *this;
  }
  Lanes& operator-=(Lanes o) {
    v -= o.v;
    return *this;
  }
  Lanes& operator*=(Lanes o) {
    v *= o.v;
    return *this;
  }
};

/// Per-lane truth value of a comparison (all bits set where true).
struct LaneMask {
  using Raw = std::int64_t __attribute__((vector_size(lane_count * sizeof(double))));
  Raw v;
};

/// The Lanes whose lane k is value(k), built in registers (writing lanes one by one through
/// memory and reading the vector back stalls on every read).
template <class Value>
Lanes gather_lanes(Value&& value) {
  return [&]<int... k>(std::integer_sequence<int, k...>) { return Lanes(Lanes::Raw{value(k)...}); }
  (std::make_integer_sequence<int, lane_count>{});
}

inline Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
inline Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
inline Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
inline Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
inline Lanes operator-(Lanes a) { return Lanes(-a.v); }
inline LaneMask operator<(Lanes a, Lanes b) { return {a.v < b.v}; }
inline LaneMask operator>(Lanes a, Lanes b) { return {a.v > b.v}; }
inline LaneMask operator&&(LaneMask a, LaneMask b) { return {a.v & b.v}; }
inline LaneMask operator!(LaneMask a) { return {~a.v}; }

/// Correctly rounded per lane, as std::sqrt (found by argument-dependent lookup from theory/).
inline Lanes sqrt(Lanes a) {
  Lanes out;
  for (int k = 0; k < lane_count; ++k) out.v[k] = __builtin_sqrt(a.v[k]);
  return out;
}

inline Lanes select(LaneMask m, Lanes when_true, Lanes when_false) { return Lanes(m.v ? when_true.v : when_false.v); }
inline bool any(LaneMask m) {
  std::int64_t bits = 0;
  for (int k = 0; k < lane_count; ++k) bits |= m.v[k];
  return bits != 0;
}

// The same three for plain doubles, so one kernel serves both.
inline double select(bool m, double when_true, double when_false) { return m ? when_true : when_false; }
inline bool any(bool m) { return m; }

}  // namespace granmod::dem
