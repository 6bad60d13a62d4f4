// The CAN bus of vehicle n (family.hpp draw_bus): the messages of every input role and of the
// reference instruments, their identifiers, periods, byte orders and encodings, and the
// counters and checksums that protect them.
#include "tcestd/tcsim/family.hpp"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "family_draw.hpp"

namespace tcestd::sim {

using namespace family;

double BusSignal::minimum() const {
  const double raw = is_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
  return raw * factor + offset;
}
double BusSignal::maximum() const {
  const double raw = is_signed ? std::ldexp(1.0, bits - 1) - 1.0 : std::ldexp(1.0, bits) - 1.0;
  return raw * factor + offset;
}

namespace {

struct Encoding {
  const char* unit;
  int bits;
  bool is_signed;
  double factor;
  double offset;
};

BusSignal make_signal(const char* name, const char* role, const Encoding& e) {
  BusSignal s;
  s.name = name;
  s.role = role;
  s.unit = e.unit;
  s.bits = e.bits;
  s.is_signed = e.is_signed;
  s.factor = e.factor;
  s.offset = e.offset;
  return s;
}

BusMessage message(const char* name, const char* sender) {
  BusMessage m;
  m.name = name;
  m.sender = sender;
  return m;
}

// Start bits: each signal in whole bytes, in order; Intel's start bit is the LSB (bit 0 of
// its first byte), Motorola's the MSB of its first byte with the LSB at bit 0 of its last.
void place(BusMessage& m) {
  int byte = 0;
  for (BusSignal& s : m.signals) {
    const int nbytes = (s.bits + 7) / 8;
    s.start_bit = m.motorola ? 8 * byte + (s.bits - 1) - 8 * (nbytes - 1) : 8 * byte;
    byte += nbytes;
  }
}

// Counters and checksums, as production ECUs protect their frames (docs/tcsim.md "The
// vehicle family"): drawn per input message from a stream of their own, in the bytes its
// signals leave free, so that the signals and every other draw stay as they were. A counter
// of 4 bits in the first free byte, a checksum in the last byte: Toyota's kind of sum (a
// per-message constant, the identifier and the length), an XOR, or one of the CRC-8s.
void draw_integrity(std::uint64_t n, BusLayout& bus) {
  Rng r = vstream(n, kIntegrity);
  for (BusMessage& m : bus.messages) {
    int used = 0;
    for (const BusSignal& s : m.signals) {
      if (s.role.rfind("ref:", 0) == 0) used = 8;  // a reference instrument: left plain
      used += (s.bits + 7) / 8;
    }
    const int free = 8 - used;
    if (free < 1) continue;
    const bool counter = r.uniform() < 0.7;
    const bool checksum = r.uniform() < 0.6 && (!counter || free >= 2);
    if (counter) {
      BusSignal c = make_signal("COUNTER", "integrity:counter", {"", 4, false, 1.0, 0.0});
      c.start_bit = m.motorola ? 8 * used + 3 : 8 * used;
      m.signals.push_back(c);
    }
    if (!checksum) continue;
    static constexpr const char* kAlgorithms[] = {"sum", "xor", "crc8_sae_j1850", "crc8_h2f"};
    m.checksum = kAlgorithms[r.next() % 4];
    if (m.checksum == std::string("sum")) {
      m.checksum_init = static_cast<int>(r.next() % 256);
      m.checksum_id_length = r.uniform() < 0.5;
    }
    BusSignal k = make_signal("CHECKSUM", "integrity:checksum", {"", 8, false, 1.0, 0.0});
    k.start_bit = m.motorola ? 63 : 56;
    m.signals.push_back(k);
  }
}

}  // namespace

BusLayout draw_bus(std::uint64_t n, const PlantParams& p) {
  Rng r = vstream(n, kBus);
  BusLayout bus;
  const bool vary = n != 0;
  // The example's encodings first in each list: vehicle 0 takes them.
  const auto choose = [&](std::initializer_list<Encoding> xs) {
    const std::size_t k = vary ? r.next() % xs.size() : 0;
    return *(xs.begin() + k);
  };
  const auto period = [&](std::initializer_list<int> xs) {
    const std::size_t k = vary ? r.next() % xs.size() : 0;
    return *(xs.begin() + k);
  };
  // Identifiers: each message in its own band of the 11-bit space (the outputs' 0x6A0-0x6A6
  // are outside every band), or a 29-bit id with probability 0.3.
  const auto ident = [&](BusMessage& m, std::uint32_t std_id, std::uint32_t band_lo,
                         std::uint32_t band_hi) {
    if (!vary) {
      m.id = std_id;
      return;
    }
    m.extended = r.uniform() < 0.3;
    m.id = m.extended ? 0x18000000u + static_cast<std::uint32_t>(r.next() % 0x00FFFFFFu)
                      : band_lo + static_cast<std::uint32_t>(r.next() % (band_hi - band_lo));
  };
  const auto order = [&](BusMessage& m, bool example) {
    m.motorola = vary ? r.uniform() < 0.5 : example;
  };

  // The front shaft's torque can reach 60 % of the gearbox output's largest (first gear,
  // converter at stall): the torque sensor's scale covers it.
  const PowertrainTruth& pt = p.powertrain;
  const double peak_nm = *std::max_element(pt.full_load_nm.begin(), pt.full_load_nm.end());
  const double t_f_max = 0.6 * peak_nm * pt.gear_ratios[1] * pt.tc_ratio[0];

  BusMessage ws = message("WHEEL_SPEEDS", "ABS");
  ident(ws, 176, 0x080, 0x100);
  order(ws, false);
  ws.period_ms = period({10, 20});
  const Encoding wse = choose({{"rad/s", 16, false, 0.01, 0.0},
                               {"rad/s", 16, false, 0.005, 0.0},
                               {"rpm", 16, false, 0.1, 0.0},
                               {"deg/s", 16, false, 0.5, 0.0}});
  ws.signals = {make_signal("WHL_SPD_FL", "wheel_speed_fl", wse),
                make_signal("WHL_SPD_FR", "wheel_speed_fr", wse),
                make_signal("WHL_SPD_RL", "wheel_speed_rl", wse),
                make_signal("WHL_SPD_RR", "wheel_speed_rr", wse)};

  BusMessage vd = message("VEH_DYNAMICS", "ABS");
  ident(vd, 192, 0x100, 0x180);
  order(vd, false);
  vd.period_ms = period({10, 20});
  vd.signals = {
      make_signal("LONG_ACCEL", "accel_x",
                  choose({{"m/s^2", 16, true, 0.001, 0.0},
                          {"g", 16, true, 0.0001, 0.0},
                          {"m/s^2", 12, true, 0.01, 0.0}})),
      make_signal("YAW_RATE", "yaw_rate",
                  choose({{"rad/s", 16, true, 0.0001, 0.0}, {"deg/s", 16, true, 0.01, 0.0}})),
      make_signal("STEER_ANGLE", "steering_angle",
                  choose({{"rad", 16, true, 0.001, 0.0}, {"deg", 16, true, 0.1, 0.0}})),
      make_signal("BRAKE_SW", "brake_switch", {"", 1, false, 1.0, 0.0})};

  BusMessage en = message("ENGINE", "ECM");
  ident(en, 416, 0x180, 0x280);
  order(en, false);
  en.period_ms = period({20, 10, 25});
  en.signals = {make_signal("ENG_TORQUE", "engine_torque",
                            choose({{"Nm", 16, true, 0.1, 0.0},
                                    {"Nm", 12, false, 1.0, -500.0},
                                    {"Nm", 16, true, 0.25, 0.0}})),
                make_signal("TORQUE_RATIO", "torque_ratio",
                            choose({{"", 16, false, 0.001, 0.0}, {"", 12, false, 0.01, 0.0}})),
                make_signal("GEAR", "gear", {"", 4, false, 1.0, 0.0})};

  BusMessage ac = message("TC_ACTUATOR", "TCCM");
  ident(ac, 704, 0x280, 0x380);
  order(ac, true);
  ac.period_ms = period({10, 5});
  ac.signals = {make_signal("MOTOR_VOLTAGE", "motor_voltage",
                            choose({{"V", 16, true, 0.001, 0.0}, {"mV", 16, true, 1.0, 0.0}})),
                make_signal("CAM_POSITION", "cam_position",
                            choose({{"V", 16, false, 0.0001, 0.0},
                                    {"mV", 13, false, 1.0, 0.0},
                                    {"V", 12, false, 0.00125, 0.0}})),
                make_signal("MOTOR_BRAKE", "motor_brake", {"", 1, false, 1.0, 0.0})};

  BusMessage tp = message("TIRE_PRESSURE", "TPMS");
  ident(tp, 992, 0x380, 0x480);
  order(tp, false);
  tp.period_ms = period({1000, 500});
  const Encoding tpe = choose({{"kPa", 16, false, 0.1, 0.0},
                               {"bar", 16, false, 0.001, 0.0},
                               {"psi", 16, false, 0.05, 0.0}});
  tp.signals = {make_signal("TP_FRONT", "tire_pressure_front", tpe),
                make_signal("TP_REAR", "tire_pressure_rear", tpe)};

  BusMessage tq = message("TC_TORQUE_SENSOR", "TQSENS");
  ident(tq, 712, 0x480, 0x580);
  order(tq, false);
  tq.period_ms = 10;
  const Encoding tqe = t_f_max < 3000.0
                           ? choose({{"Nm", 16, true, 0.1, 0.0}, {"Nm", 16, true, 0.2, 0.0}})
                           : choose({{"Nm", 16, true, 0.2, 0.0}, {"Nm", 16, true, 0.5, 0.0}});
  tq.signals = {make_signal("FRONT_SHAFT_TORQUE", "ref:torque", tqe)};

  BusMessage gn = message("GNSS_REF", "GNSS");
  ident(gn, 768, 0x580, 0x690);
  order(gn, false);
  gn.period_ms = 10;
  gn.signals = {
      make_signal("GNSS_SPEED", "ref:speed",
                  choose({{"m/s", 16, false, 0.002, 0.0}, {"m/s", 16, false, 0.005, 0.0}}))};

  bus.messages = {ws, vd, en, ac, tp, tq, gn};
  for (BusMessage& m : bus.messages) {
    if (vary)  // the order of the signals in the frame, drawn too
      for (std::size_t k = m.signals.size(); k > 1; --k)
        std::swap(m.signals[k - 1], m.signals[r.next() % k]);
    place(m);
  }
  if (vary) draw_integrity(n, bus);

  // The engine and turbine speeds and the lock-up bit (vehicle.converter's inputs) in a
  // message of their own from their own stream, so the messages above keep their draws.
  Rng rt = vstream(n, kTransSpeedsBus);
  BusMessage ts = message("TRANS_SPEEDS", "TCM");
  ts.id = 420;
  if (vary) {
    const auto taken = [&bus](const BusMessage& x) {
      return std::any_of(bus.messages.begin(), bus.messages.end(), [&x](const BusMessage& m) {
        return m.id == x.id && m.extended == x.extended;
      });
    };
    do {
      ts.extended = rt.uniform() < 0.3;
      ts.id = ts.extended ? 0x18000000u + static_cast<std::uint32_t>(rt.next() % 0x00FFFFFFu)
                          : 0x180u + static_cast<std::uint32_t>(rt.next() % 0x100u);
    } while (taken(ts));
    ts.motorola = rt.uniform() < 0.5;
  }
  const std::initializer_list<Encoding> speeds = {{"rpm", 16, false, 0.25, 0.0},
                                                  {"rpm", 16, false, 0.5, 0.0},
                                                  {"rad/s", 16, false, 0.025, 0.0}};
  const Encoding se = *(speeds.begin() + (vary ? rt.next() % speeds.size() : 0));
  ts.period_ms = vary ? (rt.uniform() < 0.5 ? 20 : 10) : 20;
  ts.signals = {make_signal("ENG_SPEED", "engine_speed", se),
                make_signal("TURBINE_SPEED", "turbine_speed", se),
                make_signal("TCC_LOCKED", "converter_locked", {"", 1, false, 1.0, 0.0})};
  if (vary)
    for (std::size_t k = ts.signals.size(); k > 1; --k)
      std::swap(ts.signals[k - 1], ts.signals[rt.next() % k]);
  place(ts);
  bus.messages.push_back(ts);
  return bus;
}

}  // namespace tcestd::sim
