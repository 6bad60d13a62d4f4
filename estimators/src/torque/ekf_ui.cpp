#include "tcestd/estimators/torque/ekf_ui.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace tcestd::est {

namespace ekf_ui {

namespace {

// The correction for R measured outputs (R = 2: [w_f, v_c]; R = 1: w_f alone) over N states.
template <int N, int R>
CorrectionN<N> correct_n(const Eigen::Matrix<double, N, 1>& x_pred,
                         const Eigen::Matrix<double, N, N>& p_pred,
                         const Eigen::Matrix<double, N, 1>& g, const Eigen::Matrix<double, R, N>& c,
                         const Eigen::Matrix<double, R, R>& v, double d_old,
                         const Eigen::Matrix<double, R, 1>& y) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  using VecR = Eigen::Matrix<double, R, 1>;
  using MatR = Eigen::Matrix<double, R, R>;
  CorrectionN<N> out;
  out.x = x_pred;
  out.p = p_pred;
  // Innovation covariance from the predicted covariance, R~ = C P_xp C^T + V, where
  // (5.28) prints P_x,k+1 (docs/equations.md "Slips in the text").
  const MatR rt = c * p_pred * c.transpose() + v;
  const Eigen::LDLT<MatR> ldlt(rt);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return out;
  const VecR f = c * g;               // F = C B_k
  const VecR rinv_f = ldlt.solve(f);  // R~^-1 F
  const double ftrf = f.dot(rinv_f);  // F^T R~^-1 F: the rank condition r >= q
  if (!(ftrf > 0.0) || !std::isfinite(ftrf)) return out;
  const VecR nu = y - c * x_pred;  // innovation against the predicted output (5.29)
  // eq. (5.28) third line, (5.30): U = (F^T R~^-1 F)^-1 (with V^-1 (I - C K) = R~^-1), and
  // d = d_old + U F^T R~^-1 nu: the "+ C B u_k" of (5.30) undoes the d_old in x_p.
  const Eigen::Matrix<double, 1, R> m = rinv_f.transpose() / ftrf;  // M
  const double dd = m * nu;
  out.d = d_old + dd;
  out.d_var = 1.0 / ftrf;
  // State with the input estimate, x* = x_p + G (d - d_old), and its covariance
  // P* = (I - G M C) P_p (I - G M C)^T + G M V M^T G^T (Gillijns-De Moor (25)).
  const VecN x_star = x_pred + g * dd;
  const Eigen::Matrix<double, N, R> gm = g * m;
  const MatN i_gmc = MatN::Identity() - gm * c;
  MatN p_star = i_gmc * p_pred * i_gmc.transpose() + gm * v * gm.transpose();
  out.x = x_star;
  out.p = 0.5 * (p_star + p_star.transpose());
  if constexpr (R > 1) {
    // What the input did not explain: e* = y - C x* = (I - F M) nu, covariance
    // R~* = (I - F M) R~ (I - F M)^T of rank R - 1. The gain (GDM Theorem 8) acts on the
    // directions alpha with alpha F = 0; for R = 2 that is alpha = [-F_2, F_1].
    static_assert(R == 2, "one unknown input, two outputs");
    const VecR nu_star = nu - f * dd;
    const MatR i_fm = MatR::Identity() - f * m;
    const MatR rt_star = i_fm * rt * i_fm.transpose();
    const Eigen::Matrix<double, 1, R> alpha(-f[1], f[0]);
    const double a_r_a = alpha * rt_star * alpha.transpose();
    if (!(a_r_a > 0.0) || !std::isfinite(a_r_a)) return out;
    // V* = P* C^T + S*, S* = E[x~* v^T] = -G M V.
    const Eigen::Matrix<double, N, R> v_star = p_star * c.transpose() - gm * v;
    const Eigen::Matrix<double, N, R> k = v_star * alpha.transpose() * alpha / a_r_a;
    out.x = x_star + k * nu_star;  // (5.29), corrected
    // eq. (5.31), corrected: P = P* - K V*^T - V* K^T + K R~* K^T (equal to P* - K V*^T for
    // this gain, written so that rounding keeps it symmetric).
    const MatN p_new =
        p_star - k * v_star.transpose() - v_star * k.transpose() + k * rt_star * k.transpose();
    out.p = 0.5 * (p_new + p_new.transpose());
  }
  out.ok = out.x.allFinite() && out.p.allFinite() && std::isfinite(out.d);
  return out;
}

template <int N>
CorrectionN<N> correct_gated(const Eigen::Matrix<double, N, 1>& x_pred,
                             const Eigen::Matrix<double, N, N>& p_pred,
                             const Eigen::Matrix<double, N, 1>& g,
                             const Eigen::Matrix<double, kNy, N>& c, const Mat2& v, double d_old,
                             const Vec2& y, double gate_sd) {
  // The speed measurement's test. What the unknown input cannot explain is the component
  // alpha nu with alpha F = 0 (alpha = [-F_2, F_1]): its variance alpha R~ alpha^T does not
  // involve the input, so it can be gated like an ordinary innovation.
  const Mat2 rt = c * p_pred * c.transpose() + v;
  const Vec2 f = c * g;
  const Vec2 nu = y - c * x_pred;
  const Eigen::Matrix<double, 1, kNy> alpha(-f[1], f[0]);
  const double res = alpha * nu;
  const double var = alpha * rt * alpha.transpose();
  const double ratio = res * res / (gate_sd * gate_sd * var);
  const bool fuse_speed = std::isfinite(ratio) && ratio <= 1.0;
  CorrectionN<N> r;
  if (fuse_speed) {
    r = correct_n<N, kNy>(x_pred, p_pred, g, c, v, d_old, y);
  } else {
    const Eigen::Matrix<double, 1, N> c1 = c.row(kYWf);
    const Eigen::Matrix<double, 1, 1> v1(v(kYWf, kYWf));
    const Eigen::Matrix<double, 1, 1> y1(y[kYWf]);
    r = correct_n<N, 1>(x_pred, p_pred, g, c1, v1, d_old, y1);
  }
  r.innov = nu;
  r.innov_var = rt.diagonal();
  r.speed_residual = res / std::sqrt(std::max(alpha.squaredNorm(), 1e-300));
  r.speed_residual_var = var / std::max(alpha.squaredNorm(), 1e-300);
  r.speed_test_ratio = ratio;
  r.speed_fused = fuse_speed;
  return r;
}

}  // namespace

