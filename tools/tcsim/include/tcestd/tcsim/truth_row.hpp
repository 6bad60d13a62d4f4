// The ground truth the simulator emits every 10 ms (docs/tcsim.md "Ground truth"), and its CSV
// form.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace tcestd::sim {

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

/// CSV header and row of the truth file (t_s printed from integer ns as the estimates are).
std::string truth_csv_header();
std::size_t format_truth_row(char* buf, std::size_t size, const TruthRow& r);

}  // namespace tcestd::sim
