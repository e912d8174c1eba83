#include "granmod/stats/irreversibility.hpp"

#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "granmod/base/errors.hpp"
#include "granmod/theory/compensated_sum.hpp"

namespace granmod::stats {
namespace {

struct PairHash {
  std::size_t operator()(const std::pair<std::size_t, std::size_t>& key) const {
    return std::hash<std::size_t>()(key.first) * 0x9E3779B97F4A7C15ULL ^ std::hash<std::size_t>()(key.second);
  }
};
using PairKey = std::pair<std::size_t, std::size_t>;
using StateIndex = std::unordered_map<PairKey, const ContactState*, PairHash>;

PairKey key_of(const ContactState& contact) {
  return {std::min(contact.first, contact.second), std::max(contact.first, contact.second)};
}

StateIndex index_state(std::span<const ContactState> state, const char* name) {
  StateIndex index;
  index.reserve(state.size());
  for (const auto& contact : state) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(contact.displacement[k]) || !std::isfinite(contact.force[k])) {
        throw InvalidArgument(std::string("irreversibility: contact (") + std::to_string(contact.first) + ", " +
                              std::to_string(contact.second) + ") in state " + name +
                              " has a non-finite displacement or force");
      }
    }
    if (!index.emplace(key_of(contact), &contact).second) {
      throw InvalidArgument(std::string("irreversibility: contact (") + std::to_string(contact.first) + ", " +
                            std::to_string(contact.second) + ") is listed twice in state " + name);
    }
  }
  return index;
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// forward[i] = |x(F) - x(R)|, backward[i] = |x(B) - x(R)| for the matched contacts.
RatioMeasure ratio_measure(const std::vector<double>& forward, const std::vector<double>& backward,
                           double relative_floor) {
  CompensatedSum total_forward;
  for (double value : forward) total_forward.add(value);
  const double floor = relative_floor * total_forward.value() / static_cast<double>(forward.size());
  RatioMeasure result{0.0, 0.0, 0, 0, floor};
  CompensatedSum ratios, sum_forward, sum_backward;
  for (std::size_t i = 0; i < forward.size(); ++i) {
    if (!(forward[i] > floor) || forward[i] == 0.0) {
      ++result.left_out;
      continue;
    }
    ratios.add(backward[i] / forward[i]);
    sum_forward.add(forward[i]);
    sum_backward.add(backward[i]);
    ++result.used;
  }
  if (result.used > 0) {
    result.mean_ratio = ratios.value() / static_cast<double>(result.used);
    result.ratio_of_sums = sum_backward.value() / sum_forward.value();
  } else {
    result.mean_ratio = result.ratio_of_sums = std::nan("");
  }
  return result;
}

}  // namespace

Irreversibility irreversibility(std::span<const ContactState> reference, std::span<const ContactState> forward,
                                std::span<const ContactState> backward, const IrreversibilityOptions& options) {
  require_finite("irreversibility: relative floor", options.relative_floor);
  if (options.relative_floor < 0.0) {
    throw InvalidArgument("irreversibility: relative floor must be >= 0, got " + format_number(options.relative_floor));
  }
  const StateIndex r = index_state(reference, "R");
  const StateIndex f = index_state(forward, "F");
  const StateIndex b = index_state(backward, "B");

  Irreversibility result{};
  result.reference = reference.size();
  std::vector<double> forward_u, backward_u, forward_f, backward_f;
  std::vector<PairKey> matched;
  for (const auto& contact : reference) {
    const auto in_f = f.find(key_of(contact));
    const auto in_b = b.find(key_of(contact));
    if (in_f == f.end() || in_b == b.end()) {
      ++result.lost;
      continue;
    }
    matched.push_back(key_of(contact));
    forward_u.push_back(distance(in_f->second->displacement, contact.displacement));
    backward_u.push_back(distance(in_b->second->displacement, contact.displacement));
    forward_f.push_back(distance(in_f->second->force, contact.force));
    backward_f.push_back(distance(in_b->second->force, contact.force));
  }
  result.matched = forward_u.size();
  std::unordered_set<PairKey, PairHash> gained;
  for (const auto* state : {&f, &b}) {
    for (const auto& [key, contact] : *state) {
      if (!r.contains(key)) gained.insert(key);
    }
  }
  result.gained = gained.size();
  if (result.matched == 0) {
    throw NoPersistentContact("irreversibility: no contact of R is present in both F and B");
  }
  result.zeta = ratio_measure(forward_u, backward_u, options.relative_floor);
  result.chi = ratio_measure(forward_f, backward_f, options.relative_floor);
  if (options.per_contact) {
    // The same rule as the means: a change at or below the floor gives no ratio.
    const auto ratio = [](double back, double forth, double floor) {
      return forth > floor && forth != 0.0 ? back / forth : std::nan("");
    };
    for (std::size_t i = 0; i < matched.size(); ++i) {
      result.contacts.push_back({matched[i].first, matched[i].second,
                                 ratio(backward_u[i], forward_u[i], result.zeta.floor),
                                 ratio(backward_f[i], forward_f[i], result.chi.floor)});
    }
  }
  return result;
}

}  // namespace granmod::stats
