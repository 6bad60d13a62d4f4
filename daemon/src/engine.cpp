#include "tcestd/daemon/engine.hpp"

#include <bit>
#include <cmath>

namespace tcestd::daemon {

Engine::Engine(const config::Config& c, TickSink& sink)
    : tick_cfg_(c.tick),
      trigger_key_(can::frame_key(c.tick.trigger_id, c.tick.trigger_extended)),
      table_(c),
      pipeline_(c.pipeline),
      frames_(c.outputs),
      schedule_(c.outputs, frames_.dbc()),
      sink_(sink) {}

namespace {
std::uint32_t saturate32(std::uint64_t v) {
  return static_cast<std::uint32_t>(v > 0xFFFFFFFFu ? 0xFFFFFFFFu : v);
}
}  // namespace

void Engine::fill_integrity_health() {
  std::uint64_t failures = 0, repeats = 0, jumps = 0, lost = 0;
  for (const MessageStatus& m : table_.messages()) {
    failures += m.counters.failed_checksum + m.counters.bad_counter + m.counters.wrong_length;
    repeats += m.counters.repeated;
    jumps += m.counters.jumped;
    lost += m.counters.lost;
  }
  health_.integrity_faults = table_.integrity_faults();
  health_.integrity_failures = saturate32(failures);
  health_.counter_repeats = saturate32(repeats);
  health_.counter_jumps = saturate32(jumps);
  health_.lost_frames = saturate32(lost);
}

std::int64_t Engine::align_up(std::int64_t t) const {
  // Ticks fall on whole multiples of the period, so two replays of logs that start at
  // different moments still tick at the same instants of log time.
  const std::int64_t p = tick_cfg_.period_ns;
  const std::int64_t q = t / p;
  return (q * p < t ? q + 1 : q) * p;
}

void Engine::on_frame(const can::Frame& f, std::int64_t time_ns) {
  if (!tick_cfg_.triggered) {
    if (!started_) {
      next_tick_ns_ = align_up(time_ns);
      started_ = true;
    }
    if (time_ns - next_tick_ns_ >= tick_cfg_.max_gap_ns) {
      ++counters_.gaps_skipped;
      next_tick_ns_ = align_up(time_ns);
    }
    // A tick at T sees the frames stamped before T; a frame stamped exactly T comes after it.
    while (next_tick_ns_ <= time_ns) {
      tick(next_tick_ns_);
      next_tick_ns_ += tick_cfg_.period_ns;
    }
  }
  if (time_ns < last_frame_ns_) ++counters_.out_of_order;
  last_frame_ns_ = time_ns;
  if (!tick_cfg_.triggered) {
    apply_counted(f, time_ns);
    return;
  }
  const bool is_trigger = can::frame_key(f.id, f.extended) == trigger_key_;
  if (!started_) {
    // Before the first trigger, frames keep their measured time; the first trigger sets the
    // tick clock's origin to its own measured time, so ages stay consistent.
    if (!is_trigger) {
      apply_counted(f, time_ns);
      return;
    }
    started_ = true;
    clock_ns_ = time_ns;
  } else if (is_trigger) {
    // One period per trigger: the sender samples at its own fixed rate, and the arrival
    // jitter of its frames (bus, gateway, canplayer) is not a change of the sample interval.
    const std::int64_t gap = time_ns - last_tick_measured_;
    std::int64_t advance = tick_cfg_.period_ns;
    if (gap > tick_cfg_.trigger_timeout()) {
      const std::int64_t p = tick_cfg_.period_ns;
      advance = (gap + p / 2) / p * p;
    }
    clock_ns_ += advance;
  }
  if (!is_trigger) {
    // Stamped just after the last tick: at tick k+j its age is j periods less 1 ns, the same
    // timeout decisions as log time makes for a frame sent between two triggers.
    apply_counted(f, clock_ns_ + 1);
    return;
  }
  apply_counted(f, clock_ns_);
  last_tick_measured_ = time_ns;
  tick(clock_ns_);
}

void Engine::apply_counted(const can::Frame& f, std::int64_t time_ns) {
  if (table_.apply(f, time_ns))
    ++counters_.frames_used;
  else
    ++counters_.frames_unknown;
}

void Engine::apply_frame(const can::Frame& f, std::int64_t time_ns) {
  if (time_ns < last_frame_ns_) ++counters_.out_of_order;
  last_frame_ns_ = time_ns;
  apply_counted(f, time_ns);
}

void Engine::tick_at(std::int64_t time_ns) {
  tick(time_ns);
}

bool Engine::trigger_silent(std::int64_t measured_ns) const {
  return started_ && measured_ns - last_tick_measured_ > tick_cfg_.trigger_timeout();
}

void Engine::tick_fallback(std::int64_t measured_ns) {
  clock_ns_ += tick_cfg_.period_ns;
  last_tick_measured_ = measured_ns;
  tick(clock_ns_);
}

void Engine::tick(std::int64_t time_ns) {
  table_.snapshot(time_ns, snapshot_);
  sink_.on_snapshot(snapshot_);
  const est::Outputs out = pipeline_.step(snapshot_);

  const std::uint64_t bad = table_.bad_frames();
  counters_.bad_input_frames = bad;
  health_.bad_input_frames = saturate32(bad);
  fill_integrity_health();
  frames_.encode(out, health_, all_);
  schedule_.select(all_, encoded_);
  ++health_.tick_counter;

  ++counters_.ticks;
  counters_.clutch_state_ticks[static_cast<std::size_t>(out.clutch_state) & 3u]++;
  for (unsigned bits = out.valid_bits; bits != 0; bits &= bits - 1)
    ++counters_.valid_ticks[static_cast<std::size_t>(std::countr_zero(bits))];
  if (out.valid_bits & est::output_valid::kFrontTorque) {
    counters_.t_f_sum += out.t_f_nm;
    if (std::fabs(out.t_f_nm) > std::fabs(counters_.t_f_max)) counters_.t_f_max = out.t_f_nm;
  }
  if ((out.valid_bits & est::output_valid::kVehicleSpeed) && out.v_mps > counters_.v_max)
    counters_.v_max = out.v_mps;
  sink_.on_tick(out, encoded_);
}

}  // namespace tcestd::daemon
