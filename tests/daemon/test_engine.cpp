// The deterministic core: input table validity, tick timing, and the output frames.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/input_table.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/output_schedule.hpp"

using namespace tcestd;
using est::Role;

namespace {

config::Config example() {
  auto res = config::load_config(TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml");
  REQUIRE(res.ok());
  return res.config;
}

// A frame carrying `value` (physical, in the signal's own unit) for one role.
can::Frame frame_for(const config::Config& c, Role r, double value) {
  const auto& src = c.role(r).source;
  can::Frame f;
  f.id = src.id;
  f.extended = src.extended;
  f.len = src.frame_len;
  REQUIRE(can::encode(src.layout, f.data.data(), f.len, value));
  return f;
}

struct Recorder final : daemon::TickSink {
  std::vector<est::Outputs> ticks;
  std::vector<daemon::OutputFrameSet> frames;
  void on_tick(const est::Outputs& o, const daemon::OutputFrameSet& f) override {
    ticks.push_back(o);
    frames.push_back(f);
  }
};

constexpr std::int64_t kMs = 1'000'000;

}  // namespace

TEST_CASE("input table converts to SI and times values out", "[input_table]") {
  const config::Config c = example();
  daemon::InputTable table(c);
  est::Snapshot s;
  // Tire pressure in kPa on the bus, Pa inside.
  REQUIRE(table.apply(frame_for(c, Role::kTirePressureFront, 250.0), 0));
  table.snapshot(1 * kMs, s);
  REQUIRE(s[Role::kTirePressureFront].valid);
  REQUIRE(s[Role::kTirePressureFront].value == Approx(250e3));
  // Timeout 3000 ms: valid at the limit, invalid just after.
  table.snapshot(3000 * kMs, s);
  REQUIRE(s[Role::kTirePressureFront].valid);
  table.snapshot(3000 * kMs + 1, s);
  REQUIRE_FALSE(s[Role::kTirePressureFront].valid);
  // Never received: invalid.
  REQUIRE_FALSE(s[Role::kWheelSpeedFl].valid);
  REQUIRE(table.counters()[static_cast<std::size_t>(Role::kWheelSpeedFl)].stale_ticks == 3);
}

TEST_CASE("a frame that fails its checks updates nothing it should not", "[input_table]") {
  const config::Config c = example();
  daemon::InputTable table(c);
  est::Snapshot s;
  can::Frame f = frame_for(c, Role::kWheelSpeedFl, 50.0);
  table.apply(f, 0);
  can::Frame shorter = f;
  shorter.len = 6;
  can::encode(c.role(Role::kWheelSpeedFl).source.layout, shorter.data.data(), 8, 60.0);
  REQUIRE(table.apply(shorter, 5 * kMs));  // known ID, wrong length
  table.snapshot(6 * kMs, s);
  REQUIRE(s[Role::kWheelSpeedFl].value == Approx(50.0));  // not updated
  REQUIRE(table.counters()[0].wrong_length == 1);
  // Out of the DBC range [0|655.34]: raw 0xFFFF reads 655.35 -> invalid until a good value.
  can::Frame high = f;
  high.data[0] = 0xFF;
  high.data[1] = 0xFF;
  table.apply(high, 7 * kMs);
  table.snapshot(8 * kMs, s);
  REQUIRE_FALSE(s[Role::kWheelSpeedFl].valid);
  REQUIRE(s[Role::kWheelSpeedFr].valid);  // same frame, other signal in range
  REQUIRE(table.counters()[0].out_of_range == 1);
  // Unknown identifiers are not ours.
  can::Frame other;
  other.id = 0x123;
  other.len = 8;
  REQUIRE_FALSE(table.apply(other, 9 * kMs));
}

TEST_CASE("fixed-period ticks fall on multiples of the period in frame time", "[engine]") {
  const config::Config c = example();
  Recorder rec;
  daemon::Engine engine(c, rec);
  const can::Frame f = frame_for(c, Role::kWheelSpeedFl, 50.0);
  engine.on_frame(f, 1'000'003 * kMs + 400'000);  // 1000003.4 ms: first tick due at ...010 ms
  REQUIRE(rec.ticks.empty());
  engine.on_frame(f, 1'000'010 * kMs);  // exactly on a tick: the tick runs first
  REQUIRE(rec.ticks.size() == 1);
  REQUIRE(rec.ticks[0].time_ns == 1'000'010 * kMs);
  engine.on_frame(f, 1'000'045 * kMs);
  REQUIRE(rec.ticks.size() == 4);  // 20, 30, 40
  REQUIRE(rec.ticks[3].time_ns == 1'000'040 * kMs);
  // A silence longer than max_gap (5 s) is skipped, not ticked through.
  engine.on_frame(f, 1'010'000 * kMs + 1);
  REQUIRE(rec.ticks.size() == 4);
  REQUIRE(engine.counters().gaps_skipped == 1);
  engine.on_frame(f, 1'010'020 * kMs);
  REQUIRE(rec.ticks.size() == 6);  // 1010010, 1010020
  REQUIRE(rec.ticks.back().time_ns == 1'010'020 * kMs);
}

TEST_CASE("a tick at T sees the frames stamped before T", "[engine]") {
  const config::Config c = example();
  Recorder rec;
  daemon::Engine engine(c, rec);
  engine.on_frame(frame_for(c, Role::kTirePressureFront, 230.0), 5 * kMs);
  engine.on_frame(frame_for(c, Role::kTirePressureFront, 260.0), 10 * kMs);
  engine.on_frame(frame_for(c, Role::kTirePressureFront, 260.0), 10 * kMs + 1);
  REQUIRE(rec.ticks.size() == 1);
  // The tick at 10 ms used 230 kPa: the radius of a 230 kPa tire, not of a 260 kPa one.
  est::TireRadius tr{c.pipeline.tire};
  const double r230 = tr.step(est::TireRadiusInput{230e3, true, 240e3, false}).r_ef_m;
  REQUIRE(rec.ticks[0].r_ef_m == Approx(r230));
}

TEST_CASE("trigger-frame ticks run on each arrival of the trigger", "[engine]") {
  config::Config c = example();
  c.tick.triggered = true;
  c.tick.trigger_id = c.role(Role::kWheelSpeedFl).source.id;
  Recorder rec;
  daemon::Engine engine(c, rec);
  engine.on_frame(frame_for(c, Role::kAccelX, 1.0), 3 * kMs);
  REQUIRE(rec.ticks.empty());
  engine.on_frame(frame_for(c, Role::kWheelSpeedFl, 50.0), 7 * kMs);
  engine.on_frame(frame_for(c, Role::kWheelSpeedFl, 50.0), 13 * kMs);
  REQUIRE(rec.ticks.size() == 2);
  // The first trigger sets the tick clock to its own time; each further trigger advances it by
  // exactly one period, whatever the arrival jitter (docs/live.md).
  REQUIRE(rec.ticks[0].time_ns == 7 * kMs);
  REQUIRE(rec.ticks[1].time_ns == 7 * kMs + c.tick.period_ns);
}

TEST_CASE("output frames carry values, and not-available for invalid ones", "[output_frames]") {
  const config::Config c = example();
  const daemon::OutputFrames of(c.outputs);
  est::Outputs o;
  o.t_f_nm = 321.5;
  o.t_r_nm = -12.25;
  o.v_mps = 23.45;
  o.r_ef_m = 0.40237;
  o.slip_rpm = -3.2;
  o.clutch_state = est::ClutchState::kSlip;
  o.valid_bits = est::output_valid::kFrontTorque | est::output_valid::kVehicleSpeed |
                 est::output_valid::kSlipSpeed;
  o.health = 0x1234;
  daemon::OutputFrameSet f;
  of.encode(o, daemon::HealthCounters{7, 300}, f);
  REQUIRE(f[0].id == 0x6A0);
  REQUIRE(f[3].id == 0x6A3);
  REQUIRE(of.decode(f, "TcTorqueFront") == Approx(321.5));
  REQUIRE(of.decode(f, "TcVehicleSpeed") == Approx(23.45));
  REQUIRE(of.decode(f, "TcSlipSpeed") == Approx(-3.2));
  REQUIRE(of.decode(f, "TcClutchState") == 3.0);
  REQUIRE(of.decode(f, "TcStatusBits") == double(0x1234));
  REQUIRE(of.decode(f, "TcTickCounter") == 7.0);
  REQUIRE(of.decode(f, "TcBadInputFrames") == 255.0);  // saturates
  // Invalid (bit clear) and non-finite values read as not available.
  REQUIRE(std::isnan(of.decode(f, "TcTorqueRear")));
  REQUIRE(std::isnan(of.decode(f, "TcRadiusFront")));
  REQUIRE(std::isnan(of.decode(f, "TcTouchpoint")));
  // A huge valid value saturates one step short of the reserved raw value.
  o.t_f_nm = 1e9;
  of.encode(o, daemon::HealthCounters{}, f);
  REQUIRE(of.decode(f, "TcTorqueFront") == Approx(32767 * 0.25));
  o.t_f_nm = -1e9;
  of.encode(o, daemon::HealthCounters{}, f);
  REQUIRE(of.decode(f, "TcTorqueFront") == Approx(-32767 * 0.25));
}

TEST_CASE("the output DBC reads back through the DBC reader", "[output_frames]") {
  const config::Config c = example();
  const daemon::OutputFrames of(c.outputs);
  const auto parsed = can::parse_dbc(can::format_dbc(of.dbc()));
  for (const auto& e : parsed.errors) UNSCOPED_INFO(e.line << ":" << e.column << " " << e.message);
  REQUIRE(parsed.ok());
  REQUIRE(parsed.db.messages.size() == daemon::kOutputFrameCount);
  const auto* m = parsed.db.find_message("TCESTD_TORQUE");
  REQUIRE(m != nullptr);
  REQUIRE(m->id == 0x6A0);
  REQUIRE(m->cycle_time_ms == 10);
  const auto* s = m->find_signal("TcTorqueFront");
  REQUIRE(s != nullptr);
  REQUIRE(s->layout.is_signed);
  REQUIRE(s->value_descriptions.count(-32768) == 1);
  // No two signals of one output frame share a bit.
  for (const auto& msg : parsed.db.messages)
    for (std::size_t a = 0; a < msg.signals.size(); ++a)
      for (std::size_t b = a + 1; b < msg.signals.size(); ++b)
        for (unsigned bit = 0; bit < 64; ++bit)
          REQUIRE_FALSE((can::covers_bit(msg.signals[a].layout, bit) &&
                         can::covers_bit(msg.signals[b].layout, bit)));
}

namespace {
// The example with VEH_DYNAMICS (accel_x, yaw_rate, steering_angle, brake_switch in bits
// 0-48) protected by a counter in bits 52-55 and a CRC-8 SAE J1850 in byte 7.
config::Config example_with_integrity() {
  config::Config c = example();
  config::MessageIntegrity m;
  m.id = c.role(Role::kAccelX).source.id;
  m.name = "VEH_DYNAMICS";
  m.spec.counter.present = true;
  m.spec.counter.field = can::SignalLayout{52, 4};
  m.spec.checksum.algorithm = can::ChecksumAlgorithm::kCrc8SaeJ1850;
  m.spec.checksum.field = can::SignalLayout{56, 8};
  m.spec.checksum.covered_bytes = can::default_covered_bytes(m.spec.checksum.field, 8);
  m.spec.checksum.init = 0xFF;
  m.spec.checksum.xor_out = 0xFF;
  REQUIRE(can::integrity_error(m.spec, 8) == nullptr);
  c.integrity.push_back(m);
  c.outputs.integrity = true;
  return c;
}

can::Frame sealed_accel(const config::Config& c, double accel, std::uint16_t counter) {
  can::Frame f = frame_for(c, Role::kAccelX, accel);
  can::seal_frame(c.integrity[0].spec, f, counter);
  return f;
}
}  // namespace

TEST_CASE("a frame failing its integrity updates none of its signals", "[input_table]") {
  const config::Config c = example_with_integrity();
  daemon::InputTable table(c);
  est::Snapshot s;
  REQUIRE(table.apply(sealed_accel(c, 1.5, 0), 0));
  table.snapshot(1 * kMs, s);
  REQUIRE(s[Role::kAccelX].valid);
  REQUIRE(s[Role::kAccelX].value == Approx(1.5));
  // A bad CRC: the value stays, its age is not refreshed, the role is flagged.
  can::Frame bad = sealed_accel(c, 2.5, 1);
  bad.data[7] ^= 0x40;
  REQUIRE(table.apply(bad, 10 * kMs));
  table.snapshot(11 * kMs, s);
  REQUIRE(s[Role::kAccelX].value == Approx(1.5));
  REQUIRE(table.integrity_faults() == ((1u << static_cast<unsigned>(Role::kAccelX)) |
                                       (1u << static_cast<unsigned>(Role::kYawRate)) |
                                       (1u << static_cast<unsigned>(Role::kSteeringAngle)) |
                                       (1u << static_cast<unsigned>(Role::kBrakeSwitch))));
  // A repeated counter (a frozen sender sending its last frame again) refreshes nothing:
  // the role goes stale at its timeout (50 ms) after the last accepted frame.
  REQUIRE(table.apply(sealed_accel(c, 1.5, 0), 40 * kMs));
  table.snapshot(50 * kMs, s);
  REQUIRE(s[Role::kAccelX].valid);
  table.snapshot(50 * kMs + 1, s);
  REQUIRE_FALSE(s[Role::kAccelX].valid);
  // The next counter after 0 skipping 1 and 2: accepted, two lost.
  REQUIRE(table.apply(sealed_accel(c, 3.0, 3), 60 * kMs));
  table.snapshot(61 * kMs, s);
  REQUIRE(s[Role::kAccelX].valid);
  REQUIRE(s[Role::kAccelX].value == Approx(3.0));
  REQUIRE(table.integrity_faults() == 0);
  const daemon::MessageCounters& n = table.messages().at(0).counters;
  CHECK(n.checked == 4);
  CHECK(n.failed_checksum == 1);
  CHECK(n.repeated == 1);
  CHECK(n.jumped == 1);
  CHECK(n.lost == 2);
  CHECK(table.counters()[static_cast<std::size_t>(Role::kAccelX)].failed_integrity == 2);
}

TEST_CASE("TCESTD_INTEGRITY carries the counts and is declared only with an integrity list",
          "[output_frames]") {
  const config::Config c = example_with_integrity();
  Recorder rec;
  daemon::Engine e(c, rec);
  can::Frame bad = sealed_accel(c, 1.0, 5);
  bad.data[0] ^= 1;
  e.on_frame(sealed_accel(c, 1.0, 0), 1 * kMs);
  e.on_frame(bad, 2 * kMs);
  e.on_frame(sealed_accel(c, 1.0, 0), 3 * kMs);
  e.on_frame(sealed_accel(c, 1.0, 4), 4 * kMs);
  e.on_frame(bad, 25 * kMs);
  e.on_frame(sealed_accel(c, 1.0, 6), 35 * kMs);  // ticks at 30 ms before it
  REQUIRE(!rec.frames.empty());
  const daemon::OutputFrameSet& f = rec.frames.back();
  REQUIRE(f.size() == daemon::kOutputFrameCount + 1);
  const daemon::OutputFrames& of = e.output_frames();
  CHECK(f[daemon::kOutputFrameCount].id == 0x6A7);
  CHECK(of.decode(f, "TcIntegrityFailures") == 2.0);
  CHECK(of.decode(f, "TcCounterRepeats") == 1.0);
  CHECK(of.decode(f, "TcCounterJumps") == 1.0);
  CHECK(of.decode(f, "TcLostFrames") == 3.0);
  CHECK(of.decode(f, "TcIntegrityFaults") ==
        double(1u << static_cast<unsigned>(Role::kAccelX) |
               1u << static_cast<unsigned>(Role::kYawRate) |
               1u << static_cast<unsigned>(Role::kSteeringAngle) |
               1u << static_cast<unsigned>(Role::kBrakeSwitch)));
  CHECK(of.decode(f, "TcBadInputFrames") == 12.0);  // 4 roles x 3 refused frames
  const auto parsed = can::parse_dbc(can::format_dbc(of.dbc()));
  REQUIRE(parsed.ok());
  REQUIRE(parsed.db.find_message("TCESTD_INTEGRITY") != nullptr);
  // Without the list: the six frames of always, byte for byte.
  const config::Config plain = example();
  const daemon::OutputFrames po(plain.outputs);
  CHECK(po.dbc().messages.size() == daemon::kOutputFrameCount);
  daemon::OutputFrameSet a, b;
  est::Outputs o{};
  po.encode(o, daemon::HealthCounters{}, a);
  of.encode(o, daemon::HealthCounters{}, b);
  REQUIRE(a.size() == daemon::kOutputFrameCount);
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k].data == b[k].data);
}

