// The contact laws run four contacts at a time (dem::Lanes) in the engine: each contact must get
// exactly the bits of the scalar laws, in every branch (new contact, small and large turns of
// the normal, sliding, damping), whichever lane it sits in and whichever version (AVX2 or
// baseline) of the engine's loop the processor runs.
#include <array>
#include <catch2/catch.hpp>
#include <cstring>
#include <random>

#include "granmod/dem/contact_force.hpp"
#include "granmod/dem/engine.hpp"
#include "granmod/dem/state_measures.hpp"
#include "scenes.hpp"

using namespace granmod;
using dem::ContactState;
using dem::lane;
using dem::Lanes;
using dem::Vec3;

using granmod::test::paper_radius;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

/// Four contacts that take every branch of the laws: a fresh contact (no spring), a spring
/// nearly in the tangent plane (small turn), one far out of it (large turn, exact rescale),
/// and one beyond the Coulomb cap (sliding).
std::array<ContactState<double>, dem::lane_count> four_contacts() {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto random_vector = [&](double scale) {
    return Vec3{scale * unit(engine), scale * unit(engine), scale * unit(engine)};
  };
  std::array<ContactState<double>, dem::lane_count> states{};
  for (int k = 0; k < dem::lane_count; ++k) {
    ContactState<double>& s = states[static_cast<std::size_t>(k)];
    s.radius_first = paper_radius * (1.0 + 0.1 * k);
    s.radius_second = paper_radius;
    const Vec3 direction = random_vector(1.0);
    s.branch = ((s.radius_first + s.radius_second) * (1.0 - 1e-4 * (k + 1)) / dem::norm(direction)) * direction;
    s.velocity_first = random_vector(1e-3);
    s.velocity_second = random_vector(1e-3);
    s.angular_velocity_first = random_vector(10.0);
    s.angular_velocity_second = random_vector(10.0);
    s.effective_mass = 1e-8;
    const Vec3 n = (1.0 / dem::norm(s.branch)) * s.branch;
    const Vec3 tangent = dem::cross(n, Vec3{0.3, -0.5, 0.8});
    if (k == 1) s.spring = 1e-4 * tangent + 1e-9 * n;  // u ~ 1e-10
    if (k == 2) s.spring = 1e-4 * tangent + 3e-5 * n;  // u ~ 0.1
    if (k == 3) s.spring = 1.0 * tangent;              // far above mu P
  }
  return states;
}

template <class Model>
void check_lanes_match_scalar(const dem::ContactParameters& contact, const std::array<int, dem::lane_count>& order) {
  const auto pair = theory::identical_spheres(theory::Material::glass());
  const auto states = four_contacts();
  ContactState<Lanes> packed;
  for (int k = 0; k < dem::lane_count; ++k) {
    const ContactState<double>& s = states[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
    for (int c = 0; c < 3; ++c) {
      packed.branch[c].set(k, s.branch[c]);
      packed.velocity_first[c].set(k, s.velocity_first[c]);
      packed.velocity_second[c].set(k, s.velocity_second[c]);
      packed.angular_velocity_first[c].set(k, s.angular_velocity_first[c]);
      packed.angular_velocity_second[c].set(k, s.angular_velocity_second[c]);
      packed.spring[c].set(k, s.spring[c]);
    }
    packed.radius_first.set(k, s.radius_first);
    packed.radius_second.set(k, s.radius_second);
    packed.effective_mass.set(k, s.effective_mass);
  }
  const double dt = 1e-8;
  const auto together = dem::contact_force<Model>(pair, contact, packed, dt);
  bool sliding_seen = false;
  for (int k = 0; k < dem::lane_count; ++k) {
    const auto alone = dem::contact_force<Model>(
        pair, contact, states[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])], dt);
    CHECK(same_bits(lane(together.force, k), alone.force));
    CHECK(same_bits(lane(together.spring, k), alone.spring));
    CHECK(same_bits(lane(together.torque_on_first, k), alone.torque_on_first));
    CHECK(same_bits(lane(together.torque_on_second, k), alone.torque_on_second));
    CHECK(same_bits(together.normal_force[k], alone.normal_force));
    CHECK(same_bits(together.overlap[k], alone.overlap));
    CHECK(alone.overlap > 0.0);
    if (Model::sliding && order[static_cast<std::size_t>(k)] == 3) {
      // The cap holds: |T| = mu P (to rounding).
      sliding_seen = true;
      CHECK(dem::norm(alone.spring) == Approx(contact.friction * alone.normal_force).epsilon(1e-12));
    }
  }
  CHECK(sliding_seen == Model::sliding);
}

}  // namespace

