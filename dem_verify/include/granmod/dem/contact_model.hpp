#pragma once
// The contact laws a scene composes at compile time (SPEC 1, 5). A frictionless scene carries
// no tangential springs and no rotations; a no-sliding probe skips the Coulomb check.

namespace granmod::dem {

struct FrictionlessHertz {
  static constexpr bool tangential = false;  // no Mindlin spring, no torques, no rotations
  static constexpr bool sliding = false;
  static constexpr const char* name = "hertz";
};

struct HertzMindlinCoulomb {
  static constexpr bool tangential = true;
  static constexpr bool sliding = true;  // |T| <= mu_f P
  static constexpr const char* name = "hertz-mindlin-coulomb";
};

/// Probes (SPEC 5): friction high enough that nothing slides, so the cap is never applied.
struct HertzMindlinNoSlip {
  static constexpr bool tangential = true;
  static constexpr bool sliding = false;
  static constexpr const char* name = "hertz-mindlin-no-slip";
};

}  // namespace granmod::dem
