// Physics sanity of the driveline, tire and body plant, and of the simulator's sensors:
// coast-down, locked clutch, clutch torque (6.1), wheel speeds against speed and slip, energy
// balance, low-friction tire slip, pothole, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "tcestd/can/signal_codec.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/tcsim/simulator.hpp"
#include "tcsim_test_support.hpp"

using namespace tcestd::sim;
using tcestd::est::Role;
using tcsim_test::config;
using tcsim_test::inline_scenario;

namespace {

Scenario shipped(const std::string& name) {
  const auto s = load_scenario(TCESTD_SOURCE_DIR "/tools/tcsim/scenarios/" + name + ".yaml");
  for (const auto& e : s.errors) INFO(e.to_string());
  REQUIRE(s.ok());
  return s.scenario;
}

struct Frame {
  std::int64_t t;
  tcestd::can::Frame f;
  TruthRow truth;  ///< the latest truth row when the frame went out
};

struct Collect : Sink {
  std::vector<TruthRow> rows;
  std::vector<Frame> frames;
  bool keep_frames = true;
  void on_frame(std::int64_t t, const tcestd::can::Frame& f) override {
    if (keep_frames) frames.push_back({t, f, rows.empty() ? TruthRow{} : rows.back()});
  }
  void on_truth(const TruthRow& r) override { rows.push_back(r); }
};

double decode(const tcestd::config::Config& c, Role r, const tcestd::can::Frame& f) {
  const auto& src = c.role(r).source;
  return *tcestd::can::decode(src.layout, f.data.data(), f.len) * src.si_scale + src.si_offset;
}

}  // namespace

TEST_CASE("coast-down in neutral follows drag and rolling resistance") {
  PlantParams p;
  // Leave only the road loads: no gearbox spin loss, no clutch drag.
  p.powertrain.spin_loss_nm = p.powertrain.spin_loss_nm_per_radps = 0.0;
  p.clutch.drag_nm_per_radps = 0.0;
  Collect sink;
  sink.keep_frames = false;
  Simulator sim(p, shipped("coast-down"), 1, config());
  sim.run(sink);
  // Reference: (m + rotating inertias / r^2) dv/dt = -(F_a + F_ro), (4.5)-(4.7) with the true
  // coefficients; rolling resistance acts as a moment at the loaded radius, so it is felt at
  // the wheel as F_ro R_l / r_e.
  const TireBodyTruth& tb = p.tire;
  const double m = tb.mass_kg;
  const double r = 0.5 * (sink.rows[0].r_ef_m + sink.rows[0].r_er_m);
  const double j_rot = 4 * p.driveline.wheel_inertia_kgm2 +
                       (p.powertrain.output_inertia_kgm2 + p.driveline.front_shaft_inertia_kgm2) *
                           p.driveline.rear_diff_ratio * p.driveline.rear_diff_ratio / 2.0;
  const double m_eff = m + j_rot / (r * r);
  double v = sink.rows[0].v_mps;
  const double dt = 0.01;
  double worst = 0.0;
  for (std::size_t k = 1; k < sink.rows.size(); ++k) {
    const double rl_over_re = 0.985;  // loaded / effective radius of these tires, about
    const double f = 0.5 * tb.drag_product_kg_per_m * v * v +
                     (tb.rolling_f0 + tb.rolling_f2_s2_per_m2 * v * v) * m * kGravity * rl_over_re;
    v -= dt * f / m_eff;
    worst = std::max(worst, std::fabs(sink.rows[k].v_mps - v));
  }
  const double drop = sink.rows[0].v_mps - sink.rows.back().v_mps;
  INFO("speed drop " << drop << " m/s, worst difference " << worst << " m/s");
  REQUIRE(drop > 5.0);
  CHECK(worst < 0.02 * drop);
}

