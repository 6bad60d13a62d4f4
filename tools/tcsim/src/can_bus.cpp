// The frames on the bus: the messages each ECU sends (one per identifier, each from its own
// clock), their schedule with jitter, arbitration in time order, the encoding of each
// role's value, counter and checksum, and the time a frame takes on the wire.
#include <algorithm>
#include <cmath>
#include <string>

#include "simulator_impl.hpp"
#include "tcestd/can/signal_codec.hpp"

namespace tcestd::sim {

namespace {

constexpr RefSpec kRefSpecs[] = {
    {"TC_TORQUE_SENSOR", "FRONT_SHAFT_TORQUE", RefKind::kFrontShaftTorque},
    {"GNSS_REF", "GNSS_SPEED", RefKind::kGnssSpeed},
};

}  // namespace

using est::Role;

void Simulator::Impl::add_messages(Rng& rng_fixed, std::uint64_t seed) {
  // Messages from the configured input layouts, one per identifier, each from its ECU's clock.
  for (std::size_t r = 0; r < est::kRoleCount; ++r) {
    const auto& role = cfg.inputs[r];
    if (!role.configured) continue;
    auto it = std::find_if(msgs.begin(), msgs.end(), [&](const TxMessage& m) {
      return m.id == role.source.id && m.extended == role.source.extended;
    });
    if (it == msgs.end()) {
      TxMessage m;
      m.id = role.source.id;
      m.extended = role.source.extended;
      m.len = role.source.frame_len;
      m.period_s =
          static_cast<double>(role.source.period_ns > 0 ? role.source.period_ns : 10'000'000) *
          1e-9;
      msgs.push_back(m);
      it = msgs.end() - 1;
    }
    it->period_s = std::min(
        it->period_s,
        static_cast<double>(role.source.period_ns > 0 ? role.source.period_ns : 10'000'000) * 1e-9);
    it->roles.push_back(r);
  }
  for (TxMessage& m : msgs) {
    m.next_s = rng_fixed.uniform(0.05e-3, m.period_s);
    m.drift = 1.0 + p.sensors.clock_drift_ppm * 1e-6 * rng_fixed.uniform(-1.0, 1.0);
  }
  // Reference instruments, after the inputs and from their own stream, so that the inputs'
  // messages draw the same numbers whether the DBC names the instruments or not.
  Rng rng_ref_fixed = stream(seed, 6);
  for (const RefSpec& spec : kRefSpecs) {
    std::string why;
    const auto src = config::find_dbc_signal(cfg, spec.message, spec.signal, why);
    if (!src) continue;
    auto it = std::find_if(msgs.begin(), msgs.end(), [&](const TxMessage& m) {
      return m.id == src->id && m.extended == src->extended;
    });
    if (it == msgs.end()) {
      TxMessage m;
      m.id = src->id;
      m.extended = src->extended;
      m.len = src->frame_len;
      m.period_s = static_cast<double>(src->period_ns > 0 ? src->period_ns : 10'000'000) * 1e-9;
      m.next_s = rng_ref_fixed.uniform(0.05e-3, m.period_s);
      m.drift = 1.0 + p.sensors.clock_drift_ppm * 1e-6 * rng_ref_fixed.uniform(-1.0, 1.0);
      msgs.push_back(m);
      it = msgs.end() - 1;
    }
    it->refs.push_back(refs.size());
    refs.push_back({*src, spec.kind});
  }
  // The sender's counter and checksum, as the configuration declares them (`integrity`).
  for (TxMessage& m : msgs)
    for (const config::MessageIntegrity& mi : cfg.integrity)
      if (mi.id == m.id && mi.extended == m.extended) m.integrity = &mi.spec;
}

void Simulator::Impl::schedule_frames(double t_end, Sink& sink) {
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    TxMessage& m = msgs[i];
    while (m.next_s <= t_end) {
      const double jitter = rng_can.uniform(-p.sensors.tx_jitter_s, p.sensors.tx_jitter_s);
      ready.push_back({std::max(0.0, m.next_s + jitter + p.sensors.tx_jitter_s), i});
      m.next_s += m.period_s * m.drift;
    }
  }
  if (ready.empty()) return;
  // Arbitration: in time order, and a frame waits while the bus carries another.
  std::sort(ready.begin(), ready.end(), [&](const Ready& a, const Ready& b) {
    return a.t_s != b.t_s ? a.t_s < b.t_s : msgs[a.msg].id < msgs[b.msg].id;
  });
  for (const Ready& r : ready) {
    const TxMessage& m = msgs[r.msg];
    can::Frame f;
    f.id = m.id;
    f.extended = m.extended;
    f.len = m.len;
    for (std::size_t role : m.roles) {
      const auto& src = cfg.inputs[role].source;
      const double si = role_value(static_cast<Role>(role), r.t_s);
      can::encode(src.layout, f.data.data(), f.len, (si - src.si_offset) / src.si_scale);
    }
    for (std::size_t k : m.refs) {
      const auto& src = refs[k].src;
      const double si = ref_value(refs[k].kind);
      can::encode(src.layout, f.data.data(), f.len, (si - src.si_offset) / src.si_scale);
    }
    if (m.integrity) {
      can::seal_frame(*m.integrity, f, m.counter);
      msgs[r.msg].counter = can::next_counter(m.integrity->counter, m.counter);
    }
    // 8-byte classic frame with stuffing: about 125 bits; 29-bit ids 20 more.
    const double bits = 47.0 + 8.0 * m.len * 1.1 + (m.extended ? 20.0 : 0.0);
    const double start = std::max(r.t_s, bus_free_s);
    bus_free_s = start + bits / p.sensors.bitrate_bps;
    const auto ns = static_cast<std::int64_t>(std::llround(bus_free_s * 1e9 / 1000.0)) * 1000;
    sink.on_frame(kLogEpochNs + ns, f);
    ++frames;
  }
  ready.clear();
}

}  // namespace tcestd::sim
