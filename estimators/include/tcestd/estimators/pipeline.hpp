// The estimation pipeline: one snapshot in, the published outputs out. Stages run in the
// order of the architecture's data flow; each stage is its own estimator class.
// Driveline side of Chapters 4-5: tire radius, acceleration phase, radius compensation
// (CTM-2), clutch state, slip compensation (CTM-3), vehicle speed, then T_f from the model the
// configuration selects (CTM-1, CTM-2, CTM-3 or the EKF-UI, the default).
#pragma once

#include <limits>

#include <array>
#include <cstdint>
#include <string_view>

#include "tcestd/estimators/friction/adaptive_table.hpp"
#include "tcestd/estimators/friction/mu_direct.hpp"
#include "tcestd/estimators/friction/torque_fusion.hpp"
#include "tcestd/estimators/inputs.hpp"
#include "tcestd/estimators/outputs.hpp"
#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/compensation.hpp"
#include "tcestd/estimators/torque/converter.hpp"
#include "tcestd/estimators/torque/ctm1.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"
#include "tcestd/estimators/torque/vehicle_speed.hpp"
#include "tcestd/estimators/touchpoint/touchpoint_stage.hpp"

namespace tcestd::est {

inline constexpr std::size_t kMaxGears = 16;

struct DrivelineParams {
  /// (1) engine-to-output ratio per gear, index = gear number (index 0 unused: neutral).
  std::array<double, kMaxGears + 1> gear_ratios{};
  std::uint8_t gear_count = 0;  ///< how many of gear_ratios[1..] are configured
  /// (1) the engine torque the ECM reports times this is the torque T_to is built from; an
  /// ECM's torque model is a calibration, not a measurement (`tcestd calibrate` fits it).
  double engine_torque_scale = 1.0;
  /// (1) differential efficiencies while driving: the wheels get eta i_d T of the shaft
  /// torque T. 1 is the text's (4.2), (5.1)-(5.3); docs/torque.md "Losses at the wheels".
  double front_diff_efficiency = 1.0;
  double rear_diff_efficiency = 1.0;
  /// Rolling resistance (4.7) as a moment at each wheel, (a_r + b_r v^2) F_z r per wheel with
  /// the static axle loads, in place of the text's force on the body in (4.9) and (5.6): a
  /// free-rolling wheel then carries no slip force and a driven one carries the moment too.
  bool rolling_at_wheels = false;
  /// The converter's TR(SR) (vehicle.converter): multiplies the gear's ratio where the bus
  /// has no valid torque_ratio (docs/torque.md, "The converter characteristic").
  ConverterParams converter;
};

/// Which clutch torque model publishes T_f (estimators.torque.model).
enum class TorqueModel : std::uint8_t { kCtm1, kCtm2, kCtm3, kEkfUi };
inline constexpr std::array<std::string_view, 4> kTorqueModelNames = {"ctm1", "ctm2", "ctm3",
                                                                      "ekf_ui"};

struct TorqueParams {
  TorqueModel model = TorqueModel::kEkfUi;
  double ekf_min_speed_mps = 1.0;  ///< (m/s) the EKF-UI runs above this estimated speed
};

/// Chapter 6 (estimators.friction): direct mu (6.1)-(6.3), the RLS table (6.4)-(6.12) and the
/// fused clutch torque (docs/friction.md).
struct ClutchFrictionParams {
  bool enabled = true;
  MuDirectParams direct;      ///< geometry n_c, R_ci, R_co and the (6.3) window
  AdaptiveTableParams table;  ///< nodes, forgetting, floor
  bool fuse = true;           ///< publish T_f fused with the table torque, (F.1)-(F.2)
  /// (F.1)-(F.2); its min_normal_force_n is taken from direct's (the (6.3) floor).
  TorqueFusionParams fusion;
  double normal_force_sd_floor_n = 50.0;  ///< (N) added to k_c SD(x_ct) in the table torque's SD
};

/// What the pipeline has learned and the learned-state file keeps.
struct PipelineLearnedState {
  AdaptiveTouchpoint::LearnedState touchpoint;
  AdaptiveTableState table;
  std::uint64_t engagements = 0;  ///< slip phases that taught the table
  /// (N m^2) m of (F.2), the fused torque's running mean square disagreement; NaN when the
  /// file predates it (schema 1): the fusion then starts from its configured prior.
  double fusion_mean_square_nm2 = std::numeric_limits<double>::quiet_NaN();
  /// The backstepping scheme's state (schema 3); applied only when it is the configured
  /// scheme. has_backstepping false: the file predates it, the scheme starts from its prior.
  DeadbeatBackstepping::LearnedState backstepping;
  bool has_backstepping = false;
  /// false: the file holds no touchpoint (cleared by `tcestd state reset --part touchpoint`):
  /// the adaptive and backstepping schemes start from their configured priors.
  bool has_touchpoint = true;
  /// false: the file holds no table (`--part table`): the table and the engagement count
  /// start from the configuration.
  bool has_table = true;
};

struct PipelineParams {
  TireRadiusParams tire;
  VehicleSpeedParams speed;
  ClutchStateParams clutch;
  Ctm1Params ctm1;
  AccelPhaseParams accel;
  RadiusCompensationParams radius_comp;
  SlipCompensationParams slip_comp;
  EkfUiParams ekf;
  TorqueParams torque;
  DrivelineParams driveline;
  TouchpointParams touchpoint;          ///< Ch. 2-3 stage (scheme, trigger, friction, actuator)
  ClutchFrictionParams friction;        ///< Ch. 6 stage
  std::uint32_t configured_inputs = 0;  ///< bit per Role the configuration provides
};

class Pipeline {
 public:
  using Params = PipelineParams;
  explicit Pipeline(const Params& p);
  Outputs step(const Snapshot& s);
  void reset();
  const Params& params() const { return p_; }

