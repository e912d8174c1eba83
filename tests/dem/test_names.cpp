// The enums' names are the words packing files, checkpoints' progress and reports spell
// (docs/pack.md, docs/probe.md): one per enumerator, none shared.
#include <catch2/catch.hpp>
#include <set>
#include <string>

#include "granmod/dem/contact_model.hpp"
#include "granmod/dem/ladder.hpp"
#include "granmod/dem/prepare.hpp"

using namespace granmod::dem;

TEST_CASE("contact laws, preparation stages and ladder rungs are named as the files spell them", "[dem][names]") {
  CHECK(std::string(to_string(ContactLaw::frictionless_hertz)) == "hertz");
  CHECK(std::string(to_string(ContactLaw::hertz_mindlin_coulomb)) == "hertz-mindlin-coulomb");
  CHECK(std::string(to_string(ContactLaw::hertz_mindlin_no_slip)) == "hertz-mindlin-no-slip");
  CHECK(HertzMindlinCoulomb::law == law_for_friction(0.3));
  CHECK(FrictionlessHertz::law == law_for_friction(0.0));

  CHECK(std::string(to_string(PreparationStage::compress)) == "compress");
  CHECK(std::string(to_string(PreparationStage::above_p0)) == "above_p0");
  CHECK(std::string(to_string(PreparationStage::stress)) == "stress");
  CHECK(std::string(to_string(PreparationStage::servo)) == "servo");

  const std::set<std::string> rungs = {"theory_exponential", "theory_fitted", "theory_refit",    "affine",
                                       "local_particle",     "local_pair",    "linear_response", "nonlinear"};
  std::set<std::string> named;
  for (int k = 0; k <= static_cast<int>(LadderModel::nonlinear); ++k) {
    named.insert(to_string(static_cast<LadderModel>(k)));
  }
  CHECK(named == rungs);
  CHECK(std::string(to_string(LadderModel::local_pair)) == "local_pair");
}
