// The live daemon's learned-state file (docs/live.md, "Learned state"): loaded at start,
// saved periodically, after each completed engagement and on a clean stop, in the format of
// `tcestd replay --state` (learned_state.hpp).
//
// The loop never writes the file itself: write + fsync + rename + fsync(directory) can take
// tens of milliseconds on an SD card or eMMC, several tick periods. The loop encodes the
// state into a slot allocated at start-up and hands it to one writer thread, which does the
// I/O and reports back through atomics. While the writer is busy the slot stays its own and
// the loop tries again at the next tick: a save is delayed, never queued, never allocated.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/estimators/pipeline.hpp"

namespace tcestd::daemon {

/// The file's name inside the state directory.
inline constexpr const char* kLearnedStateFileName = "learned.state";

/// The state directory of `tcestd run`: `--state-dir`, else the first entry of systemd's
/// $STATE_DIRECTORY (colon-separated when the unit names several), else "" (no persistence).
std::string live_state_dir(const std::string& option, const char* state_directory_env);

class LearnedStateStore {
 public:
  /// `dir` "" keeps nothing (TcLearnedState 0). Starts the writer thread when there is a dir.
  LearnedStateStore(const std::string& dir, const config::Config& c);
  ~LearnedStateStore();
  LearnedStateStore(const LearnedStateStore&) = delete;
  LearnedStateStore& operator=(const LearnedStateStore&) = delete;

  bool enabled() const { return enabled_; }
  const std::string& path() const { return path_; }

  /// Start-up: load the file into `p` (a bad file is moved aside); `message` for the log.
  /// Returns the status the BUS frame publishes.
  LearnedStateStatus load(est::Pipeline& p, std::string& message);

  /// In the loop: hand the current state to the writer. Allocates nothing and never waits
  /// for I/O; false when the writer is still busy with the previous save (try again later).
  bool request(const est::Pipeline& p);

  /// What the writer has done (read by the loop).
  struct Report {
    std::uint64_t saves = 0;     ///< files written
    std::uint64_t failures = 0;  ///< saves that failed (the previous file stays)
    SaveError last_error;        ///< of the last failure
    bool last_failed = false;    ///< the most recent save failed
  };
  Report report() const;

  /// After the loop: wait for the writer, then save synchronously. False with `message`.
  bool save_now(const est::Pipeline& p, std::string& message);

 private:
  void writer_main();
  bool write_slot(std::size_t n);

  bool enabled_ = false;
  std::string path_, tmp_, dir_;
  LearnedStateIdentity id_;
  LearnedStateProvenance prov_;  ///< writer `run`, the configuration's hash, this version
  std::uint64_t sequence_ = 0;

  std::array<std::uint8_t, kLearnedStateMaxSize> slot_{};
  std::size_t slot_n_ = 0;
  std::atomic<bool> busy_{false};  ///< the slot belongs to the writer until it clears this
  std::mutex m_;
  std::condition_variable cv_;
  bool pending_ = false, quit_ = false;  ///< under m_
  std::thread writer_;

  std::atomic<std::uint64_t> saves_{0}, failures_{0};
  std::atomic<bool> last_failed_{false};
  std::atomic<const char*> err_step_{nullptr};
  std::atomic<int> err_no_{0};
};

}  // namespace tcestd::daemon