TEST_CASE("a locked clutch keeps slip at zero and a slipping one transmits n mu F_N R (6.1)") {
  Collect sink;
  sink.keep_frames = false;
  Simulator sim(PlantParams{}, shipped("standing-start-locked"), 3, config());
  sim.run(sink);
  int locked = 0;
  double worst = 0.0;
  for (const auto& r : sink.rows)
    if (r.clutch_state == 2) {
      ++locked;
      worst = std::max(worst, std::fabs(r.slip_rpm));
    }
  REQUIRE(locked > 1000);
  CHECK(worst < 0.01);  // rpm

  Collect slip;
  slip.keep_frames = false;
  const PlantParams p;
  Simulator sim2(p, shipped("launch-slip"), 3, config());
  sim2.run(slip);
  const double r_ceff = 0.5 * (p.clutch.inner_radius_m + p.clutch.outer_radius_m);
  int n = 0;
  double worst_rel = 0.0;
  for (const auto& r : slip.rows) {
    if (r.clutch_state != 3 || std::fabs(r.slip_rpm) < 0.5) continue;
    ++n;
    const double expect = std::copysign(p.clutch.surfaces * r.mu_c * r.f_n_n * r_ceff, r.slip_rpm);
    const double drag = p.clutch.drag_nm_per_radps * r.slip_rpm / kRpmPerRadps;
    worst_rel = std::max(worst_rel, std::fabs(r.t_c_nm - drag - expect) / std::fabs(expect));
  }
  REQUIRE(n > 300);
  // mu is sampled at the row's slip; the torque used the slip at the start of the last step.
  CHECK(worst_rel < 0.02);
}

TEST_CASE("wheel speeds agree with vehicle speed and tire slip and ABS speeds with the wheels") {
  const auto& c = config();
  Collect sink;
  Simulator sim(PlantParams{}, shipped("cruise-2wd"), 5, c);
  sim.run(sink);
  // Truth: r_e w = v (1 + kappa) in steady driving (kappa relaxes towards the slip of 4.3).
  // Shifts change the rear torque faster than the slip relaxes (sigma / v, about 14 ms), so a
  // few rows are allowed a larger difference.
  int n = 0, loose = 0;
  for (const auto& r : sink.rows) {
    if (r.v_mps < 5.0 || std::fabs(r.a_mps2) > 0.3) continue;
    ++n;
    const double front = r.r_ef_m * 0.5 * (r.wheel_radps[0] + r.wheel_radps[1]);
    const double rear = r.r_er_m * 0.5 * (r.wheel_radps[2] + r.wheel_radps[3]);
    const double ef = std::fabs(front - r.v_mps * (1.0 + r.kappa_front)) / r.v_mps;
    const double er = std::fabs(rear - r.v_mps * (1.0 + r.kappa_rear)) / r.v_mps;
    REQUIRE(ef < 1e-2);
    REQUIRE(er < 1e-2);
    if (ef > 1e-3 || er > 1e-3) ++loose;
  }
  REQUIRE(n > 1000);
  CHECK(loose < n / 25);
  // Sensor: the ABS's tone-wheel speed against the true wheel speed (pitch errors, runout,
  // window lag, timer quantization: within a per cent, a fraction of that on average).
  const std::uint32_t id = c.role(Role::kWheelSpeedFl).source.id;
  std::vector<double> err;
  for (const auto& f : sink.frames) {
    if (f.f.id != id || f.truth.v_mps < 5.0 || f.t < kLogEpochNs + 100'000'000) continue;
    const double meas = decode(c, Role::kWheelSpeedRl, f.f);
    err.push_back((meas - f.truth.wheel_radps[2]) / f.truth.wheel_radps[2]);
  }
  REQUIRE(err.size() > 1000);
  double mean = 0.0;
  std::vector<double> mag;
  for (double e : err) {
    mean += e / static_cast<double>(err.size());
    mag.push_back(std::fabs(e));
  }
  std::sort(mag.begin(), mag.end());
  const double p99 = mag[mag.size() * 99 / 100], worst = mag.back();
  // The frame is compared with the truth row up to 10 ms older, and the ABS value lags by half
  // its window: in transients (shifts) a few samples differ by more.
  INFO("ABS error: mean " << mean << ", 99th percentile " << p99 << ", worst " << worst);
  CHECK(std::fabs(mean) < 1e-3);
  CHECK(p99 < 8e-3);
  CHECK(worst < 0.03);
  CHECK(p99 > 1e-4);  // it is a sensor, not a copy of the truth
}

