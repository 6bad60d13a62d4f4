#include "tcestd/estimators/touchpoint/identify.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace tcestd::est {

namespace {

using Mat = Eigen::Matrix<double, 8, 8>;
using Vec = Eigen::Matrix<double, 8, 1>;

// A least-squares fit of y on the regressors sum_j T(i, j) z_i (T maps the accumulated
// regressors z to the model's, n of them), solved from the accumulated normal equations.
struct Solved {
  bool ok = false;
  int n = 0;
  Vec c = Vec::Zero();    ///< coefficients (first n)
  Mat cov = Mat::Zero();  ///< covariance of the coefficients (first n x n)
  double sse = 0.0;
};

Solved solve(const Mat& normal, double samples, const Eigen::Matrix<double, 7, 8>& t, int n) {
  Solved s;
  s.n = n;
  const Eigen::Matrix<double, 7, 7> zz = normal.topLeftCorner<7, 7>();
  const Eigen::Matrix<double, 7, 1> zy = normal.block<7, 1>(0, 7);
  const Mat m = t.transpose() * zz * t;  // only the top-left n x n is used
  const Vec v = t.transpose() * zy;
  const double yy = normal(7, 7);
  Mat a = Mat::Identity();
  a.topLeftCorner(n, n) = m.topLeftCorner(n, n);
  Vec rhs = Vec::Zero();
  rhs.head(n) = v.head(n);
  // Scale to unit diagonal so that the rank test does not depend on the units.
  Vec d = Vec::Ones();
  for (int i = 0; i < n; ++i) {
    if (!(a(i, i) > 0.0)) return s;
    d(i) = 1.0 / std::sqrt(a(i, i));
  }
  const Mat as = d.asDiagonal() * a * d.asDiagonal();
  const Eigen::LDLT<Mat> ldlt(as);
  if (ldlt.info() != Eigen::Success) return s;
  const Vec dv = ldlt.vectorD();
  if (!(dv.minCoeff() > 1e-12 * dv.maxCoeff())) return s;  // not excited: collinear columns
  const Vec cs = ldlt.solve(d.asDiagonal() * rhs);
  s.c = d.asDiagonal() * cs;
  s.c.tail(8 - n).setZero();
  s.sse = std::max(0.0, yy - 2.0 * s.c.head(n).dot(rhs.head(n)) +
                            s.c.head(n).dot(a.topLeftCorner(n, n) * s.c.head(n)));
  if (samples <= n) return s;
  const double s2 = s.sse / (samples - n);
  const Mat inv = d.asDiagonal() * ldlt.solve(Mat::Identity()) * d.asDiagonal();
  s.cov = s2 * inv;
  s.cov.bottomRightCorner(8 - n, 8 - n).setZero();
  s.ok = true;
  return s;
}

double se(const Vec& g, const Mat& cov) {
  return std::sqrt(std::max(0.0, g.dot(cov * g)));
}

}  // namespace

ActuatorIdentifier::ActuatorIdentifier(const Params& p) : p_(p), model_(p.actuator) {
  const double h = p.period_s > 0.0 ? std::round(p.speed_half_window_s / p.period_s) : 1.0;
  half_ = static_cast<int>(std::clamp(h, 1.0, static_cast<double>(kMaxHalfWindow)));
  const ActuatorParams& a = p.actuator;
  current_pole_ = std::exp(-a.motor_resistance_ohm * p.period_s / a.motor_inductance_h);
  reset();
}

void ActuatorIdentifier::reset() {
  count_ = 0;
  head_ = -1;
  observer_started_ = false;
  current_a_ = 0.0;
  held_s_ = 0.0;
  held_dir_ = 0;
  all_.setZero();
  back_.setZero();
  n_back_ = n_eng_ = 0.0;
  w_lo_ = 1.0;
  w_hi_ = 0.0;
  theta2_median_.reset();
  theta2_back_median_.reset();
  th2_lo_ = th2_back_lo_ = 1e300;
  th2_hi_ = th2_back_hi_ = -1e300;
}

