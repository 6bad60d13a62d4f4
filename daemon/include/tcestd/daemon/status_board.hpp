// The hand-over of the status snapshot from the loop to the status server: a triple buffer.
// The writer (the loop) fills the slot it owns and swaps it with the middle one in one atomic
// exchange; the reader (the server thread) swaps the middle one with its own when it is
// fresher. Neither side ever waits for the other, takes a lock or sees a slot being written:
// a reader that is stalled, slow or gone costs the writer nothing.
#pragma once

#include <atomic>
#include <cstdint>

#include "tcestd/daemon/status_snapshot.hpp"

namespace tcestd::daemon {

class StatusBoard {
 public:
  /// The writer's side: `s` becomes the latest snapshot. One writer thread at a time.
  void publish(const StatusSnapshot& s) {
    slots_[back_] = s;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndex;
  }

  /// The reader's side: the latest snapshot into `out`; false while none was ever published.
  /// One reader thread at a time.
  bool read(StatusSnapshot& out) {
    if (middle_.load(std::memory_order_acquire) & kFresh) {
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = old & kIndex;
      any_ = true;
    }
    if (!any_) return false;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kIndex = 3;
  static constexpr std::uint8_t kFresh = 4;

  StatusSnapshot slots_[3];
  std::uint8_t back_ = 0;                ///< the writer's
  std::atomic<std::uint8_t> middle_{1};  ///< index, and kFresh when not read yet
  std::uint8_t front_ = 2;               ///< the reader's
  bool any_ = false;                     ///< the reader's: a snapshot was published
};

}  // namespace tcestd::daemon
