// The status replies: the snapshot as `name : value` lines or as one JSON object, written with
// snprintf into the caller's buffer.
#include "tcestd/daemon/status_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "tcestd/can/bus_state.hpp"
#include "tcestd/daemon/learned_state_status.hpp"
#include "tcestd/estimators/inputs.hpp"

namespace tcestd::daemon {
namespace {

// Appends to a fixed buffer; what does not fit is cut off, the text stays NUL-terminated.
class Appender {
 public:
  Appender(char* b, std::size_t n) : b_(b), n_(n) {
    if (n_) b_[0] = '\0';
  }
  void print(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    if (len_ + 1 >= n_) return;
    va_list ap;
    va_start(ap, fmt);
    const int w = std::vsnprintf(b_ + len_, n_ - len_, fmt, ap);
    va_end(ap);
    if (w < 0) return;
    len_ = std::min(len_ + static_cast<std::size_t>(w), n_ - 1);
  }
  /// A JSON number, or null when it is not finite.
  void num(double v) {
    if (std::isfinite(v))
      print("%.9g", v);
    else
      print("null");
  }
  /// `s` as a JSON string, quotes included, escaped as json_string() (state_json.hpp) does:
  /// '"' and '\\' by a backslash, the control characters as \u00XX.
  void json_string(const char* s) {
    print("\"");
    for (; *s; ++s) {
      const unsigned char ch = static_cast<unsigned char>(*s);
      if (ch == '"' || ch == '\\')
        print("\\%c", ch);
      else if (ch < 0x20)
        print("\\u%04x", ch);
      else
        print("%c", ch);
    }
    print("\"");
  }
  std::size_t len() const { return len_; }

 private:
  char* b_;
  std::size_t n_;
  std::size_t len_ = 0;
};

constexpr const char* kHealthNames[16] = {"wheel_speed_missing",
                                          "accel_missing",
                                          "radius_from_nominal_pressure",
                                          "below_min_speed",
                                          "transmission_torque_missing",
                                          "actuator_signal_missing",
                                          "touchpoint_not_estimated",
                                          "mu_not_estimated",
                                          "torque_inactive",
                                          "torque_speed_rejected",
                                          "torque_reinitialized",
                                          "torque_numerical_guard",
                                          "torque_rejected_input",
                                          "torque_disturbed",
                                          "converter_from_characteristic",
                                          "cam_sensor_drift"};
constexpr const char* kClutchNames[] = {"unknown", "open", "overtaken", "slip"};

const char* clutch_name(std::uint8_t c) {
  return c < 4 ? kClutchNames[c] : "?";
}
const char* bus_name(std::uint8_t b) {
  return can::bus_state_name(static_cast<can::BusState>(b));
}
const char* learned_name(std::uint8_t s) {
  return learned_state_status_name(static_cast<LearnedStateStatus>(s));
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns) / 1e9;
}
/// Seconds from `then` to `now`; NaN when `then` is 0 (never).
double age(std::int64_t now, std::int64_t then) {
  return then ? seconds(now - then) : est::kNan;
}

constexpr int kLabel = 19;  ///< the label column's width

void text_estimate(Appender& o, const char* label, const StatusEstimate& e, double scale,
                   const char* fmt, const char* unit) {
  o.print("%-*s : ", kLabel, label);
  if (std::isfinite(e.value))
    o.print(fmt, e.value * scale);
  else
    o.print("-");
  o.print("%s, sd ", unit);
  if (std::isfinite(e.sd))
    o.print(fmt, e.sd * scale);
  else
    o.print("-");
  o.print("%s, %s\n", unit, e.valid ? "valid" : "invalid");
}

void text_bits(Appender& o, const StatusSnapshot& s) {
  o.print("%-*s : 0x%04X", kLabel, "Health", s.health);
  for (unsigned b = 0; b < 16; ++b)
    if (s.health & (1u << b)) o.print(" %s", kHealthNames[b]);
  o.print("\n%-*s :", kLabel, "Stale inputs");
  if (!s.stale_inputs) o.print(" none");
  for (std::size_t r = 0; r < est::kRoleCount && r < 32; ++r)
    if (s.stale_inputs & (1u << r))
      o.print(" %.*s", static_cast<int>(est::kRoleNames[r].size()), est::kRoleNames[r].data());
  o.print("\n");
}

void json_estimate(Appender& o, const char* key, const StatusEstimate& e) {
  o.print("\"%s\":{\"value\":", key);
  o.num(e.value);
  o.print(",\"sd\":");
  o.num(e.sd);
  o.print(",\"valid\":%s}", e.valid ? "true" : "false");
}

void json_bits(Appender& o, const StatusSnapshot& s) {
  o.print("\"health\":{\"bits\":%u,\"names\":[", s.health);
  const char* sep = "";
  for (unsigned b = 0; b < 16; ++b)
    if (s.health & (1u << b)) {
      o.print("%s\"%s\"", sep, kHealthNames[b]);
      sep = ",";
    }
  o.print("]},\"stale_inputs\":[");
  sep = "";
  for (std::size_t r = 0; r < est::kRoleCount && r < 32; ++r)
    if (s.stale_inputs & (1u << r)) {
      o.print("%s\"%.*s\"", sep, static_cast<int>(est::kRoleNames[r].size()),
              est::kRoleNames[r].data());
      sep = ",";
    }
  o.print("],");
}

void json_channels(Appender& o, const StatusSnapshot& s) {
  o.print("\"interfaces\":[");
  for (std::uint32_t i = 0; i < s.channel_count && i < kStatusMaxChannels; ++i) {
    const StatusChannel& c = s.channels[i];
    o.print("%s{\"name\":", i ? "," : "");
    o.json_string(c.name);
    o.print(",\"phase\":\"%s\",\"bus\":\"%s\",\"inputs\":%s,", link_phase_name(c.phase),
            bus_name(c.bus_state), c.inputs ? "true" : "false");
    o.print(
        "\"rx_frames\":%llu,\"rx_drops\":%llu,\"rx_errors\":%llu,\"rx_remote\":%llu,",
        static_cast<unsigned long long>(c.rx_frames), static_cast<unsigned long long>(c.rx_drops),
        static_cast<unsigned long long>(c.rx_errors), static_cast<unsigned long long>(c.rx_remote));
    o.print(
        "\"tx_frames\":%llu,\"tx_drops\":%llu,\"error_frames\":%u,\"events\":%u,\"reopens\":%u}",
        static_cast<unsigned long long>(c.tx_frames), static_cast<unsigned long long>(c.tx_drops),
        c.error_frames, c.events, c.reopens);
  }
  o.print("]");
}

}  // namespace