Correction correct(const Vec3& x_pred, const Mat3& p_pred, const Vec3& g, const Mat23& c,
                   const Mat2& v, double d_old, const Vec2& y, double gate_sd) {
  return correct_gated<kNx>(x_pred, p_pred, g, c, v, d_old, y, gate_sd);
}

CorrectionN<kNt> correct(const Vec5& x_pred, const Mat5& p_pred, const Vec5& g,
                         const Eigen::Matrix<double, kNy, kNt>& c, const Mat2& v, double d_old,
                         const Vec2& y, double gate_sd) {
  return correct_gated<kNt>(x_pred, p_pred, g, c, v, d_old, y, gate_sd);
}

}  // namespace ekf_ui

using namespace ekf_ui;

EkfUi::EkfUi(const Params& p) : p_(p) {
  q_.c << 1.0, 0.0, 0.0,  // C_k of (5.14): y = [w_f, v_c]
      0.0, 0.0, 1.0;
  v_ = Vec2(p.meas_sd_w_f_radps * p.meas_sd_w_f_radps, p.meas_sd_v_mps * p.meas_sd_v_mps)
           .asDiagonal();
  q_.w =
      Vec3(p.process_sd_w_f_radps * p.process_sd_w_f_radps,
           p.process_sd_w_r_radps * p.process_sd_w_r_radps, p.process_sd_v_mps * p.process_sd_v_mps)
          .asDiagonal();
  q_.p0 =
      Vec3(p.initial_sd_w_f_radps * p.initial_sd_w_f_radps,
           p.initial_sd_w_r_radps * p.initial_sd_w_r_radps, p.initial_sd_v_mps * p.initial_sd_v_mps)
          .asDiagonal();
  // The transient tire (R.1): the same W and P_xp,0 on [w_f, w_r, v_c], the slips' own on an
  // axle that relaxes, and an inert lambda'_i (no noise) on one whose sigma is 0.
  const VehicleParams& veh = p.model.vehicle;
  transient_ = veh.relaxation_length_front_m > 0.0 || veh.relaxation_length_rear_m > 0.0;
  const double q_slip = p.process_sd_slip * p.process_sd_slip;
  t_.c.setZero();
  t_.c.leftCols<kNx>() = q_.c;
  t_.w.setZero();
  t_.w.topLeftCorner<kNx, kNx>() = q_.w;
  t_.w(kLf, kLf) = veh.relaxation_length_front_m > 0.0 ? q_slip : 0.0;
  t_.w(kLr, kLr) = veh.relaxation_length_rear_m > 0.0 ? q_slip : 0.0;
  t_.p0.setZero();
  t_.p0.topLeftCorner<kNx, kNx>() = q_.p0;
  t_.p0(kLf, kLf) = t_.p0(kLr, kLr) = p.initial_sd_slip * p.initial_sd_slip;
  reset();
}

