#include "thread_layout.hpp"

#include <algorithm>
#include <tuple>
#include <utility>

namespace granmod::dem {

// Thread t owns a contiguous range of particles holding about 1/T of the pairs as `first`,
// and computes those pairs. Pairs are sorted by `first` and first < second, so a pair's
// `second` belongs to the same thread or a later one; it is shared when it belongs to a later one.
namespace {

// The longest run [from, to) of particles in [begin, end) that all satisfy `member` (the first
// of equal length; an empty run at `begin` when none does).
template <class Member>
std::pair<std::uint32_t, std::uint32_t> longest_run(std::uint32_t begin, std::uint32_t end, Member member) {
  std::pair<std::uint32_t, std::uint32_t> longest{begin, begin};
  std::uint32_t run_from = begin;
  for (std::uint32_t i = begin; i <= end; ++i) {
    if (i < end && member(i)) continue;
    if (i - run_from > longest.second - longest.first) longest = {run_from, i};
    run_from = i + 1;
  }
  return longest;
}

}  // namespace

std::size_t ThreadLayout::lay_out(const PairList& pairs, std::size_t n, const std::vector<double>& pair_share) {
  const std::size_t threads = pair_share.size();
  owned_from = owned_ranges(pairs, n, pair_share);
  slot_from.assign(threads + 1, static_cast<std::uint32_t>(n));
  shared.clear(threads);
  handed_off.clear(threads);
  if (threads == 1) {  // no slots: the contact loop delivers to pairs.first and pairs.second
    target_of_first.clear();
    target_of_second.clear();
    return n;
  }
  Marks marks{std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0), std::vector<std::uint32_t>(n, 0)};
  const std::size_t entries = assign_targets(pairs, n, marks);
  list_slot_sums(pairs, marks);
  find_handoff_points(pairs, marks);
  return entries;
}

std::size_t ThreadLayout::assign_targets(const PairList& pairs, std::size_t n, Marks& marks) {
  const std::size_t m = pairs.size();
  const std::size_t threads = owned_from.size() - 1;
  const auto& offset = pairs.first_offset;
  // Slots after the n particles, so the contact loop delivers each end of a pair to one index
  // with no test. A shared particle's contributions as `second` come in canonical order thread
  // by thread (pairs are sorted by `first`), so those of the first thread to touch it are a
  // prefix of its sum: that thread adds them up in one slot as they come, the same additions in
  // the same order. Every other end at a shared particle gets a slot of its own. Thread t's
  // slots start on a fresh cache line (8 Vec3 = 3 lines), so no line has two writers; its
  // prefix slots come first, in particle order, so their owners read them front to back.
  target_of_first.resize(m);
  target_of_second.resize(m);
  constexpr std::uint32_t slots_per_line_group = 8;
  // A particle is shared once a thread before its owner reaches it (later threads' pairs never
  // reach back), so thread t's first pass marks the particles whose prefix it sums, and every
  // mark thread t's second pass reads is already made.
  std::vector<std::uint8_t>& is_shared = marks.shared;
  std::vector<std::uint8_t>& is_handed_off = marks.handed_off;
  std::vector<std::uint32_t>& prefix_slot = marks.prefix_slot;
  std::vector<std::uint32_t> prefix_particles;
  // The same pass lists the later threads' particles each thread's pairs reach, in index order
  // (see contact_loop); read_by is the latest thread that listed a particle.
  std::vector<std::uint32_t> read_by(n, static_cast<std::uint32_t>(threads));
  faces_read.clear();
  faces_read_from.assign(1, 0);
  std::uint32_t next_slot = static_cast<std::uint32_t>(n);
  for (std::size_t t = 0; t < threads; ++t) {
    next_slot = (next_slot + slots_per_line_group - 1) / slots_per_line_group * slots_per_line_group;
    slot_from[t] = next_slot;
    const std::uint32_t pairs_from = offset[owned_from[t]], pairs_to = offset[owned_from[t + 1]];
    // Thread t's shared particles past its longest run of unshared ones are handed off (on a
    // slab, the face at the periodic wrap, which thread 0 computes at the start of its loop
    // and thread t reaches last): see contact_loop. Their marks are all made by now.
    const auto unshared = longest_run(owned_from[t], owned_from[t + 1], [&](std::uint32_t i) { return !is_shared[i]; });
    for (std::uint32_t i = unshared.second; i < owned_from[t + 1]; ++i) is_handed_off[i] = is_shared[i];
    prefix_particles.clear();
    const auto faces_from = static_cast<std::uint32_t>(faces_read.size());
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t j = pairs.second[q];
      if (j < owned_from[t + 1]) continue;
      if (!is_shared[j]) {
        is_shared[j] = 1;
        prefix_particles.push_back(j);
      }
      if (read_by[j] != t) {
        read_by[j] = static_cast<std::uint32_t>(t);
        faces_read.push_back(j);
      }
    }
    std::sort(prefix_particles.begin(), prefix_particles.end());
    std::sort(faces_read.begin() + faces_from, faces_read.end());
    faces_read_from.push_back(static_cast<std::uint32_t>(faces_read.size()));
    for (std::uint32_t j : prefix_particles) prefix_slot[j] = next_slot++;
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t i = pairs.first[q], j = pairs.second[q];
      target_of_first[q] = is_shared[i] && !is_handed_off[i] ? next_slot++ : i;
      if (!is_shared[j] || is_handed_off[j]) {  // handed off: t owns it
        target_of_second[q] = j;
      } else if (prefix_slot[j] >= slot_from[t]) {  // t laid it out: t's part is the prefix
        target_of_second[q] = prefix_slot[j];
      } else {
        target_of_second[q] = next_slot++;
      }
    }
  }
  slot_from[threads] = next_slot;
  return next_slot;
}

