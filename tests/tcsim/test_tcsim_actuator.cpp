// The clutch actuator plant and its controller: the step response against the linearized
// model (2.19) where the cam is near-linear, touchpoint drift, closed-loop tracking.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "tcestd/tcsim/actuator.hpp"

using namespace tcestd::sim;

namespace {

// The plant's load torque at the motor without friction, by virtual work (for the test's own
// linearization, from the public profile and spring functions).
double load_torque(const ClutchActuator& a, double theta1) {
  const ActuatorTruth& p = a.params();
  const double t2 = theta1 / p.reduction_ratio, h = 1e-6;
  const double dxb = (a.ball_position_at(t2 + h) - a.ball_position_at(t2 - h)) / (2 * h);
  const double xb = a.ball_position_at(t2);
  const double f = a.spring_force(xb - a.touchpoint()) + p.return_spring_preload_n +
                   p.return_spring_rate_n_per_m * (xb - a.ball_position_at(0.0));
  return f * dxb / p.reduction_ratio;
}

ActuatorTruth frictionless() {
  ActuatorTruth p;
  p.friction_coulomb_n = p.friction_stiction_n = 0.0;
  p.friction_coulomb_per_load = p.friction_stiction_per_load = 0.0;
  p.viscous_n_s_per_m = 0.0;
  p.efficiency_forward = p.efficiency_backward = 1.0;
  return p;
}

}  // namespace

