#include "tcestd/tcsim/vehicle.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace tcestd::sim {

namespace {

template <std::size_t N>
double interp(const std::array<double, N>& xs, const std::array<double, N>& ys, double x) {
  if (x <= xs[0]) return ys[0];
  for (std::size_t k = 1; k < N; ++k)
    if (x <= xs[k]) return ys[k - 1] + (ys[k] - ys[k - 1]) * (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
  return ys[N - 1];
}

constexpr double kRadpsPerRpm = 2.0 * 3.14159265358979323846 / 60.0;

// The tire's longitudinal force at slip kappa, peak d and slip stiffness ck (TireLaw).
double longitudinal_force(const TireBodyTruth& tb, double d, double ck, double kappa) {
  if (tb.law == TireLaw::kExponential)
    return std::copysign(d * (1.0 - std::exp(-ck * std::fabs(kappa) / d)), kappa);
  const double b = ck / (tb.mf_c * d);
  const double x = b * kappa;
  return d * std::sin(tb.mf_c * std::atan(x - tb.mf_e * (x - std::atan(x))));
}

}  // namespace

Vehicle::Vehicle(const PlantParams& p) : p_(p) {
  inertia_[dof::kEngine] = p_.powertrain.engine_inertia_kgm2;
  inertia_[dof::kTurbine] = p_.powertrain.turbine_inertia_kgm2;
  inertia_[dof::kOutput] = p_.powertrain.output_inertia_kgm2;
  inertia_[dof::kFrontShaft] = p_.driveline.front_shaft_inertia_kgm2;
  for (int k = 0; k < 4; ++k) inertia_[dof::kWheel0 + k] = p_.driveline.wheel_inertia_kgm2;
  clutch_temp_c_ = p_.clutch.initial_temp_c;
  reset(0.0, 1);
}

double Vehicle::mu_curve(double slip_rpm, double temp_c) const {
  const ClutchTruth& c = p_.clutch;
  const double s = std::fabs(slip_rpm);
  const double base =
      c.mu0 + (c.mu1 - c.mu0) * (1.0 - std::exp(-s / c.mu_s0_rpm)) + c.mu_per_rpm * s;
  return base * (1.0 - c.mu_temp_coeff_per_k * (temp_c - c.mu_ref_temp_c));
}

void Vehicle::reset(double v_mps, int gear) {
  time_s_ = 0.0;
  v_ = v_mps;
  a_ = 0.0;
  pitch_ = pitch_rate_ = 0.0;
  gear_ = gear_from_ = std::clamp(gear, 1, p_.powertrain.gear_count);
  shift_phase_ = 0;
  neutral_ = false;
  update_loads(0.0);
  update_tires(0.0);  // radii at this load
  for (int k = 0; k < 4; ++k) {
    w_[dof::kWheel0 + k] = v_ / r_eff_[k];
    kappa_[k] = 0.0;
    fx_[k] = 0.0;
  }
  w_[dof::kFrontShaft] = p_.driveline.front_diff_ratio * 0.5 * (w_[4] + w_[5]);
  w_[dof::kOutput] = p_.driveline.rear_diff_ratio * 0.5 * (w_[6] + w_[7]);
  w_[dof::kTurbine] = p_.powertrain.gear_ratios[gear_] * w_[dof::kOutput];
  w_[dof::kEngine] = std::max(p_.powertrain.idle_rpm * kRadpsPerRpm, w_[dof::kTurbine] * 1.03);
  locked_.fill(false);
  lambda_.fill(0.0);
  ledger_ = EnergyLedger{};
}

double Vehicle::kinetic_energy() const {
  double e = 0.5 * p_.tire.mass_kg * v_ * v_;
  for (int k = 0; k < dof::kCount; ++k) e += 0.5 * inertia_[k] * w_[k] * w_[k];
  return e;
}

double Vehicle::engine_full_load(double w) const {
  return interp(p_.powertrain.full_load_rpm, p_.powertrain.full_load_nm, w / kRadpsPerRpm);
}

void Vehicle::converter(double w_e, double w_t, double& t_pump, double& t_turb) {
  const PowertrainTruth& pt = p_.powertrain;
  if (w_e >= w_t) {
    // Pump torque c(SR) w_e^2 and torque ratio TR(SR) from the converter's maps.
    const double sr = w_e > 1.0 ? std::max(0.0, w_t / w_e) : 0.0;
    t_pump = interp(pt.tc_sr, pt.tc_capacity, sr) * w_e * w_e;
    tc_ratio_ = interp(pt.tc_sr, pt.tc_ratio, sr);
    t_turb = tc_ratio_ * t_pump;
  } else {
    // Overrun (coasting): the turbine drives the pump, as a fluid coupling.
    t_pump = -pt.tc_overrun_nm_per_radps2 * (w_t * w_t - w_e * w_e);
    tc_ratio_ = 1.0;
    t_turb = t_pump;
  }
}

void Vehicle::update_loads(double dt) {
  const TireBodyTruth& tb = p_.tire;
  const double m = tb.mass_kg, l = tb.cg_to_front_axle_m + tb.cg_to_rear_axle_m;
  const double h = tb.sprung_fraction * tb.sprung_cg_height_m +
                   (1.0 - tb.sprung_fraction) * tb.unsprung_cg_height_m;
  // Pitch of the sprung mass (nose up positive) driven by the inertial moment m_s a h_s; the
  // suspension passes k phi + c phi' to the axles, the unsprung mass its share at once. In a
  // steady acceleration the transfer is m a h / L; in a transient it lags and overshoots.
  if (dt > 0.0) {
    const double ms = tb.sprung_fraction * m;
    const double acc = (ms * a_ * tb.sprung_cg_height_m - tb.pitch_stiffness_nm_per_rad * pitch_ -
                        tb.pitch_damping_nms_per_rad * pitch_rate_) /
                       tb.pitch_inertia_kgm2;
    pitch_rate_ += dt * acc;
    pitch_ += dt * pitch_rate_;
  }
  const double transfer =
      (tb.pitch_stiffness_nm_per_rad * pitch_ + tb.pitch_damping_nms_per_rad * pitch_rate_) / l +
      (1.0 - tb.sprung_fraction) * m * a_ * tb.unsprung_cg_height_m / l;
  const double g = kGravity;
  const double fz_f =
      m * g * (std::cos(grade_) * tb.cg_to_rear_axle_m - std::sin(grade_) * h) / l - transfer;
  const double fz_r =
      m * g * (std::cos(grade_) * tb.cg_to_front_axle_m + std::sin(grade_) * h) / l + transfer;
  for (int k = 0; k < 4; ++k) {
    double f = 0.5 * (k < 2 ? fz_f : fz_r);
    // Pothole: the wheel drops into it (load nearly gone), then hits its far edge.
    double& pt = pothole_t_[k];
    if (pt < 0.075) {
      f *= pt < 0.035 ? 0.10 : 1.9;
      pt += dt;
    }
    fz_[k] = std::max(f, 0.0);
  }
}

void Vehicle::update_tires(double dt) {
  const TireBodyTruth& tb = p_.tire;
  const double v = v_;
  for (int k = 0; k < 4; ++k) {
    const double w = w_[dof::kWheel0 + k];
    // Inflation pressure rises as the tires warm up while driving.
    const double p_kpa =
        tb.cold_pressure_kpa[k] *
        (1.0 + tb.hot_pressure_rise * (1.0 - std::exp(-drive_time_s_ / tb.tire_warmup_s)));
    pressure_pa_[k] = p_kpa * 1e3;
    // Vertical stiffness from pressure, (4.16) with this tire's coefficients, progressive.
    const double kz = 9806.65 * (tb.stiffness_tp * tb.stiffness_a * p_kpa + tb.stiffness_b);
    const double zp = tb.stiffness_progressive_m;
    const double z = 0.5 * zp * (std::sqrt(1.0 + 4.0 * fz_[k] / (kz * zp)) - 1.0);
    const double r0 = tb.unloaded_radius_m[k];
    const double growth = w * r0 / 30.0;
    const double r_free = r0 * (1.0 + tb.radius_growth_coeff * growth * growth);
    r_load_[k] = r_free - z;
    r_eff_[k] = r_free - tb.effective_radius_factor * z;  // (4.12) with its own factor
    if (dt <= 0.0) continue;
    // Transient slip, relaxation length sigma: sigma dk/dt + |V| k = r_e w - V (implicit in k).
    const double sigma = tb.relaxation_length_m;
    const double slip_v = r_eff_[k] * w - v;
    kappa_[k] = (kappa_[k] + dt * slip_v / sigma) / (1.0 + dt * std::fabs(v) / sigma);
  }
}

void Vehicle::update_transmission(double dt, const DriverInput& in) {
  const PowertrainTruth& pt = p_.powertrain;
  since_shift_s_ += dt;
  const double w_o = w_[dof::kOutput];
  // Gear selection: the TCM's schedule on vehicle speed, later at more pedal.
  int desired = gear_;
  if (in.gear_request > 0) {
    desired = std::clamp(in.gear_request, 1, pt.gear_count);
  } else if (in.gear_request == 0) {
    const double scale = 1.0 + pt.shift_pedal_gain * in.pedal;
    if (gear_ < pt.gear_count && v_ > pt.upshift_speed_mps[gear_ - 1] * scale)
      desired = gear_ + 1;
    else if (gear_ > 1 && v_ < pt.downshift_fraction * pt.upshift_speed_mps[gear_ - 2] * scale)
      desired = gear_ - 1;
  }
  const bool want_neutral = in.gear_request < 0;
  if (want_neutral && !neutral_) {
    neutral_ = true;
    shift_phase_ = 0;
  } else if (!want_neutral && neutral_) {
    // Leaving neutral: engage the gear that fits the speed through its clutch.
    neutral_ = false;
    gear_ = gear_from_ = desired;
    shift_phase_ = 3;
    shift_timer_ = 0.0;
    since_shift_s_ = 0.0;
  } else if (!neutral_ && shift_phase_ == 0 && desired != gear_ && since_shift_s_ > 1.0) {
    gear_from_ = gear_;
    gear_ += desired > gear_ ? 1 : -1;
    shift_phase_ = gear_ > gear_from_ ? 1 : 2;
    shift_timer_ = 0.0;
    since_shift_s_ = 0.0;
    // Upshift: the on-coming clutch must take the turbine torque and pull the turbine (and
    // the engine behind the open converter) down to the new ratio in the inertia phase.
    const double dw = std::fabs(w_[dof::kTurbine] - pt.gear_ratios[gear_] * w_o);
    shift_cap_ =
        (pt.turbine_inertia_kgm2 + 0.5 * pt.engine_inertia_kgm2) * dw / pt.shift_inertia_phase_s;
  }
  if (shift_phase_ != 0) shift_timer_ += dt;
  if (shift_phase_ == 2 &&
      (w_[dof::kTurbine] >= pt.gear_ratios[gear_] * w_o || shift_timer_ > 0.4)) {
    shift_phase_ = 3;  // flare reached the new ratio (or timed out): engage the new gear
  }
  // Engine torque cut during an upshift's inertia phase (spark retard), restored after.
  const double cut_target = shift_phase_ == 1 ? 1.0 - pt.shift_torque_reduction : 0.0;
  cut_ += (cut_target - cut_) * std::min(1.0, dt / (cut_target > cut_ ? 0.03 : 0.12));
  // Lock-up clutch: applied in the high gears at speed, released for shifts and kick-downs.
  const bool lu = !neutral_ && shift_phase_ == 0 && gear_ >= pt.lockup_min_gear &&
                  v_ > pt.lockup_min_speed_mps && in.pedal < 0.85 && since_shift_s_ > 1.5;
  lockup_cap_ =
      lu ? std::min(pt.lockup_capacity_nm, lockup_cap_ + dt * pt.lockup_capacity_nm / 1.2) : 0.0;
}

void Vehicle::solve_joints(double dt, const std::array<double, dof::kCount>& tau,
                           std::array<double, dof::kCount>& w_new) {
  using Mat =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, joint::kCount, joint::kCount>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, joint::kCount, 1>;
  const PowertrainTruth& pt = p_.powertrain;
  const DrivelineTruth& dl = p_.driveline;
  // Jacobian rows: G_j w = relative speed of joint j.
  Eigen::Matrix<double, joint::kCount, dof::kCount> g = decltype(g)::Zero();
  g(joint::kFrontDiff, dof::kFrontShaft) = 1.0;
  g(joint::kFrontDiff, dof::kWheel0 + 0) = g(joint::kFrontDiff, dof::kWheel0 + 1) =
      -0.5 * dl.front_diff_ratio;
  g(joint::kRearDiff, dof::kOutput) = 1.0;
  g(joint::kRearDiff, dof::kWheel0 + 2) = g(joint::kRearDiff, dof::kWheel0 + 3) =
      -0.5 * dl.rear_diff_ratio;
  g(joint::kLockup, dof::kEngine) = 1.0;
  g(joint::kLockup, dof::kTurbine) = -1.0;
  const int ratio_gear = shift_phase_ == 2 ? gear_from_ : gear_;
  g(joint::kGear, dof::kTurbine) = 1.0;
  g(joint::kGear, dof::kOutput) = -pt.gear_ratios[ratio_gear];
  g(joint::kClutch, dof::kOutput) = 1.0;
  g(joint::kClutch, dof::kFrontShaft) = -1.0;
  for (int k = 0; k < 4; ++k) g(joint::kBrake0 + k, dof::kWheel0 + k) = 1.0;

  // Capacities: < 0 means a rigid joint, 0 an absent one.
  std::array<double, joint::kCount> cap_static{}, cap_kin{};
  cap_static[joint::kFrontDiff] = cap_static[joint::kRearDiff] = -1.0;
  cap_static[joint::kLockup] = cap_kin[joint::kLockup] = lockup_cap_;
  if (neutral_) {
    cap_static[joint::kGear] = 0.0;
  } else if (shift_phase_ == 0) {
    cap_static[joint::kGear] = -1.0;
  } else {
    const double tt = std::fabs(t_turb_);
    const double c = shift_phase_ == 1   ? tt + shift_cap_ + 20.0
                     : shift_phase_ == 2 ? 0.35 * tt + 15.0
                                         : tt + 250.0;
    cap_static[joint::kGear] = cap_kin[joint::kGear] = c;
  }
  const ClutchTruth& ct = p_.clutch;
  const double r_ceff = 0.5 * (ct.inner_radius_m + ct.outer_radius_m);  // eq. (6.2)
  const double slip_rpm = (w_[dof::kOutput] - w_[dof::kFrontShaft]) * kRpmPerRadps;
  cap_static[joint::kClutch] = ct.surfaces * ct.mu_static * fn_ * r_ceff;
  mu_ = mu_curve(slip_rpm, clutch_temp_c_);  // the truth's mu_c is the one this step uses
  cap_kin[joint::kClutch] = ct.surfaces * mu_ * fn_ * r_ceff;  // (6.1)
  for (int k = 0; k < 4; ++k)
    cap_static[joint::kBrake0 + k] = cap_kin[joint::kBrake0 + k] = brake_cap_[k];

  std::array<int, joint::kCount> mode{};  // 0 absent, 1 locked, 2 slipping
  std::array<double, joint::kCount> lam{};
  Eigen::Matrix<double, dof::kCount, 1> minv, w0, wcur;
  for (int k = 0; k < dof::kCount; ++k) {
    minv(k) = 1.0 / inertia_[k];
    wcur(k) = w_[k];
    w0(k) = w_[k] + dt * tau[k] * minv(k);  // unconstrained step
  }
  for (int j = 0; j < joint::kCount; ++j) {
    mode[j] = cap_static[j] == 0.0 ? 0 : 1;
    // A friction joint that slips fast stays slipping: its kinetic torque cannot stop the
    // relative motion within this step, so trying to lock it would only cost a solve.
    if (mode[j] == 1 && cap_static[j] > 0.0 && !locked_[j]) {
      const double rel = g.row(j).dot(wcur);
      const double reach =
          dt * cap_kin[j] * (g.row(j).cwiseProduct(minv.transpose())).dot(g.row(j));
      if (std::fabs(rel) > 4.0 * reach + 1e-3) {
        mode[j] = 2;
        lam[j] = -std::copysign(cap_kin[j], rel);
      }
    }
  }
  Eigen::Matrix<double, dof::kCount, 1> wstar;
  for (int iter = 0; iter <= joint::kCount; ++iter) {
    wstar = w0;
    for (int j = 0; j < joint::kCount; ++j)
      if (mode[j] == 2) wstar += dt * lam[j] * minv.cwiseProduct(g.row(j).transpose());
    // Only the locked joints enter the solve (at most 9, usually 3-5): a compact system with
    // fixed maximum size, so nothing is allocated.
    int idx[joint::kCount];
    int n = 0;
    for (int i = 0; i < joint::kCount; ++i)
      if (mode[i] == 1) idx[n++] = i;
    Mat a(n, n);
    Vec b(n);
    for (int r = 0; r < n; ++r) {
      const int i = idx[r];
      b(r) = -g.row(i).dot(wstar) / dt;
      const Eigen::Matrix<double, 1, dof::kCount> gm = g.row(i).cwiseProduct(minv.transpose());
      for (int c = r; c < n; ++c) a(r, c) = a(c, r) = gm.dot(g.row(idx[c]));
      a(r, r) += 1e-9 * (1.0 + a(r, r));  // a redundant set (all wheels braked) stays solvable
    }
    Vec xs(n);
    if (n > 0) xs = a.ldlt().solve(b);
    Eigen::Matrix<double, joint::kCount, 1> x = Eigen::Matrix<double, joint::kCount, 1>::Zero();
    for (int r = 0; r < n; ++r) x(idx[r]) = xs(r);
    // The friction joint most over its capacity breaks away and slips at its kinetic torque.
    int worst = -1;
    double worst_ratio = 1.0;
    for (int j = 0; j < joint::kCount; ++j) {
      if (mode[j] != 1) continue;
      lam[j] = x(j);
      if (cap_static[j] > 0.0 && std::fabs(x(j)) / cap_static[j] > worst_ratio) {
        worst_ratio = std::fabs(x(j)) / cap_static[j];
        worst = j;
      }
    }
    if (worst < 0) break;
    mode[worst] = 2;
    lam[worst] = std::copysign(cap_kin[worst], x(worst));
  }
  Eigen::Matrix<double, dof::kCount, 1> wn = wstar;
  for (int j = 0; j < joint::kCount; ++j)
    if (mode[j] == 1) wn += dt * lam[j] * minv.cwiseProduct(g.row(j).transpose());
  for (int k = 0; k < dof::kCount; ++k) w_new[k] = wn(k);

  // Energy: a joint delivers lam * (G w_mid); slipping joints dissipate it.
  for (int j = 0; j < joint::kCount; ++j) {
    locked_[j] = mode[j] == 1;
    lambda_[j] = mode[j] == 0 ? 0.0 : lam[j];
    if (mode[j] == 0) continue;
    double rel = 0.0;
    for (int k = 0; k < dof::kCount; ++k) rel += g(j, k) * 0.5 * (w_[k] + w_new[k]);
    const double e = -lam[j] * rel * dt;
    if (mode[j] == 1)
      ledger_.constraint += e;
    else if (j >= joint::kBrake0)
      ledger_.brakes += e;
    else
      ledger_.clutches += e;
  }
  t_to_ = neutral_ ? 0.0 : -lambda_[joint::kGear] * pt.gear_ratios[ratio_gear];
}

void Vehicle::step(double dt, const DriverInput& in, double clutch_normal_force) {
  const PowertrainTruth& pt = p_.powertrain;
  const DrivelineTruth& dl = p_.driveline;
  const TireBodyTruth& tb = p_.tire;
  fn_ = clutch_normal_force;
  pedal_ = std::clamp(in.pedal, 0.0, 1.0);
  mu_road_ = in.road_mu;
  grade_ += (in.grade_rad - grade_) * std::min(1.0, dt / 2.0);  // roads change grade gradually
  brake_level_ +=
      (std::clamp(in.brake, 0.0, 1.0) - brake_level_) * std::min(1.0, dt / dl.brake_lag_s);
  for (int k = 0; k < 4; ++k)
    brake_cap_[k] = brake_level_ * (k < 2 ? dl.brake_nm_max_front : dl.brake_nm_max_rear);
  if (std::fabs(v_) > 1.0) drive_time_s_ += dt;

  update_transmission(dt, in);

  // Engine: pedal between the friction and full-load curves, an idle governor, a rev limiter,
  // the manifold's lag; a shift's torque cut acts at once (spark).
  const double w_e = w_[dof::kEngine];
  const double fric = pt.friction_nm + pt.friction_nm_per_krpm * w_e / kRadpsPerRpm / 1000.0;
  double cmd = pedal_ * engine_full_load(w_e) - (1.0 - pedal_) * fric;
  if (w_e > pt.rev_limit_rpm * kRadpsPerRpm) cmd = -fric;
  t_eng_cmd_ = cmd;
  t_eng_ += (t_eng_cmd_ - t_eng_) * std::min(1.0, dt / pt.torque_lag_s);
  // The idle governor works through spark and idle air on top of the pedal's torque: fast
  // enough that its PI does not cycle against the manifold lag.
  const double idle_err = pt.idle_rpm * kRadpsPerRpm - w_e;
  idle_integ_ = std::clamp(idle_integ_ + dt * 150.0 * idle_err, 0.0, 120.0);
  const double idle =
      w_e > pt.rev_limit_rpm * kRadpsPerRpm ? 0.0 : std::max(0.0, 3.0 * idle_err + idle_integ_);
  const double t_raw = t_eng_ + idle;
  const double t_eng = t_raw > 0.0 ? t_raw * (1.0 - cut_) : t_raw;
  t_eng_raw_ = t_raw;
  t_eng_out_ = t_eng;

  converter(w_e, w_[dof::kTurbine], t_pump_, t_turb_);
  update_loads(dt);

  // Tire forces from the transient slip (the tire's force law, TireLaw), plus the low-speed damping
  // that a relaxation model needs near standstill.
  std::array<double, dof::kCount> tau{};
  std::array<double, 4> m_roll{};
  for (int k = 0; k < 4; ++k) {
    const double fz = fz_[k];
    const double dfz = (fz - tb.nominal_load_n) / tb.nominal_load_n;
    const double d = mu_road_ * tb.mf_mu_peak * (1.0 + tb.mf_mu_load_sens * dfz) * fz;
    const double ck = fz * tb.slip_stiffness_per_load * (1.0 + tb.slip_stiffness_load_sens * dfz);
    double f = 0.0;
    if (d > 1.0) f = longitudinal_force(tb, d, ck, kappa_[k]);
    // The far edge of a pothole pushes the tire back as it climbs out: a braking impulse.
    if (pothole_t_[k] >= 0.035 && pothole_t_[k] < 0.075) f -= 0.5 * fz;
    const double w = w_[dof::kWheel0 + k];
    const double low = std::max(0.0, 1.0 - std::fabs(v_) / tb.low_speed_mps);
    f += tb.low_speed_damping_n_s_per_m * low * (r_eff_[k] * w - v_) *
         std::min(1.0, fz / tb.nominal_load_n);
    fx_[k] = f;
    // Rolling resistance as a moment at the wheel (the tire's M_y), f0 + f2 v^2 (4.7).
    m_roll[k] =
        fz * (tb.rolling_f0 + tb.rolling_f2_s2_per_m2 * v_ * v_) * r_load_[k] * std::tanh(w / 0.5);
    // The contact force acts at the loaded radius, not the effective rolling radius.
    tau[dof::kWheel0 + k] = -f * r_load_[k] - m_roll[k];
  }
  const double slip_w = w_[dof::kOutput] - w_[dof::kFrontShaft];
  const double drag_t = p_.clutch.drag_nm_per_radps * slip_w;  // open wet clutch's drag
  const double spin = (pt.spin_loss_nm + pt.spin_loss_nm_per_radps * std::fabs(w_[dof::kOutput])) *
                      std::tanh(w_[dof::kOutput] / 1.0);
  tau[dof::kEngine] = t_eng - t_pump_;
  tau[dof::kTurbine] = t_turb_;
  tau[dof::kOutput] = -spin - drag_t;
  tau[dof::kFrontShaft] = drag_t;

  std::array<double, dof::kCount> w_new{};
  solve_joints(dt, tau, w_new);

  // Body: m dv/dt = sum F_x - F_a - m g sin(theta) (4.5), rolling resistance being at the wheels.
  double fsum = 0.0;
  for (int k = 0; k < 4; ++k) fsum += fx_[k];
  const double f_drag = 0.5 * tb.drag_product_kg_per_m * v_ * std::fabs(v_);
  const double f_grade = tb.mass_kg * kGravity * std::sin(grade_);
  const double v_new = v_ + dt * (fsum - f_drag - f_grade) / tb.mass_kg;

  // Ledger with midpoint speeds: exact for this velocity-level step.
  const auto mid = [&](int k) { return 0.5 * (w_[k] + w_new[k]); };
  const double v_mid = 0.5 * (v_ + v_new);
  ledger_.engine += t_eng * mid(dof::kEngine) * dt;
  ledger_.converter += (t_pump_ * mid(dof::kEngine) - t_turb_ * mid(dof::kTurbine)) * dt;
  ledger_.clutches += drag_t * (mid(dof::kOutput) - mid(dof::kFrontShaft)) * dt;
  ledger_.gearbox += spin * mid(dof::kOutput) * dt;
  for (int k = 0; k < 4; ++k) {
    ledger_.tires += fx_[k] * (r_load_[k] * mid(dof::kWheel0 + k) - v_mid) * dt;
    ledger_.rolling += m_roll[k] * mid(dof::kWheel0 + k) * dt;
  }
  ledger_.drag += f_drag * v_mid * dt;
  ledger_.potential += f_grade * v_mid * dt;

  for (int k = 0; k < 4; ++k)
    wheel_angle_[k] += dt * 0.5 * (w_[dof::kWheel0 + k] + w_new[dof::kWheel0 + k]);
  a_ = (v_new - v_) / dt;
  w_ = w_new;
  v_ = v_new;
  update_tires(dt);

  // Truth of the torques this step. T_f is the front propeller shaft's torque into the front
  // differential; T_c the clutch's (6.1) plus its drag; T_r the rear shaft's.
  t_f_ = -lambda_[joint::kFrontDiff];
  t_r_ = -lambda_[joint::kRearDiff];
  t_c_ = -lambda_[joint::kClutch] + drag_t;
  t_to_ -= spin;
  if (shift_phase_ != 0 && locked_[joint::kGear] && shift_phase_ != 2) shift_phase_ = 0;
  // Clutch heat: slip power in, convection to the oil out.
  const double p_slip = std::fabs(t_c_ * (w_[dof::kOutput] - w_[dof::kFrontShaft]));
  slip_energy_step_ = p_slip * dt;
  const ClutchTruth& ct = p_.clutch;
  clutch_temp_c_ += dt * (p_slip - ct.cooling_w_per_k * (clutch_temp_c_ - ct.oil_temp_c)) /
                    ct.heat_capacity_j_per_k;
  time_s_ += dt;
}

}  // namespace tcestd::sim