void ThreadLayout::list_slot_sums(const PairList& pairs, const Marks& marks) {
  const std::size_t m = pairs.size();
  const std::size_t threads = owned_from.size() - 1;
  const auto& offset = pairs.first_offset;
  const std::vector<std::uint8_t>& is_shared = marks.shared;
  const std::vector<std::uint8_t>& is_handed_off = marks.handed_off;
  const std::vector<std::uint32_t>& prefix_slot = marks.prefix_slot;
  // What each shared particle sums, in the canonical order: as `second` in pair order (its
  // prefix slot once), then as `first` in pair order.
  std::vector<std::uint32_t> pair_at(m);  // the pairs in `second` order
  for (std::uint32_t q = 0; q < m; ++q) pair_at[pairs.second_slot[q]] = q;
  for (std::size_t t = 0; t < threads; ++t) {
    shared.from[t] = static_cast<std::uint32_t>(shared.particles.size());
    handed_off.from[t] = static_cast<std::uint32_t>(handed_off.particles.size());
    for (std::uint32_t i = owned_from[t]; i < owned_from[t + 1]; ++i) {
      if (is_handed_off[i]) {  // what the threads before t deliver: the first pairs in `second` order
        handed_off.particles.push_back(i);
        handed_off.sources.push_back(prefix_slot[i]);
        for (std::uint32_t k = pairs.second_offset[i]; k < pairs.second_offset[i + 1]; ++k) {
          const std::uint32_t q = pair_at[k];
          if (pairs.first[q] >= owned_from[t]) break;
          if (target_of_second[q] != prefix_slot[i]) handed_off.sources.push_back(target_of_second[q]);
        }
        handed_off.source_from.push_back(static_cast<std::uint32_t>(handed_off.sources.size()));
        continue;
      }
      if (!is_shared[i]) continue;
      shared.particles.push_back(i);
      shared.sources.push_back(prefix_slot[i]);
      for (std::uint32_t k = pairs.second_offset[i]; k < pairs.second_offset[i + 1]; ++k) {
        const std::uint32_t slot = target_of_second[pair_at[k]];
        if (slot != prefix_slot[i]) shared.sources.push_back(slot);
      }
      for (std::uint32_t q = offset[i]; q < offset[i + 1]; ++q) shared.sources.push_back(target_of_first[q]);
      shared.source_from.push_back(static_cast<std::uint32_t>(shared.sources.size()));
    }
  }
  shared.from[threads] = static_cast<std::uint32_t>(shared.particles.size());
  handed_off.from[threads] = static_cast<std::uint32_t>(handed_off.particles.size());
}

void ThreadLayout::find_handoff_points(const PairList& pairs, const Marks& marks) {
  const std::size_t threads = owned_from.size() - 1;
  const auto& offset = pairs.first_offset;
  const std::vector<std::uint8_t>& is_shared = marks.shared;
  const std::vector<std::uint8_t>& is_handed_off = marks.handed_off;
  // Where each thread's loop is through the pairs that deliver to later threads' handed-off
  // particles, and where it first reaches one of its own.
  handoff_ready_pair.resize(threads);
  handoff_wait_pair.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    const std::uint32_t pairs_from = offset[owned_from[t]], pairs_to = offset[owned_from[t + 1]];
    handoff_ready_pair[t] = pairs_from;
    handoff_wait_pair[t] = pairs_to;
    for (std::uint32_t q = pairs_from; q < pairs_to; ++q) {
      const std::uint32_t i = pairs.first[q], j = pairs.second[q];
      const bool later_thread = j >= owned_from[t + 1];
      if (is_handed_off[j] && later_thread) handoff_ready_pair[t] = q + 1;
      if (is_handed_off[i] || (is_handed_off[j] && !later_thread))
        handoff_wait_pair[t] = std::min(handoff_wait_pair[t], q);
    }
  }
  // Each thread's interior: the longest run of its particles that wait for no shared sum.
  interior_from.resize(threads);
  interior_to.resize(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    std::tie(interior_from[t], interior_to[t]) = longest_run(
        owned_from[t], owned_from[t + 1], [&](std::uint32_t i) { return !is_shared[i] || is_handed_off[i]; });
  }
}

std::vector<std::uint32_t> ThreadLayout::owned_ranges(const PairList& pairs, std::size_t n,
                                                      const std::vector<double>& pair_share) {
  const std::size_t m = pairs.size();
  const std::size_t threads = pair_share.size();
  const auto& offset = pairs.first_offset;
  std::vector<std::uint32_t> from(threads + 1, static_cast<std::uint32_t>(n));
  from[0] = 0;
  double cumulative_share = 0.0;
  for (std::size_t t = 1; t < threads; ++t) {
    cumulative_share += pair_share[t - 1];
    const auto target = static_cast<std::size_t>(static_cast<double>(m) * cumulative_share);
    from[t] = static_cast<std::uint32_t>(std::lower_bound(offset.begin(), offset.end(), target) - offset.begin());
    from[t] = std::clamp(from[t], from[t - 1], static_cast<std::uint32_t>(n));
  }
  return from;
}

}  // namespace granmod::dem
