// tcestd-gendrive: writes a candump log of a simple 4WD drive in the layout a vehicle
// configuration declares, and a ground-truth CSV beside it.
//
// This is a kinematic generator, not the project's test track: the body follows a scripted
// acceleration profile, tire forces follow the linear tire model with a load-transfer radius
// change, and the clutch is open, locked or slipping at a set torque. It exists so the
// foundation (codec, log format, loop, CTM-1) can be exercised end to end and benchmarked on
// logs of any length; the estimators are to be judged on a faithful plant simulator.
//
// usage: tcestd-gendrive --config VEHICLE.yaml --out drive.log [--truth truth.csv]
//                        [--duration SECONDS] [--seed N]
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "tcestd/can/candump_log.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"

namespace {

using tcestd::est::Role;

enum class Mode { kBrakeStill, kOpen, kLocked, kSlip, kBraking };

struct Segment {
  double duration_s;
  double accel_mps2;  ///< requested body acceleration
  Mode mode;
  double clutch_nm;  ///< clutch torque while slipping
};

// One cycle of 65 s: standstill, locked launch, 2WD cruise, slipping launch, locked cruise,
// braking, a second locked launch, braking.
constexpr Segment kCycle[] = {
    {3.0, 0.0, Mode::kBrakeStill, 0.0}, {8.0, 2.5, Mode::kLocked, 0.0},
    {9.0, 0.3, Mode::kOpen, 0.0},       {10.0, 1.2, Mode::kSlip, 250.0},
    {10.0, 0.0, Mode::kLocked, 0.0},    {8.0, -2.5, Mode::kBraking, 0.0},
    {12.0, 1.8, Mode::kLocked, 0.0},    {5.0, -1.5, Mode::kBraking, 0.0},
};

// Gear ratios of the generated vehicle, and the speeds (m/s) where it upshifts.
constexpr double kGears[] = {4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85};
constexpr double kUpshift[] = {4.0, 8.0, 12.0, 16.0, 20.0, 24.0, 28.0};

struct Truth {
  double v = 0.0, a = 0.0;
  double w_f = 0.0, w_r = 0.0;  ///< mean axle wheel speeds (rad/s)
  double r_ef = 0.0, r_er = 0.0;
  double t_f = 0.0, t_r = 0.0, t_to = 0.0;
  double slip_rpm = 0.0;
  int clutch_state = 1;  ///< as est::ClutchState: 1 open, 2 overtaken, 3 slip
  int gear = 1;
  double cam_v = 1.0;
  double brake = 0.0;
};

struct TxFrame {
  std::uint32_t id;
  bool extended;
  std::uint8_t len;
  std::int64_t period_ns;
  std::int64_t next_ns;
  std::vector<std::size_t> roles;
};

double role_value(Role r, const Truth& t, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double ratio = kGears[t.gear - 1];
  switch (r) {
    case Role::kWheelSpeedFl:
    case Role::kWheelSpeedFr:
      return std::max(0.0, t.w_f + 0.02 * n(rng));
    case Role::kWheelSpeedRl:
    case Role::kWheelSpeedRr:
      return std::max(0.0, t.w_r + 0.02 * n(rng));
    case Role::kAccelX:
      return t.a + 0.03 * n(rng);
    case Role::kMotorVoltage:
      return t.clutch_state == 1 ? 0.0 : 1.5;
    case Role::kCamPosition:
      return t.cam_v + 0.005 * n(rng);
    case Role::kEngineTorque:
      return t.t_to / ratio;
    case Role::kTorqueRatio:
      return ratio;
    case Role::kGear:
      return t.gear;
    case Role::kTirePressureFront:
    case Role::kTirePressureRear:
      return 240e3;
    case Role::kBrakeSwitch:
      return t.brake;
    default:
      return 0.0;
  }
}

// Effective radius (4.12)-(4.16) of one tire under a given load: the generator moves load
// between the axles with acceleration (pitch), which CTM-1's static radius ignores.
double radius(const tcestd::est::TireRadiusParams& p, double r_w, double a, double b,
              double load_n) {
  const double k = (p.lumped_tire_param * a * 240.0 + b) * p.stiffness_unit_n_per_m;
  return r_w - load_n / k / 3.0;
}

int usage() {
  std::fprintf(stderr,
               "usage: tcestd-gendrive --config VEHICLE.yaml --out drive.log [--truth truth.csv]"
               " [--duration SECONDS] [--seed N]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, out_path, truth_path;
  double duration = 65.0;
  unsigned long long seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage();
    if (a == "--config")
      config_path = argv[++i];
    else if (a == "--out")
      out_path = argv[++i];
    else if (a == "--truth")
      truth_path = argv[++i];
    else if (a == "--duration")
      duration = std::atof(argv[++i]);
    else if (a == "--seed")
      seed = std::strtoull(argv[++i], nullptr, 10);
    else
      return usage();
  }
  if (config_path.empty() || out_path.empty() || !(duration > 0)) return usage();
  const tcestd::config::LoadResult cfg = tcestd::config::load_config(config_path);
  for (const auto& e : cfg.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!cfg.ok()) return 2;
  const tcestd::config::Config& c = cfg.config;
  const auto& tp = c.pipeline.tire;
  const auto& sp = c.pipeline.speed;
  const double m = sp.vehicle.mass_kg, g = sp.vehicle.gravity_mps2;
  const double cf = sp.stiffness_front_n, cr = sp.stiffness_rear_n;
  const double ifd = c.pipeline.vehicle.front_diff_ratio, ird = c.pipeline.vehicle.rear_diff_ratio;
  const double jf = c.pipeline.vehicle.front_inertia_kgm2, jr = jf;
  const double wheelbase = tp.cg_to_front_axle_m + tp.cg_to_rear_axle_m;
  constexpr double kCgHeight = 0.85;  // m, for load transfer

  // Frames to send, from the configuration's input layouts.
  std::vector<TxFrame> frames;
  for (std::size_t r = 0; r < tcestd::est::kRoleCount; ++r) {
    const auto& in = c.inputs[r];
    if (!in.configured) continue;
    auto it = std::find_if(frames.begin(), frames.end(), [&](const TxFrame& f) {
      return f.id == in.source.id && f.extended == in.source.extended;
    });
    if (it == frames.end()) {
      frames.push_back(
          {in.source.id, in.source.extended, in.source.frame_len, in.source.period_ns, 0, {}});
      it = frames.end() - 1;
    }
    it->period_ns = std::min(it->period_ns, in.source.period_ns);
    it->roles.push_back(r);
  }
  // Stagger the first transmissions so frames of different IDs do not share a timestamp.
  for (std::size_t k = 0; k < frames.size(); ++k)
    frames[k].next_ns = static_cast<std::int64_t>(k) * 1'000'000 / 3 + 250'000;

  std::FILE* out = std::fopen(out_path.c_str(), "wb");
  if (!out) {
    std::perror(out_path.c_str());
    return 1;
  }
  std::vector<char> obuf(1 << 20);
  std::setvbuf(out, obuf.data(), _IOFBF, obuf.size());
  std::FILE* truth = truth_path.empty() ? nullptr : std::fopen(truth_path.c_str(), "wb");
  if (!truth_path.empty() && !truth) {
    std::perror(truth_path.c_str());
    return 1;
  }
  if (truth)
    std::fprintf(
        truth, "t_s,v_mps,a_mps2,t_f_nm,t_r_nm,t_to_nm,r_ef_m,r_er_m,slip_rpm,clutch_state,gear\n");

  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> jitter(-200'000, 200'000);  // +-0.2 ms
  const std::int64_t t0_ns = 1'765'000'000'000'000'000;
  const std::int64_t step_ns = 1'000'000;  // 1 ms
  const auto steps = static_cast<std::int64_t>(duration * 1000.0);
  const double dt = 1e-3;
  Truth t;
  double seg_t = 0.0;
  std::size_t seg = 0;
  double prev_w_f = 0.0, prev_w_r = 0.0;
  double wdot_f = 0.0, wdot_r = 0.0;
  const std::string iface = c.interfaces.front();
  char line[tcestd::can::kMaxLogLine];
  std::uint64_t nframes = 0;
  std::int64_t last_stamp = 0;

  for (std::int64_t k = 0; k < steps; ++k) {
    const Segment& s = kCycle[seg];
    // Body motion: the requested acceleration fades near 30 m/s; stop at zero speed.
    double a = s.accel_mps2 > 0 ? s.accel_mps2 * std::max(0.0, 1.0 - t.v / 32.0) : s.accel_mps2;
    if (s.mode == Mode::kBrakeStill || (t.v <= 0.0 && a < 0)) a = 0.0;
    t.v = std::max(0.0, t.v + a * dt);
    t.a = a;
    t.brake = (s.mode == Mode::kBraking || s.mode == Mode::kBrakeStill) ? 1.0 : 0.0;

    // Axle loads with pitch: accelerating moves load to the rear.
    const double dfz = m * a * kCgHeight / wheelbase;
    const double fz_f = 0.5 * (m * g * tp.cg_to_rear_axle_m / wheelbase - dfz);
    const double fz_r = 0.5 * (m * g * tp.cg_to_front_axle_m / wheelbase + dfz);
    t.r_ef =
        radius(tp, tp.undeformed_radius_front_m, tp.stiffness_a_front, tp.stiffness_b_front, fz_f);
    t.r_er =
        radius(tp, tp.undeformed_radius_rear_m, tp.stiffness_a_rear, tp.stiffness_b_rear, fz_r);

    // Force the tires must deliver: (4.9) with drag and rolling resistance.
    const double drag = 0.5 * sp.vehicle.drag_product_kg_per_m * t.v * t.v;
    const double roll =
        t.v > 0.01 ? (sp.vehicle.rolling_a + sp.vehicle.rolling_b_s2_per_m2 * t.v * t.v) * m * g
                   : 0.0;
    const double force = t.v > 0.01 ? m * a + drag + roll : 0.0;
    double lf = 0.0, lr = 0.0;  // slip ratios, (4.3)
    t.cam_v = 1.0;
    if (s.mode == Mode::kLocked) {
      // Locked clutch: w_f i_fd = w_r i_rd, so r_er (1 - l_r) i_fd = r_ef (1 - l_f) i_rd, and
      // C_f l_f + C_r l_r = F; the split follows from the radii.
      const double rho = t.r_ef * ird / (t.r_er * ifd);
      lf = (force - cr * (1.0 - rho)) / (cf + cr * rho);
      lr = 1.0 - rho + rho * lf;
      t.clutch_state = 2;
      t.cam_v = 3.0;
    } else if (s.mode == Mode::kSlip) {
      const double f_f = std::min(force, s.clutch_nm * ifd / t.r_ef);
      lf = f_f / cf;
      lr = (force - f_f) / cr;
      t.cam_v = 2.6;
      t.clutch_state = 3;
    } else if (s.mode == Mode::kBraking) {
      // Brakes on all wheels, 60 % front; braking slip is relative to v, (4.3).
      lf = 0.6 * force / cf;
      lr = 0.4 * force / cr;
      t.clutch_state = 1;
    } else {
      lr = force / cr;
      t.clutch_state = 1;
    }
    if (t.v > 0.01) {
      if (s.mode == Mode::kBraking) {
        t.w_f = t.v * (1.0 + lf) / t.r_ef;
        t.w_r = t.v * (1.0 + lr) / t.r_er;
      } else {
        t.w_f = t.v / (t.r_ef * (1.0 - lf));
        t.w_r = t.v / (t.r_er * (1.0 - lr));
      }
    } else {
      t.w_f = t.w_r = 0.0;
    }
    if (k > 0) {
      wdot_f += 0.05 * ((t.w_f - prev_w_f) / dt - wdot_f);
      wdot_r += 0.05 * ((t.w_r - prev_w_r) / dt - wdot_r);
    }
    prev_w_f = t.w_f;
    prev_w_r = t.w_r;
    // Tire dynamics (4.2) on each axle give the shaft torques.
    const double ff = s.mode == Mode::kBraking ? 0.0 : cf * lf;
    const double fr = s.mode == Mode::kBraking ? 0.0 : cr * lr;
    t.t_f = t.clutch_state == 1 ? 0.0 : (jf * wdot_f + ff * t.r_ef) / ifd;
    t.t_r = s.mode == Mode::kBraking || t.v <= 0.01 ? 0.0 : (jr * wdot_r + fr * t.r_er) / ird;
    t.t_to = t.t_f + t.t_r;
    t.slip_rpm = (t.w_r * ird - t.w_f * ifd) * 60.0 / (2.0 * std::numbers::pi);
    while (t.gear < 8 && t.v > kUpshift[t.gear - 1]) ++t.gear;
    while (t.gear > 1 && t.v < kUpshift[t.gear - 2] - 2.0) --t.gear;

    const std::int64_t now = k * step_ns;
    for (TxFrame& f : frames) {
      if (now < f.next_ns) continue;
      tcestd::can::Frame fr_out;
      fr_out.id = f.id;
      fr_out.extended = f.extended;
      fr_out.len = f.len;
      for (std::size_t r : f.roles) {
        const auto& src = c.inputs[r].source;
        const double si = role_value(static_cast<Role>(r), t, rng);
        tcestd::can::encode(src.layout, fr_out.data.data(), f.len,
                            (si - src.si_offset) / src.si_scale);
      }
      // Receive order is time order in a real capture: keep stamps strictly increasing.
      const std::int64_t stamp = std::max(t0_ns + f.next_ns + jitter(rng), last_stamp + 1000);
      last_stamp = stamp;
      const std::size_t n = tcestd::can::format_log_line(line, stamp, iface, fr_out);
      std::fwrite(line, 1, n, out);
      ++nframes;
      f.next_ns += f.period_ns;
    }
    if (truth && k % 10 == 0) {
      const std::int64_t ts = t0_ns + now;
      std::fprintf(truth, "%lld.%06lld,%.4f,%.4f,%.2f,%.2f,%.2f,%.5f,%.5f,%.2f,%d,%d\n",
                   static_cast<long long>(ts / 1'000'000'000),
                   static_cast<long long>(ts % 1'000'000'000 / 1000), t.v, t.a, t.t_f, t.t_r,
                   t.t_to, t.r_ef, t.r_er, t.slip_rpm, t.clutch_state, t.gear);
    }
    seg_t += dt;
    if (seg_t >= s.duration_s - 1e-9) {
      seg_t = 0.0;
      seg = (seg + 1) % std::size(kCycle);
    }
  }
  std::fclose(out);
  if (truth) std::fclose(truth);
  std::fprintf(stderr, "tcestd-gendrive: %llu frames, %.1f s -> %s\n",
               static_cast<unsigned long long>(nframes), duration, out_path.c_str());
  return 0;
}