void ActuatorIdentifier::step(const ActuatorIdentifyInput& in) {
  if (!in.valid || !std::isfinite(in.motor_voltage_v) || !std::isfinite(in.cam_v)) {
    // A gap: the ticks still in the window are dropped with it, the observer restarts.
    count_ = 0;
    observer_started_ = false;
    held_s_ = 0.0;
    held_dir_ = 0;
    return;
  }
  const double theta2 = model_.cam_angle_rad(in.cam_v);
  head_ = (head_ + 1) % kRing;
  ring_[static_cast<std::size_t>(head_)] =
      Tick{model_.motor_angle_rad(theta2), theta2, in.motor_voltage_v, in.motor_brake};
  count_ = std::min(count_ + 1, kRing);
  // Tick j = k - h is taken once ticks j - h - 1 .. j + h have arrived (k the newest).
  const int m = half_;
  if (count_ < 2 * m + 2) return;
  auto at = [&](int back) -> const Tick& {  // the tick `back` ticks before the newest
    return ring_[static_cast<std::size_t>((head_ - back + kRing) % kRing)];
  };
  const double dt = p_.period_s;
  const Tick& j = at(m);
  // Speed over the period (j - 1, j], centred on it; the speed at j; the acceleration at j by
  // the second difference over +-h.
  const double w_period = (at(0).theta1 - at(2 * m + 1).theta1) / ((2 * m + 1) * dt);
  const double w = (at(0).theta1 - at(2 * m).theta1) / (2 * m * dt);
  const double w_dot = (at(0).theta1 - 2.0 * j.theta1 + at(2 * m).theta1) / (m * m * dt * dt);
  take(j, w_period, w, w_dot, at(m + 1).u);
}

void ActuatorIdentifier::take(const Tick& t, double w_period, double omega, double omega_dot,
                              double u_prev) {
  const ActuatorParams& a = p_.actuator;
  const double theta2 = t.theta2;
  // Current from the exact-ZOH observer of (2.1) with u(j-1) held over the period and the
  // back-EMF of the period's (centred) mean speed; it starts at the first period's quasi-static
  // current (u - K_e w) / R.
  if (!observer_started_) {
    current_a_ = (u_prev - a.back_emf_v_s_per_rad * w_period) / a.motor_resistance_ohm;
    observer_started_ = true;
  } else {
    current_a_ = current_pole_ * current_a_ + (1.0 - current_pole_) *
                                                  (u_prev - a.back_emf_v_s_per_rad * w_period) /
                                                  a.motor_resistance_ohm;
  }
  const double v_b = omega * model_.ball_per_motor_rad_at_m(theta2);
  const double ball = model_.ball_m(theta2);
  const bool engaged = !t.brake && ball > a.nominal_touchpoint_m + p_.ball_beyond_nominal_m;
  int dir = 0;
  if (engaged && v_b >= p_.ball_velocity_min_mps && v_b <= p_.ball_velocity_max_mps) dir = -1;
  if (engaged && v_b >= p_.engage_velocity_min_mps && v_b <= p_.engage_velocity_max_mps) dir = 1;
  held_s_ = dir != 0 && dir == held_dir_ ? held_s_ + p_.period_s : (dir != 0 ? p_.period_s : 0.0);
  held_dir_ = dir;
  if (dir == 0 || held_s_ < p_.min_dwell_s - 1e-9) return;
  // eq. (2.2): K_t i - b_1 w - J_m w' = T_l1, as a force at the ball by virtual work through
  // the cam and the ball ramp (2.12)-(2.15): T_l1 / (dx_b/dtheta_1).
  const double lever = model_.ball_per_motor_rad_at_m(theta2);
  if (!(lever > 0.0)) return;
  const double y = (a.torque_constant_nm_per_a * current_a_ - a.motor_damping_nms * omega -
                    a.motor_inertia_kgm2 * omega_dot) /
                   lever;
  // x_b about the nominal touchpoint, in mm, for conditioning.
  const double b = (ball - a.nominal_touchpoint_m) * 1e3;
  const BallRampFrictionParams& f = p_.friction;
  const double w =
      f.stribeck_velocity_mps > 0.0
          ? std::exp(-std::pow(std::fabs(v_b / f.stribeck_velocity_mps), f.stribeck_exponent))
          : 0.0;
  const double s = static_cast<double>(dir);
  // The viscous F_v v enters as c_f F_v v = C F_v v / k_c: on the spring's slope column.
  const double visc_mm = a.clutch_stiffness_n_per_m > 0.0
                             ? 1e3 * f.viscous_n_s_per_m * v_b / a.clutch_stiffness_n_per_m
                             : 0.0;
  Vec z;
  z << 1.0, b + visc_mm, b * b, s * (1.0 - w), s * (1.0 - w) * b, s * w, s * w * b, y;
  all_.noalias() += z * z.transpose();
  theta2_median_.add(theta2);
  th2_lo_ = std::min(th2_lo_, theta2);
  th2_hi_ = std::max(th2_hi_, theta2);
  w_lo_ = std::min(w_lo_, w);
  w_hi_ = std::max(w_hi_, w);
  if (dir < 0) {
    // The one-direction fit: no friction columns, the viscous term in the load.
    Vec zb;
    zb << 1.0, b, b * b, 0.0, 0.0, 0.0, 0.0, y;
    back_.noalias() += zb * zb.transpose();
    n_back_ += 1.0;
    theta2_back_median_.add(theta2);
    th2_back_lo_ = std::min(th2_back_lo_, theta2);
    th2_back_hi_ = std::max(th2_back_hi_, theta2);
  } else {
    n_eng_ += 1.0;
  }
}

