#include "granmod/stats/coordination.hpp"

#include <cmath>
#include <string>

#include "granmod/base/errors.hpp"

namespace granmod::stats {
namespace {

ContactNumberDistribution distribution(const std::vector<std::size_t>& degree, const std::vector<bool>& excluded) {
  ContactNumberDistribution result{{}, 0.0, 0.0};
  std::size_t counted = 0;
  for (std::size_t i = 0; i < degree.size(); ++i) {
    if (excluded[i]) continue;
    if (degree[i] >= result.probability.size()) result.probability.resize(degree[i] + 1, 0.0);
    result.probability[degree[i]] += 1.0;
    ++counted;
  }
  if (counted == 0) return result;
  for (double& p : result.probability) p /= static_cast<double>(counted);
  for (std::size_t z = 0; z < result.probability.size(); ++z) {
    result.mean += static_cast<double>(z) * result.probability[z];
  }
  for (std::size_t z = 0; z < result.probability.size(); ++z) {
    const double deviation = static_cast<double>(z) - result.mean;
    result.rms_deviation += deviation * deviation * result.probability[z];
  }
  result.rms_deviation = std::sqrt(result.rms_deviation);
  return result;
}

// A contact between two distinct particles of the count, with a force that is a number.
void require_valid_contact(const ContactPair& contact, std::size_t c, std::size_t particle_count) {
  if (contact.first >= particle_count || contact.second >= particle_count) {
    throw InvalidArgument("coordination: contact " + std::to_string(c) + " names particle " +
                          std::to_string(std::max(contact.first, contact.second)) + ", outside [0, " +
                          std::to_string(particle_count - 1) + "]");
  }
  if (contact.first == contact.second) {
    throw InvalidArgument("coordination: contact " + std::to_string(c) + " joins particle " +
                          std::to_string(contact.first) + " to itself");
  }
  if (std::isnan(contact.normal_force)) {
    throw InvalidArgument("coordination: contact " + std::to_string(c) + " has a NaN force");
  }
}

}  // namespace

CoordinationStats coordination(std::size_t particle_count, std::span<const ContactPair> contacts,
                               const CoordinationOptions& options) {
  if (particle_count == 0) throw InvalidArgument("coordination: no particles");
  require_finite("coordination: force threshold", options.force_threshold);
  const std::size_t min_contacts = options.friction == ContactFriction::frictional ? 2 : 4;

  // Force-carrying neighbour lists (CSR).
  std::vector<std::size_t> degree(particle_count, 0);
  std::size_t carrying = 0;
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const auto& contact = contacts[c];
    require_valid_contact(contact, c, particle_count);
    if (contact.normal_force > options.force_threshold) {
      ++degree[contact.first];
      ++degree[contact.second];
      ++carrying;
    }
  }
  std::vector<std::size_t> offset(particle_count + 1, 0);
  for (std::size_t i = 0; i < particle_count; ++i) offset[i + 1] = offset[i] + degree[i];
  std::vector<std::size_t> neighbours(offset.back());
  std::vector<std::size_t> fill(offset.begin(), offset.end() - 1);
  for (const auto& contact : contacts) {
    if (contact.normal_force > options.force_threshold) {
      neighbours[fill[contact.first]++] = contact.second;
      neighbours[fill[contact.second]++] = contact.first;
    }
  }

  // Iterative removal: taking a rattler out can leave its neighbours below the limit.
  std::vector<std::size_t> remaining = degree;
  std::vector<bool> rattler(particle_count, false);
  std::vector<std::size_t> queue;
  for (std::size_t i = 0; i < particle_count; ++i) {
    if (remaining[i] < min_contacts) {
      rattler[i] = true;
      queue.push_back(i);
    }
  }
  while (!queue.empty()) {
    const std::size_t i = queue.back();
    queue.pop_back();
    for (std::size_t k = offset[i]; k < offset[i + 1]; ++k) {
      const std::size_t j = neighbours[k];
      if (rattler[j]) continue;
      if (--remaining[j] < min_contacts) {
        rattler[j] = true;
        queue.push_back(j);
      }
    }
  }
  std::size_t backbone_contacts = 0;
  for (const auto& contact : contacts) {
    if (contact.normal_force > options.force_threshold && !rattler[contact.first] && !rattler[contact.second]) {
      ++backbone_contacts;
    }
  }
  std::size_t rattlers = 0;
  for (bool r : rattler) rattlers += r ? 1 : 0;

  CoordinationStats stats{};
  stats.particles = particle_count;
  stats.force_carrying_contacts = carrying;
  stats.z = 2.0 * static_cast<double>(carrying) / static_cast<double>(particle_count);
  stats.rattlers = rattlers;
  stats.rattler_fraction = static_cast<double>(rattlers) / static_cast<double>(particle_count);
  stats.z_star = rattlers == particle_count
                     ? 0.0
                     : 2.0 * static_cast<double>(backbone_contacts) / static_cast<double>(particle_count - rattlers);
  stats.min_contacts = min_contacts;
  stats.all_particles = distribution(degree, std::vector<bool>(particle_count, false));
  stats.without_rattlers = distribution(remaining, rattler);
  stats.is_rattler = std::move(rattler);
  return stats;
}

}  // namespace granmod::stats
