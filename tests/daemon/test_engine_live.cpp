// The engine as the live loop drives it: frames without ticks, ticks from the timer, the
// tick clock of triggered mode, outages and the BUS frame. No sockets: pure logic, fed from
// the committed golden drive.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/can/candump_log.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/time_base.hpp"

using namespace tcestd;

namespace {

const std::string kSrc = TCESTD_SOURCE_DIR;

config::Config example(bool triggered) {
  config::LoadResult r = config::load_config(kSrc + "/config/examples/example_4wd.yaml");
  REQUIRE(r.ok());
  if (triggered) {
    r.config.tick.triggered = true;
    r.config.tick.trigger_id = 0x0B0;  // WHEEL_SPEEDS
    r.config.tick.trigger_extended = false;
  }
  return r.config;
}

struct Timed {
  std::int64_t t;
  can::Frame f;
};

std::vector<Timed> drive() {
  std::ifstream in(kSrc + "/tests/data/golden/short.log");
  std::vector<Timed> out;
  std::string line;
  can::LogRecord rec;
  while (std::getline(in, line))
    if (can::parse_log_line(line, rec).status == can::LineStatus::kFrame)
      out.push_back({rec.time_ns, rec.frame});
  REQUIRE(out.size() > 5000);
  return out;
}

// Records every tick's encoded frames.
struct Recorder final : daemon::TickSink {
  std::vector<daemon::OutputFrameSet> ticks;
  std::vector<est::Outputs> outs;
  void on_tick(const est::Outputs& o, const daemon::OutputFrameSet& f) override {
    ticks.push_back(f);
    outs.push_back(o);
  }
};

bool same_frames(const Recorder& a, const Recorder& b) {
  if (a.ticks.size() != b.ticks.size()) return false;
  for (std::size_t i = 0; i < a.ticks.size(); ++i)
    for (std::size_t k = 0; k < daemon::kOutputFrameCount; ++k)
      if (a.ticks[i][k].data != b.ticks[i][k].data || a.ticks[i][k].id != b.ticks[i][k].id)
        return false;
  return true;
}

}  // namespace

TEST_CASE("triggered ticks: outputs depend on the order of frames, not on their jitter") {
  const config::Config c = example(true);
  const std::vector<Timed> frames = drive();
  Recorder exact, jittered;
  {
    daemon::Engine e(c, exact);
    for (const Timed& t : frames) e.on_frame(t.f, t.t);
  }
  {
    // As canplayer into vcan delivers them: the same order, every frame shifted by up to
    // +-3 ms (less than half the gap between two triggers), plus a constant offset (another
    // clock).
    std::mt19937 rng(42);
    std::uniform_int_distribution<std::int64_t> d(-3'000'000, 3'000'000);
    daemon::Engine e(c, jittered);
    std::int64_t last = 0;
    for (const Timed& t : frames) {
      std::int64_t m = t.t - 1'765'000'000'000'000'000 + 123'456'789 + d(rng);
      if (m < last) m = last;  // arrival order is kept
      last = m;
      e.on_frame(t.f, m);
    }
  }
  REQUIRE(exact.ticks.size() == 1500);
  CHECK(same_frames(exact, jittered));
  // The tick clock advances exactly one period per trigger.
  CHECK(exact.outs[10].time_ns - exact.outs[9].time_ns == c.tick.period_ns);
  // And something was estimated (the comparison is not between two empty runs).
  std::size_t valid = 0;
  for (const est::Outputs& o : exact.outs)
    valid += (o.valid_bits & est::output_valid::kVehicleSpeed) ? 1 : 0;
  CHECK(valid > 1000);
}