void EkfUi::reset() {
  q_.x = Vec3(p_.initial_state[0], p_.initial_state[1], p_.initial_state[2]);
  q_.p = q_.p0;
  t_.x << q_.x, 0.0, 0.0;
  t_.p = t_.p0;
  d_ = p_.initial_torque_nm;
  initialized_ = false;
  reset_pending_ = false;
  rejections_ = 0;
  last_time_ns_ = 0;
  last_known_ = KnownInputs{};
}

bool EkfUi::inputs_finite(const EkfUiInput& in) const {
  return std::isfinite(in.w_f_radps) && std::isfinite(in.w_r_radps) && std::isfinite(in.v_mps) &&
         std::isfinite(in.known.t_to_nm) && std::isfinite(in.known.slip_radps) &&
         std::isfinite(in.known.r_ef_m) && std::isfinite(in.known.r_er_m) &&
         in.known.r_ef_m > 0.0 && in.known.r_er_m > 0.0;
}

template <int N>
void EkfUi::initialize(FilterState<N>& fs, const EkfUiInput& in) {
  // Step 0 (5.26), defaults of 5.5.1. From the measurement when asked (the default): the
  // text's x(0) = 0.01 exists only to keep (A.1)'s denominators finite at standstill, and the
  // filter here starts only above the minimum speed, where the measurement is the better prior.
  Vec3 x0;
  if (p_.init_from_measurement)
    x0 = Vec3(in.w_f_radps, in.w_r_radps, in.v_mps);
  else
    x0 = Vec3(p_.initial_state[0], p_.initial_state[1], p_.initial_state[2]);
  x0[kWf] = std::max(x0[kWf], p_.floor_wheel_radps);
  x0[kWr] = std::max(x0[kWr], p_.floor_wheel_radps);
  x0[kVc] = std::max(x0[kVc], p_.floor_speed_mps);
  fs.x.template head<kNx>() = x0;
  fs.p = fs.p0;
  if constexpr (N == kNt) {
    // The transient slips start relaxed, lambda'_i = lambda_i (R.1) of those speeds, their
    // variance initial_sd_slip^2 plus what the speeds' noise V puts in lambda_i (w_r taken as
    // noisy as w_f): at low speed that is most of it.
    const std::array<SteadySlip, 2> lam =
        steady_slips(p_.model, x0, in.known, p_.floor_wheel_radps);
    for (int i = 0; i < 2; ++i) {
      fs.x[kLf + i] = lam[i].lam;
      fs.p(kLf + i, kLf + i) += std::pow(lam[i].dlam_dw * p_.meas_sd_w_f_radps, 2) +
                                std::pow(lam[i].dlam_dv * p_.meas_sd_v_mps, 2);
    }
  }
  fs.p_aug.setZero();
  fs.p_aug.template topLeftCorner<N, N>() = fs.p;
  fs.p_aug(N, N) = p_.initial_sd_t_f_nm * p_.initial_sd_t_f_nm;
  d_ = p_.initial_torque_nm;
  rejections_ = 0;
  initialized_ = true;
  reset_pending_ = false;
  last_time_ns_ = in.time_ns;
  last_known_ = in.known;
}

void EkfUi::count_speed_rejection(bool fused, EkfUiOutput& out) {
  // The speed gate: too many rejections in a row and the filter restarts at the next tick.
  if (!fused) {
    out.health |= ekf_ui_health::kSpeedRejected;
    if (++rejections_ >= p_.max_consecutive_rejections) reset_pending_ = true;
  } else {
    rejections_ = 0;
  }
}