TEST_CASE("driveline energy balance closes") {
  for (const char* name : {"launch-slip", "shifts-under-load", "braking"}) {
    Collect sink;
    sink.keep_frames = false;
    Simulator sim(PlantParams{}, shipped(name), 1, config());
    const double ke0 = sim.vehicle().kinetic_energy();
    sim.run(sink);
    const Vehicle& v = sim.vehicle();
    const EnergyLedger& e = v.energy();
    const double out = (v.kinetic_energy() - ke0) + e.potential + e.converter + e.clutches +
                       e.brakes + e.tires + e.rolling + e.drag + e.gearbox + e.constraint;
    const double scale = std::max(std::fabs(e.engine), ke0);
    INFO(name << ": engine " << e.engine << " J, accounted " << out << " J, brakes " << e.brakes
              << " J, tires " << e.tires << " J, constraint " << e.constraint << " J");
    REQUIRE(scale > 1e4);
    CHECK(std::fabs(e.engine - out) < 1e-3 * scale);  // stated tolerance: 0.1 %
    CHECK(std::fabs(e.constraint) < 1e-3 * scale);
  }
}

TEST_CASE("low friction road slips beyond the linear range while a dry road stays inside it") {
  Collect snow, dry;
  snow.keep_frames = dry.keep_frames = false;
  Simulator s1(PlantParams{}, shipped("low-mu"), 2, config());
  s1.run(snow);
  Simulator s2(PlantParams{}, shipped("standing-start-locked"), 2, config());
  s2.run(dry);
  double snow_max = 0.0, dry_max = 0.0;
  for (const auto& r : snow.rows)
    if (r.v_mps > 1.0) snow_max = std::max(snow_max, std::fabs(r.kappa_rear));
  for (const auto& r : dry.rows)
    if (r.v_mps > 1.0)
      dry_max = std::max({dry_max, std::fabs(r.kappa_rear), std::fabs(r.kappa_front)});
  CHECK(snow_max > 0.2);  // past the peak of the magic formula
  CHECK(dry_max < 0.08);  // in the linear range (lambda_0 about 0.05-0.1, Ch. 5)
}

TEST_CASE("a pothole spikes one wheel speed and not its neighbour") {
  const auto& c = config();
  Collect sink;
  Simulator sim(PlantParams{}, shipped("pothole"), 4, c);
  sim.run(sink);
  // Deviation of each front wheel from the axle's mean around the event at 3.0 s.
  double fl = 0.0, fr_before = 0.0;
  for (const auto& r : sink.rows) {
    const double t = static_cast<double>(r.time_ns - kLogEpochNs) * 1e-9;
    const double mean = 0.5 * (r.wheel_radps[0] + r.wheel_radps[1]);
    if (t > 2.9 && t < 3.3) fl = std::max(fl, std::fabs(r.wheel_radps[0] - mean));
    if (t > 1.5 && t < 2.9) fr_before = std::max(fr_before, std::fabs(r.wheel_radps[1] - mean));
  }
  INFO("FL spike " << fl << " rad/s, quiet " << fr_before << " rad/s");
  CHECK(fl > 0.1);
  CHECK(fl > 10.0 * fr_before);
}

