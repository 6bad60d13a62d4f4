// The 4WD vehicle as a plant: engine, torque converter with lock-up, automatic gearbox with
// shift events, transfer case (rear solid, front through the wet clutch), open front and rear
// differentials, four wheels with magic-formula tires, body with pitch and load transfer.
//
// The rotating parts form one small multibody system, stepped at the velocity level: eight
// speeds (engine, turbine, transmission output, front propeller shaft, four wheels) tied by
// joints. The differentials are always-on joints; the lock-up clutch, the gearbox's shifting
// clutch, the transfer-case clutch and the four brakes are friction joints, each either locked
// (the torque that holds zero slip is within its capacity) or slipping at its kinetic torque:
// the stick/slip logic of docs/tcsim.md, solved together each step so that a locked clutch
// keeps exactly zero slip.
#pragma once

#include <array>
#include <cstdint>

#include "tcestd/tcsim/params.hpp"

namespace tcestd::sim {

/// Index of each rotating speed in the multibody state.
namespace dof {
inline constexpr int kEngine = 0, kTurbine = 1, kOutput = 2, kFrontShaft = 3;
inline constexpr int kWheel0 = 4;  ///< FL, FR, RL, RR follow
inline constexpr int kCount = 8;
}  // namespace dof

/// Joints of the multibody system, in solve order.
namespace joint {
inline constexpr int kFrontDiff = 0, kRearDiff = 1, kLockup = 2, kGear = 3, kClutch = 4;
inline constexpr int kBrake0 = 5;  ///< FL, FR, RL, RR follow
inline constexpr int kCount = 9;
}  // namespace joint

enum class Wheel : std::uint8_t { kFl, kFr, kRl, kRr };

struct DriverInput {
  double pedal = 0.0;      ///< accelerator, 0..1
  double brake = 0.0;      ///< brake pedal, 0..1 of full braking
  int gear_request = 0;    ///< 0 automatic, -1 neutral, 1..8 held in that gear
  double grade_rad = 0.0;  ///< road grade (positive uphill)
  double road_mu = 1.0;    ///< road friction scale of the magic formula's D
};

/// Energy ledger (J) since the start, for the energy-balance check.
struct EnergyLedger {
  double engine = 0.0;     ///< net engine torque times engine speed
  double converter = 0.0;  ///< hydrodynamic loss in the torque converter
  double clutches = 0.0;   ///< slip losses: lock-up, shift clutch, transfer clutch + drag
  double brakes = 0.0;
  double tires = 0.0;       ///< slip and damping power at the contact patches
  double rolling = 0.0;     ///< rolling-resistance moments
  double drag = 0.0;        ///< aerodynamic
  double gearbox = 0.0;     ///< spin losses
  double potential = 0.0;   ///< m g h climbed
  double constraint = 0.0;  ///< work of the joints' impulses (numerical, should be ~0)
};

class Vehicle {
 public:
  explicit Vehicle(const PlantParams& p);

  /// Start at speed `v` in a steady state (wheels rolling freely, engine in gear if v > 0).
  void reset(double v_mps, int gear);

  /// One step. `clutch_normal_force` is the actuator's F_N during the step.
  void step(double dt, const DriverInput& in, double clutch_normal_force);

  /// A pothole under one wheel: its load drops, then spikes, over about 80 ms.
  void pothole(Wheel w) { pothole_t_[static_cast<int>(w)] = 0.0; }

