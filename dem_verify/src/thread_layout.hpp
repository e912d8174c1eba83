#pragma once
// How T threads share one force evaluation of the engine without changing a bit of its sums
// (dem_verify/README.md, "Determinism"); private to the engine (force_team.hpp). It depends on the pair list only, not
// on the contact law: the engine sizes its force and torque arrays from what lay_out returns.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granmod/dem/pair_list.hpp"

namespace granmod::dem {

// Particle s of a list (particles[s], in index order, thread t's from from[t]) gets the sum of
// the slots sources[source_from[s] .. source_from[s + 1]).
struct ThreadSlotSums {
  std::vector<std::uint32_t> particles, from, sources, source_from;
  void clear(std::size_t threads) {
    particles.clear();
    from.assign(threads + 1, 0);
    sources.clear();
    source_from.assign(1, 0);
  }
};

struct ThreadLayout {
  using SlotSums = ThreadSlotSums;

  /// Lays out pair_share.size() threads over `pairs` of `particles` particles, thread t taking
  /// about pair_share[t] of the pairs. Returns how many force entries (the particles, then the
  /// slots) the contact loops write.
  std::size_t lay_out(const PairList& pairs, std::size_t particles, const std::vector<double>& pair_share);
  /// The owned ranges (owned_from) that lay_out would make for these shares.
  static std::vector<std::uint32_t> owned_ranges(const PairList& pairs, std::size_t particles,
                                                 const std::vector<double>& pair_share);

  // With more than one thread: thread t owns particles [owned_from[t], owned_from[t + 1]) and
  // computes the pairs whose `first` it owns. A particle is shared when some pair computed by
  // another thread touches it. The force and torque arrays hold the n particles, then slots
  // (thread t writes [slot_from[t], slot_from[t + 1])): per shared particle one for the part
  // of the first thread that touches it, and one per other end of a pair at a shared particle.
  // Pair q delivers to target_of_first[q] and target_of_second[q], each a particle or a slot.
  std::vector<std::uint32_t> owned_from, slot_from, target_of_first, target_of_second;
  // Thread t's pairs reach the later threads' particles faces_read[faces_read_from[t] ..
  // faces_read_from[t + 1]) (a slab's two faces on the periodic cell).
  std::vector<std::uint32_t> faces_read, faces_read_from;
  // Shared particles, once the threads before the owner are through their contact loops: every
  // slot. Handed-off ones (shared, and past the owner's longest run of unshared particles), by
  // their owner in its contact loop before it first reaches one: the slots of the threads
  // before, once each has passed handoff_ready_pair (its last pair at a later thread's
  // handed-off particle); thread t first reaches one of its own at handoff_wait_pair[t].
  SlotSums shared, handed_off;
  std::vector<std::uint32_t> handoff_ready_pair, handoff_wait_pair;
  // Thread t's particles [interior_from[t], interior_to[t]) are no thread's shared ones: their
  // forces are complete when t's own contact loop is, and no other thread reads them after it.
  std::vector<std::uint32_t> interior_from, interior_to;

 private:
  // Per particle, what the layout decided: shared, handed off, and its prefix slot.
  struct Marks {
    std::vector<std::uint8_t> shared, handed_off;
    std::vector<std::uint32_t> prefix_slot;
  };
  // lay_out in three passes: each pair's two targets (returns the force entries), each shared
  // and handed-off particle's list of slots, where the hand-offs happen and each interior.
  std::size_t assign_targets(const PairList& pairs, std::size_t n, Marks& marks);
  void list_slot_sums(const PairList& pairs, const Marks& marks);
  void find_handoff_points(const PairList& pairs, const Marks& marks);
};

}  // namespace granmod::dem
