// The readers of the configuration's sections (docs/configuration.md) and of their parts, each
// in the file named beside it, in the order load_config_text (loader.cpp) reads the sections.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <vector>

#include "dbc_sources.hpp"
#include "readers.hpp"
#include "tcestd/config/config.hpp"

namespace tcestd::config::detail {

/// `can` (can.cpp): the interfaces, listed once each, and `fd`.
void parse_can(MapView& can_view, Config& c);

/// `tick` (tick.cpp): the period, the gap limit and the frame that triggers a tick.
void parse_tick(MapView& t, const std::vector<LoadedDbc>& dbcs, TickConfig& tick);

/// `inputs` (inputs.cpp): every role under `inputs`, then the roles that share a frame.
/// `root` places the error of a missing `inputs`.
void parse_inputs(const Ctx& ctx, const YAML::Node& root, const YAML::Node& inputs,
                  const std::vector<LoadedDbc>& dbcs, Config& c);

/// `integrity` (integrity.cpp): the counter and checksum of each message checked on receipt.
void parse_integrity(const Ctx& ctx, const YAML::Node& node, const std::vector<LoadedDbc>& dbcs,
                     Config& c);

/// A counter's bits, step and wrap (integrity.cpp), of an input's or an output's message.
void parse_counter(MapView& m, const can::DbcMessage* msg, can::CounterSpec& c);
/// A checksum's algorithm, bits and parameters (integrity.cpp).
void parse_checksum(MapView& m, const can::DbcMessage* msg, std::uint8_t frame_len,
                    can::ChecksumSpec& k);
/// A checksum's start value, final XOR, extra inputs and data ID (integrity.cpp).
void checksum_parameters(MapView& m, std::uint64_t max_value, std::uint64_t max_data_id,
                         can::ChecksumSpec& k);

/// `vehicle` with its `converter`, and `tires` (vehicle.cpp).
void parse_vehicle(MapView& v, Config& c);
void parse_tires(MapView& t, est::PipelineParams& p);

/// `actuator` (actuator.cpp): motor, reduction, cam and ball ramp, clutch spring.
void parse_actuator(MapView& a, est::ActuatorParams& p);
/// A cam profile g(theta_2) of (3.3), four finite numbers h_0..h_3 (actuator.cpp); false with
/// `h` unchanged otherwise.
bool cam_polynomial(const YAML::Node& n, std::array<double, 4>& h);

/// `estimators` (estimators.cpp), with `estimators.touchpoint` (touchpoint.cpp) and
/// `estimators.friction` (friction.cpp). `actuator`: the `actuator` section as read, whose cam
/// the touchpoint's old key `backstepping.cam_poly_m` is checked against.
void parse_estimators(MapView& e, const est::ActuatorParams& actuator, est::PipelineParams& p);
void parse_touchpoint(MapView& t, const est::ActuatorParams& actuator, est::TouchpointParams& p);
void parse_friction(MapView& f, est::ClutchFrictionParams& p);
/// `estimators.cam_reference` (cam_reference.cpp): the cam sensor checked at the home stop.
void parse_cam_reference(MapView& c, est::CamReferenceParams& p);

/// `outputs` (outputs.cpp): identifiers, bitrates and the bus-load limit, control mode's
/// command; `outputs.messages` (output_messages.cpp) and `outputs.protection`
/// (output_protection.cpp).
void parse_outputs(MapView& o, const std::vector<LoadedDbc>& dbcs, Config& c);
void parse_output_messages(MapView& o, const std::vector<LoadedDbc>& dbcs, Config& c);
bool parse_protection(MapView& p, can::ChecksumSpec& k, std::uint16_t& wrap);
void protect_own_frames(const Ctx& ctx, const YAML::Mark& at, const can::ChecksumSpec& k,
                        std::uint16_t wrap, Config& c);

/// `live` (live.cpp): memory locking, priority, bus-off restart, state saving, buffers.
void parse_live(MapView& l, LiveConfig& live);

/// `logging` (logging.cpp): the log level of every command that loads the file.
void parse_logging(MapView& l, LoggingConfig& logging);

/// The values several estimators share, copied into each one's Params (shared_parameters.cpp).
void share_parameters(Config& c);

}  // namespace tcestd::config::detail
