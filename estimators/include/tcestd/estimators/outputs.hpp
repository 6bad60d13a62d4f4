// What the pipeline publishes each tick. Every estimate carries a validity bit; a value whose
// bit is clear is not to be used (it is written as "nan" in CSV and as the signal's
// not-available raw value on CAN). Health bits: docs/outputs.md "Health convention".
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "tcestd/estimators/torque/clutch_state.hpp"
#include "tcestd/estimators/torque/ekf_ui.hpp"

namespace tcestd::est {

/// Bits of Outputs::valid_bits: which of its estimates may be used.
namespace output_valid {
inline constexpr std::uint16_t kVehicleSpeed = 1u << 0;
inline constexpr std::uint16_t kTireRadius = 1u << 1;
inline constexpr std::uint16_t kClutchState = 1u << 2;
inline constexpr std::uint16_t kSlipSpeed = 1u << 3;
inline constexpr std::uint16_t kFrontTorque = 1u << 4;
inline constexpr std::uint16_t kRearTorque = 1u << 5;
inline constexpr std::uint16_t kTouchpoint = 1u << 6;
inline constexpr std::uint16_t kMuDirect = 1u << 7;      ///< mu_c (6.3), fresh or held
inline constexpr std::uint16_t kNormalForce = 1u << 8;   ///< F_N = k_c (x_b - x_ct)
inline constexpr std::uint16_t kMuTable = 1u << 9;       ///< table mu and its SD (6.5)
inline constexpr std::uint16_t kTableTorque = 1u << 10;  ///< n_c mu_table F_N R_ceff (6.1)
inline constexpr std::uint16_t kFusedTorque = 1u << 11;  ///< T_f and the table torque fused
}  // namespace output_valid

/// Bits of Outputs::health: why an estimate is degraded or missing.
namespace output_health {
inline constexpr std::uint16_t kWheelSpeedMissing = 1u << 0;
inline constexpr std::uint16_t kAccelMissing = 1u << 1;
inline constexpr std::uint16_t kRadiusFromNominalPressure = 1u << 2;
inline constexpr std::uint16_t kBelowMinSpeed = 1u << 3;
inline constexpr std::uint16_t kTransmissionTorqueMissing = 1u << 4;
inline constexpr std::uint16_t kActuatorSignalMissing = 1u << 5;
inline constexpr std::uint16_t kTouchpointNotEstimated =
    1u << 6;                                               ///< no valid touchpoint estimate (yet)
inline constexpr std::uint16_t kMuNotEstimated = 1u << 7;  ///< no mu_c (6.3) yet (none since start)
/// Clutch engaged but outside the torque estimator's window (not accelerating, braking, below
/// its minimum speed): T_f is withheld (EKF-UI; the CTMs compute wherever engaged and moving).
inline constexpr std::uint16_t kTorqueInactive = 1u << 8;
/// EKF-UI: the speed measurement failed its innovation gate at this tick (T_f from w_f alone).
inline constexpr std::uint16_t kTorqueSpeedRejected = 1u << 9;
/// EKF-UI: (re)initialised at this tick (first tick of a window, engagement after open, reset,
/// a gap in the ticks).
inline constexpr std::uint16_t kTorqueReinitialized = 1u << 10;
/// EKF-UI: a numerical guard acted (variance clamped, state floored, failed solve).
inline constexpr std::uint16_t kTorqueNumericalGuard = 1u << 11;
/// A torque-model input was non-finite and was rejected at the door.
inline constexpr std::uint16_t kTorqueRejectedInput = 1u << 12;
/// The bus reports a gear shift or a traction-control intervention (shift_in_progress,
/// traction_control_active): the transmission torque is not what the engine torque and the
/// ratio say (4.5.2 leaves shifts out), so T_f is flagged and nothing learns from it.
inline constexpr std::uint16_t kTorqueDisturbed = 1u << 13;
/// T_to's converter torque ratio comes from the configured characteristic TR(SR) (or is 1 for
/// an engaged lock-up clutch), not from a torque_ratio signal (docs/torque.md).
inline constexpr std::uint16_t kConverterFromCharacteristic = 1u << 14;
/// The cam sensor read the home stop further from estimators.cam_reference.home_stop_v than
/// its tolerance this drive: its frame has shifted (docs/touchpoint.md "Cam sensor drift").
inline constexpr std::uint16_t kCamSensorDrift = 1u << 15;
}  // namespace output_health

inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct Outputs {
  std::int64_t time_ns = 0;
  double x_ct_m = kNan;     ///< clutch touchpoint
  double x_0_m = kNan;      ///< touchpoint offset from nominal
  double x_ct_v = kNan;     ///< touchpoint in cam-sensor volts (as Table 2.2 reports it)
  double x_ct_sd_m = kNan;  ///< standard deviation of x_ct the estimator reports
  std::uint16_t trigger_conditions = 0;  ///< Table 2.1 rows that hold (est::trigger_condition)
  std::uint8_t touchpoint_health = 0;    ///< est::touchpoint_health
  /// (V) control mode: the motor voltage command for the next period (3.16), NaN when
  /// refused or when control is off; its health in command_health (est::command_health).
  double command_v = kNan;
  double command_request_m = kNan;  ///< (m) the position request it tracks, NaN when stale
  std::uint8_t command_health = 0;
  double t_f_nm = kNan;     ///< front propeller-shaft torque (clutch torque, eq. 4.1)
  double t_f_sd_nm = kNan;  ///< its standard deviation, when the estimator provides one
  double t_r_nm = kNan;     ///< rear propeller-shaft torque T_to - T_f
  double t_to_nm = kNan;    ///< transmission output torque
  double mu_c = kNan;       ///< clutch friction coefficient (6.3), fresh or held (mu_direct_health)
  double f_n_n = kNan;      ///< clutch normal force k_c (x_b - x_ct), (2.11)
  double mu_table = kNan;   ///< table mu at the current slip speed (6.5)
  double mu_table_sd = kNan;               ///< its SD from the information matrix
  double t_c_table_nm = kNan;              ///< n_c mu_table F_N R_ceff (6.1)
  double t_c_table_sd_nm = kNan;           ///< its SD
  double t_c_fused_nm = kNan;              ///< T_f and the table torque fused by their variances
  double t_c_fused_sd_nm = kNan;           ///< its SD
  std::uint8_t mu_direct_health = 0;       ///< est::mu_direct_health
  std::uint8_t adaptive_table_health = 0;  ///< est::adaptive_table_health
  double v_mps = kNan;                     ///< vehicle speed (4.11)
  double r_ef_m = kNan;                    ///< effective front tire radius
  double r_er_m = kNan;                    ///< effective rear tire radius
  double slip_rpm = kNan;                  ///< propeller-shaft slip speed (4.20)
  ClutchState clutch_state = ClutchState::kUnknown;
  std::uint16_t valid_bits = 0;
  std::uint16_t health = 0;        ///< est::output_health
  std::uint32_t stale_inputs = 0;  ///< bit per Role: configured but not valid at this tick
  /// EKF-UI health (not in the CSV or on CAN beyond the health bits above): its own bits
  /// (est::ekf_ui_health) and the per-measurement diagnostics of y = [w_f, v_c].
  std::uint16_t ekf_ui_health = 0;
  std::array<MeasurementDiag, ekf_ui::kNy> torque_meas{};
  bool accelerating = false;  ///< the acceleration-phase decision of this tick
  /// (V) the cam sensor's offset measured at the home stop this drive (NaN: not yet, or no
  /// reference configured); est::cam_reference_health in cam_reference_health.
  double cam_offset_v = kNan;
  std::uint8_t cam_reference_health = 0;
};

}  // namespace tcestd::est