  /// Learned state for the state file (get after any tick; set before the first).
  PipelineLearnedState learned_state() const;
  /// Adopt a learned state; false (nothing changed) when it does not fit this configuration.
  bool set_learned_state(const PipelineLearnedState& s);
  /// Completed slip phases that taught the table: the daemon saves the state when it rises.
  std::uint64_t engagements() const { return engagements_; }

 private:
  /// T_to (1) from the engine torque and the torque_ratio role, else the gear's ratio times
  /// the converter's TR; w_r: the mean rear wheel speed (rad/s), for the turbine speed where
  /// the bus has none. from_converter: TR came from the converter characteristic or lock-up.
  double transmission_output_torque(const Snapshot& s, double w_r, bool rear_wheels, bool& valid,
                                    bool& from_converter) const;

  Params p_;
  TireRadius tire_;
  AccelerationPhase accel_;
  RadiusCompensation radius_comp_;
  VehicleSpeed speed_;
  ClutchStateDetector clutch_;
  SlipCompensation slip_comp_;
  Ctm1Torque ctm1_;
  EkfUi ekf_;
  ClutchState last_clutch_ = ClutchState::kUnknown;
  /// (V) the last tick's estimated touchpoint in cam volts (NaN: none, or only the prior):
  /// the clutch state's open threshold follows it (it runs before the touchpoint stage).
  double touchpoint_cam_v_ = kNan;
  TouchpointStage touchpoint_;

  MuDirect mu_;
  AdaptiveTable table_;
  TorqueFusion fusion_;
  std::uint64_t engagements_ = 0;
  bool learned_this_phase_ = false;
  double ball_m_ = 0.0;
  bool ball_valid_ = false;

  static Sample axle_pressure(const Snapshot& s, Role left, Role right, Role axle);
  void touchpoint_stage(const Snapshot& s, Outputs& out);
  void friction_stage(Outputs& out);
};

}  // namespace tcestd::est
