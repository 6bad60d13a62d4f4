// Real vehicles: the public Ford Fusion and Toyota RAV4 logs in ../shared/data/real, replayed
// through their own DBC files and checked against the cars' own signals. The figures are
// printed (docs/real-vehicles.md records them); the assertions are the targets.
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"
#include "tcestd/daemon/engine.hpp"
#include "tcestd/daemon/log_reader.hpp"

using namespace tcestd;

namespace {

const std::string kReal = TCESTD_SHARED_DIR "/data/real/";
const std::string kFord = kReal + "ford_fusion_2017/";
const std::string kFordCfg = TCESTD_SOURCE_DIR "/config/vehicles/ford_fusion_2017.yaml";
const std::string kRavCfg = TCESTD_SOURCE_DIR "/config/vehicles/toyota_rav4_2017.yaml";
const std::string kRavLog = kReal + "toyota_rav4_comma2k19/rav4_seg40.log";
const char* kFordRuns[] = {"acc_on_speed_changing_from_30km_to_80km_per_hour",
                           "acc_on_speed_changing_from_80km_to_30km_per_hour",
                           "acc_on_going_at_60km_per_hour", "acc_on_going_at_50km_per_hour"};
const std::string kSpeedRef = "BrakeSysFeatures.Veh_V_ActlBrk";
const std::string kTorqueRef = "VehicleOperatingModes.PrplWhlTot2_Tq_Actl";

config::Config load(const std::string& path) {
  auto res = config::load_config(path);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  return res.config;
}

std::string ford_log(const char* run) {
  return kFord + run + ".candump";
}

// Per tick: the outputs and the latest value of two reference signals.
struct Tick {
  est::Outputs out;
  double a = 0.0;
  double speed_ref = NAN;
  double torque_ref = NAN;
};

struct Run {
  std::vector<Tick> ticks;
  daemon::LogReadCounts counts;
  double seconds = 0.0;  ///< wall time of the replay
};

class Recorder final : public daemon::TickSink {
 public:
  explicit Recorder(Run& r) : r_(r) {}
  void on_snapshot(const est::Snapshot& s) override { a_ = s[est::Role::kAccelX].value; }
  void on_tick(const est::Outputs& o, const daemon::OutputFrameSet&) override {
    r_.ticks.push_back(Tick{o, a_, speed, torque});
  }
  double speed = NAN, torque = NAN;

 private:
  Run& r_;
  double a_ = 0.0;
};

Run replay(const config::Config& c, const std::string& log, const std::string& speed_ref,
           const std::string& torque_ref) {
  Run run;
  Recorder rec(run);
  daemon::Engine engine(c, rec);
  std::string why;
  auto split = [&](const std::string& s) {
    const auto d = s.find('.');
    auto src = config::find_dbc_signal(c, s.substr(0, d), s.substr(d + 1), why);
    INFO(why);
    REQUIRE(src);
    return *src;
  };
  const config::SignalSource vs = split(speed_ref);
  std::optional<config::SignalSource> ts;
  if (!torque_ref.empty()) ts = split(torque_ref);
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = daemon::read_log(daemon::LogReadOptions{log, c.interfaces, false, false, {}},
                                  run.counts, error, [&](const can::Frame& f, std::int64_t t) {
                                    engine.on_frame(f, t);
                                    auto take = [&](const config::SignalSource& src, double& dst) {
                                      if (f.id != src.id || f.extended != src.extended) return;
                                      if (auto v = can::decode(src.layout, f.data.data(), f.len))
                                        dst = *v * src.si_scale + src.si_offset;
                                    };
                                    take(vs, rec.speed);
                                    if (ts) take(*ts, rec.torque);
                                  });
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(error);
  REQUIRE(rc == 0);
  return run;
}

double speed_rmse_pct(const Run& r) {
  double e2 = 0;
  std::size_t n = 0;
  for (const Tick& t : r.ticks) {
    if (!(t.out.valid_bits & est::output_valid::kVehicleSpeed) || !(t.speed_ref > 3.0)) continue;
    const double e = (t.out.v_mps - t.speed_ref) / t.speed_ref;
    e2 += e * e;
    ++n;
  }
  REQUIRE(n > 100);
  return 100.0 * std::sqrt(e2 / double(n));
}

// (4.30) over the traction phases: the driven (front) axle's wheel torque i_fd T_f against
// the car's own total wheel torque, where that torque drives (above 50 N*m) and the car is
// not braking (a_x > -0.1 m/s^2). The dissertation's "acceleration phases" are where its
// clutch transmits torque; for a front-driven car cruising, that is any traction.
double torque_rmse_pct(const Run& r, double ifd, std::size_t& n) {
  double e2 = 0;
  n = 0;
  for (const Tick& t : r.ticks) {
    if (!(t.out.valid_bits & est::output_valid::kFrontTorque) || t.a <= -0.1 ||
        !(t.torque_ref > 50.0))
      continue;
    const double e = (ifd * t.out.t_f_nm - t.torque_ref) / t.torque_ref;
    e2 += e * e;
    ++n;
  }
  return n ? 100.0 * std::sqrt(e2 / double(n)) : NAN;
}

// The values a user has before calibrating: the public tire size's unloaded radius
// (235/50R17: 0.3334 m) and Table 4.1's tire stiffness.
config::Config uncalibrated_ford() {
  config::Config c = load(kFordCfg);
  c.pipeline.radius_comp = est::RadiusCompensationParams{};  // the text's n_f1 = 3e-4 only
  c.pipeline.tire.undeformed_radius_front_m = c.pipeline.tire.undeformed_radius_rear_m = 0.3334;
  c.pipeline.speed.stiffness_front_n = c.pipeline.speed.stiffness_rear_n = 2.5e5;
  c.pipeline.ctm.vehicle.stiffness_front_n = 2.5e5;
  return c;
}

void apply(config::Config& c, const daemon::CalibrateReport& rep) {
  auto& rc = c.pipeline.radius_comp;
  for (const auto& f : rep.fits) {
    if (!f.fitted) continue;
    if (f.key == "estimators.radius_compensation.n_f1_s4_per_m") rc.n_f1_s4_per_m = f.value;
    if (f.key == "estimators.radius_compensation.n_f2_s2") rc.n_f2_s2 = f.value;
    if (f.key == "estimators.radius_compensation.n_f3_m") rc.n_f3_m = f.value;
    if (f.key == "estimators.radius_compensation.n_r1_s4_per_m") rc.n_r1_s4_per_m = f.value;
    if (f.key == "estimators.radius_compensation.n_r2_s2") rc.n_r2_s2 = f.value;
    if (f.key == "estimators.radius_compensation.n_r3_m") rc.n_r3_m = f.value;
    if (f.key == "tires.undeformed_radius_front_m")
      c.pipeline.tire.undeformed_radius_front_m = f.value;
    if (f.key == "tires.undeformed_radius_rear_m")
      c.pipeline.tire.undeformed_radius_rear_m = f.value;
    if (f.key == "tires.longitudinal_stiffness_front_n")
      c.pipeline.speed.stiffness_front_n = c.pipeline.ctm.vehicle.stiffness_front_n = f.value;
  }
}

}  // namespace

