#include "tcestd/daemon/input_table.hpp"

#include <algorithm>
#include <cmath>

#include "tcestd/can/signal_codec.hpp"

namespace tcestd::daemon {

InputTable::InputTable(const config::Config& c) : roles_(c.inputs) {
  const auto entry = [this](std::uint32_t key, std::uint8_t len) {
    auto it = std::find_if(frames_.begin(), frames_.end(),
                           [key](const FrameRoles& f) { return f.key == key; });
    if (it != frames_.end()) return it;
    frames_.push_back(FrameRoles{key, len, 0, {}, -1, {}});
    return frames_.end() - 1;
  };
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const config::InputRole& role = roles_[r];
    if (!role.configured) continue;
    readers_[r] = can::PreparedSignal(role.source.layout);
    const auto it =
        entry(can::frame_key(role.source.id, role.source.extended), role.source.frame_len);
    it->roles[it->count++] = static_cast<std::uint8_t>(r);
  }
  // A checked message no role reads is still checked and counted.
  for (const config::MessageIntegrity& m : c.integrity) {
    const auto it = entry(can::frame_key(m.id, m.extended), m.frame_len);
    it->integrity = static_cast<std::int16_t>(messages_.size());
    messages_.push_back(MessageStatus{m.name, m.id, m.extended, m.spec, {}});
  }
  std::sort(frames_.begin(), frames_.end(),
            [](const FrameRoles& a, const FrameRoles& b) { return a.key < b.key; });
}

void InputTable::reset() {
  slots_ = {};
  counters_ = {};
  for (MessageStatus& m : messages_) m.counters = {};
  for (FrameRoles& fr : frames_) fr.counter = {};
  integrity_faults_ = 0;
  bad_frames_ = 0;
}

void InputTable::invalidate() {
  for (Slot& s : slots_) s.received = false;
  // The next counter after a silence continues nothing the table remembers.
  for (FrameRoles& fr : frames_) fr.counter = {};
}

bool InputTable::check_integrity(FrameRoles& fr, const can::Frame& f) {
  if (fr.integrity < 0) return true;
  MessageStatus& m = messages_[static_cast<std::size_t>(fr.integrity)];
  MessageCounters& n = m.counters;
  ++n.checked;
  const can::IntegrityResult r = can::check_frame(m.spec, f, fr.counter);
  switch (r.verdict) {
    case can::IntegrityVerdict::kOk:
      break;
    case can::IntegrityVerdict::kJumped:
      ++n.jumped;
      n.lost += r.lost;
      break;
    case can::IntegrityVerdict::kJumpedAgain:
      ++n.jumped;
      n.lost += r.lost;
      ++n.bad_counter;
      break;
    case can::IntegrityVerdict::kRepeated:
      ++n.repeated;
      break;
    case can::IntegrityVerdict::kBadCounter:
      ++n.bad_counter;
      break;
    case can::IntegrityVerdict::kBadChecksum:
      ++n.failed_checksum;
      break;
    case can::IntegrityVerdict::kBadLength:
      ++n.wrong_length;
      break;
  }
  const bool ok = can::accepted(r.verdict);
  mark_integrity(fr, ok);
  for (std::uint8_t k = 0; k < fr.count && !ok; ++k) ++counters_[fr.roles[k]].failed_integrity;
  if (!ok) bad_frames_ += fr.count;
  return ok;
}

void InputTable::mark_integrity(const FrameRoles& fr, bool ok) {
  for (std::uint8_t k = 0; k < fr.count; ++k) {
    const std::uint32_t bit = 1u << fr.roles[k];
    integrity_faults_ = ok ? (integrity_faults_ & ~bit) : (integrity_faults_ | bit);
  }
}

bool InputTable::apply(const can::Frame& f, std::int64_t time_ns) {
  const std::uint32_t key = can::frame_key(f.id, f.extended);
  const auto it =
      std::lower_bound(frames_.begin(), frames_.end(), key,
                       [](const FrameRoles& fr, std::uint32_t k) { return fr.key < k; });
  if (it == frames_.end() || it->key != key) return false;
  if (f.len != it->len) {
    // A frame that fails its check updates nothing (opendbc's rule): no partial updates.
    for (std::uint8_t k = 0; k < it->count; ++k) ++counters_[it->roles[k]].wrong_length;
    bad_frames_ += it->count;
    if (it->integrity >= 0) {
      MessageCounters& n = messages_[static_cast<std::size_t>(it->integrity)].counters;
      ++n.checked;
      ++n.wrong_length;
      mark_integrity(*it, false);
    }
    return it->count > 0;
  }
  // The same rule for the message's counter and checksum: a refused frame (a repeated counter
  // too) refreshes no role's age, so a frozen sender goes stale at its timeout.
  if (!check_integrity(*it, f)) return it->count > 0;
  for (std::uint8_t k = 0; k < it->count; ++k) {
    const std::uint8_t r = it->roles[k];
    const config::SignalSource& src = roles_[r].source;
    const auto phys = readers_[r].decode(f.data.data(), f.len);
    Slot& slot = slots_[r];
    slot.received = true;
    slot.time_ns = time_ns;
    if (!phys || (src.has_range && (*phys < src.minimum || *phys > src.maximum))) {
      // Out of the signal's declared range: the role is invalid until a good value comes.
      slot.in_range = false;
      ++counters_[r].out_of_range;
      ++bad_frames_;
      continue;
    }
    slot.in_range = true;
    slot.value = *phys * src.si_scale + src.si_offset;
    ++counters_[r].frames;
  }
  return it->count > 0;
}

void InputTable::snapshot(std::int64_t time_ns, est::Snapshot& out) {
  out.time_ns = time_ns;
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const Slot& slot = slots_[r];
    est::Sample& s = out.in[r];
    s.value = slot.value;
    s.valid = roles_[r].configured && slot.received && slot.in_range &&
              time_ns - slot.time_ns <= roles_[r].source.timeout_ns;
    if (roles_[r].configured && !s.valid) ++counters_[r].stale_ticks;
  }
}

}  // namespace tcestd::daemon