TEST_CASE("deterministic for a seed and the seed changes the noise not the drive") {
  const auto run = [](std::uint64_t seed) {
    Collect sink;
    Simulator sim(PlantParams{}, inline_scenario(R"(
name: short
segments:
  - {duration_s: 1, brake: 0.4, clutch: lock}
  - {duration_s: 3, pedal: 0.5, clutch: lock}
)"),
                  seed, config());
    sim.run(sink);
    return sink;
  };
  const Collect a = run(11), b = run(11), c = run(12);
  REQUIRE(a.frames.size() == b.frames.size());
  bool same = true;
  for (std::size_t k = 0; k < a.frames.size(); ++k)
    same &= a.frames[k].t == b.frames[k].t && a.frames[k].f.data == b.frames[k].f.data;
  CHECK(same);
  bool differ = a.frames.size() != c.frames.size();
  for (std::size_t k = 0; !differ && k < a.frames.size(); ++k)
    differ = a.frames[k].f.data != c.frames[k].f.data;
  CHECK(differ);
  // The plant itself does not depend on the seed.
  CHECK(a.rows.back().v_mps == Approx(c.rows.back().v_mps).epsilon(1e-3));
}

TEST_CASE("truth rows sit on the 10 ms grid and frames are in time order on a shared bus") {
  Collect sink;
  Simulator sim(PlantParams{}, shipped("braking"), 1, config());
  sim.run(sink);
  for (std::size_t k = 0; k < sink.rows.size(); ++k)
    REQUIRE(sink.rows[k].time_ns == kLogEpochNs + static_cast<std::int64_t>(k) * 10'000'000);
  for (std::size_t k = 1; k < sink.frames.size(); ++k)
    REQUIRE(sink.frames[k].t - sink.frames[k - 1].t >=
            200'000);  // >= one 8-byte frame at 500 kbit/s
  char buf[1024];
  const std::size_t n = format_truth_row(buf, sizeof buf, sink.rows[1]);
  CHECK(std::string(buf, n).rfind("1765000000.010000,", 0) == 0);
  // Header and rows agree on the number of columns.
  const std::string h = truth_csv_header();
  CHECK(std::count(h.begin(), h.end(), ',') == std::count(buf, buf + n, ','));
}

TEST_CASE("wear moves the touchpoint by the configured amount per engagement") {
  Collect sink;
  sink.keep_frames = false;
  Scenario s = inline_scenario(R"(
name: wear
plant: {wear_per_engagement_um: 5}
repeat: 3
segments:
  - {duration_s: 0.5, brake: 0.4, clutch: open}
  - {duration_s: 0.8, brake: 0.4, clutch: 400}
  - {duration_s: 0.8, brake: 0.4, clutch: open}
)");
  Simulator sim(PlantParams{}, s, 1, config());
  sim.run(sink);
  CHECK(sim.actuator().engagements() == 3);
  const double dx = sink.rows.back().x_ct_m - sink.rows.front().x_ct_m;
  // 3 x 5 um, plus the small thermal and slip-energy terms (standstill: no slip energy).
  CHECK(dx == Approx(15e-6).margin(1e-6));
}

TEST_CASE("the cam sensor drift appears in the reported voltage and nowhere in the truth") {
  const auto& c = config();
  Collect sink;
  Simulator sim(PlantParams{}, inline_scenario(R"(
name: drift
sensors: {cam_drift_v: 0.12, cam_drift_start_s: 1, cam_drift_ramp_s: 2}
segments:
  - {duration_s: 5, brake: 0.4, clutch: 300}
)"),
                1, c);
  sim.run(sink);
  const std::uint32_t id = c.role(Role::kCamPosition).source.id;
  double early = 0.0, late = 0.0;
  int ne = 0, nl = 0;
  for (const auto& f : sink.frames) {
    if (f.f.id != id) continue;
    const double t = static_cast<double>(f.t - kLogEpochNs) * 1e-9;
    const double d = decode(c, Role::kCamPosition, f.f) - f.truth.cam_v;
    if (t > 0.5 && t < 0.95) early += d, ++ne;
    if (t > 3.5) late += d, ++nl;
  }
  REQUIRE(ne > 20);
  REQUIRE(nl > 100);
  CHECK(std::fabs(early / ne) < 0.01);
  CHECK(late / nl == Approx(0.12).margin(0.01));
}

TEST_CASE("the engine controller's torque is a few per cent off and worse during shifts") {
  const auto& c = config();
  Collect sink;
  Simulator sim(PlantParams{}, shipped("shifts-under-load"), 1, c);
  sim.run(sink);
  const std::uint32_t id = c.role(Role::kEngineTorque).source.id;
  std::vector<double> rel;
  double worst_abs = 0.0, typical_abs = 0.0;
  int gear_prev = 0, since_shift = 0, n_steady = 0;
  for (const auto& f : sink.frames) {
    if (f.f.id != id) continue;
    const int gear = static_cast<int>(decode(c, Role::kGear, f.f));
    since_shift = gear != gear_prev ? 0 : since_shift + 1;
    gear_prev = gear;
    const double err = decode(c, Role::kEngineTorque, f.f) - f.truth.engine_nm;
    worst_abs = std::max(worst_abs, std::fabs(err));
    // Steady pedal, well after a shift: the ECM's model error alone.
    if (since_shift > 50 && f.truth.engine_nm > 150.0 && f.truth.pedal > 0.8) {
      rel.push_back(err / f.truth.engine_nm);
      typical_abs += std::fabs(err);
      ++n_steady;
    }
  }
  REQUIRE(n_steady > 100);
  std::sort(rel.begin(), rel.end());
  const double median = rel[rel.size() / 2];
  typical_abs /= n_steady;
  INFO("median relative error " << median << ", typical " << typical_abs << " N*m, worst "
                                << worst_abs);
  CHECK(median > 0.01);
  CHECK(median < 0.08);
  CHECK(worst_abs > 3.0 * typical_abs);  // shifts: the reported cut lags and misses a share
}

TEST_CASE("the tone wheel's runout moves its edges by its fraction of a pitch") {
  // A clean tone wheel (no pitch errors, jitter or timer steps) with a runout of 0.05 of a
  // pitch: the edges move by 0.05 pitch sin(theta), so the edge-period speed over a window of
  // angle W ripples once per revolution by 0.05 pitch sinc(W / 2) of the speed. Read in
  // radians, the same number would ripple 1 / pitch (7.6 at 48 teeth) times more.
  PlantParams p;
  p.sensors.tooth_pitch_error_sd = 0.0;
  p.sensors.edge_jitter_sd_s = 0.0;
  p.sensors.edge_timer_resolution_s = 1e-9;
  p.sensors.runout_amplitude = 0.05;
  const auto& c = config();
  Collect sink;
  Simulator sim(p, inline_scenario(R"(
name: cruise
initial: {speed_mps: 25}
segments:
  - {duration_s: 8, speed_mps: 25, accel_mps2: 1, clutch: open}
)"),
                1, c);
  sim.run(sink);
  const auto& src = c.role(Role::kWheelSpeedFl).source;
  const double pitch = 2.0 * std::numbers::pi / p.sensors.tone_wheel_teeth;
  double sum2 = 0.0, w_mean = 0.0;
  int n = 0;
  for (const auto& f : sink.frames) {
    if (f.f.id != src.id || f.t < kLogEpochNs + 2'000'000'000) continue;
    const double w_true = f.truth.wheel_radps[0];
    const double e = decode(c, Role::kWheelSpeedFl, f.f) / w_true - 1.0;
    sum2 += e * e;
    w_mean += w_true;
    ++n;
  }
  REQUIRE(n > 400);
  w_mean /= n;
  const double window = w_mean * 0.010;  // one 10 ms report of WHEEL_SPEEDS
  const double expected = 0.05 * pitch * std::sin(window / 2.0) / (window / 2.0);
  const double amplitude = std::sqrt(2.0 * sum2 / n);  // of a sinusoid with that RMS
  INFO("ripple amplitude " << amplitude << " of the speed, expected " << expected);
  CHECK(amplitude == Approx(expected).epsilon(0.05));
}
