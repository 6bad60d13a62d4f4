// The loop's way to the log allocates nothing (docs/live.md "Logs"): LoopLog's lines,
// rate-limited and not, through the run's queue and its thread into the standard-error sink,
// and the journal entry built for the journal sink. Linked with daemon/src/alloc_count.cpp,
// which counts every malloc of the process, the queue's thread's included.
#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include "live/loop_log.hpp"
#include "log/journal_sink.hpp"
#include "log/log_queue.hpp"
#include "log/stderr_sink.hpp"
#include "log_capture.hpp"

extern "C" unsigned long long tcestd_allocations();

namespace dlog = tcestd::daemon::log;
using tcestd::daemon::live::kInfo;
using tcestd::daemon::live::kWarn;
using tcestd::daemon::live::LogKind;
using tcestd::daemon::live::LoopLog;

namespace {

// Holds the queue's thread in a line while `hold` is set, allocating nothing.
class HoldSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::atomic<bool> hold{false};

 protected:
  void sink_it_(const spdlog::details::log_msg&) override {
    while (hold.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void flush_() override {}
};

}  // namespace

TEST_CASE("the allocation counter counts", "[log][alloc]") {
  const unsigned long long before = tcestd_allocations();
  std::string* s = new std::string(100, 'x');
  delete s;
  CHECK(tcestd_allocations() - before >= 1);
}

TEST_CASE("no allocation from the loop's log line to the sink", "[log][alloc]") {
  tcestd::test::capture_log();
  const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  REQUIRE(null_fd >= 0);
  auto hold = std::make_shared<HoldSink>();
  dlog::detail::use_sinks({hold, std::make_shared<dlog::StderrSink>(null_fd)});
  dlog::set_context("/etc/tcestd/can0.yaml", {"can0"});
  std::uint64_t ticks = 0;
  LoopLog loop(&ticks);
  const std::string long_text(700, 'y');
  unsigned long long counted = 0;
  {
    dlog::LoopQueue q;
    // Warm-up: the first line of each path, so that first-use set-up is not counted.
    loop.log(LogKind::kTx, 0, kWarn, "can0", "%s: warm-up", "can0");
    tcestd::daemon::live::log_line(kInfo, "ready: %s", "warm-up");
    q.flush();
    const unsigned long long start = tcestd_allocations();
    constexpr std::int64_t kMs = 1'000'000;
    for (int i = 0; i < 20'000; ++i) {
      ticks = static_cast<std::uint64_t>(i);
      const std::int64_t now = i * kMs * 5;  // 100 s: twenty windows of each kind
      loop.log(LogKind::kTx, now, kWarn, "can0", "%s: transmit queue full: output frame dropped",
               "can0");
      loop.log(LogKind::kBus, now, kWarn, "can0", "%s: bus %s -> %s (error frame class 0x%03X)",
               "can0", "error-active", "error-passive", 0x004u);
      loop.log(LogKind::kTimer, now, kWarn, nullptr, "overrun: %llu tick period(s) missed",
               static_cast<unsigned long long>(i));
      loop.log(LogKind::kRx, now, kWarn, "can0", "%s", long_text.c_str());  // cut, not grown
    }
    // The queue's thread held in a line: the unlimited lines fill the queue and the rest
    // are dropped and counted, then reported.
    hold->hold = true;
    for (int i = 0; i < 200; ++i)
      dlog::detail::write_nowait(dlog::Level::kInfo, "an unlimited line from the loop", nullptr);
    hold->hold = false;
    tcestd::daemon::live::log_line(kInfo, "summary: ticks=%d", 20'000);
    q.flush();
    counted = tcestd_allocations() - start;
    CHECK(q.dropped() > 0);  // the unlimited lines overran the queue: the drop path ran too
  }
  CHECK(counted == 0);
  ::close(null_fd);
  dlog::set_context("", {});
  tcestd::test::capture_log();
}

TEST_CASE("no allocation building a journal entry of a loop line", "[log][alloc]") {
  const dlog::detail::Context ctx = tcestd::test::two_interface_context();
  dlog::JournalEntry e;
  dlog::Fields f;
  f.interface = "can1";
  f.has_ticks = true;
  const std::string text(dlog::LoopQueue::kTextMax, 'z');
  e.build(spdlog::level::warn, text, &f, ctx);
  const unsigned long long start = tcestd_allocations();
  for (std::uint64_t i = 0; i < 10'000; ++i) {
    f.ticks = i;
    e.build(i % 2 ? spdlog::level::warn : spdlog::level::info, text, i % 3 ? &f : nullptr, ctx);
  }
  CHECK(tcestd_allocations() - start == 0);
  CHECK(e.size() == 6);
}