TEST_CASE("frame bit times at the worst case of stuffing", "[output_schedule]") {
  // ISO 11898-1's worst cases with the 3-bit intermission: 135 bits for a standard frame of
  // 8 bytes, 160 extended; 55 and 80 without data.
  REQUIRE(daemon::frame_bit_times(false, 8, false, 5e5, 5e5) == 135.0);
  REQUIRE(daemon::frame_bit_times(true, 8, false, 5e5, 5e5) == 160.0);
  REQUIRE(daemon::frame_bit_times(false, 0, false, 5e5, 5e5) == 55.0);
  REQUIRE(daemon::frame_bit_times(true, 0, false, 5e5, 5e5) == 80.0);
  // A faster data phase shortens an FD frame; 64 bytes take longer than 8.
  REQUIRE(daemon::frame_bit_times(false, 64, true, 5e5, 2e6) <
          daemon::frame_bit_times(false, 64, true, 5e5, 5e5));
  REQUIRE(daemon::frame_bit_times(false, 8, true, 5e5, 2e6) <
          daemon::frame_bit_times(false, 64, true, 5e5, 2e6));
}

TEST_CASE("the example's own frames load a 500 kbit/s bus as their bits say", "[output_schedule]") {
  const config::Config c = example();
  const daemon::OutputFrames of(c.outputs);
  // Six standard 8-byte frames every 10 ms: 6 * 135 bits * 100 / s of 500 kbit/s.
  REQUIRE(daemon::output_bus_load_percent(c.outputs, of.dbc()) ==
          Approx(100.0 * 6 * 135 * 100 / 5e5));
  config::OutputConfig slow = c.outputs;
  slow.bitrate_bps = 125'000;  // a bench bus: four times the load, above the default limit
  REQUIRE(daemon::output_bus_load_percent(slow, of.dbc()) == Approx(4 * 16.2));
  REQUIRE(!daemon::check_outputs(slow).empty());
  slow.listen_only = true;  // sends nothing: no load to refuse
  REQUIRE(daemon::check_outputs(slow).empty());
}