template <int N>
void EkfUi::floor_states(FilterState<N>& fs, EkfUiOutput& out) {
  // States off the model's zeros (the denominators of (A.1)), flagged when it acts.
  auto& x = fs.x;
  if (x[kWf] < p_.floor_wheel_radps || x[kWr] < p_.floor_wheel_radps ||
      x[kVc] < p_.floor_speed_mps) {
    x[kWf] = std::max(x[kWf], p_.floor_wheel_radps);
    x[kWr] = std::max(x[kWr], p_.floor_wheel_radps);
    x[kVc] = std::max(x[kVc], p_.floor_speed_mps);
    out.health |= ekf_ui_health::kStateFloored;
  }
}

EkfUiOutput EkfUi::step(const EkfUiInput& in) {
  EkfUiOutput out;
  // Stage 1: the door. Nothing non-finite enters; a missing measurement invalidates at once.
  if (!in.t_to_valid) out.health |= ekf_ui_health::kTransOutMissing;
  if (!in.measurements_valid || !in.t_to_valid) {
    out.health |= ekf_ui_health::kMeasurementInvalid;
    initialized_ = false;  // the state is stale once a measurement is missed
    return out;
  }
  if (!inputs_finite(in)) {
    out.health |= ekf_ui_health::kRejectedInput;
    initialized_ = false;
    return out;
  }
  // Stage 2: the trigger window. Outside it the filter holds and the output is flagged.
  if (!in.active) {
    out.health |= ekf_ui_health::kInactive;
    initialized_ = false;  // re-initialise when the window opens again
    return out;
  }
  // (5.27)-(5.28) are discretised over the measured dt, with W per step of T_s: a step of
  // 0.5 to 2 T_s is predicted over as it is. One outside that (two or more ticks missed, an
  // early or repeated time) is a gap: not predicted over, the filter restarts on this
  // measurement (docs/torque.md "Ticks and gaps").
  const double dt = static_cast<double>(in.time_ns - last_time_ns_) * 1e-9;
  const double ts = p_.sample_time_s;
  const bool gap = initialized_ && !(dt >= 0.5 * ts && dt <= 2.0 * ts);
  const bool restart =
      !initialized_ || reset_pending_ || in.reinit || gap || !(dt > 0.0) || dt > p_.max_gap_s;
  if (restart) {
    out.health |= ekf_ui_health::kInitialized;
    if (gap) out.health |= ekf_ui_health::kGap;
    if (transient_) {
      initialize(t_, in);
      out.x = t_.x.head<kNx>();
      out.sd = t_.p.diagonal().head<kNx>().cwiseSqrt();
    } else {
      initialize(q_, in);
      out.x = q_.x;
      out.sd = q_.p.diagonal().cwiseSqrt();
    }
    return out;  // the first input estimate needs the next measurement (one-step lag)
  }
  if (p_.input_model == EkfInputModel::kRandomWalk)
    return transient_ ? step_random_walk(t_, in, dt, out) : step_random_walk(q_, in, dt, out);
  return transient_ ? step_unknown_input(t_, in, dt, out) : step_unknown_input(q_, in, dt, out);
}

