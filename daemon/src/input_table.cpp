#include "tcestd/daemon/input_table.hpp"

#include <algorithm>
#include <cmath>

#include "tcestd/can/signal_codec.hpp"

namespace tcestd::daemon {

InputTable::InputTable(const config::Config& c) : roles_(c.inputs) {
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const config::InputRole& role = roles_[r];
    if (!role.configured) continue;
    readers_[r] = can::PreparedSignal(role.source.layout);
    const std::uint32_t key = can::frame_key(role.source.id, role.source.extended);
    auto it = std::find_if(frames_.begin(), frames_.end(),
                           [key](const FrameRoles& f) { return f.key == key; });
    if (it == frames_.end()) {
      frames_.push_back(FrameRoles{key, role.source.frame_len, 0, {}});
      it = frames_.end() - 1;
    }
    it->roles[it->count++] = static_cast<std::uint8_t>(r);
  }
  std::sort(frames_.begin(), frames_.end(),
            [](const FrameRoles& a, const FrameRoles& b) { return a.key < b.key; });
}

void InputTable::reset() {
  slots_ = {};
  counters_ = {};
  bad_frames_ = 0;
}

void InputTable::invalidate() {
  for (Slot& s : slots_) s.received = false;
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
    return true;
  }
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
  return true;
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
