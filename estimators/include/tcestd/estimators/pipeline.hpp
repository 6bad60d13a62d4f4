// The estimation pipeline: one snapshot in, the published outputs out. Stages run in the
// order of the architecture's data flow; each stage is its own estimator class.
// This is the CTM-1 baseline of Chapter 4 (tire radius, speed, clutch state, T_f); later
// estimators replace and extend the stages behind the same step().
#pragma once

#include <array>
#include <cstdint>

#include "tcestd/estimators/inputs.hpp"
#include "tcestd/estimators/outputs.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"
#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/ctm1.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"
#include "tcestd/estimators/torque/vehicle_speed.hpp"

namespace tcestd::est {

inline constexpr std::size_t kMaxGears = 16;

struct DrivelineParams {
  /// (1) engine-to-output ratio per gear, index = gear number (index 0 unused: neutral).
  std::array<double, kMaxGears + 1> gear_ratios{};
  std::uint8_t gear_count = 0;  ///< how many of gear_ratios[1..] are configured
};

struct PipelineParams {
  TireRadiusParams tire;
  VehicleSpeedParams speed;
  ClutchStateParams clutch;
  Ctm1Params ctm1;
  DrivelineParams driveline;
  TouchpointParams touchpoint;  ///< Ch. 2-3 stage (scheme, trigger, friction, actuator)
  std::uint32_t configured_inputs = 0;  ///< bit per Role the configuration provides
};

class Pipeline {
 public:
  using Params = PipelineParams;
  explicit Pipeline(const Params& p);
  Outputs step(const Snapshot& s);
  void reset();
  const Params& params() const { return p_; }

 private:
  double transmission_output_torque(const Snapshot& s, bool& valid) const;

  Params p_;
  TireRadius tire_;
  VehicleSpeed speed_;
  ClutchStateDetector clutch_;
  Ctm1Torque ctm1_;
  TouchpointStage touchpoint_;

  void touchpoint_stage(const Snapshot& s, Outputs& out);
};

}  // namespace tcestd::est
