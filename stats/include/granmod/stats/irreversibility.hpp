#pragma once
// Irreversibility of a forward-backward strain cycle R -> F -> B (SPEC 5; the paper's zeta and
// chi): zeta = < |u(B) - u(R)| / |u(F) - u(R)| >, chi the same with the contact forces.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "granmod/base/errors.hpp"

namespace granmod::stats {

/// One contact in one state. `displacement` is the relative displacement of the two surfaces
/// at the contact point (normal and tangential, rotations included), measured from any fixed
/// origin shared by the three states; `force` the contact force vector.
struct ContactState {
  std::size_t first;
  std::size_t second;
  std::array<double, 3> displacement;  // m
  std::array<double, 3> force;         // N
};

struct IrreversibilityOptions {
  /// A contact whose forward change |x(F) - x(R)| is below relative_floor times the mean forward
  /// change is left out of that measure (and counted): its ratio would be noise over nothing.
  double relative_floor = 1e-3;
  /// Also each matched contact's own ratios (Irreversibility::contacts), for measures that
  /// need them at the contacts (the soft modes' amplitude there: docs/modes.md).
  bool per_contact = false;
};

/// One matched contact's ratios, |x(B) - x(R)| / |x(F) - x(R)| for the displacement (zeta) and
/// the force (chi); NaN where its forward change is below that measure's floor.
struct ContactRatio {
  std::size_t first;  // as the states name the particles, first < second
  std::size_t second;
  double zeta;
  double chi;
};

struct RatioMeasure {
  double mean_ratio;     // < |x(B) - x(R)| / |x(F) - x(R)| > over the contacts used
  double ratio_of_sums;  // sum |x(B) - x(R)| / sum |x(F) - x(R)| over the same contacts
  std::size_t used;
  std::size_t left_out;  // forward change below the floor
  double floor;          // the absolute floor applied (m or N)
};

struct Irreversibility {
  RatioMeasure zeta;                   // displacements
  RatioMeasure chi;                    // forces
  std::size_t reference;               // contacts in R
  std::size_t matched;                 // contacts of R present in F and in B
  std::size_t lost;                    // contacts of R missing from F or from B
  std::size_t gained;                  // distinct contacts of F or B that R does not have
  std::vector<ContactRatio> contacts;  // with IrreversibilityOptions::per_contact, R's order
};

/// No contact of R is in both F and B: the increment changed the whole network (too large a strain).
class NoPersistentContact : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// Contacts are matched by their unordered particle pair. Throws granmod::InvalidArgument for
/// a pair listed twice in one state, a non-finite vector or a floor < 0, and NoPersistentContact
/// when no contact is matched.
Irreversibility irreversibility(std::span<const ContactState> reference, std::span<const ContactState> forward,
                                std::span<const ContactState> backward, const IrreversibilityOptions& options = {});

}  // namespace granmod::stats
