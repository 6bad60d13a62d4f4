// The hooks through which the live daemon keeps learned state (touchpoint, friction table)
// across restarts. Issue 6 owns the state file and the estimators that learn; until then the
// daemon runs with NoLearnedState, publishes TcLearnedState = none, and calls the hooks at
// the points where the real store will run:
//   load()  once at start-up, before the sockets open (and after a reload);
//   save()  on SIGTERM/SIGINT and before a reload swaps the configuration, after the loop
//           has stopped: never inside the loop.
#pragma once

#include <string>

#include "tcestd/daemon/output_frames.hpp"

namespace tcestd::daemon {

class LearnedStateStore {
 public:
  virtual ~LearnedStateStore() = default;
  /// Restore from `dir` (systemd's StateDirectory); returns what happened.
  virtual LearnedStatus load(const std::string& dir, std::string& detail) = 0;
  /// Write atomically to `dir`; false (with `detail`) when the write failed.
  virtual bool save(const std::string& dir, std::string& detail) = 0;
};

/// No estimator learns yet: nothing to load or save, status "none".
class NoLearnedState final : public LearnedStateStore {
 public:
  LearnedStatus load(const std::string&, std::string& detail) override {
    detail = "no estimator keeps learned state";
    return LearnedStatus::kNone;
  }
  bool save(const std::string&, std::string& detail) override {
    detail = "nothing to save";
    return true;
  }
};

}  // namespace tcestd::daemon
