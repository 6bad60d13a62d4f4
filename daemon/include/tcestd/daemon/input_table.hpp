// The input table: latest value, receive time and validity per signal role, fed frame by
// frame and read as a snapshot at each tick. Built once from the configuration; apply() and
// snapshot() allocate nothing.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/estimators/inputs.hpp"

namespace tcestd::daemon {

struct RoleCounters {
  std::uint64_t frames = 0;            ///< frames that updated the role
  std::uint64_t wrong_length = 0;      ///< frames of the role's ID with another payload length
  std::uint64_t out_of_range = 0;      ///< decoded outside the signal's [min, max]
  std::uint64_t stale_ticks = 0;       ///< ticks at which the role was configured but invalid
  std::uint64_t failed_integrity = 0;  ///< frames refused by its message's counter or checksum
};

/// Per message of the configuration's `integrity` list (docs/configuration.md).
struct MessageCounters {
  std::uint64_t checked = 0;          ///< frames of the message checked
  std::uint64_t failed_checksum = 0;  ///< checksum or CRC did not match: refused
  std::uint64_t bad_counter = 0;      ///< counter above its wrap, or jumping again (can::
                                      ///< kMaxRecentJumps): refused
  std::uint64_t wrong_length = 0;     ///< too short for its counter or checksum: refused
  std::uint64_t repeated = 0;         ///< counter did not move (a frozen sender): refused
  std::uint64_t jumped = 0;           ///< counter skipped values: frames were lost
  std::uint64_t lost = 0;             ///< frames missing, summed over the jumps
};

struct MessageStatus {
  std::string name;  ///< as config::MessageIntegrity names it
  std::uint32_t id = 0;
  bool extended = false;
  can::IntegritySpec spec;
  MessageCounters counters;
};

class InputTable {
 public:
  explicit InputTable(const config::Config& c);

  /// Feed one data frame received at `time_ns`. Returns false when no role uses its ID (a
  /// message listed only for its integrity is checked and counted all the same).
  bool apply(const can::Frame& f, std::int64_t time_ns);
  /// Validity and values at tick time `time_ns` (a value older than its timeout is invalid).
  void snapshot(std::int64_t time_ns, est::Snapshot& out);
  void reset();
  /// Forget every received value (counters kept): all roles invalid until fresh frames.
  void invalidate();

  const std::array<RoleCounters, est::kRoleCount>& counters() const { return counters_; }
  /// One per entry of the configuration's `integrity`, in its order.
  const std::vector<MessageStatus>& messages() const { return messages_; }
  /// Bit per input role whose checked message refused its last frame (counter, checksum or
  /// length; cleared by the next accepted frame), in the order of est::Role.
  std::uint32_t integrity_faults() const { return integrity_faults_; }
  /// Sum of wrong_length, out_of_range and failed_integrity over the roles.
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
    std::int16_t integrity = -1;  ///< index into messages_, -1: not checked
    can::CounterState counter{};
  };

  /// The frame's verdict, counted; true when its signals may be used.
  bool check_integrity(FrameRoles& fr, const can::Frame& f);
  /// Set (refused) or clear (accepted) the integrity fault bits of the frame's roles.
  void mark_integrity(const FrameRoles& fr, bool ok);

  std::array<config::InputRole, est::kRoleCount> roles_;
  std::array<can::PreparedSignal, est::kRoleCount> readers_{};  ///< roles_[r].source.layout
  std::array<Slot, est::kRoleCount> slots_{};
  std::array<RoleCounters, est::kRoleCount> counters_{};
  std::uint64_t bad_frames_ = 0;
  std::vector<FrameRoles> frames_;       ///< sorted by key, filled at construction only
  std::vector<MessageStatus> messages_;  ///< filled at construction only
  std::uint32_t integrity_faults_ = 0;
};

}  // namespace tcestd::daemon