TEST_CASE("four contacts side by side get the scalar laws' bits in every lane", "[dem][lanes]") {
  dem::ContactParameters contact;
  contact.friction = 0.3;
  const std::array<int, dem::lane_count> in_order{0, 1, 2, 3}, reversed{3, 2, 1, 0};
  SECTION("Hertz-Mindlin-Coulomb") {
    check_lanes_match_scalar<dem::HertzMindlinCoulomb>(contact, in_order);
    check_lanes_match_scalar<dem::HertzMindlinCoulomb>(contact, reversed);
  }
  SECTION("no sliding, frictionless") {
    check_lanes_match_scalar<dem::HertzMindlinNoSlip>(contact, in_order);
    check_lanes_match_scalar<dem::FrictionlessHertz>(contact, reversed);
  }
  SECTION("viscous damping") {
    contact.normal_damping_ratio = 0.2;
    contact.tangential_damping_ratio = 0.1;
    check_lanes_match_scalar<dem::HertzMindlinCoulomb>(contact, in_order);
  }
}

TEST_CASE("the engine's contact loop gives every contact the scalar laws' force", "[dem][lanes]") {
  // 32 spheres (too few for spatial reordering: engine index = input index), random velocities
  // and springs; the engine's first force evaluation (dt = 0) against the scalar laws.
  dem::Scene scene = test::jittered_fcc(2, paper_radius, 1.97 * paper_radius, 0.02 * paper_radius, 11);
  scene.contact.friction = 0.4;
  std::mt19937_64 engine(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::size_t i = 0; i < scene.particles.size(); ++i) {
    scene.particles.velocity[i] = {1e-3 * unit(engine), 1e-3 * unit(engine), 1e-3 * unit(engine)};
    scene.particles.angular_velocity[i] = {10 * unit(engine), 10 * unit(engine), 10 * unit(engine)};
  }
  const dem::Engine<dem::HertzMindlinCoulomb> probe(scene, {});
  for (const auto& c : contacts(probe)) {
    // A spring partly out of the tangent plane, some above the cap.
    const double size = (c.first + c.second) % 3 == 0 ? 1.0 : 1e-4;
    scene.history.push_back({c.first, c.second, Vec3{size * unit(engine), size * unit(engine), size * unit(engine)}});
  }
  REQUIRE(scene.history.size() > 40);
  const dem::Engine<dem::HertzMindlinCoulomb> run(scene, {});
  const auto& p = run.particles();
  REQUIRE(p.id[5] == 5);  // not reordered
  const auto pair = theory::identical_spheres(scene.material.elastic);
  std::size_t checked = 0;
  for (const auto& c : contacts(run)) {
    ContactState<double> s{};
    s.branch = c.branch;
    s.radius_first = p.radius[c.first];
    s.radius_second = p.radius[c.second];
    s.velocity_first = p.velocity[c.first];
    s.velocity_second = p.velocity[c.second];
    s.angular_velocity_first = p.angular_velocity[c.first];
    s.angular_velocity_second = p.angular_velocity[c.second];
    for (const auto& h : scene.history) {
      if (h.first == c.first && h.second == c.second) s.spring = h.tangential_force;
    }
    const auto alone = dem::contact_force<dem::HertzMindlinCoulomb>(pair, scene.contact, s, 0.0);
    CHECK(same_bits(c.force, alone.force));
    CHECK(same_bits(c.tangential_force, alone.spring));
    CHECK(same_bits(c.normal_force, alone.normal_force));
    ++checked;
  }
  CHECK(checked == scene.history.size());
}
