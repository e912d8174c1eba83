#pragma once
// The contact laws a scene composes at compile time (SPEC 1, 5). A frictionless scene carries
// no tangential springs and no rotations; a no-sliding probe skips the Coulomb check.

namespace granmod::dem {

/// The three laws by name, for choices made at run time.
enum class ContactLaw { frictionless_hertz, hertz_mindlin_coulomb, hertz_mindlin_no_slip };

struct FrictionlessHertz {
  static constexpr bool tangential = false;  // no Mindlin spring, no torques, no rotations
  static constexpr bool sliding = false;
  static constexpr const char* name = "hertz";
  static constexpr ContactLaw law = ContactLaw::frictionless_hertz;
};

struct HertzMindlinCoulomb {
  static constexpr bool tangential = true;
  static constexpr bool sliding = true;  // |T| <= mu_f P
  static constexpr const char* name = "hertz-mindlin-coulomb";
  static constexpr ContactLaw law = ContactLaw::hertz_mindlin_coulomb;
};

/// Probes (SPEC 5): friction high enough that nothing slides, so the cap is never applied.
struct HertzMindlinNoSlip {
  static constexpr bool tangential = true;
  static constexpr bool sliding = false;
  static constexpr const char* name = "hertz-mindlin-no-slip";
  static constexpr ContactLaw law = ContactLaw::hertz_mindlin_no_slip;
};

/// The law's name as packing files and reports spell it (the model's `name`).
constexpr const char* to_string(ContactLaw law) {
  switch (law) {
    case ContactLaw::frictionless_hertz:
      return FrictionlessHertz::name;
    case ContactLaw::hertz_mindlin_coulomb:
      return HertzMindlinCoulomb::name;
    case ContactLaw::hertz_mindlin_no_slip:
      break;
  }
  return HertzMindlinNoSlip::name;
}

/// The law a scene's Coulomb friction mu_f implies (validated >= 0, scene.hpp): Hertz-Mindlin
/// capped by Coulomb when mu_f > 0, frictionless Hertz when mu_f = 0. The one place that
/// decides it.
constexpr ContactLaw law_for_friction(double friction) {
  return friction > 0 ? ContactLaw::hertz_mindlin_coulomb : ContactLaw::frictionless_hertz;
}

/// Calls `f` with a value of the law's model type (FrictionlessHertz{}, ...), so a run-time
/// choice reaches the compile-time policy in one switch: with_law(law, [&](auto model) {
/// Engine<decltype(model)> engine(...); ... }).
template <class F>
decltype(auto) with_law(ContactLaw law, F&& f) {
  switch (law) {
    case ContactLaw::frictionless_hertz:
      return f(FrictionlessHertz{});
    case ContactLaw::hertz_mindlin_coulomb:
      return f(HertzMindlinCoulomb{});
    case ContactLaw::hertz_mindlin_no_slip:
      break;
  }
  return f(HertzMindlinNoSlip{});
}

}  // namespace granmod::dem
