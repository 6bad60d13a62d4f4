// A drive, as declared in a scenario YAML file (tools/tcsim/scenarios/*.yaml).
//
//   name: launch-slip
//   description: "..."
//   initial: {speed_mps: 0, gear: 1}
//   road: {grade_pct: 0, mu: 1.0}
//   repeat: 1
//   segments:
//     - {duration_s: 3, brake: 0.4, clutch: open}
//     - {duration_s: 10, pedal: 0.5, clutch: 300}           # a clutch torque request, N*m
//     - {duration_s: 20, speed_mps: 25, clutch: lock}       # the driver holds a speed
//     - {duration_s: 30, pedal: 0, gear: neutral, until_speed_below_mps: 5}
//   events:
//     - {at_s: 12.5, pothole: fl}
//   sensors: {cam_drift_v: 0.12, cam_drift_start_s: 60, cam_drift_ramp_s: 600}
//   plant: {wear_per_engagement_um: 2.0, home_at_start: true}
#pragma once

#include "tcestd/config/config.hpp"

#include <optional>
#include <string>
#include <vector>

#include "tcestd/tcsim/actuator.hpp"
#include "tcestd/tcsim/vehicle.hpp"

namespace tcestd::sim {

struct Segment {
  double duration_s = 0.0;
  std::optional<double> pedal;  ///< accelerator 0..1 (constant, or ramps to pedal_end)
  std::optional<double> pedal_end;
  std::optional<double> speed_mps;  ///< a driver model holds this speed instead of a pedal
  double accel_mps2 = 1.5;          ///< how fast the driver's target speed moves
  double brake = 0.0;               ///< brake pedal 0..1
  ClutchRequest clutch = ClutchRequest::kOpen;
  double clutch_nm = 0.0;
  int gear = 0;                     ///< 0 automatic, -1 neutral, 1..8 held
  std::optional<double> grade_pct;  ///< overrides the road's
  std::optional<double> mu;
  std::optional<double> until_speed_above_mps;  ///< segment ends early once crossed
  std::optional<double> until_speed_below_mps;
  int line = 0;
};

struct Event {
  double at_s = 0.0;
  Wheel pothole = Wheel::kFl;
  int line = 0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string path;
  double initial_speed_mps = 0.0;
  int initial_gear = 1;
  double grade_pct = 0.0;
  double mu = 1.0;
  int repeat = 1;
  std::vector<Segment> segments;
  std::vector<Event> events;
  double cam_drift_v = 0.0;  ///< the cam sensor's output drifts by this (Fig. 2.23)
  double cam_drift_start_s = 0.0;
  double cam_drift_ramp_s = 1.0;
  std::optional<double> wear_per_engagement_um;
  std::optional<double> initial_clutch_temp_c;
  /// The controller's end-stop learn at key-on (ControllerTruth::home_at_start); unset: the
  /// vehicle's own (off for vehicle 0, on for the family's).
  std::optional<bool> home_at_start;
  double max_duration_s = 4.0 * 3600.0;  ///< a guard: `until` conditions that never fire
};

/// file:line:col: message, as the configuration loader reports its errors.
using ScenarioError = config::ConfigError;

struct ScenarioLoad {
  Scenario scenario;
  std::vector<ScenarioError> errors;
  bool ok() const { return errors.empty(); }
};

ScenarioLoad load_scenario_text(const std::string& text, const std::string& path);
ScenarioLoad load_scenario(const std::string& path);

}  // namespace tcestd::sim
