// The input table: latest value, receive time and validity per signal role, fed frame by
// frame and read as a snapshot at each tick. Built once from the configuration; apply() and
// snapshot() allocate nothing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/estimators/inputs.hpp"

namespace tcestd::daemon {

struct RoleCounters {
  std::uint64_t frames = 0;        ///< frames that updated the role
  std::uint64_t wrong_length = 0;  ///< frames of the role's ID with another payload length
  std::uint64_t out_of_range = 0;  ///< decoded outside the signal's [min, max]
  std::uint64_t stale_ticks = 0;   ///< ticks at which the role was configured but invalid
};

class InputTable {
 public:
  explicit InputTable(const config::Config& c);

  /// Feed one data frame received at `time_ns`. Returns false when no role uses its ID.
  bool apply(const can::Frame& f, std::int64_t time_ns);
  /// Validity and values at tick time `time_ns` (a value older than its timeout is invalid).
  void snapshot(std::int64_t time_ns, est::Snapshot& out);
  void reset();
  /// Forget every received value (counters kept): all roles invalid until fresh frames.
  void invalidate();

  const std::array<RoleCounters, est::kRoleCount>& counters() const { return counters_; }
  /// Sum of wrong_length and out_of_range over the roles.
  std::uint64_t bad_frames() const { return bad_frames_; }

 private:
  struct Slot {
    double value = 0.0;
    std::int64_t time_ns = 0;
    bool received = false;
    bool in_range = false;
  };
  struct FrameRoles {
    std::uint32_t key = 0;  ///< can::frame_key
    std::uint8_t len = 0;
    std::uint8_t count = 0;
    std::array<std::uint8_t, est::kRoleCount> roles{};
  };

  std::array<config::InputRole, est::kRoleCount> roles_;
  std::array<can::PreparedSignal, est::kRoleCount> readers_{};  ///< roles_[r].source.layout
  std::array<Slot, est::kRoleCount> slots_{};
  std::array<RoleCounters, est::kRoleCount> counters_{};
  std::uint64_t bad_frames_ = 0;
  std::vector<FrameRoles> frames_;  ///< sorted by key, filled at construction only
};

}  // namespace tcestd::daemon