const char* status_health_name(unsigned bit) {
  return bit < 16 ? kHealthNames[bit] : "?";
}

std::size_t format_status_text(const StatusSnapshot& s, std::int64_t now_ns, char* buf,
                               std::size_t n) {
  Appender o(buf, n);
  using ull = unsigned long long;
  o.print("%-*s : tcestd %s (pid %lld)\n", kLabel, "Version", s.version,
          static_cast<long long>(s.pid));
  o.print("%-*s : %.1f s (%u reload(s))\n", kLabel, "Uptime", seconds(now_ns - s.started_ns),
          s.reloads);
  o.print("%-*s : %s\n", kLabel, "Configuration", s.config_path);
  o.print("%-*s : sha256 %s\n", kLabel, "Configuration hash", s.config_sha256);
  o.print("%-*s : every %.3f ms, %s%s\n", kLabel, "Tick", static_cast<double>(s.period_ns) / 1e6,
          s.triggered ? "on the trigger frame" : "from the timer",
          s.listen_only ? ", listen-only" : "");
  o.print("%-*s : %llu (timer wakes %llu, overruns %llu)\n", kLabel, "Ticks", ull(s.ticks),
          ull(s.timer_wakes), ull(s.overruns));
  o.print("%-*s : mean %lld us, max %lld us\n", kLabel, "Timer jitter",
          static_cast<long long>(s.jitter_mean_ns / 1000),
          static_cast<long long>(s.jitter_max_ns / 1000));
  o.print("%-*s : p99 %lld us, max %lld us (last window)\n", kLabel, "Tick latency",
          static_cast<long long>(s.latency_p99_ns / 1000),
          static_cast<long long>(s.latency_max_ns / 1000));
  const double tick_age = age(now_ns, s.last_tick_ns);
  if (std::isfinite(tick_age))
    o.print("%-*s : %.3f s ago\n", kLabel, "Last tick", tick_age);
  else
    o.print("%-*s : none yet\n", kLabel, "Last tick");
  text_estimate(o, "x_ct", s.x_ct_m, 1e3, "%.3f", " mm");
  text_estimate(o, "T_f", s.t_f_nm, 1.0, "%.1f", " Nm");
  text_estimate(o, "mu_c", s.mu_c, 1.0, "%.4f", "");
  text_estimate(o, "mu table", s.mu_table, 1.0, "%.4f", "");
  o.print("%-*s : %s\n", kLabel, "Clutch state", clutch_name(s.clutch_state));
  text_bits(o, s);
  o.print("%-*s : %s\n", kLabel, "Bus", bus_name(s.bus_state));
  o.print("%-*s : used %llu, unknown %llu, bad %llu\n", kLabel, "Input frames", ull(s.frames_used),
          ull(s.frames_unknown), ull(s.bad_input_frames));
  o.print("%-*s : faults 0x%X, refused %u, lost %u\n", kLabel, "Integrity", s.integrity_faults,
          s.integrity_failures, s.lost_frames);
  for (std::uint32_t i = 0; i < s.channel_count && i < kStatusMaxChannels; ++i) {
    const StatusChannel& c = s.channels[i];
    o.print(
        "%-*s : %s, %s, rx %llu (dropped %llu, errors %llu), tx %llu (dropped %llu), events %u, "
        "reopens %u\n",
        kLabel, c.name, link_phase_name(c.phase), bus_name(c.bus_state), ull(c.rx_frames),
        ull(c.rx_drops), ull(c.rx_errors), ull(c.tx_frames), ull(c.tx_drops), c.events, c.reopens);
  }
  if (!s.learned_enabled) {
    o.print("%-*s : not kept (no state directory)\n", kLabel, "Learned state");
  } else {
    o.print("%-*s : %s, saves %llu (failed %llu%s), ", kLabel, "Learned state",
            learned_name(s.learned_status), ull(s.learned_saves), ull(s.learned_failures),
            s.learned_save_failed ? ", the last one" : "");
    const double saved = age(now_ns, s.learned_saved_ns);
    if (std::isfinite(saved))
      o.print("last saved %.1f s ago\n", saved);
    else
      o.print("not saved yet\n");
  }
  return o.len();
}

