// The queue between the live loop and the log (docs/live.md "Logs"): lines of a fixed size
// in a ring allocated when it starts, written to spdlog by a thread of its own. A line from
// the loop is copied into a free slot and never waits: the slot's copy, an atomic store and
// a wake-up are all the loop pays; formatting it for its sink, the journal's socket (which
// blocks while journald is behind) and standard error are the thread's. A full ring drops
// the loop's line, counted, and the thread then says how many were lost. Lines written
// outside the loop on the same thread wait for a slot instead, so none is lost and every
// line keeps its order.
//
// One producer: the thread that constructs the queue (the one that runs the loop).
// log::write() and the loop's lines go through it while it exists on that thread.
#pragma once

#include <pthread.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <thread>

#include "tcestd/daemon/log.hpp"

namespace tcestd::daemon::log {

class LoopQueue {
 public:
  static constexpr std::size_t kSlots = 64;     ///< a power of two
  static constexpr std::size_t kTextMax = 502;  ///< a longer line is cut here

  /// Allocates the ring, starts the thread and registers the queue (log::write uses it).
  LoopQueue();
  /// Writes what is left, stops the thread, unregisters.
  ~LoopQueue();
  LoopQueue(const LoopQueue&) = delete;
  LoopQueue& operator=(const LoopQueue&) = delete;

  /// True on the producer's thread.
  bool owner() const { return std::this_thread::get_id() == owner_; }

  /// The loop's line: copied into a free slot; false, dropped and counted, when none is free.
  /// Never waits, never allocates.
  bool try_push(Level level, std::string_view text, const Fields* fields, bool plain);
  /// A line from outside the loop: waits for a free slot.
  void push(Level level, std::string_view text, const Fields* fields, bool plain);
  /// Returns when every line pushed so far is written.
  void flush();
  /// Lines try_push dropped so far.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    Level level = Level::kInfo;
    bool plain = false;
    bool has_ticks = false;
    std::uint16_t len = 0;
    std::uint64_t ticks = 0;
    char interface[24] = {};
    char text[kTextMax] = {};
  };

  void fill(Slot& s, Level level, std::string_view text, const Fields* fields, bool plain);
  void publish();
  void writer_main();
  static void* writer_entry(void* self);

  std::unique_ptr<std::array<Slot, kSlots>> slots_;
  std::atomic<std::uint32_t> head_{0};  ///< lines pushed (wrapping)
  std::atomic<std::uint32_t> tail_{0};  ///< lines written (wrapping)
  std::atomic<std::uint32_t> wake_{0};  ///< bumped to wake the thread
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> quit_{false};
  std::thread::id owner_;
  pthread_t thread_{};
  bool started_ = false;
};

}  // namespace tcestd::daemon::log