// The published recursion (5.26)-(5.31), corrected (docs/torque.md), over the quasi-static
// tire's states or the transient tire's (R.1).
template <int N>
EkfUiOutput EkfUi::step_unknown_input(FilterState<N>& fs, const EkfUiInput& in, double dt,
                                      EkfUiOutput out) {
  using MatN = Eigen::Matrix<double, N, N>;
  // Stage 3: prediction (5.27) and covariance prediction (5.28) first line, linearised at the
  // last estimate (5.16)-(5.19), over the known inputs of the interval's start (forward Euler).
  const DiscreteN<N> m = discretise(p_.model, fs.x, d_, last_known_, dt, p_.floor_wheel_radps);
  MatN p_pred = m.a * fs.p * m.a.transpose() + fs.w;
  p_pred = 0.5 * (p_pred + p_pred.transpose());

  // Stage 4: input estimate, speed gate and correction (5.28)-(5.31), corrected.
  const Vec2 y(in.w_f_radps, in.v_mps);
  const CorrectionN<N> c = correct(m.f, p_pred, m.g, fs.c, v_, d_, y, p_.innovation_gate_sd);
  if (!c.ok) {
    out.health |= ekf_ui_health::kNumericalReset;
    reset_pending_ = true;
    return out;
  }
  const double gate2 = p_.innovation_gate_sd * p_.innovation_gate_sd;
  // Per-measurement diagnostics. The speed channel's test is on the part of its innovation the
  // input cannot explain; the w_f innovation is what estimates T_f, so it has no test of its own
  // (its ratio is reported against its prediction variance for information only).
  out.meas[kYVc].innovation = c.speed_residual;
  out.meas[kYVc].variance = c.speed_residual_var;
  out.meas[kYVc].test_ratio = c.speed_test_ratio;
  out.meas[kYVc].rejected = !c.speed_fused;
  out.meas[kYVc].fused = c.speed_fused;
  out.meas[kYWf].innovation = c.innov[kYWf];
  out.meas[kYWf].variance = c.innov_var[kYWf];
  out.meas[kYWf].test_ratio = c.innov[kYWf] * c.innov[kYWf] / (gate2 * c.innov_var[kYWf]);
  out.meas[kYWf].fused = true;
  count_speed_rejection(c.speed_fused, out);

  // Stage 6: keep the estimate healthy: states off the model's zeros, variances bounded.
  fs.x = c.x;
  floor_states(fs, out);
  fs.p = c.p;
  for (int i = 0; i < N; ++i) {
    const double var = fs.p(i, i);
    if (var < p_.min_variance || var > p_.max_variance) {
      const double clamped = std::clamp(var, p_.min_variance, p_.max_variance);
      // Scale the row and column so the correlations stay valid (PSD is kept).
      const double sc = std::sqrt(clamped / std::max(var, 1e-300));
      fs.p.row(i) *= sc;
      fs.p.col(i) *= sc;
      out.health |= ekf_ui_health::kCovarianceClamped;
    }
  }
  d_ = c.d;
  last_time_ns_ = in.time_ns;
  last_known_ = in.known;

  out.t_f_nm = c.d;
  out.t_f_sd_nm = std::sqrt(c.d_var + std::pow(p_.sd_model_error_rel * c.d, 2));
  out.x = fs.x.template head<kNx>();
  out.sd = fs.p.diagonal().template head<kNx>().cwiseSqrt();
  out.valid = std::isfinite(out.t_f_nm) && std::isfinite(out.t_f_sd_nm);
  return out;
}

