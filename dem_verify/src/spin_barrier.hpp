#pragma once
// Waiting for a team that has a core per thread, by spinning: a barrier on one shared counter,
// so the last to arrive releases the others with one store, and per-thread progress counters,
// so a thread can wait for the few threads whose results it needs rather than for the whole
// team. OpenMP's barrier (libgomp) wakes its waiters with a futex system call every time,
// which on this project's virtual machines costs microseconds a barrier. Past a spin limit a
// waiter yields its core; a team with more threads than the machine has cores yields at once,
// since the thread it waits for may need that core.
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace granmod::dem {

namespace detail {

inline constexpr std::uint32_t spin_limit = 1u << 14;  // ~100 us of PAUSE on x86-64

inline std::uint32_t spin_limit_for(unsigned threads, unsigned cores) { return threads <= cores ? spin_limit : 0; }

template <class Done>
void spin_until(Done done, std::uint32_t limit) {
  for (std::uint32_t spins = 0; !done(); ++spins) {
    if (spins < limit) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

}  // namespace detail

class SpinBarrier {
 public:
  SpinBarrier(unsigned threads, unsigned cores)
      : threads_(threads), spin_limit_(detail::spin_limit_for(threads, cores)) {}
  SpinBarrier(const SpinBarrier&) = delete;
  SpinBarrier& operator=(const SpinBarrier&) = delete;

  /// Returns once all `threads` have called it; every write before it is visible after it.
  void arrive_and_wait() {
    const std::uint32_t generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads_) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(generation + 1, std::memory_order_release);
      return;
    }
    detail::spin_until([&] { return generation_.load(std::memory_order_acquire) != generation; }, spin_limit_);
  }

 private:
  const unsigned threads_;
  const std::uint32_t spin_limit_;
  alignas(64) std::atomic<std::uint32_t> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
};

/// One counter per thread of how many times it got through some phase, a cache line each.
class ProgressCounters {
 public:
  ProgressCounters(unsigned threads, unsigned cores)
      : counters_(std::make_unique<Counter[]>(threads)), spin_limit_(detail::spin_limit_for(threads, cores)) {}

  /// Thread `thread` has been through the phase `count` times; its writes before are visible
  /// to whoever waits for that count.
  void publish(unsigned thread, std::uint64_t count) {
    counters_[thread].value.store(count, std::memory_order_release);
  }
  /// Returns once `thread` has published at least `count`.
  void wait_for(unsigned thread, std::uint64_t count) const {
    const auto& counter = counters_[thread].value;
    detail::spin_until([&] { return counter.load(std::memory_order_acquire) >= count; }, spin_limit_);
  }

 private:
  struct alignas(64) Counter {
    std::atomic<std::uint64_t> value{0};
  };
  std::unique_ptr<Counter[]> counters_;
  const std::uint32_t spin_limit_;
};

}  // namespace granmod::dem