  // --- truth ---
  double time() const { return time_s_; }
  double speed() const { return v_; }
  double accel() const { return a_; }  ///< dv/dt
  double grade() const { return grade_; }
  double pitch() const { return pitch_; }
  double wheel_speed(int i) const { return w_[dof::kWheel0 + i]; }
  double wheel_angle(int i) const { return wheel_angle_[i]; }
  double effective_radius(int i) const { return r_eff_[i]; }
  double loaded_radius(int i) const { return r_load_[i]; }
  double normal_load(int i) const { return fz_[i]; }
  double tire_force(int i) const { return fx_[i]; }
  double slip_ratio(int i) const { return kappa_[i]; }
  double tire_pressure_pa(int i) const { return pressure_pa_[i]; }
  double engine_speed() const { return w_[dof::kEngine]; }
  double turbine_speed() const { return w_[dof::kTurbine]; }
  double engine_torque() const { return t_eng_out_; }        ///< net brake torque delivered
  double engine_torque_uncut() const { return t_eng_raw_; }  ///< before a shift's torque cut
  double engine_torque_cut() const { return cut_; }  ///< fraction removed for a shift (0..1)
  double transmission_output_torque() const { return t_to_; }
  double front_shaft_torque() const { return t_f_; }  ///< front propeller shaft, at the diff
  double rear_shaft_torque() const { return t_r_; }
  double clutch_torque() const { return t_c_; }
  double clutch_slip_radps() const { return w_[dof::kOutput] - w_[dof::kFrontShaft]; }
  bool clutch_locked() const { return locked_[joint::kClutch]; }
  double clutch_mu() const { return mu_; }  ///< true mu at the current slip, temp
  double clutch_temperature() const { return clutch_temp_c_; }
  double clutch_slip_energy_step() const { return slip_energy_step_; }
  int gear() const { return gear_; }  ///< engaged (target during a shift)
  bool shifting() const { return shift_phase_ != 0; }
  bool lockup_engaged() const { return lockup_cap_ > 0.0; }
  double converter_torque_ratio() const { return tc_ratio_; }
  double brake_torque(int i) const { return brake_cap_[i]; }
  double brake_level() const { return brake_level_; }
  const EnergyLedger& energy() const { return ledger_; }
  /// Stored energy (J): rotating parts, body translation.
  double kinetic_energy() const;
  const PlantParams& params() const { return p_; }
  /// True clutch friction coefficient at a slip speed (rpm) and temperature (6.1).
  double mu_curve(double slip_rpm, double temp_c) const;

 private:
  void update_loads(double dt);
  void update_tires(double dt);
  void update_transmission(double dt, const DriverInput& in);
  double engine_full_load(double w) const;
  void converter(double w_e, double w_t, double& t_pump, double& t_turb);
  void solve_joints(double dt, const std::array<double, dof::kCount>& tau,
                    std::array<double, dof::kCount>& w_new);

  PlantParams p_;
  double time_s_ = 0.0;
  // body
  double v_ = 0.0, a_ = 0.0, grade_ = 0.0, pitch_ = 0.0, pitch_rate_ = 0.0;
  double drive_time_s_ = 0.0;
  // rotating parts
  std::array<double, dof::kCount> w_{};
  std::array<double, dof::kCount> inertia_{};
  std::array<double, 4> wheel_angle_{};
  // tires
  std::array<double, 4> fz_{}, fx_{}, kappa_{}, r_eff_{}, r_load_{}, pressure_pa_{};
  std::array<double, 4> pothole_t_{1e9, 1e9, 1e9, 1e9};
  double mu_road_ = 1.0;
  // joints
  std::array<bool, joint::kCount> locked_{};
  std::array<double, joint::kCount> lambda_{};
  std::array<double, 4> brake_cap_{};
  double brake_level_ = 0.0;
  // powertrain
  double t_eng_cmd_ = 0.0, t_eng_ = 0.0, t_eng_raw_ = 0.0, t_eng_out_ = 0.0, cut_ = 0.0,
         idle_integ_ = 0.0;
  int gear_ = 1, gear_from_ = 1;
  int shift_phase_ = 0;  ///< 0 none, 1 upshift sync, 2 downshift flare, 3 downshift engage
  double shift_timer_ = 0.0, since_shift_s_ = 10.0, shift_cap_ = 0.0;
  bool neutral_ = false;
  double lockup_cap_ = 0.0;
  double tc_ratio_ = 1.0;
  double t_pump_ = 0.0, t_turb_ = 0.0;
  double t_to_ = 0.0, t_f_ = 0.0, t_r_ = 0.0, t_c_ = 0.0;
  double mu_ = 0.0, fn_ = 0.0;
  double clutch_temp_c_ = 55.0, slip_energy_step_ = 0.0;
  double pedal_ = 0.0;
  EnergyLedger ledger_;
};

}  // namespace tcestd::sim