std::size_t format_status_json(const StatusSnapshot& s, std::int64_t now_ns, char* buf,
                               std::size_t n) {
  Appender o(buf, n);
  using ull = unsigned long long;
  o.print("{\"version\":\"%s\",\"pid\":%lld,\"uptime_s\":", s.version,
          static_cast<long long>(s.pid));
  o.num(seconds(now_ns - s.started_ns));
  o.print(",\"reloads\":%u,\"config\":{\"path\":", s.reloads);
  o.json_string(s.config_path);
  o.print(",\"sha256\":\"%s\"},", s.config_sha256);
  o.print("\"tick\":{\"period_ns\":%lld,\"triggered\":%s,\"listen_only\":%s,\"ticks\":%llu,",
          static_cast<long long>(s.period_ns), s.triggered ? "true" : "false",
          s.listen_only ? "true" : "false", ull(s.ticks));
  o.print("\"timer_wakes\":%llu,\"overruns\":%llu,\"jitter_mean_ns\":%lld,\"jitter_max_ns\":%lld,",
          ull(s.timer_wakes), ull(s.overruns), static_cast<long long>(s.jitter_mean_ns),
          static_cast<long long>(s.jitter_max_ns));
  o.print("\"latency_p99_ns\":%lld,\"latency_max_ns\":%lld,\"last_tick_age_s\":",
          static_cast<long long>(s.latency_p99_ns), static_cast<long long>(s.latency_max_ns));
  o.num(age(now_ns, s.last_tick_ns));
  o.print("},\"estimates\":{");
  json_estimate(o, "x_ct_m", s.x_ct_m);
  o.print(",");
  json_estimate(o, "t_f_nm", s.t_f_nm);
  o.print(",");
  json_estimate(o, "mu_c", s.mu_c);
  o.print(",");
  json_estimate(o, "mu_table", s.mu_table);
  o.print(",\"clutch_state\":\"%s\",\"valid_bits\":%u},", clutch_name(s.clutch_state),
          s.valid_bits);
  json_bits(o, s);
  o.print("\"bus\":{\"state\":\"%s\",\"frames_used\":%llu,\"frames_unknown\":%llu,",
          bus_name(s.bus_state), ull(s.frames_used), ull(s.frames_unknown));
  o.print(
      "\"bad_input_frames\":%llu,\"integrity_faults\":%u,\"integrity_failures\":%u,"
      "\"lost_frames\":%u,",
      ull(s.bad_input_frames), s.integrity_faults, s.integrity_failures, s.lost_frames);
  json_channels(o, s);
  o.print("},\"learned_state\":{\"kept\":%s,\"status\":\"%s\",\"save_failed\":%s,\"saves\":%llu,",
          s.learned_enabled ? "true" : "false", learned_name(s.learned_status),
          s.learned_save_failed ? "true" : "false", ull(s.learned_saves));
  o.print("\"failures\":%llu,\"last_save_age_s\":", ull(s.learned_failures));
  o.num(age(now_ns, s.learned_saved_ns));
  o.print("}}\n");
  return o.len();
}

}  // namespace tcestd::daemon
