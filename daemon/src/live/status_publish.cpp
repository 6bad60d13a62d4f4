// The loop's side of `tcestd status`: the snapshot's fixed part at start, the last tick's
// outputs at each tick, the figures and the publication once per timer period (housekeeping).
// Everything is copied into the snapshot the loop owns (snap_): nothing allocates.
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "live_loop.hpp"
#include "tcestd/daemon/provenance.hpp"
#include "tcestd/daemon/state_json.hpp"

namespace tcestd::daemon::live {
namespace {

template <std::size_t N>
void copy_text(char (&dst)[N], const std::string& s) {
  std::snprintf(dst, N, "%s", s.c_str());
}

StatusEstimate estimate(double value, double sd, std::uint16_t valid_bits, std::uint16_t bit) {
  return {value, sd, (valid_bits & bit) != 0};
}

}  // namespace

void Live::report_status(StatusBoard* board, std::int64_t started_ns, std::uint32_t reloads) {
  status_ = board;
  snap_.started_ns = started_ns;
  snap_.reloads = reloads;
}

// Start-up (may allocate): what stays the same while this configuration runs.
void Live::status_start() {
  if (!status_) return;
  StatusSnapshot& s = snap_;
  copy_text(s.version, TCESTD_VERSION);
  copy_text(s.config_path, cfg_.path);
  const std::array<std::uint8_t, 32> h = config_sha256(cfg_);
  copy_text(s.config_sha256, hex_string(h.data(), h.size()));
  s.pid = ::getpid();
  s.period_ns = cfg_.tick.period_ns;
  s.triggered = cfg_.tick.triggered;
  s.listen_only = cfg_.outputs.listen_only;
  s.learned_enabled = store_.enabled();
  s.channel_count = 0;
  for (const Channel& ch : channels_) {
    if (s.channel_count == kStatusMaxChannels) break;
    StatusChannel& c = s.channels[s.channel_count++];
    copy_text(c.name, ch.opts.interface);
    c.inputs = ch.inputs;
  }
  publish_status();  // the server answers from the start, the first tick not yet come
}

void Live::status_tick(const est::Outputs& out) {
  if (!status_) return;
  StatusSnapshot& s = snap_;
  s.last_tick_ns = now_;
  s.x_ct_m = estimate(out.x_ct_m, out.x_ct_sd_m, out.valid_bits, est::output_valid::kTouchpoint);
  s.t_f_nm = estimate(out.t_f_nm, out.t_f_sd_nm, out.valid_bits, est::output_valid::kFrontTorque);
  // (6.3) carries no SD of its own; the table's μ (6.5) does.
  s.mu_c = estimate(out.mu_c, est::kNan, out.valid_bits, est::output_valid::kMuDirect);
  s.mu_table = estimate(out.mu_table, out.mu_table_sd, out.valid_bits, est::output_valid::kMuTable);
  s.clutch_state = static_cast<std::uint8_t>(out.clutch_state);
  s.valid_bits = out.valid_bits;
  s.health = out.health;
  s.stale_inputs = out.stale_inputs;
}

void Live::publish_status() {
  if (!status_) return;
  StatusSnapshot& s = snap_;
  const EngineCounters& e = engine_.counters();
  const HealthCounters& h = engine_.health();
  s.now_ns = now_;
  s.ticks = e.ticks;
  s.timer_wakes = timer_wakes_;
  s.overruns = overruns_;
  s.jitter_mean_ns = jitter_mean_ns();
  s.jitter_max_ns = jitter_max_;
  s.latency_p99_ns = latency_.window().p99_ns;
  s.latency_max_ns = latency_.window().max_ns;
  s.frames_used = e.frames_used;
  s.frames_unknown = e.frames_unknown;
  s.bad_input_frames = e.bad_input_frames;
  s.bus_state = h.bus_state;
  s.integrity_faults = h.integrity_faults;
  s.integrity_failures = h.integrity_failures;
  s.lost_frames = h.lost_frames;
  for (std::uint32_t i = 0; i < s.channel_count; ++i) {
    const Channel& ch = channels_[i];
    StatusChannel& c = s.channels[i];
    c.phase = static_cast<std::uint8_t>(ch.phase);
    c.bus_state = static_cast<std::uint8_t>(ch.bus_state());
    c.rx_frames = ch.rx_frames;
    c.rx_drops = ch.rx_lost();
    c.rx_errors = ch.rx_errors;
    c.rx_remote = ch.rx_remote;
    c.tx_frames = ch.tx_frames;
    c.tx_drops = ch.tx_drops;
    c.error_frames = ch.bus.error_frames;
    c.events = ch.events;
    c.reopens = ch.reopens;
  }
  s.learned_status = static_cast<std::uint8_t>(h.learned);
  s.learned_save_failed = h.learned_save_failed;
  if (store_.enabled()) {
    const LearnedStateStore::Report r = store_.report();
    if (r.saves != s.learned_saves) s.learned_saved_ns = now_;
    s.learned_saves = r.saves;
    s.learned_failures = r.failures;
  }
  status_->publish(s);
}

}  // namespace tcestd::daemon::live
