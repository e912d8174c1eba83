#pragma once
// A barrier for a team that has a core per thread: the threads wait by spinning on one shared
// counter, so the last to arrive releases the others with one store. OpenMP's barrier (libgomp)
// wakes its waiters with a futex system call every time, which on this project's virtual
// machines costs microseconds a barrier. Past a spin limit a waiter yields its core; a team
// with more threads than the machine has cores yields at once, since the thread it waits for
// may need that core.
#include <atomic>
#include <cstdint>
#include <thread>

namespace granmod::dem {

class SpinBarrier {
 public:
  SpinBarrier(unsigned threads, unsigned cores)
      : threads_(threads), spin_limit_(threads <= cores ? spin_limit : 0) {}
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
    for (std::uint32_t spins = 0; generation_.load(std::memory_order_acquire) == generation; ++spins) {
      if (spins < spin_limit_) {
        pause();
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static constexpr std::uint32_t spin_limit = 1u << 14;  // ~100 us of PAUSE on x86-64
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  const unsigned threads_;
  const std::uint32_t spin_limit_;
  alignas(64) std::atomic<std::uint32_t> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
};

}  // namespace granmod::dem
