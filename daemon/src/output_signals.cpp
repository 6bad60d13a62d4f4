#include "output_signals.hpp"

#include <iterator>

namespace tcestd::daemon::signal_table {
namespace {

using est::Outputs;
namespace valid = est::output_valid;

constexpr Need value(double lo, double hi, double step) {
  return {NeedKind::kValue, lo, hi, step, 0};
}
constexpr Need bits(unsigned n) {
  return {NeedKind::kBits, 0, 0, 0, n};
}
constexpr Need kRollingNeed{NeedKind::kRolling, 0, 0, 0, 0};
constexpr Need kCountNeed{NeedKind::kCount, 0, 0, 0, 0};

constexpr can::SignalLayout intel(std::uint16_t start, std::uint8_t len, bool is_signed,
                                  double factor, double offset = 0.0) {
  return can::SignalLayout{start, len, can::ByteOrder::kIntel, is_signed, factor, offset};
}

// Signal table in frame order. Layout changes are a compatibility break for consumers: keep
// existing positions and add new signals in free bits.
const OutputSignal kSignalTable[] = {
    {"TcTorqueFront", 0, intel(0, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_f_nm; }, valid::kFrontTorque, true,
     "Front propeller-shaft (clutch) torque T_f", value(-4000, 4000, 1.0)},
    {"TcTorqueFrontSd", 0, intel(16, 16, false, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_f_sd_nm; }, valid::kFrontTorque, true,
     "Standard deviation of T_f (not available from CTM-1)", value(0, 1000, 1.0)},
    {"TcTorqueRear", 0, intel(32, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_r_nm; }, valid::kRearTorque, true,
     "Rear propeller-shaft torque T_to - T_f", value(-4000, 4000, 1.0)},
    {"TcTorqueTransOut", 0, intel(48, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_to_nm; }, valid::kRearTorque, true,
     "Transmission output torque T_to", value(-4000, 4000, 1.0)},
    {"TcVehicleSpeed", 1, intel(0, 16, false, 0.01), "m/s",
     [](const Outputs& o, const HealthCounters&) { return o.v_mps; }, valid::kVehicleSpeed, true,
     "Vehicle speed from the tire force balance (4.11)", value(0, 70, 0.02)},
    {"TcRadiusFront", 1, intel(16, 16, false, 1e-5), "m",
     [](const Outputs& o, const HealthCounters&) { return o.r_ef_m; }, valid::kTireRadius, true,
     "Effective front tire radius", value(0.2, 0.6, 1e-4)},
    {"TcRadiusRear", 1, intel(32, 16, false, 1e-5), "m",
     [](const Outputs& o, const HealthCounters&) { return o.r_er_m; }, valid::kTireRadius, true,
     "Effective rear tire radius", value(0.2, 0.6, 1e-4)},
    {"TcSlipSpeed", 1, intel(48, 16, true, 0.1), "rpm",
     [](const Outputs& o, const HealthCounters&) { return o.slip_rpm; }, valid::kSlipSpeed, true,
     "Propeller-shaft slip speed rear minus front (4.20)", value(-1000, 1000, 1.0)},
    {"TcTouchpoint", 2, intel(0, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_ct_m * 1e3; }, valid::kTouchpoint,
     true, "Clutch touchpoint x_ct", value(0, 10, 0.002)},
    {"TcTouchpointOffset", 2, intel(16, 16, true, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_0_m * 1e3; }, valid::kTouchpoint,
     true, "Touchpoint variation x_0", value(-5, 5, 0.002)},
    {"TcFrictionCoeff", 2, intel(32, 16, false, 1e-5), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_c; }, valid::kMuDirect, true,
     "Clutch friction coefficient (6.3)", value(0, 1, 1e-3)},
    {"TcClutchState", 2, intel(48, 4, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.clutch_state); }, 0, false,
     "0 unknown, 1 open, 2 overtaken, 3 slip", bits(2)},
    {"TcTouchpointFlags", 2, intel(52, 8, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.touchpoint_health); }, 0, false,
     "Touchpoint: 1 estimating, 2 held, 4 converged, 8 at bound, 16 inputs rejected, "
     "32 prior (not converged yet: TcTouchpoint is the prior), 64 a gap in the ticks",
     bits(7)},
    {"TcValidBits", 3, intel(0, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.valid_bits); }, 0, false,
     "Validity bit per estimate (docs/outputs.md)", bits(12)},
    {"TcStatusBits", 3, intel(16, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.health); }, 0, false,
     "Estimator status bits (docs/outputs.md)", bits(16)},
    {"TcStaleInputs", 3, intel(32, 16, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.stale_inputs & 0xFFFFu); }, 0,
     false, "Bit per input role configured but not valid", bits(16)},
    {"TcTickCounter", 3, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tick_counter); }, 0, false,
     "Rolling tick counter", kRollingNeed},
    {"TcBadInputFrames", 3, intel(56, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bad_input_frames); }, 0, false,
     "Input frames rejected (wrong length or out of range), saturating at 255", kCountNeed},
    // BUS (base_id + 4): live health of the interfaces and the loop; zero in replay.
    {"TcBusState", 4, intel(0, 4, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bus_state); }, 0, false,
     "0 error-active, 1 warning, 2 passive, 3 bus-off, 4 stopped, 5 down, 6 absent", bits(3)},
    {"TcLearnedState", 4, intel(4, 4, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) {
       return double(h.learned) + (h.learned_save_failed ? 4.0 : 0.0);
     },
     0, false,
     "0 none, 1 restored, 2 defaulted, 3 corrupt file kept aside; +4 while the last save failed",
     bits(3)},
    {"TcBusEvents", 4, intel(8, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.bus_events); }, 0, false,
     "Bus-off, interface down or removed events, saturating at 255", kCountNeed},
    {"TcRxDrops", 4, intel(16, 16, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.rx_drops); }, 0, false,
     "Received frames dropped (socket queue and controller), saturating", kCountNeed},
    {"TcTxDrops", 4, intel(32, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tx_drops); }, 0, false,
     "Output frames dropped (transmit queue full or bus away), saturating at 255", kCountNeed},
    {"TcLatencyMax", 4, intel(40, 8, false, 20.0), "us",
     [](const Outputs&, const HealthCounters& h) { return double(h.latency_max_ns) * 1e-3; }, 0,
     false, "Tick latency, maximum over the last second's ticks (docs/live.md), saturating",
     value(0, 5000, 20.0)},
    {"TcOverruns", 4, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.overruns); }, 0, false,
     "Tick periods missed by the loop, saturating at 255", kCountNeed},
    {"TcLatencyP99", 4, intel(56, 8, false, 20.0), "us",
     [](const Outputs&, const HealthCounters& h) { return double(h.latency_p99_ns) * 1e-3; }, 0,
     false, "Tick latency, 99th percentile over the last second's ticks, saturating",
     value(0, 5000, 20.0)},
    // FRICTION (base_id + 5): the adaptive table of Ch. 6 (docs/friction.md).
    {"TcMuTable", 5, intel(0, 16, false, 1e-5), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_table; }, valid::kMuTable, true,
     "Table friction coefficient at the current slip speed (6.5)", value(0, 1, 1e-3)},
    {"TcMuTableSd", 5, intel(16, 16, false, 1e-6), "",
     [](const Outputs& o, const HealthCounters&) { return o.mu_table_sd; }, valid::kMuTable, true,
     "Standard deviation of TcMuTable from the table's information matrix", value(0, 0.5, 1e-4)},
    {"TcTorqueTable", 5, intel(32, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_c_table_nm; }, valid::kTableTorque,
     true, "Clutch torque n_c mu_table F_N R_ceff (6.1)", value(-4000, 4000, 1.0)},
    {"TcTorqueFused", 5, intel(48, 16, true, 0.25), "Nm",
     [](const Outputs& o, const HealthCounters&) { return o.t_c_fused_nm; }, valid::kFusedTorque,
     true, "TcTorqueFront and TcTorqueTable combined by their variances", value(-4000, 4000, 1.0)},
    // COMMAND (outputs.command_id, control mode only): the backstepping law's voltage (3.16).
    {"TcCmdVoltage", 6, intel(0, 16, true, 0.001), "V",
     [](const Outputs& o, const HealthCounters&) { return o.command_v; }, 0, true,
     "Motor voltage command for the next period; not available when refused", value(-30, 30, 0.01)},
    {"TcCmdFlags", 6, intel(16, 8, false, 1.0), "",
     [](const Outputs& o, const HealthCounters&) { return double(o.command_health); }, 0, false,
     "1 issued, 2 saturated, 4 refused: actuator inputs stale, 8 refused: no fresh position "
     "request, 16 refused: not finite, 32 the estimate adapted",
     bits(6)},
    {"TcCmdCounter", 6, intel(24, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.tick_counter); }, 0, false,
     "Rolling tick counter, as TcTickCounter", kRollingNeed},
    {"TcCmdRequest", 6, intel(32, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.command_request_m * 1e3; }, 0, true,
     "Clutch position request tracked (ball position x_b)", value(0, 10, 0.002)},
    {"TcCmdTouchpoint", 6, intel(48, 16, false, 0.001), "mm",
     [](const Outputs& o, const HealthCounters&) { return o.x_ct_m * 1e3; }, valid::kTouchpoint,
     true, "Touchpoint x_ct of the estimate the law uses", value(0, 10, 0.002)},
    // INTEGRITY (outputs.integrity_id, with message integrity only): docs/outputs.md.
    {"TcIntegrityFaults", 7, intel(0, 24, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.integrity_faults); }, 0, false,
     "Bit per input role whose message refused its last frame (counter or checksum)", bits(24)},
    {"TcIntegrityFailures", 7, intel(24, 16, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.integrity_failures); }, 0, false,
     "Frames refused for checksum, counter value or length, saturating", kCountNeed},
    {"TcCounterRepeats", 7, intel(40, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.counter_repeats); }, 0, false,
     "Frames refused for a repeated counter (a frozen sender), saturating at 255", kCountNeed},
    {"TcCounterJumps", 7, intel(48, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.counter_jumps); }, 0, false,
     "Counter jumps (frames lost before an accepted one), saturating at 255", kCountNeed},
    {"TcLostFrames", 7, intel(56, 8, false, 1.0), "",
     [](const Outputs&, const HealthCounters& h) { return double(h.lost_frames); }, 0, false,
     "Frames missing by the counters, saturating at 255", kCountNeed},
};

}  // namespace

const std::span<const OutputSignal> kSignals{kSignalTable};

const OutputSignal* find_quantity(const std::string& name, std::size_t* index) {
  for (std::size_t i = 0; i < std::size(kSignals); ++i)
    if (name == kSignals[i].name) {
      if (index) *index = i;
      return &kSignals[i];
    }
  return nullptr;
}

}  // namespace tcestd::daemon::signal_table