TEST_CASE("actuator step response matches the linearized model where the cam is near-linear") {
  const ActuatorTruth p = frictionless();
  ClutchActuator a(p);
  const double theta2_0 = 0.95;  // engaged, g'(theta_2) within 1 % of its local value
  a.set_theta2(theta2_0);
  // Hold there: the voltage whose stall current balances the load.
  const double th1_0 = theta2_0 * p.reduction_ratio;
  const double t0 = load_torque(a, th1_0);
  const double u0 = t0 / p.torque_constant_nm_per_a * p.motor_resistance_ohm;
  const double dt = 1e-4;
  for (int k = 0; k < 20000; ++k) a.step(dt, u0, false);  // settle (tiny drift allowed)
  const double th1_eq = a.state().theta1_rad;
  REQUIRE(std::fabs(th1_eq - th1_0) < 0.05);

  // Linearized model (2.19): states [theta_1 - eq, omega, i - i_eq], K = dT_l/dtheta_1.
  const double k_lin = (load_torque(a, th1_eq + 1e-3) - load_torque(a, th1_eq - 1e-3)) / 2e-3;
  REQUIRE(k_lin > 0.0);
  const double du = 0.4;  // V step
  std::array<double, 3> x{0.0, a.state().omega1_radps, 0.0};
  const double i_eq = a.state().current_a;
  const auto f = [&](const std::array<double, 3>& s) {
    return std::array<double, 3>{
        s[1],
        (p.torque_constant_nm_per_a * s[2] - p.motor_damping_nms * s[1] - k_lin * s[0]) /
            p.motor_inertia_kgm2,
        (du - p.motor_resistance_ohm * s[2] - p.back_emf_v_s_per_rad * s[1]) /
            p.motor_inductance_h};
  };
  double worst = 0.0, final_lin = 0.0;
  const double u_eq = i_eq * p.motor_resistance_ohm;  // the voltage that holds i_eq at rest
  for (int k = 0; k < 3000; ++k) {                    // 0.3 s
    a.step(dt, u_eq + du, false);
    // RK4 with 10 substeps: an integrator independent of the plant's.
    for (int s = 0; s < 10; ++s) {
      const double h = dt / 10;
      auto k1 = f(x);
      std::array<double, 3> y{};
      for (int j = 0; j < 3; ++j) y[j] = x[j] + 0.5 * h * k1[j];
      auto k2 = f(y);
      for (int j = 0; j < 3; ++j) y[j] = x[j] + 0.5 * h * k2[j];
      auto k3 = f(y);
      for (int j = 0; j < 3; ++j) y[j] = x[j] + h * k3[j];
      auto k4 = f(y);
      for (int j = 0; j < 3; ++j) x[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    worst = std::max(worst, std::fabs((a.state().theta1_rad - th1_eq) - x[0]));
    final_lin = x[0];
  }
  INFO("final linear deflection " << final_lin << " rad, worst difference " << worst);
  REQUIRE(final_lin > 1.0);  // the step moves the motor by a visible amount
  CHECK(worst < 0.03 * std::fabs(final_lin));
}

TEST_CASE("touchpoint drifts with wear per engagement and with temperature") {
  ActuatorTruth p;
  ClutchActuator a(p);
  a.set_theta2(0.45);
  const double x0 = a.touchpoint();
  REQUIRE(a.normal_force() == 0.0);  // standby is below the touchpoint: open
  // Drive in and out twice with a plain voltage: two engagements.
  for (int n = 0; n < 2; ++n) {
    for (int k = 0; k < 4000; ++k) a.step(1e-4, 6.0, false);
    REQUIRE(a.normal_force() > 1000.0);
    for (int k = 0; k < 6000; ++k) a.step(1e-4, -6.0, false);
    REQUIRE(a.normal_force() == 0.0);
  }
  CHECK(a.engagements() == 2);
  CHECK(a.touchpoint() - x0 == Approx(2 * p.wear_per_engagement_m).margin(1e-9));
  const double before = a.touchpoint();
  a.set_clutch_temperature(p.reference_temp_c + 40.0);
  CHECK(a.touchpoint() - before == Approx(40.0 * p.touchpoint_temp_coeff_m_per_k).margin(1e-12));
  CHECK(a.touchpoint() < before);  // a warm pack is thicker: the gap closes
}

TEST_CASE("stiction holds the ball ramp against a small net torque, and it breaks away") {
  ActuatorTruth p;
  ClutchActuator a(p);
  a.set_theta2(0.95);
  const double t_load = load_torque(a, 0.95 * p.reduction_ratio);
  // A current that nearly balances the load: inside the static band, nothing moves.
  const double u_hold = t_load / p.torque_constant_nm_per_a * p.motor_resistance_ohm;
  for (int k = 0; k < 500; ++k) a.step(1e-4, u_hold, false);  // current builds up (L/R)
  const double held = a.theta2();
  CHECK(held == Approx(0.95).margin(1e-3));
  for (int k = 0; k < 3000; ++k) a.step(1e-4, u_hold, false);
  CHECK(a.state().stuck);
  CHECK(a.theta2() == held);
  // Far more current: it breaks away and moves in.
  for (int k = 0; k < 3000; ++k) a.step(1e-4, 3.0 * u_hold + 1.0, false);
  CHECK(a.theta2() > 0.96);
}

TEST_CASE("controller tracks a torque request, engages the motor brake, and opens again") {
  ActuatorTruth ap;
  ControllerTruth cp;
  ClutchActuator a(ap);
  ActuatorController c(cp, ap);
  a.set_theta2(cp.standby_theta2_rad);
  c.reset(cp.standby_theta2_rad);
  double u = 0.0;
  bool saw_saturation = false;
  for (int k = 0; k < 15000; ++k) {  // 1.5 s at 10 kHz, controller at 1 kHz
    if (k % 10 == 0) {
      const double cam_v = ap.cam_sensor_offset_v + ap.cam_sensor_gain_v_per_rad * a.theta2();
      u = c.update(1e-3, cam_v, ClutchRequest::kLock, 0.0);
    }
    saw_saturation |= std::fabs(u) >= ap.supply_voltage_v - 1e-9;
    a.step(1e-4, u, c.brake());
  }
  CHECK(saw_saturation);  // a step to lock drives the H-bridge into saturation
  CHECK(std::fabs(a.theta2() - c.reference_theta2()) < 0.01);
  CHECK(c.brake());
  CHECK(a.normal_force() > 10000.0);
  for (int k = 0; k < 15000; ++k) {
    if (k % 10 == 0) {
      const double cam_v = ap.cam_sensor_offset_v + ap.cam_sensor_gain_v_per_rad * a.theta2();
      u = c.update(1e-3, cam_v, ClutchRequest::kOpen, 0.0);
    }
    a.step(1e-4, u, c.brake());
  }
  CHECK(a.normal_force() == 0.0);
  CHECK(std::fabs(a.theta2() - cp.standby_theta2_rad) < 0.01);
}