TEST_CASE("triggered ticks: a silence longer than the trigger timeout is measured time") {
  config::Config c = example(true);
  c.tick.trigger_timeout_ns = 100'000'000;
  const std::vector<Timed> frames = drive();
  Recorder r;
  daemon::Engine e(c, r);
  std::size_t i = 0;
  for (; i < frames.size() && r.ticks.size() < 200; ++i) e.on_frame(frames[i].f, frames[i].t);
  const std::int64_t before = r.outs.back().time_ns;
  // Two seconds of nothing, then the drive goes on.
  for (; i < frames.size() && r.ticks.size() < 202; ++i)
    e.on_frame(frames[i].f, frames[i].t + 2'000'000'000);
  const std::int64_t after = r.outs[200].time_ns;
  CHECK(std::llabs(after - before - 2'010'000'000) <= c.tick.period_ns);
  // The wheel speeds are the trigger, so they are fresh; the tire pressure frame (1 Hz,
  // 3 s timeout) is still valid; the accelerometer's 50 ms timeout has passed.
  CHECK((r.outs[200].stale_inputs >> static_cast<int>(est::Role::kWheelSpeedFl) & 1u) == 0);
  CHECK((r.outs[200].stale_inputs >> static_cast<int>(est::Role::kAccelX) & 1u) == 1);
}

TEST_CASE("triggered ticks: the fallback tick runs only while the trigger is silent") {
  config::Config c = example(true);
  c.tick.trigger_timeout_ns = 100'000'000;
  Recorder r;
  daemon::Engine e(c, r);
  const std::vector<Timed> frames = drive();
  CHECK_FALSE(e.trigger_silent(frames[0].t + 10'000'000'000));  // not started: no trigger yet
  for (std::size_t i = 0; i < 400; ++i) e.on_frame(frames[i].f, frames[i].t);
  const std::int64_t last = frames[399].t;
  CHECK_FALSE(e.trigger_silent(last + 50'000'000));
  CHECK(e.trigger_silent(last + 150'000'000));
  const std::size_t n = r.ticks.size();
  e.tick_fallback(last + 150'000'000);
  CHECK(r.ticks.size() == n + 1);
  CHECK(r.outs.back().time_ns - r.outs[n - 1].time_ns == c.tick.period_ns);
}

TEST_CASE("fixed period: frames applied and ticks at the same deadlines equal replay") {
  const config::Config c = example(false);
  const std::vector<Timed> frames = drive();
  Recorder replay, live;
  {
    daemon::Engine e(c, replay);
    for (const Timed& t : frames) e.on_frame(t.f, t.t);
  }
  {
    // The live loop's order: the timer's deadline ticks after the frames received before it.
    daemon::Engine e(c, live);
    const std::int64_t p = c.tick.period_ns;
    std::int64_t next = (frames[0].t + p - 1) / p * p;
    for (const Timed& t : frames) {
      while (next <= t.t) {
        e.tick_at(next);
        next += p;
      }
      e.apply_frame(t.f, t.t);
    }
  }
  REQUIRE(replay.ticks.size() > 1000);
  CHECK(same_frames(replay, live));
}

TEST_CASE("an outage invalidates every input until fresh frames arrive") {
  const config::Config c = example(false);
  const std::vector<Timed> frames = drive();
  Recorder r;
  daemon::Engine e(c, r);
  std::size_t i = 0;
  for (; i < 2000; ++i) e.apply_frame(frames[i].f, frames[i].t);
  const std::int64_t t = frames[i - 1].t;
  e.tick_at(t + 1);
  REQUIRE((r.outs.back().valid_bits & est::output_valid::kVehicleSpeed) != 0);
  e.invalidate_inputs();
  e.tick_at(t + 2);
  // Only the tire radius and the touchpoint stay valid: the radius falls back to the nominal
  // pressure by design, and the touchpoint is held (here its prior, docs/touchpoint.md).
  CHECK(r.outs.back().valid_bits ==
        (est::output_valid::kTireRadius | est::output_valid::kTouchpoint));
  CHECK(r.outs.back().stale_inputs == c.pipeline.configured_inputs);
  for (std::size_t k = 0; k < 20; ++k, ++i) e.apply_frame(frames[i].f, frames[i].t);
  e.tick_at(frames[i - 1].t + 1);
  CHECK((r.outs.back().valid_bits & est::output_valid::kVehicleSpeed) != 0);
}

TEST_CASE("the BUS frame carries the live health, zero in replay") {
  const config::Config c = example(false);
  Recorder r;
  daemon::Engine e(c, r);
  e.tick_at(1'000'000'000);
  const daemon::OutputFrames& of = e.output_frames();
  REQUIRE(r.ticks.size() == 1);
  CHECK(r.ticks[0][4].id == c.outputs.base_id + 4);
  for (const char* s : {"TcBusState", "TcLearnedState", "TcBusEvents", "TcRxDrops", "TcTxDrops",
                        "TcOverruns", "TcLatencyMax", "TcLatencyP99"})
    CHECK(of.decode(r.ticks[0], s) == 0.0);
  daemon::HealthCounters& h = e.health();
  h.bus_state = static_cast<std::uint8_t>(can::BusState::kBusOff);
  h.bus_events = 300;  // saturates at 255
  h.rx_drops = 1234;
  h.tx_drops = 70000;  // saturates at 255
  h.overruns = 7;
  h.latency_max_ns = 9'000'000;  // saturates at 255 steps of 20 µs, 5.1 ms
  h.latency_p99_ns = 80'000;
  e.tick_at(1'010'000'000);
  CHECK(of.decode(r.ticks[1], "TcBusState") == 3.0);
  CHECK(of.decode(r.ticks[1], "TcBusEvents") == 255.0);
  CHECK(of.decode(r.ticks[1], "TcRxDrops") == 1234.0);
  CHECK(of.decode(r.ticks[1], "TcTxDrops") == 255.0);
  CHECK(of.decode(r.ticks[1], "TcOverruns") == 7.0);
  CHECK(of.decode(r.ticks[1], "TcLatencyMax") == 5100.0);
  CHECK(of.decode(r.ticks[1], "TcLatencyP99") == 80.0);
  h.latency_max_ns = 123'000;  // to the nearest 20 µs step
  e.tick_at(1'020'000'000);
  CHECK(of.decode(r.ticks[2], "TcLatencyMax") == 120.0);
  CHECK(of.decode(r.ticks[1], "TcLearnedState") == 0.0);
}

TEST_CASE("frame stamps: a realtime clock step never makes time run backwards or ahead") {
  using daemon::monotonic_stamp;
  constexpr std::int64_t kS = 1'000'000'000;
  // Realtime 1000 s ahead of monotonic (offset -1000 s); wake-up at monotonic 50 s.
  const std::int64_t offset = -1000 * kS, now = 50 * kS, last = 49 * kS;
  // A frame received 2 ms before the wake-up maps to monotonic 49.998 s.
  CHECK(monotonic_stamp(true, 1050 * kS - 2'000'000, offset, last, now) == now - 2'000'000);
  // Realtime stepped back an hour between the kernel's stamp and the wake-up (the offset,
  // monotonic - realtime, read after the step is an hour larger): the stamp would land an
  // hour ahead; it is held at now.
  CHECK(monotonic_stamp(true, 1050 * kS, offset + 3600 * kS, last, now) == now);
  // Stepped forward: the stamp would be an hour old, before the previous frame; held there.
  CHECK(monotonic_stamp(true, 1050 * kS, offset - 3600 * kS, last, now) == last);
  // No timestamp in the control message: the wake-up's own time.
  CHECK(monotonic_stamp(false, 0, offset, last, now) == now);
  // Over a sequence of wake-ups with steps of either sign, stamps never decrease and never
  // pass their wake-up.
  std::int64_t prev = 0, off = offset;
  for (int k = 1; k <= 200; ++k) {
    const std::int64_t wake = k * 10'000'000;
    if (k % 37 == 0) off += (k % 2 ? 1 : -1) * 7200 * kS;                    // a step
    const std::int64_t real = wake - off - 1'000'000 + (k % 5) * 3'000'000;  // jittered stamp
    const std::int64_t t =
        monotonic_stamp(true, real, off - (k % 37 == 0 ? 5 * kS : 0), prev, wake);
    CHECK(t >= prev);
    CHECK(t <= wake);
    prev = t;
  }
}

TEST_CASE("the output encoder writes can::encode's raw value for every output signal") {
  // Random values over each signal's range and beyond, and values on and one ulp either side
  // of every kind of rounding half: the reciprocal shortcut must never change a raw value.
  const config::Config c = example(false);
  const daemon::OutputFrames of(c.outputs);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (const can::DbcMessage& m : of.dbc().messages) {
    for (const can::DbcSignal& s : m.signals) {
      const auto e = daemon::OutputFrames::encoder_of(s.layout);
      const double span = can::raw_max_physical(s.layout) - can::raw_min_physical(s.layout);
      for (int k = 0; k < 20000; ++k) {
        const double base = can::raw_min_physical(s.layout) + (unit(rng) * 0.6 + 0.5) * span;
        const double half =
            (std::round((base - s.layout.offset) / s.layout.factor) + 0.5) * s.layout.factor +
            s.layout.offset;
        for (double v : {base, half, std::nextafter(half, -1e300), std::nextafter(half, 1e300)}) {
          std::uint8_t d[8] = {};
          REQUIRE(can::encode(s.layout, d, 8, v));
          REQUIRE(e.raw(v) == can::extract_raw(s.layout, d));
          ++compared;
        }
      }
    }
  }
  CHECK(compared > 1000000);
}
