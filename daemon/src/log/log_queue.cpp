#include "log_queue.hpp"

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "logger.hpp"

namespace tcestd::daemon::log {
namespace {

// The thread formats nothing deep: spdlog's call, the sink's writev or sd_journal_sendv.
// A small stack keeps what live.lock_memory locks small.
constexpr std::size_t kStackBytes = 256 * 1024;

}  // namespace

LoopQueue::LoopQueue()
    : slots_(std::make_unique<std::array<Slot, kSlots>>()), owner_(std::this_thread::get_id()) {
  // Every signal blocked in the thread: SIGTERM, SIGINT and SIGHUP are the loop's, read
  // through its signalfd, and must not be delivered here.
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, kStackBytes);
  started_ = pthread_create(&thread_, &attr, &LoopQueue::writer_entry, this) == 0;
  pthread_attr_destroy(&attr);
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  // Without its thread the queue is not used: lines are written as they come.
  if (started_) detail::set_queue(this);
}

LoopQueue::~LoopQueue() {
  if (!started_) return;
  detail::set_queue(nullptr);
  quit_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
  pthread_join(thread_, nullptr);
}

void LoopQueue::fill(Slot& s, Level level, std::string_view text, const Fields* fields,
                     bool plain) {
  s.level = level;
  s.plain = plain;
  s.len = static_cast<std::uint16_t>(std::min(text.size(), kTextMax));
  std::memcpy(s.text, text.data(), s.len);
  s.has_ticks = fields && fields->has_ticks;
  s.ticks = s.has_ticks ? fields->ticks : 0;
  s.interface[0] = '\0';
  if (fields && fields->interface) {
    std::strncpy(s.interface, fields->interface, sizeof s.interface - 1);
    s.interface[sizeof s.interface - 1] = '\0';
  }
}

void LoopQueue::publish() {
  head_.fetch_add(1, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

bool LoopQueue::try_push(Level level, std::string_view text, const Fields* fields, bool plain) {
  const std::uint32_t h = head_.load(std::memory_order_relaxed);
  if (h - tail_.load(std::memory_order_acquire) >= kSlots) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    // The writer may have drained the ring and gone to sleep since the count was read: wake
    // it, so that the lost lines are reported without waiting for the next line.
    wake_.fetch_add(1, std::memory_order_release);
    wake_.notify_one();
    return false;
  }
  fill((*slots_)[h % kSlots], level, text, fields, plain);
  publish();
  return true;
}

void LoopQueue::push(Level level, std::string_view text, const Fields* fields, bool plain) {
  const std::uint32_t h = head_.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint32_t t = tail_.load(std::memory_order_acquire);
    if (h - t < kSlots) break;
    tail_.wait(t, std::memory_order_acquire);
  }
  fill((*slots_)[h % kSlots], level, text, fields, plain);
  publish();
}

void LoopQueue::flush() {
  const std::uint32_t h = head_.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint32_t t = tail_.load(std::memory_order_acquire);
    if (t == h || !started_) return;
    tail_.wait(t, std::memory_order_acquire);
  }
}

void* LoopQueue::writer_entry(void* self) {
  static_cast<LoopQueue*>(self)->writer_main();
  return nullptr;
}

void LoopQueue::writer_main() {
  std::uint32_t tail = tail_.load(std::memory_order_relaxed);
  std::uint64_t reported = 0;
  for (;;) {
    const std::uint32_t w = wake_.load(std::memory_order_acquire);
    if (const std::uint64_t d = dropped_.load(std::memory_order_relaxed); d != reported) {
      char line[96];
      const int n =
          std::snprintf(line, sizeof line, "(%llu log lines lost: the log queue was full)",
                        static_cast<unsigned long long>(d - reported));
      reported = d;
      if (n > 0)
        detail::emit(Level::kWarning, std::string_view(line, static_cast<std::size_t>(n)), nullptr,
                     false);
    }
    if (head_.load(std::memory_order_acquire) == tail) {
      if (quit_.load(std::memory_order_acquire) && head_.load(std::memory_order_acquire) == tail)
        return;
      wake_.wait(w, std::memory_order_acquire);
      continue;
    }
    const Slot& s = (*slots_)[tail % kSlots];
    Fields f;
    f.interface = s.interface[0] != '\0' ? s.interface : nullptr;
    f.has_ticks = s.has_ticks;
    f.ticks = s.ticks;
    detail::emit(s.level, std::string_view(s.text, s.len), &f, s.plain);
    tail_.store(++tail, std::memory_order_release);
    tail_.notify_all();
  }
}

}  // namespace tcestd::daemon::log