ActuatorIdentifyResult ActuatorIdentifier::result(std::uint64_t min_samples, double min_spread_rad,
                                                  double operating_theta2_rad, bool quadratic,
                                                  bool two_directions,
                                                  double fixed_stiction_n) const {
  ActuatorIdentifyResult r;
  r.back_samples = static_cast<std::uint64_t>(n_back_);
  r.engage_samples = static_cast<std::uint64_t>(n_eng_);
  r.two_directions = two_directions;
  const double n = two_directions ? n_back_ + n_eng_ : n_back_;
  r.samples = static_cast<std::uint64_t>(n);
  if (n < 8.0) return r;
  r.theta2_min_rad = two_directions ? th2_lo_ : th2_back_lo_;
  r.theta2_max_rad = two_directions ? th2_hi_ : th2_back_hi_;
  r.median_theta2_rad = two_directions ? theta2_median_.median() : theta2_back_median_.median();
  r.stribeck_weight_min = w_lo_;
  r.stribeck_weight_max = w_hi_;
  const double th_op =
      std::isfinite(operating_theta2_rad) ? operating_theta2_rad : r.median_theta2_rad;
  r.operating_theta2_rad = th_op;
  ActuatorParams ap = p_.actuator;
  ap.operating_cam_rad = th_op;
  ap.load_stiffness_nm_per_rad = 0.0;
  const ActuatorModel op(ap);  // the tangent at th_op
  const double x_c0 = p_.actuator.nominal_touchpoint_m;
  const double bo = (op.ball_m(th_op) - x_c0) * 1e3;  // the operating point, mm about x_c0

  // The model's regressors as combinations of the accumulated ones: spring 1, b, (b^2), then
  // the friction columns: four (Coulomb and stiction apart) or two (F_c = rho F_s).
  const BallRampFrictionParams& fp = p_.friction;
  const double rho = fp.stiction_per_load > 0.0 ? fp.coulomb_per_load / fp.stiction_per_load : 1.0;
  const int ns = quadratic ? 3 : 2;
  Eigen::Matrix<double, 7, 8> t = Eigen::Matrix<double, 7, 8>::Zero();
  t(0, 0) = 1.0;
  t(1, 1) = 1.0;
  if (quadratic) t(2, 2) = 1.0;
  const double k_c = p_.actuator.clutch_stiffness_n_per_m;
  const double l_op = op.ball_per_motor_rad_m();
  Vec gs = Vec::Zero(), gl = Vec::Zero();  // gradients of the slope and the load at bo
  gs(1) = 1.0;
  gl(0) = 1.0;
  gl(1) = bo;
  if (quadratic) {
    gs(2) = 2.0 * bo;
    gl(2) = bo * bo;
  }
  // Everything but the Coulomb / stiction split from one solution.
  auto evaluate = [&](const Solved& sol, bool split, ActuatorIdentifyResult& q) {
    const Vec& c = sol.c;
    // kappa (N/m): the spring at the ball; C = k_c c_f = kappa l_op and K = kappa l_op^2 at
    // the operating angle (2.16), l_op = dx_b/dtheta_1 there.
    const double c_mm = c.dot(gs);
    const double load_op = c.dot(gl);
    const double cf = c_mm * 1e3;
    q.friction_split = split;
    q.load_per_ball_nm_per_m = cf * l_op;
    q.k_nm_per_rad = cf * l_op * l_op;
    q.k_se = se(gs, sol.cov) * 1e3 * l_op * l_op;
    q.d_se = se(gl, sol.cov) * l_op;
    q.rms_nm = std::sqrt(sol.sse / n) * l_op;
    if (!(cf > 0.0)) return;
    q.touchpoint_m = op.ball_m(th_op) - load_op / cf;
    q.d_nm = cf * l_op * (op.tangent_intercept_m() - q.touchpoint_m);
    // b_ct = x_ct - x_c0 = bo - load_op / c_mm (mm), and its gradient.
    const double b_ct = (q.touchpoint_m - x_c0) * 1e3;
    const Vec gbct = -gl / c_mm + gs * load_op / (c_mm * c_mm);
    q.touchpoint_se_m = se(gbct, sol.cov) * 1e-3;
    if (!two_directions) return;
    // A friction column pair (q0 + q1 b), a force at the ball, is (kappa / k_c) (F_0 + mu F_N)
    // with F_N = k_c (b - b_ct) 1e-3 (c_f = kappa l_op / k_c): mu = q1 / c_mm and
    // (kappa / k_c) F_0 = q0 + q1 b_ct.
    auto level_pair = [&](int i0, int i1, FittedLevel& f0, FittedLevel& mu) {
      const double q0 = c(i0), q1 = c(i1);
      mu.value = q1 / c_mm;
      Vec gm = Vec::Zero();
      gm(i1) = 1.0 / c_mm;
      gm -= gs * q1 / (c_mm * c_mm);
      mu.se = se(gm, sol.cov);
      const double tq = q0 + q1 * b_ct;
      f0.value = tq * k_c / cf;
      Vec g0 = Vec::Zero();
      g0(i0) = 1.0;
      g0(i1) = b_ct;
      g0 += q1 * gbct;
      g0 = g0 * (k_c / cf) - gs * (tq * k_c / (cf * c_mm));
      f0.se = se(g0, sol.cov);
      f0.fitted = mu.fitted = true;
    };
    if (split) {
      level_pair(ns, ns + 1, q.coulomb_n, q.coulomb_per_load);
      level_pair(ns + 2, ns + 3, q.stiction_n, q.stiction_per_load);
    } else {
      level_pair(ns, ns + 1, q.stiction_n, q.stiction_per_load);
      q.coulomb_n = {rho * q.stiction_n.value, rho * q.stiction_n.se, false};
      q.coulomb_per_load = {rho * q.stiction_per_load.value, rho * q.stiction_per_load.se, false};
    }
  };
  Solved sol;
  if (!two_directions) {
    sol = solve(back_, n, t, ns);
    if (!sol.ok) return r;
    evaluate(sol, false, r);
  } else {
    Eigen::Matrix<double, 7, 8> t4 = t;
    for (int j = 0; j < 4; ++j) t4(3 + j, ns + j) = 1.0;
    const bool fixed = std::isfinite(fixed_stiction_n);
    sol = fixed ? Solved{} : solve(all_, n, t4, ns + 4);
    ActuatorIdentifyResult q = r;
    if (sol.ok) evaluate(sol, true, q);
    // The tied fit, for the split's test and as the fallback.
    Eigen::Matrix<double, 7, 8> t2 = t;
    t2(3, ns) = rho;
    t2(5, ns) = 1.0;
    t2(4, ns + 1) = rho;
    t2(6, ns + 1) = 1.0;
    const Solved tied = solve(all_, n, t2, ns + 2);
    ActuatorIdentifyResult qt = r;
    if (tied.ok) evaluate(tied, false, qt);
    // The split counts as excited only if the Coulomb levels come out to a quarter of the tied
    // stiction levels (or of their design values, if larger), and plausible: 0 <= F_c <= F_s
    // within 2 SE. Otherwise the samples' speeds do not tell F_c from F_s.
    auto within = [](const FittedLevel& lo, const FittedLevel& hi) {
      return lo.value <= hi.value + 2.0 * std::hypot(lo.se, hi.se);
    };
    const bool split =
        sol.ok && tied.ok && q.load_per_ball_nm_per_m > 0.0 &&
        q.coulomb_n.se < 0.25 * std::max(fp.coulomb_n, std::fabs(qt.stiction_n.value)) &&
        q.coulomb_per_load.se <
            0.25 * std::max(fp.coulomb_per_load, std::fabs(qt.stiction_per_load.value)) &&
        q.coulomb_n.value > -2.0 * q.coulomb_n.se &&
        q.coulomb_per_load.value > -2.0 * q.coulomb_per_load.se &&
        within(q.coulomb_n, q.stiction_n) && within(q.coulomb_per_load, q.stiction_per_load);
    if (split) {
      r = q;
    } else {
      // F_f = sgn(v) (rho (1-w) + w) (F_s0 + mu_s F_N): s(1-w) rho + s w on one column each.
      sol = tied;
      if (!sol.ok) return r;
      r = qt;
      if (fixed && r.load_per_ball_nm_per_m > 0.0) {
        // F_s0 given: its force (kappa / k_c) F_s0 phi s is proportional to the spring's slope
        // (a term of the slope column), and the per-load column is phi s (b - b_ct) with b_ct
        // from the free fit above (linear once b_ct is known; SEs conditional on it).
        const double b_ct = (r.touchpoint_m - x_c0) * 1e3;
        const double f = fixed_stiction_n * 1e3 / k_c;
        Eigen::Matrix<double, 7, 8> tf = t;
        tf(3, 1) = rho * f;
        tf(5, 1) = f;
        tf(3, ns) = -rho * b_ct;
        tf(5, ns) = -b_ct;
        tf(4, ns) = rho;
        tf(6, ns) = 1.0;
        const Solved sf = solve(all_, n, tf, ns + 1);
        if (!sf.ok) return r;
        ActuatorIdentifyResult rf = r;
        rf.coulomb_n = rf.coulomb_per_load = rf.stiction_n = rf.stiction_per_load = FittedLevel{};
        // Evaluate with the per-load column moved to where evaluate() reads it (q1 at ns + 1,
        // q0 = -q1 b_ct at ns, the constant's part (kappa / k_c) F_s0 added to q0).
        Solved se2 = sf;
        se2.c(ns + 1) = sf.c(ns);
        se2.c(ns) = -sf.c(ns) * b_ct;
        se2.cov.setZero();
        for (int i = 0; i < ns; ++i)
          for (int j = 0; j < ns; ++j) se2.cov(i, j) = sf.cov(i, j);
        se2.cov(ns + 1, ns + 1) = sf.cov(ns, ns);
        for (int i = 0; i < ns; ++i) se2.cov(i, ns + 1) = se2.cov(ns + 1, i) = sf.cov(i, ns);
        evaluate(se2, false, rf);
        rf.stiction_n = {fixed_stiction_n, 0.0, false};
        rf.coulomb_n = {rho * fixed_stiction_n, 0.0, false};
        r = rf;
      }
    }
  }
  const bool op_in = th_op >= r.theta2_min_rad && th_op <= r.theta2_max_rad;
  r.ok = r.samples >= min_samples && r.theta2_max_rad - r.theta2_min_rad >= min_spread_rad &&
         r.load_per_ball_nm_per_m > 0.0 && op_in &&
         (!two_directions ||
          (4 * r.back_samples >= min_samples && 4 * r.engage_samples >= min_samples));
  return r;
}

}  // namespace tcestd::est
