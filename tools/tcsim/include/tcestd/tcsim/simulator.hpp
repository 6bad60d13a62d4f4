// The simulator: runs a scenario through the plant (actuator + controller + vehicle), samples
// the sensors as the vehicle's ECUs do, encodes them in the configured CAN layout and period,
// and emits frames (with bus timing) and a ground-truth row every 10 ms.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/actuator.hpp"
#include "tcestd/tcsim/params.hpp"
#include "tcestd/tcsim/scenario.hpp"
#include "tcestd/tcsim/vehicle.hpp"

namespace tcestd::sim {

/// First frame's epoch, as gendrive's: truth and estimates share the 10 ms grid from here.
inline constexpr std::int64_t kLogEpochNs = 1'765'000'000'000'000'000;

struct TruthRow {
  std::int64_t time_ns = 0;  ///< log time of the row (epoch + k * 10 ms)
  double x_ct_m = 0.0, x_0_m = 0.0, x_ct_linear_m = 0.0;
  double t_f_nm = 0.0, t_c_nm = 0.0, t_r_nm = 0.0, t_to_nm = 0.0;
  double mu_c = 0.0;  ///< NaN while the clutch is open
  double f_n_n = 0.0;
  double v_mps = 0.0, a_mps2 = 0.0;
  double r_ef_m = 0.0, r_er_m = 0.0;
  double slip_rpm = 0.0;
  int clutch_state = 1;  ///< 1 open, 2 locked (overtaken), 3 slip
  int gear = 0;          ///< 0 neutral
  std::array<double, 4> wheel_radps{};
  double x_b_m = 0.0, theta2_rad = 0.0, cam_v = 0.0, motor_v = 0.0, current_a = 0.0;
  bool motor_brake = false;
  double clutch_temp_c = 0.0;
  double engine_nm = 0.0, engine_rpm = 0.0;
  double pedal = 0.0, brake = 0.0, grade_rad = 0.0, road_mu = 0.0;
  double fz_front_n = 0.0, fz_rear_n = 0.0, kappa_front = 0.0, kappa_rear = 0.0;
  std::uint32_t engagements = 0;
};

/// Where the simulator's output goes.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void on_frame(std::int64_t time_ns, const can::Frame& f) = 0;
  virtual void on_truth(const TruthRow& row) = 0;
};

/// CSV header and row of the truth file (t_s printed from integer ns as the estimates are).
std::string truth_csv_header();
std::size_t format_truth_row(char* buf, std::size_t size, const TruthRow& r);

class Simulator {
 public:
  /// `cfg` gives the CAN layout of each input role and the nominal touchpoint (for x_0); it is
  /// referenced, not copied, and must outlive the simulator.
  Simulator(const PlantParams& p, const Scenario& s, std::uint64_t seed, const config::Config& cfg);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs the whole scenario. Returns false if the scenario hit its max_duration_s guard.
  bool run(Sink& sink);
  /// Runs one driveline step (0.5 ms); returns false once the scenario is over.
  bool step(Sink& sink);

  double time() const;
  const Vehicle& vehicle() const;
  const ClutchActuator& actuator() const;
  std::uint64_t frames() const;
  std::size_t segment_index() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace tcestd::sim
