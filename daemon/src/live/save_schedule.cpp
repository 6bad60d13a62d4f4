// The learned state: loaded before the loop, saved when due in it (periodically and after each
// completed engagement), and once more after it.
#include <cstring>

#include "live_loop.hpp"

namespace tcestd::daemon::live {

void Live::load_state() {
  std::string message;
  const LearnedStateStatus st = store_.load(engine_.pipeline(), message);
  engine_.health().learned = st;
  log_line(st == LearnedStateStatus::kMovedAside ? kWarn : kInfo, "learned state: %s (%s)",
           learned_state_status_name(st), message.c_str());
  engagements_seen_ = engine_.pipeline().engagements();
}

void Live::save_state() {
  std::string message;
  const bool ok = store_.save_now(engine_.pipeline(), message);
  log_line(ok ? kInfo : kErr, "learned state: %s", message.c_str());
}

void Live::state_housekeeping() {
  if (!store_.enabled()) return;
  // An engagement is complete when a slip phase that taught the friction table ends
  // (Pipeline::engagements(), from the clutch-state detector): the state learned over it
  // is worth a save at once rather than at the next period.
  const std::uint64_t eng = engine_.pipeline().engagements();
  if (eng != engagements_seen_) {
    engagements_seen_ = eng;
    state_save_due_ = true;
    ++state_engagement_saves_;
  }
  if (now_ >= next_state_save_) {
    next_state_save_ = now_ + state_period_ns_;
    state_save_due_ = true;
  }
  if (state_save_due_) {
    // The writer may still be on the previous file (a slow medium): try at the next tick.
    if (store_.request(engine_.pipeline())) {
      state_save_due_ = false;
      ++state_requests_;
    } else {
      ++state_deferred_;
    }
  }
  const LearnedStateStore::Report r = store_.report();
  engine_.health().learned_save_failed = r.last_failed;
  if (r.failures != state_failures_seen_) {
    state_failures_seen_ = r.failures;
    log_.log(LogKind::kState, now_, kErr, nullptr,
             "learned state: save failed at %s: %s (%llu failed so far); the previous file is kept",
             r.last_error.step ? r.last_error.step : "?", std::strerror(r.last_error.err),
             static_cast<unsigned long long>(r.failures));
  }
}

}  // namespace tcestd::daemon::live