TEST_CASE("every line of every real log parses", "[real]") {
  const config::Config ford = load(kFordCfg);
  const std::uint64_t expected[] = {41250, 31662, 0, 0};
  for (int k = 0; k < 4; ++k) {
    const Run r = replay(ford, ford_log(kFordRuns[k]), kSpeedRef, "");
    INFO(kFordRuns[k]);
    REQUIRE(r.counts.bad_lines == 0);
    REQUIRE(r.counts.frames == r.counts.lines);
    if (expected[k]) REQUIRE(r.counts.frames == expected[k]);
    std::printf("ford %-50s %6llu frames, replay %.2f M frames/s\n", kFordRuns[k],
                static_cast<unsigned long long>(r.counts.frames),
                double(r.counts.frames) / r.seconds / 1e6);
  }
  const config::Config rav = load(kRavCfg);
  const Run r = replay(rav, kRavLog, "SPEED.SPEED", "");
  REQUIRE(r.counts.bad_lines == 0);
  REQUIRE(r.counts.frames == 98800);
  REQUIRE(r.counts.other_interface == 45000);  // can1 and can2 are not configured
  std::printf("rav4 %-50s %6llu frames, replay %.2f M frames/s\n", "rav4_seg40",
              static_cast<unsigned long long>(r.counts.frames),
              double(r.counts.frames) / r.seconds / 1e6);
}

TEST_CASE("Ford: speed (4.11) against the car's own, calibrated on one run", "[real][ford]") {
  config::Config c = uncalibrated_ford();
  daemon::CalibrateOptions opt;
  opt.logs = {ford_log(kFordRuns[0])};
  opt.speed_ref = kSpeedRef;
  opt.torque_ref = kTorqueRef;
  daemon::CalibrateReport rep;
  std::string error;
  REQUIRE(daemon::run_calibrate(c, opt, rep, error) == 0);
  std::printf("calibration on %s:\n%s", kFordRuns[0], rep.fragment.c_str());
  // The values committed in the configuration are this fit's.
  const config::Config committed = load(kFordCfg);
  for (const auto& f : rep.fits) {
    if (f.key == "tires.undeformed_radius_rear_m")
      REQUIRE(committed.pipeline.tire.undeformed_radius_rear_m == Approx(f.value).epsilon(1e-5));
    if (f.key == "tires.longitudinal_stiffness_front_n")
      REQUIRE(committed.pipeline.speed.stiffness_front_n == Approx(f.value).epsilon(1e-4));
    if (f.key == "estimators.radius_compensation.n_f1_s4_per_m")
      REQUIRE(committed.pipeline.radius_comp.n_f1_s4_per_m == Approx(f.value).epsilon(1e-4));
  }
  // The rolling radius the data README measured: 0.3251 +- 0.0003 m.
  REQUIRE(rep.rolling_radius_rear_m == Approx(0.3251).margin(0.0006));
  const config::Config before = c;
  apply(c, rep);
  for (int k = 1; k < 4; ++k) {
    const double raw = speed_rmse_pct(replay(before, ford_log(kFordRuns[k]), kSpeedRef, ""));
    const double cal = speed_rmse_pct(replay(c, ford_log(kFordRuns[k]), kSpeedRef, ""));
    std::printf("ford %-50s speed RMSE %.3f %% calibrated (%.3f %% with the tire size's radius)\n",
                kFordRuns[k], cal, raw);
    INFO(kFordRuns[k]);
    REQUIRE(cal < 1.0);
  }
}