// The random-walk input model (docs/torque.md, a deviation from (5.26)-(5.31)): T_f is the
// fourth state. z_k = [x_k, u_1,k-1] holds the input of the interval that ended at the last
// measurement (the same timing as the unknown-input estimate); the interval's input is
// u_1,k = u_1,k-1 + eta, var(eta) = q_T, and x_k+1 = f(x_k, u_1,k) with the discretised model
// (A.1)-(A.3) (the implicit step for three states, the exponential one for five): linearised,
// x_k+1 = f(x_k, u_1,k-1) + B eta, so z_p = [f(x, u_old), u_old], A_z = [[A, B], [0, 1]],
// P_p = A_z P A_z^T + diag(W, 0) + q_T Gamma Gamma^T with Gamma = [B; 1]. Then the ordinary EKF
// correction (Joseph form). As q_T -> infinity the prior on u_1,k is flat and the filter is the
// unknown-input one.
template <int N>
EkfUiOutput EkfUi::step_random_walk(FilterState<N>& fs, const EkfUiInput& in, double dt,
                                    EkfUiOutput out) {
  // z = [x, T_f]: T_f at index N (kZTf over the quasi-static tire's states).
  constexpr int kZ = N + 1;
  using VecZ = Eigen::Matrix<double, kZ, 1>;
  using MatZ = Eigen::Matrix<double, kZ, kZ>;
  const DiscreteN<N> m = discretise(p_.model, fs.x, d_, last_known_, dt, p_.floor_wheel_radps);
  MatZ a = MatZ::Zero();
  a.template topLeftCorner<N, N>() = m.a;
  a.template block<N, 1>(0, N) = m.g;
  a(N, N) = 1.0;
  VecZ gamma;
  gamma << m.g, 1.0;
  MatZ p_pred = a * fs.p_aug * a.transpose() +
                (p_.process_sd_t_f_nm * p_.process_sd_t_f_nm) * (gamma * gamma.transpose());
  p_pred.template topLeftCorner<N, N>() += fs.w;
  p_pred = 0.5 * (p_pred + p_pred.transpose());
  VecZ z_pred;
  z_pred << m.f, d_;

  Eigen::Matrix<double, kNy, kZ> c = Eigen::Matrix<double, kNy, kZ>::Zero();
  c(kYWf, kWf) = 1.0;  // C of (5.14), with a zero column for T_f
  c(kYVc, kVc) = 1.0;
  const Vec2 y(in.w_f_radps, in.v_mps);
  const Vec2 nu = y - c * z_pred;
  const Mat2 s = c * p_pred * c.transpose() + v_;
  // The speed's test, on the part of its innovation the w_f innovation does not explain (the
  // conditional residual; with the unknown-input filter it is the part the input cannot).
  const double s_ww = s(kYWf, kYWf);
  const double res = nu[kYVc] - s(kYVc, kYWf) / s_ww * nu[kYWf];
  const double var = s(kYVc, kYVc) - s(kYVc, kYWf) * s(kYWf, kYVc) / s_ww;
  const double gate2 = p_.innovation_gate_sd * p_.innovation_gate_sd;
  const double ratio = res * res / (gate2 * var);
  const bool fuse_speed = std::isfinite(ratio) && ratio <= 1.0;
  Eigen::Matrix<double, kZ, kNy> k = Eigen::Matrix<double, kZ, kNy>::Zero();
  bool ok = s_ww > 0.0 && std::isfinite(s_ww) && var > 0.0;
  if (ok && fuse_speed) {
    const Eigen::LDLT<Mat2> ldlt(s);
    ok = ldlt.info() == Eigen::Success && ldlt.isPositive();
    if (ok) k = ldlt.solve(c * p_pred).transpose();  // K = P_p C^T S^-1 (S symmetric)
  } else if (ok) {
    k.col(kYWf) = p_pred.col(kWf) / s_ww;
  }
  VecZ z = z_pred + k * nu;
  const MatZ i_kc = MatZ::Identity() - k * c;
  MatZ p_new = i_kc * p_pred * i_kc.transpose() + k * v_ * k.transpose();  // Joseph form
  p_new = 0.5 * (p_new + p_new.transpose());
  if (!ok || !z.allFinite() || !p_new.allFinite()) {
    out.health |= ekf_ui_health::kNumericalReset;
    reset_pending_ = true;
    return out;
  }
  out.meas[kYVc].innovation = res;
  out.meas[kYVc].variance = var;
  out.meas[kYVc].test_ratio = ratio;
  out.meas[kYVc].rejected = !fuse_speed;
  out.meas[kYVc].fused = fuse_speed;
  out.meas[kYWf].innovation = nu[kYWf];
  out.meas[kYWf].variance = s_ww;
  out.meas[kYWf].test_ratio = nu[kYWf] * nu[kYWf] / (gate2 * s_ww);
  out.meas[kYWf].fused = true;
  count_speed_rejection(fuse_speed, out);
  fs.x = z.template head<N>();
  floor_states(fs, out);
  for (int i = 0; i < kZ; ++i) {
    const double v = p_new(i, i);
    const double hi = i == N ? 1e12 : p_.max_variance;  // T_f in (N m)^2
    if (v < p_.min_variance || v > hi) {
      const double sc = std::sqrt(std::clamp(v, p_.min_variance, hi) / std::max(v, 1e-300));
      p_new.row(i) *= sc;
      p_new.col(i) *= sc;
      out.health |= ekf_ui_health::kCovarianceClamped;
    }
  }
  fs.p_aug = p_new;
  fs.p = fs.p_aug.template topLeftCorner<N, N>();
  d_ = z[N];
  last_time_ns_ = in.time_ns;
  last_known_ = in.known;
  out.t_f_nm = d_;
  out.t_f_sd_nm = std::sqrt(fs.p_aug(N, N) + std::pow(p_.sd_model_error_rel * d_, 2));
  out.x = fs.x.template head<kNx>();
  out.sd = fs.p.diagonal().template head<kNx>().cwiseSqrt();
  out.valid = std::isfinite(out.t_f_nm) && std::isfinite(out.t_f_sd_nm);
  return out;
}

}  // namespace tcestd::est
