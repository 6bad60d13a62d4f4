#include "tcestd/daemon/output_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tcestd::daemon {

OutputSchedule::OutputSchedule(const config::OutputConfig& c, const can::DbcDatabase& layout) {
  slots_.resize(layout.messages.size());
  for (std::size_t k = 0; k < layout.messages.size(); ++k) {
    const std::string& name = layout.messages[k].name;
    const std::vector<config::OutputMessage>& list = c.mapped.empty() ? c.own_schedule : c.mapped;
    for (const config::OutputMessage& m : list) {
      if (m.message.name != name) continue;
      Slot& s = slots_[k];
      s.period = std::max<std::int64_t>(1, m.period_ticks);
      s.min_interval = std::max<std::int64_t>(1, m.min_interval_ticks);
      s.on_change = m.on_change;
      s.seal = m.integrity;
    }
  }
}

void OutputSchedule::select(const OutputFrameSet& all, OutputFrameSet& due) {
  due.count = 0;
  for (std::size_t k = 0; k < all.count && k < slots_.size(); ++k) {
    Slot& s = slots_[k];
    const can::Frame& f = all[k];
    ++s.age;
    bool send = !s.sent || s.age >= s.period;
    if (!send && s.on_change && s.age >= s.min_interval)
      send = f.len != s.last_len || std::memcmp(f.data.data(), s.last.data(), f.len) != 0;
    if (!send) continue;
    s.sent = true;
    s.age = 0;
    s.last_len = f.len;
    std::memcpy(s.last.data(), f.data.data(), f.len);
    can::Frame& out = due[due.count++];
    out = f;
    if (s.seal.any()) {
      can::seal_frame(s.seal, out, s.counter);
      if (s.seal.counter.present) s.counter = can::next_counter(s.seal.counter, s.counter);
    }
  }
}

double frame_bit_times(bool extended, std::uint8_t len, bool fd, double nominal_bps,
                       double data_bps) {
  const double n = 8.0 * len;
  if (!fd) {
    // SOF..CRC (stuffed: 34 + 8n standard, 54 + 8n extended), its worst-case stuff bits
    // (one per four after the first), CRC delimiter, ACK (2), EOF (7), intermission (3).
    const double stuffed = (extended ? 54.0 : 34.0) + n;
    return stuffed + std::floor((stuffed - 1.0) / 4.0) + 13.0;
  }
  // CAN FD: arbitration (SOF, identifier, control up to BRS) at the nominal rate, then ESI,
  // DLC, data, stuff count and CRC (17 bits up to 16 bytes, 21 above) at the data rate, the
  // end at the nominal rate; stuff bits at the worst case of one per four.
  // Arbitration: SOF, identifier (11, or 29 with SRR and IDE), RRS, IDE, FDF, res, BRS
  // (17 standard, 36 extended), dynamically stuffed; the data phase: ESI, DLC, the data
  // (dynamically stuffed), the stuff count (4) and the CRC (17 bits up to 16 bytes, 21 above)
  // with their fixed stuff bits (one per four: 6 and 7).
  const double arbitration = extended ? 36.0 : 17.0;
  const double crc_field = len > 16 ? 4.0 + 21.0 + 7.0 : 4.0 + 17.0 + 6.0;
  const double data_phase = (1.0 + 4.0 + n) * 1.25 + crc_field;
  const double ratio = data_bps > 0.0 ? nominal_bps / data_bps : 1.0;
  return arbitration * 1.25 + data_phase * ratio + 13.0;
}

double output_bus_load_percent(const config::OutputConfig& c, const can::DbcDatabase& layout) {
  const double data_bps = c.data_bitrate_bps > 0.0 ? c.data_bitrate_bps : c.bitrate_bps;
  double bits_per_s = 0.0;
  for (const can::DbcMessage& m : layout.messages) {
    double period_ms = c.tick_period_ms;
    const std::vector<config::OutputMessage>& list = c.mapped.empty() ? c.own_schedule : c.mapped;
    // An on-change message at its minimum interval, the most it can send (its heartbeat is
    // never shorter: the loader sees to it).
    for (const config::OutputMessage& o : list)
      if (o.message.name == m.name)
        period_ms = o.on_change
                        ? static_cast<double>(std::min(o.min_interval_ticks, o.period_ticks)) *
                              c.tick_period_ms
                        : o.period_ms;
    const bool fd = m.length > can::kClassicMaxLen;
    bits_per_s +=
        frame_bit_times(m.extended, m.length, fd, c.bitrate_bps, data_bps) / (period_ms * 1e-3);
  }
  return 100.0 * bits_per_s / c.bitrate_bps;
}

std::vector<config::ConfigError> check_outputs(const config::OutputConfig& c) {
  std::vector<config::ConfigError> errors = OutputFrames::check(c);
  if (!errors.empty() || c.listen_only) return errors;
  const OutputFrames frames(c);
  const double load = output_bus_load_percent(c, frames.dbc());
  if (load > c.bus_load_limit_percent) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the outputs load %s at %.0f bit/s to %.1f %% (worst-case stuffing), above "
                  "'outputs.bus_load_limit_percent' %g: lengthen periods or send on change",
                  c.interface.c_str(), c.bitrate_bps, load, c.bus_load_limit_percent);
    errors.push_back({c.file, c.line, c.column, buf});
  }
  return errors;
}

}  // namespace tcestd::daemon
