// The vehicle family (docs/tcsim.md "The vehicle family"): `tcsim --vehicle N` draws a whole
// vehicle, its plant and its CAN bus, from documented plausible ranges, and writes what its
// maker would hand over: a DBC and a design-data configuration with drawing tolerances.
//
// Vehicle 0 is PlantParams{} (the example pickup of config/examples/example_4wd.yaml). Every
// other vehicle comes from per-purpose SplitMix64 streams keyed by N (tcsim/rng.hpp), so a
// vehicle is the same on any machine and independent of `--seed`, the drive's noise seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/tcsim/params.hpp"

namespace tcestd::sim {

/// The plant of vehicle n; n = 0 returns PlantParams{} exactly.
PlantParams draw_vehicle(std::uint64_t n);

/// One signal of a drawn bus message, in DBC terms.
struct BusSignal {
  std::string name;
  std::string role;  ///< the configuration's input role, or a reference ("ref:torque", "ref:speed")
  std::string unit;  ///< DBC unit, one the configuration converts (docs/configuration.md)
  int bits = 16;
  bool is_signed = false;
  double factor = 1.0;  ///< physical = raw * factor + offset
  double offset = 0.0;
  int start_bit = 0;       ///< DBC start bit: LSB for Intel, MSB (sawtooth numbering) for Motorola
  double minimum() const;  ///< physical value of the smallest raw value
  double maximum() const;  ///< physical value of the largest raw value
};

struct BusMessage {
  std::string name;
  std::string sender;
  std::uint32_t id = 0;  ///< 11-bit, or 29-bit when extended
  bool extended = false;
  bool motorola = false;  ///< every signal of the message in one byte order
  int period_ms = 10;
  std::vector<BusSignal> signals;  ///< with COUNTER / CHECKSUM (roles "integrity:...") if drawn
  /// The CHECKSUM signal's algorithm (the configuration's word), "" without one.
  std::string checksum;
  int checksum_init = 0;            ///< a sum's per-message constant
  bool checksum_id_length = false;  ///< a sum over the identifier and length too (Toyota's)
};

/// The CAN bus of a vehicle: every input role and the calibration car's two reference
/// instruments (TC_TORQUE_SENSOR.FRONT_SHAFT_TORQUE, GNSS_REF.GNSS_SPEED).
struct BusLayout {
  std::vector<BusMessage> messages;
};

/// The bus of vehicle n (n = 0: config/examples/example_4wd.dbc's identifiers, periods,
/// byte orders and encodings, the signals packed in whole bytes; drawn for the others); `p`
/// is the vehicle's plant, whose signal ranges the scales cover.
BusLayout draw_bus(std::uint64_t n, const PlantParams& p);

/// A DBC file of the layout (strict: check-config --strict-dbc reads it without a warning).
std::string write_dbc(std::uint64_t n, const BusLayout& bus);

/// One line of the vehicle's key values (mass, gears, tone wheel and ABS method, cam range,
/// structural variants, identifiers), as `tcsim --write-vehicle` prints it.
std::string describe_vehicle(std::uint64_t n, const PlantParams& p, const BusLayout& bus);

/// The maker's design-data configuration of vehicle n: example_yaml (the text of
/// config/examples/example_4wd.yaml, whose schema and estimator sections it keeps) with the
/// vehicle's design values perturbed by drawing tolerances from a stream of their own, its
/// inputs mapped onto `bus`, and `dbc` naming dbc_file. Throws std::runtime_error when
/// example_yaml is not the example's schema.
std::string write_design_yaml(std::uint64_t n, const PlantParams& p, const BusLayout& bus,
                              const std::string& example_yaml, const std::string& dbc_file);

}  // namespace tcestd::sim
