// The EKF-UI's process model: the propulsion model (A.1) corrected, its slip variant and its
// implicit Euler discretisation (A.2)-(A.8) for the three states; with the transient tire
// (R.1)-(R.2) of docs/equations.md as two more states, the exponential Euler step.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "tcestd/estimators/torque/ekf_ui.hpp"
#include "tcestd/estimators/torque/ekf_ui_exponential.hpp"
#include "tcestd/estimators/torque/transient_slip.hpp"

namespace tcestd::est {

namespace ekf_ui {

namespace {

// What both tire models share at the speed v_c: the resistances (5.6), F_a + F_ro =
// (C_a rho_a A_a / 2) v^2 + (a_r + b_r v^2) m g, and their slope; the rolling moments at the
// wheels when (4.7) acts there instead (docs/torque.md); the differentials' efficiencies:
// eta i_d T reaches the wheels.
struct BodyLoads {
  double res = 0.0, dres_dv = 0.0;  ///< (N), (N s/m)
  double m_f = 0.0, m_r = 0.0;      ///< (N m) rolling moments at the front and rear wheels
  double ef = 0.0, er = 0.0;        ///< (1) eta_d i_d, front and rear
};

BodyLoads body_loads(const VehicleParams& p, const KnownInputs& k, double v) {
  BodyLoads b;
  b.res = 0.5 * p.drag_product_kg_per_m * v * v +
          (p.rolling_a + p.rolling_b_s2_per_m2 * v * v) * p.mass_kg * p.gravity_mps2;
  b.dres_dv =
      p.drag_product_kg_per_m * v + 2.0 * p.rolling_b_s2_per_m2 * p.mass_kg * p.gravity_mps2 * v;
  b.m_f = (p.front_rolling_a_n + p.front_rolling_b_n_s2_per_m2 * v * v) * k.r_ef_m;
  b.m_r = (p.rear_rolling_a_n + p.rear_rolling_b_n_s2_per_m2 * v * v) * k.r_er_m;
  b.ef = p.front_diff_efficiency * p.front_diff_ratio;
  b.er = p.rear_diff_efficiency * p.rear_diff_ratio;
  return b;
}

// The rows w_f, w_r, v_c of eq. (A.1), corrected (row 1 with the front radius r_fef,
// docs/equations.md "Slips in the text"), for the tire forces f_fc, f_r:
// J_f w_f' = T_f i_fd - F_fc r_fef (5.2), (5.1) and (5.3) at the rear, (5.6)-(5.7) for v_c
// (the grade in W).
Vec3 body_rates(const VehicleParams& p, const KnownInputs& k, const BodyLoads& b, double t_f_nm,
                double f_fc, double f_r) {
  return Vec3((t_f_nm * b.ef - f_fc * k.r_ef_m - b.m_f) / p.front_inertia_kgm2,
              ((k.t_to_nm - t_f_nm) * b.er - f_r * k.r_er_m - b.m_r) / p.rear_inertia_kgm2,
              (f_fc + f_r - b.res) / p.mass_kg);
}

}  // namespace

Discrete discretise(const ModelParams& m, const Vec3& x, double t_f_nm, const KnownInputs& k,
                    double dt_s, double floor_wheel_radps) {
  const double jf = m.vehicle.front_inertia_kgm2, jr = m.vehicle.rear_inertia_kgm2;
  const double ifd = m.vehicle.front_diff_ratio;
  const double cf = m.vehicle.stiffness_front_n, cr = m.vehicle.stiffness_rear_n;
  const double mass = m.vehicle.mass_kg;
  const double rf = k.r_ef_m, rr = k.r_er_m;
  // Slip variant (5.9)-(5.11): v_fc = r_fef w_f + k r_fef u_3 / i_fd = r_fef (w_f + s), so the
  // overtaken model (A.1) is the case s = 0. `wf_s` is the front tire's compensated angular speed.
  const double s = m.slip_speed_factor * k.slip_radps / ifd;
  const double wf_s = std::max(x[kWf] + s, floor_wheel_radps);
  const double wr = std::max(x[kWr], floor_wheel_radps);
  const double v = x[kVc];
  // Tire forces (5.4)-(5.5): F_fc = C_f (1 - v_c / v_fc), F_r = C_r (1 - v_c / (r_ref w_r)).
  const double f_fc = cf * (1.0 - v / (rf * wf_s));
  const double f_r = cr * (1.0 - v / (rr * wr));
  const BodyLoads b = body_loads(m.vehicle, k, v);
  // eq. (A.1), corrected; row 3 divides x3/x1 and x3/x2 by the radii as (A.7) does.
  const Vec3 xdot = body_rates(m.vehicle, k, b, t_f_nm, f_fc, f_r);

  // Jacobian of (A.1), (A.5)-(A.7) divided by T_s, with x1 replaced by x1 + s in the slip variant.
  Mat3 j = Mat3::Zero();
  j(kWf, kWf) = -cf * v / (jf * wf_s * wf_s);
  j(kWf, kVc) = cf / (jf * wf_s) - 2.0 * m.vehicle.front_rolling_b_n_s2_per_m2 * v * rf / jf;
  j(kWr, kWr) = -cr * v / (jr * wr * wr);
  j(kWr, kVc) = cr / (jr * wr) - 2.0 * m.vehicle.rear_rolling_b_n_s2_per_m2 * v * rr / jr;
  j(kVc, kWf) = cf * v / (mass * rf * wf_s * wf_s);
  j(kVc, kWr) = cr * v / (mass * rr * wr * wr);
  j(kVc, kVc) = -cf / (mass * rf * wf_s) - cr / (mass * rr * wr) - b.dres_dv / mass;
  const Vec3 b_c(b.ef / jf, -b.er / jr, 0.0);  // (A.8) divided by T_s

  // Discretisation. (A.2)-(A.3) is forward Euler, x+ = x + T_s f_c, A = I + T_s J. The wheel
  // slip modes have time constants J w / (C r) of a fraction of a millisecond, so at
  // T_s = 10 ms the Euler factor 1 - T_s C v / (J w^2) is about -20: the unmeasured w_r
  // prediction diverges (the "vibrations in rear tire speed" of 5.5.2). We take the linearly
  // implicit Euler step instead, x+ = x + (I - T_s J)^-1 T_s f_c, A = (I - T_s J)^-1,
  // B = (I - T_s J)^-1 T_s b_c: the same first-order accuracy, stable for any T_s, and equal
  // to (A.3)-(A.8) as T_s -> 0 (docs/torque.md). f stays affine in u_1 exactly.
  const Mat3 lhs = Mat3::Identity() - dt_s * j;
  const Eigen::PartialPivLU<Mat3> lu(lhs);
  Discrete d;
  d.a = lu.solve(Mat3::Identity());
  d.f = x + lu.solve(dt_s * xdot);
  d.g = lu.solve(dt_s * b_c);
  return d;
}

namespace {

// (R.1): |v_c| is kept at least this in the time constant sigma / |v_c|, as TransientSlip does.
const double kMinRelaxationSpeedMps = TransientSlipParams{}.min_speed_mps;

// One axle's part of the transient rates: its wheel row w, its slip state l.
struct Axle {
  int w, l;
  double c, r, inertia, sigma;
  SteadySlip slip;  ///< the text's slip (4.3) and its derivatives in w and v_c
};

// The slip row (R.1) and the force's columns where the axle relaxes (sigma > 0); else the
// text's force C lambda (A.5)-(A.7) with x1 + s at the front, and an inert lambda' (zero row
// and column).
void axle_terms(TransientRates& t, const Axle& a, const Vec5& x, double mass, double speed,
                double dspeed_dv) {
  Mat5& j = t.j;
  if (a.sigma > 0.0) {
    t.xdot[a.l] = speed / a.sigma * (a.slip.lam - x[a.l]);
    j(a.w, a.l) = -a.c * a.r / a.inertia;
    j(kVc, a.l) = a.c / mass;
    j(a.l, a.w) = speed / a.sigma * a.slip.dlam_dw;
    j(a.l, kVc) = speed / a.sigma * a.slip.dlam_dv + dspeed_dv / a.sigma * (a.slip.lam - x[a.l]);
    j(a.l, a.l) = -speed / a.sigma;
  } else {
    t.xdot[a.l] = 0.0;
    j(a.w, a.w) = -a.c * a.r * a.slip.dlam_dw / a.inertia;
    j(a.w, kVc) += -a.c * a.r * a.slip.dlam_dv / a.inertia;
    j(kVc, a.w) = a.c * a.slip.dlam_dw / mass;
    j(kVc, kVc) += a.c * a.slip.dlam_dv / mass;
  }
}

}  // namespace

std::array<SteadySlip, 2> steady_slips(const ModelParams& m, const Vec3& x, const KnownInputs& k,
                                       double floor_wheel_radps) {
  const double s = m.slip_speed_factor * k.slip_radps / m.vehicle.front_diff_ratio;
  const double wf_s = std::max(x[kWf] + s, floor_wheel_radps);
  const double wr = std::max(x[kWr], floor_wheel_radps);
  const double v = x[kVc], rf = k.r_ef_m, rr = k.r_er_m;
  return {SteadySlip{1.0 - v / (rf * wf_s), v / (rf * wf_s * wf_s), -1.0 / (rf * wf_s)},
          SteadySlip{1.0 - v / (rr * wr), v / (rr * wr * wr), -1.0 / (rr * wr)}};
}

TransientRates transient_rates(const ModelParams& m, const Vec5& x, double t_f_nm,
                               const KnownInputs& k, double floor_wheel_radps) {
  const VehicleParams& p = m.vehicle;
  const double jf = p.front_inertia_kgm2, jr = p.rear_inertia_kgm2;
  const double cf = p.stiffness_front_n, cr = p.stiffness_rear_n;
  const double mass = p.mass_kg;
  const double rf = k.r_ef_m, rr = k.r_er_m;
  const double sig_f = p.relaxation_length_front_m, sig_r = p.relaxation_length_rear_m;
  const bool lag_f = sig_f > 0.0, lag_r = sig_r > 0.0;  // else the axle's lambda' is inert
  const double v = x[kVc];
  // The text's slips (4.3) and their derivatives, the slip variant and the floors as in
  // discretise over [w_f, w_r, v_c].
  const std::array<SteadySlip, 2> lam = steady_slips(m, x.head<kNx>(), k, floor_wheel_radps);
  // (R.1): F_i = C_i lambda'_i where the axle relaxes, the text's C_i lambda_i (5.4)-(5.5) else.
  const double f_fc = cf * (lag_f ? x[kLf] : lam[0].lam);
  const double f_r = cr * (lag_r ? x[kLr] : lam[1].lam);
  const BodyLoads b = body_loads(p, k, v);
  // (R.1)'s rate |v| / sigma, with |v| floored, and its derivative in v.
  const double speed = std::max(std::fabs(v), kMinRelaxationSpeedMps);
  const double dspeed_dv = std::fabs(v) > kMinRelaxationSpeedMps ? std::copysign(1.0, v) : 0.0;

  TransientRates r;
  r.xdot.head<kNx>() = body_rates(p, k, b, t_f_nm, f_fc, f_r);
  r.b << b.ef / jf, -b.er / jr, 0.0, 0.0, 0.0;  // (A.8) divided by T_s

  Mat5& j = r.j;
  j.setZero();
  j(kWf, kVc) = -2.0 * p.front_rolling_b_n_s2_per_m2 * v * rf / jf;
  j(kWr, kVc) = -2.0 * p.rear_rolling_b_n_s2_per_m2 * v * rr / jr;
  j(kVc, kVc) = -b.dres_dv / mass;
  axle_terms(r, Axle{kWf, kLf, cf, rf, jf, sig_f, lam[0]}, x, mass, speed, dspeed_dv);
  axle_terms(r, Axle{kWr, kLr, cr, rr, jr, sig_r, lam[1]}, x, mass, speed, dspeed_dv);
  return r;
}

DiscreteTransient discretise(const ModelParams& m, const Vec5& x, double t_f_nm,
                             const KnownInputs& k, double dt_s, double floor_wheel_radps) {
  // The exponential Euler step of the linearisation (docs/torque.md "The transient tire in the
  // EKF-UI"): x+ = x + T_s phi1(T_s J) f_c, A = e^(T_s J), B = T_s phi1(T_s J) b_c with
  // phi1(Z) = Z^-1 (e^Z - I), the blocks of the exponential of
  //   T_s [[J, f_c, b_c], [0, 0, 0], [0, 0, 0]] = [[A, x+ - x, B], [0, I]]
  // (exponential_blocks: the 5x5 block and its two columns, never the 7x7 matrix).
  // With a relaxing tire the wheel and its slip ring at sqrt(C r^2 / (J sigma)) (about 40 Hz),
  // nearly undamped; the implicit step of discretise over [w_f, w_r, v_c] damps that mode
  // within a tick and lags T_f by several ticks, the exponential one is exact for it and as
  // stable on the stiff modes. An inert lambda'_i (zero row and column of J) keeps A's identity
  // row and column and its value.
  const TransientRates r = transient_rates(m, x, t_f_nm, k, floor_wheel_radps);
  Mat52 c;
  c.col(0) = dt_s * r.xdot;
  c.col(1) = dt_s * r.b;
  const ExponentialBlocks e = exponential_blocks(dt_s * r.j, c);
  DiscreteTransient d;
  d.a = e.e;
  d.f = x + e.phi_c.col(0);
  d.g = e.phi_c.col(1);
  return d;
}

}  // namespace ekf_ui

}  // namespace tcestd::est
