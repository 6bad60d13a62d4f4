// The run's log queue (log/log_queue.hpp) and the loop's rate-limited lines
// (live/loop_log.hpp): order, fields, drops when full, and the rate limit.
#include <catch2/catch.hpp>

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "live/loop_log.hpp"
#include "log/log_queue.hpp"
#include "log_capture.hpp"

namespace dlog = tcestd::daemon::log;
using dlog::Level;
using tcestd::daemon::live::LogKind;
using tcestd::daemon::live::LoopLog;

namespace {

// Holds the queue's thread in its first line until opened.
class GateSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  void open() {
    std::lock_guard<std::mutex> lock(m_);
    open_ = true;
    cv_.notify_all();
  }
  void wait_entered() {
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [this] { return entered_; });
  }

 protected:
  void sink_it_(const spdlog::details::log_msg&) override {
    std::unique_lock<std::mutex> lock(m_);
    entered_ = true;
    cv_.notify_all();
    cv_.wait(lock, [this] { return open_; });
  }
  void flush_() override {}

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = false, entered_ = false;
};

}  // namespace

TEST_CASE("the queue writes the run's lines in order, from its own thread", "[log]") {
  auto sink = tcestd::test::capture_log();
  {
    dlog::LoopQueue q;
    REQUIRE(q.owner());
    for (int i = 0; i < 500; ++i) dlog::write(Level::kInfo, "line " + std::to_string(i));
    dlog::located(Level::kError, "cfg.yaml:1:2: as it is");
    // Another thread is not the queue's producer: its lines are written there and then.
    bool other_owns = true;
    std::thread([&] { other_owns = q.owner(); }).join();
    CHECK_FALSE(other_owns);
    q.flush();
    CHECK(sink->lines().size() == 501);
  }
  const auto lines = sink->lines();
  REQUIRE(lines.size() == 501);
  for (int i = 0; i < 500; ++i)
    CHECK(lines[static_cast<std::size_t>(i)].text == "line " + std::to_string(i));
  CHECK(lines[500].text == "cfg.yaml:1:2: as it is");
  CHECK(lines[500].logger.empty());
  CHECK(lines[0].logger == "tcestd");
}

TEST_CASE("a full queue drops the loop's lines, counts them and says so", "[log]") {
  tcestd::test::capture_log();
  auto gate = std::make_shared<GateSink>();
  auto sink = std::make_shared<tcestd::test::CaptureSink>();
  dlog::detail::use_sinks({gate, sink});
  {
    dlog::LoopQueue q;
    REQUIRE(q.try_push(Level::kInfo, "first", nullptr, false));
    gate->wait_entered();  // the thread holds "first": its slot is not free yet
    int taken = 0;
    for (int i = 0; i < 70; ++i) taken += q.try_push(Level::kWarning, "x", nullptr, false) ? 1 : 0;
    CHECK(taken == static_cast<int>(dlog::LoopQueue::kSlots) - 1);
    CHECK(q.dropped() == 70 - (dlog::LoopQueue::kSlots - 1));
    gate->open();
    q.flush();
  }
  const auto lines = sink->lines();
  REQUIRE(lines.size() == dlog::LoopQueue::kSlots + 1);
  CHECK(lines[0].text == "first");
  bool said = false;
  for (const auto& l : lines)
    said |=
        l.text == "(7 log lines lost: the log queue was full)" && l.level == spdlog::level::warn;
  CHECK(said);
  tcestd::test::capture_log();
}

TEST_CASE("a line outside the loop waits for a slot: none is lost", "[log]") {
  tcestd::test::capture_log();
  auto gate = std::make_shared<GateSink>();
  auto sink = std::make_shared<tcestd::test::CaptureSink>();
  dlog::detail::use_sinks({gate, sink});
  {
    dlog::LoopQueue q;
    dlog::write(Level::kInfo, "first");
    gate->wait_entered();
    std::thread opener([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      gate->open();
    });
    for (int i = 0; i < 200; ++i) dlog::write(Level::kInfo, "summary " + std::to_string(i));
    opener.join();
    q.flush();
    CHECK(q.dropped() == 0);
  }
  CHECK(sink->lines().size() == 201);
  tcestd::test::capture_log();
}

TEST_CASE("the loop's lines: ticks, interface, cut at 502 characters", "[log]") {
  auto sink = tcestd::test::capture_log();
  std::uint64_t ticks = 41;
  LoopLog loop(&ticks);
  {
    dlog::LoopQueue q;
    loop.log(LogKind::kTx, 0, tcestd::daemon::live::kWarn, "can1",
             "%s: transmit queue full: output frame dropped", "can1");
    ticks = 42;
    loop.log(LogKind::kTimer, 0, tcestd::daemon::live::kWarn, nullptr,
             "overrun: %llu tick period(s) missed", 3ull);
    loop.log(LogKind::kRx, 0, tcestd::daemon::live::kWarn, "can0", "%s",
             std::string(900, 'x').c_str());
    tcestd::daemon::live::log_line(tcestd::daemon::live::kInfo, "ready: %s", "cfg.yaml");
  }
  const auto lines = sink->lines();
  REQUIRE(lines.size() == 4);
  CHECK(lines[0].text == "can1: transmit queue full: output frame dropped");
  CHECK(lines[0].interface == "can1");
  CHECK(lines[0].has_ticks);
  CHECK(lines[0].ticks == 41);
  CHECK(lines[1].interface.empty());
  CHECK(lines[1].ticks == 42);
  CHECK(lines[2].text == std::string(502, 'x'));
  CHECK(lines[3].text == "ready: cfg.yaml");
  CHECK_FALSE(lines[3].has_ticks);
}

TEST_CASE("the loop's lines are rate-limited per kind, and the next window says how many",
          "[log]") {
  auto sink = tcestd::test::capture_log();
  LoopLog loop;
  constexpr std::int64_t kSec = 1'000'000'000;
  for (int i = 0; i < 50; ++i)
    loop.log(LogKind::kBus, i * kSec / 10, tcestd::daemon::live::kWarn, "can0", "bus %d", i);
  loop.log(LogKind::kLink, 0, tcestd::daemon::live::kInfo, "can0", "link is its own kind");
  loop.log(LogKind::kBus, 11 * kSec, tcestd::daemon::live::kWarn, "can0", "bus later");
  // A level below the logger's costs no line of the budget.
  dlog::set_level(Level::kWarning, dlog::LevelSource::kCommandLine);
  for (int i = 0; i < 10; ++i)
    loop.log(LogKind::kTx, 0, tcestd::daemon::live::kInfo, "can0", "filtered %d", i);
  dlog::detail::reset_level();
  loop.log(LogKind::kTx, 0, tcestd::daemon::live::kInfo, "can0", "tx after the filtered");
  const auto lines = sink->lines();
  REQUIRE(lines.size() == 9);
  CHECK(lines[4].text == "bus 4");
  CHECK(lines[5].text == "link is its own kind");
  CHECK(lines[6].text == "(45 more bus lines suppressed)");
  CHECK(lines[7].text == "bus later");
  CHECK(lines[8].text == "tx after the filtered");
}