// Only the 30 -> 80 km/h run has traction phases (the car's own wheel torque above 50 N*m in
// 2,011 of its 2,089 frames; in the other three it never exceeds 36 N*m): the torque model is
// calibrated on the first 60 % of that run and validated on the remaining 40 %.
TEST_CASE("Ford: tire-force wheel torque against PrplWhlTot2_Tq_Actl", "[real][ford]") {
  const std::string run = ford_log(kFordRuns[0]);
  const std::string dir = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp");
  const std::string first = dir + "/tcestd-ford-first.candump";
  const std::string rest = dir + "/tcestd-ford-rest.candump";
  {
    std::ifstream in(run);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    REQUIRE(lines.size() == 41250);
    std::ofstream a(first), b(rest);
    const std::size_t cut = lines.size() * 6 / 10;
    for (std::size_t k = 0; k < lines.size(); ++k) (k < cut ? a : b) << lines[k] << '\n';
  }
  config::Config c = uncalibrated_ford();
  const double ifd = c.pipeline.vehicle.front_diff_ratio;
  daemon::CalibrateOptions opt;
  opt.logs = {first};
  opt.speed_ref = kSpeedRef;
  opt.torque_ref = kTorqueRef;
  daemon::CalibrateReport rep;
  std::string error;
  REQUIRE(daemon::run_calibrate(c, opt, rep, error) == 0);
  std::printf("calibration on the first 60 %% of %s:\n%s", kFordRuns[0], rep.fragment.c_str());
  const config::Config uncalibrated = c;
  apply(c, rep);
  std::size_t n = 0, n0 = 0, n_fit = 0;
  const double fit = torque_rmse_pct(replay(c, first, kSpeedRef, kTorqueRef), ifd, n_fit);
  const double val = torque_rmse_pct(replay(c, rest, kSpeedRef, kTorqueRef), ifd, n);
  const double raw = torque_rmse_pct(replay(uncalibrated, rest, kSpeedRef, kTorqueRef), ifd, n0);
  std::printf(
      "ford CTM-2 wheel torque RMSE (4.30): %.1f %% on the calibration part (%zu traction "
      "ticks), %.1f %% on the validation part (%zu ticks); %.1f %% there before "
      "calibration\n",
      fit, n_fit, val, n, raw);
  REQUIRE(n > 300);
  REQUIRE(std::isfinite(val));
  std::remove(first.c_str());
  std::remove(rest.c_str());
}

TEST_CASE("RAV4: the speedometer offset is recovered", "[real][rav4]") {
  const config::Config c = load(kRavCfg);
  daemon::CalibrateOptions opt;
  opt.logs = {kRavLog};
  opt.speed_ref = "SPEED.SPEED";
  daemon::CalibrateReport rep;
  std::string error;
  REQUIRE(daemon::run_calibrate(c, opt, rep, error) == 0);
  const double offset_pct = 100.0 * (rep.speed_ref_over_wheel_speed - 1.0);
  std::printf("rav4: SPEED reads %+.2f %% against the mean wheel speed (data README: +2.14 %%)\n",
              offset_pct);
  REQUIRE(offset_pct == Approx(2.14).margin(0.1));
}

TEST_CASE("a steady-speed log cannot identify the acceleration terms", "[real][ford]") {
  const config::Config c = load(kFordCfg);
  daemon::CalibrateOptions opt;
  opt.logs = {ford_log(kFordRuns[2])};  // steady 60 km/h
  opt.speed_ref = kSpeedRef;
  opt.torque_ref = kTorqueRef;
  daemon::CalibrateReport rep;
  std::string error;
  REQUIRE(daemon::run_calibrate(c, opt, rep, error) == 0);
  bool refused_n = false, fitted_radius = false;
  for (const auto& f : rep.fits) {
    if (f.key.find("1..3") != std::string::npos) refused_n |= !f.fitted;
    if (f.key == "tires.undeformed_radius_rear_m") fitted_radius = f.fitted;
  }
  REQUIRE(refused_n);
  REQUIRE(fitted_radius);
  REQUIRE(rep.fragment.find(
              "not fitted: estimators.radius_compensation.n_r1..3: the data do not excite") !=
          std::string::npos);
}