TEST_CASE("the schedule sends at periods, on change, and seals counter and CRC",
          "[output_schedule]") {
  config::OutputConfig c;
  c.mapped.resize(2);
  can::DbcDatabase layout;
  layout.messages.resize(2);
  layout.messages[0].name = c.mapped[0].message.name = "PERIODIC";
  layout.messages[1].name = c.mapped[1].message.name = "CHANGING";
  c.mapped[0].period_ticks = 3;
  c.mapped[0].integrity.counter = {true, can::SignalLayout{48, 4}, 1, 14};
  c.mapped[0].integrity.checksum.algorithm = can::ChecksumAlgorithm::kCrc8SaeJ1850;
  c.mapped[0].integrity.checksum.field = can::SignalLayout{56, 8};
  c.mapped[0].integrity.checksum.covered_bytes = 0x7F;
  c.mapped[0].integrity.checksum.init = 0xFF;
  c.mapped[0].integrity.checksum.xor_out = 0xFF;
  c.mapped[1].on_change = true;
  c.mapped[1].min_interval_ticks = 2;
  c.mapped[1].period_ticks = 5;
  daemon::OutputSchedule s(c, layout);
  daemon::OutputFrameSet all, due;
  all.count = 2;
  all[0].id = 1;
  all[1].id = 2;
  all[0].len = all[1].len = 8;
  std::vector<int> sent0, sent1;
  can::CounterState rx;
  const int changes[] = {3, 4, 9};  // ticks at which frame 2's content changes
  for (int t = 0; t < 15; ++t) {
    for (int ch : changes)
      if (t == ch) ++all[1].data[0];
    s.select(all, due);
    for (const can::Frame& f : due) {
      if (f.id == 1) {
        sent0.push_back(t);
        // What a receiver with the same specification makes of it: fresh, counted.
        REQUIRE(can::check_frame(c.mapped[0].integrity, f, rx).verdict ==
                can::IntegrityVerdict::kOk);
      } else {
        sent1.push_back(t);
      }
    }
  }
  REQUIRE(sent0 == std::vector<int>{0, 3, 6, 9, 12});
  // At 0 (the first), 3 (changed, 3 >= 2 ticks after 0), 5 (4's change waits out the minimum
  // interval), 9 (changed), 14 (nothing changed: the period of 5 ticks as the heartbeat).
  REQUIRE(sent1 == std::vector<int>{0, 3, 5, 9, 14});
}
