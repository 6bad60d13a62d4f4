// The deterministic core shared by replay and live operation: frames in timestamp order
// update the input table; ticks come at a fixed period of frame time or on each arrival of
// a trigger frame; each tick snapshots the table, runs the pipeline and encodes the outputs.
// Time is whatever the frames carry (log time in replay, monotonic live), never a clock
// read here.
//
// Triggered ticks run on a tick clock (docs/live.md): each trigger advances estimator time
// by exactly one period, and frames between triggers are stamped just after the last tick.
// The outputs then depend only on the order of frames, not on their arrival jitter, so a log
// played into vcan gives the same outputs live as offline. A trigger silence longer than
// tick.trigger_timeout advances the clock by the measured silence instead.
#pragma once

#include <array>
#include <cstdint>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/input_table.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/output_schedule.hpp"
#include "tcestd/estimators/pipeline.hpp"

namespace tcestd::daemon {

/// Receives each tick's outputs and their encoded frames.
class TickSink {
 public:
  virtual ~TickSink() = default;
  virtual void on_tick(const est::Outputs& out, const OutputFrameSet& frames) = 0;
  /// The inputs the tick's outputs were computed from (tools that fit parameters need them).
  virtual void on_snapshot(const est::Snapshot& /*snapshot*/) {}
};

struct EngineCounters {
  std::uint64_t ticks = 0;
  std::uint64_t frames_used = 0;     ///< data frames whose ID some role uses
  std::uint64_t frames_unknown = 0;  ///< data frames no role uses
  std::uint64_t out_of_order = 0;    ///< frames older than the frame before them
  std::uint64_t gaps_skipped = 0;    ///< silences longer than max_gap, not ticked through
  std::uint64_t bad_input_frames = 0;
  std::array<std::uint64_t, 4> clutch_state_ticks{};  ///< by est::ClutchState
  std::array<std::uint64_t, 16> valid_ticks{};        ///< per valid bit
  double t_f_sum = 0.0;                               ///< sum of valid T_f, for the summary's mean
  double t_f_max = 0.0;
  double v_max = 0.0;
};

class Engine {
 public:
  Engine(const config::Config& c, TickSink& sink);

  /// One data frame received at `time_ns`. Runs the fixed-period ticks due before it
  /// (replay), or the tick it triggers.
  void on_frame(const can::Frame& f, std::int64_t time_ns);

  // Live operation with a fixed period: frames only update the table, the timer ticks.
  /// Update the input table with one data frame received at monotonic `time_ns`.
  void apply_frame(const can::Frame& f, std::int64_t time_ns);
  /// One tick at monotonic `time_ns` (the timer's deadline).
  void tick_at(std::int64_t time_ns);

  // Live operation with triggered ticks.
  /// True when the trigger has been silent (in measured time) longer than its timeout.
  bool trigger_silent(std::int64_t measured_ns) const;
  /// A tick while the trigger is silent: the tick clock advances one period, inputs age.
  void tick_fallback(std::int64_t measured_ns);

  /// Every input invalid until a fresh frame arrives (the bus went away).
  void invalidate_inputs() { table_.invalidate(); }
  /// Live health published in the BUS frame; replay leaves it zero.
  HealthCounters& health() { return health_; }

  const EngineCounters& counters() const { return counters_; }
  const InputTable& inputs() const { return table_; }
  const OutputFrames& output_frames() const { return frames_; }
  /// The pipeline, for the learned state (get/set between ticks only).
  est::Pipeline& pipeline() { return pipeline_; }
  /// Reported in the frames from the next tick on.
  void set_learned_state_status(LearnedStateStatus s) { health_.learned = s; }

 private:
  void tick(std::int64_t time_ns);
  void apply_counted(const can::Frame& f, std::int64_t time_ns);
  /// The message-integrity counts of the table into health_ (TCESTD_INTEGRITY).
  void fill_integrity_health();
  std::int64_t align_up(std::int64_t t) const;

  config::TickConfig tick_cfg_;
  std::uint32_t trigger_key_ = 0;
  InputTable table_;
  est::Pipeline pipeline_;
  OutputFrames frames_;
  OutputSchedule schedule_;
  TickSink& sink_;
  bool started_ = false;
  std::int64_t next_tick_ns_ = 0;
  std::int64_t last_frame_ns_ = 0;
  // Tick clock of triggered mode.
  std::int64_t clock_ns_ = 0;            ///< estimator time of the last tick
  std::int64_t last_tick_measured_ = 0;  ///< measured time of the last tick
  est::Snapshot snapshot_{};
  OutputFrameSet all_{};      ///< every message's frame of the tick
  OutputFrameSet encoded_{};  ///< the frames due at the tick (schedule_), for the sink
  HealthCounters health_{};
  EngineCounters counters_{};
};

}  // namespace tcestd::daemon
