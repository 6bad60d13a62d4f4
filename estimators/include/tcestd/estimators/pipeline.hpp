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
#include "tcestd/estimators/torque/ctm.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/tire_radius.hpp"
#include "tcestd/estimators/torque/vehicle_params.hpp"
#include "tcestd/estimators/torque/vehicle_speed.hpp"
#include "tcestd/estimators/touchpoint/cam_reference.hpp"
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
  /// The vehicle's values the stages share: share_vehicle copies them into each stage's
  /// Params that holds them (tire, speed, clutch, ctm, slip_comp, ekf.model).
  VehicleParams vehicle;
  TireRadiusParams tire;
  VehicleSpeedParams speed;
  ClutchStateParams clutch;
  CtmParams ctm;
  AccelPhaseParams accel;
  RadiusCompensationParams radius_comp;
  SlipCompensationParams slip_comp;
  EkfUiParams ekf;
  TorqueParams torque;
  DrivelineParams driveline;
  TouchpointParams touchpoint;          ///< Ch. 2-3 stage (scheme, trigger, friction, actuator)
  ClutchFrictionParams friction;        ///< Ch. 6 stage
  std::uint32_t configured_inputs = 0;  ///< bit per Role the configuration provides
  CamReferenceParams cam_reference;     ///< the cam sensor checked at the home stop
};

/// Copies p.vehicle into the Params of each stage that holds it: after the vehicle's values
/// change, before a Pipeline or a stage is built from p.
void share_vehicle(PipelineParams& p);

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
  /// What the driveline stages of one tick hand on to the later ones; nothing in it outlives
  /// the tick.
  struct DrivelineTick {
    TireRadiusOutput radius;
    AccelPhaseOutput phase;
    RadiusCompensationOutput rc;
    bool radius_ok = false;  ///< the radii and their compensation valid
    bool wheels = false;     ///< all four wheel speeds valid
    double w_f = 0.0;        ///< (rad/s) mean front wheel speed
    double w_r = 0.0;        ///< (rad/s) mean rear wheel speed
    ClutchStateOutput clutch{};
    SlipCompensationOutput slip{};
    VehicleSpeedOutput speed;
    double t_to = kNan;  ///< (N m) T_to of (1)
    bool t_to_valid = false;
    double t_f = kNan;     ///< (N m) T_f from the selected model
    double t_f_sd = kNan;  ///< (N m) its SD (the EKF-UI's; NaN from a CTM)
    bool t_f_valid = false;
  };

  // The stages of step(), declared in the order it calls them; each reads what the earlier
  // ones published (in `out`, or in the tick's DrivelineTick).
  /// Stale configured inputs, the not-yet-estimated bits, a shift or traction intervention.
  void input_status_stage(const Snapshot& s, Outputs& out) const;
  /// Stage 1: effective tire radii from pressure, (4.12)-(4.17).
  void tire_radius_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 2: the acceleration phase, the "accelerating" of (4.18) and the estimators' window.
  void acceleration_phase_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 3: compensated radii (4.18)-(4.19) for CTM-2, CTM-3 and the EKF-UI's (5.13).
  void radius_compensation_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 4: axle speeds (bicycle model) and the clutch state, (4.20)-(4.21).
  void clutch_state_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 5: slip compensation (4.22)-(4.23) for CTM-3 and the EKF-UI's slip variant.
  void slip_compensation_stage(const Snapshot& s, DrivelineTick& d);
  /// Stage 6: vehicle speed, (4.11), or (4.24) with v_fc = r_efc w_f + Delta v_f (4.23).
  void vehicle_speed_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 7: the transmission output torque T_to (1) the torque models are driven by.
  void transmission_torque_stage(const Snapshot& s, DrivelineTick& d, Outputs& out) const;
  /// Stage 8: front propeller-shaft torque T_f from the selected model.
  void front_torque_stage(const Snapshot& s, DrivelineTick& d, Outputs& out);
  /// Stage 9: rear propeller-shaft torque from the known transmission output torque, (5.1).
  static void rear_torque_stage(const DrivelineTick& d, Outputs& out);
  /// Stage 10 (Ch. 2-3): the touchpoint, from the actuator's signals and stages 4 and 6.
  void touchpoint_stage(const Snapshot& s, Outputs& out);
  /// Stage 10's cam reading checked at the home stop, and corrected when configured.
  void cam_reference_stage(TouchpointStageInput& in, Outputs& out);
  /// Stage 11 (Ch. 6): F_N, mu_c, the table and the fused torque.
  void friction_stage(Outputs& out);

  /// Stage 8 by the EKF-UI (Ch. 5); by CTM-1, -2 or -3 (Ch. 4).
  void ekf_ui_torque(const Snapshot& s, DrivelineTick& d, Outputs& out);
  void ctm_torque(const Snapshot& s, DrivelineTick& d);
  /// T_to (1) from the engine torque and the torque_ratio role, else the gear's ratio times
  /// the converter's TR; w_r: the mean rear wheel speed (rad/s), for the turbine speed where
  /// the bus has none. from_converter: TR came from the converter characteristic or lock-up.
  double transmission_output_torque(const Snapshot& s, double w_r, bool rear_wheels, bool& valid,
                                    bool& from_converter) const;
  static Sample axle_pressure(const Snapshot& s, Role left, Role right, Role axle);

  Params p_;
  TireRadius tire_;
  AccelerationPhase accel_;
  RadiusCompensation radius_comp_;
  VehicleSpeed speed_;
  ClutchStateDetector clutch_;
  SlipCompensation slip_comp_;
  CtmTorque ctm_;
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
  CamReference cam_ref_;
};

}  // namespace tcestd::est
