// Configuration loading: the example loads, and every kind of mistake a user makes is one
// error naming the file, line and column and what was expected.
#include <sys/stat.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"

using tcestd::config::load_config;
using tcestd::config::load_config_text;
using tcestd::est::Role;

namespace {

const std::string kExample = TCESTD_SOURCE_DIR "/config/examples/example_4wd.yaml";

std::string example_text() {
  std::ifstream f(kExample);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The example with `from` replaced by `to` (which must occur).
std::string mutate(const std::string& from, const std::string& to) {
  std::string t = example_text();
  const auto pos = t.find(from);
  REQUIRE(pos != std::string::npos);
  t.replace(pos, from.size(), to);
  return t;
}

// `text` with `from` replaced by `to` (which must occur).
std::string replace_in(std::string t, const std::string& from, const std::string& to) {
  const auto pos = t.find(from);
  REQUIRE(pos != std::string::npos);
  t.replace(pos, from.size(), to);
  return t;
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  REQUIRE(pos != std::string::npos);
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

// Exactly one error, containing `what`; returns it.
tcestd::config::ConfigError one_error(const std::string& text, const std::string& what) {
  const auto res = load_config_text(text, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 1);
  const auto& e = res.errors.front();
  INFO(e.to_string());
  REQUIRE(e.to_string().find(what) != std::string::npos);
  REQUIRE(e.file == kExample);
  return e;
}

// A fresh folder under the system's temporary folder, removed with its contents.
class TempDir {
 public:
  TempDir() {
    std::string name = (std::filesystem::temp_directory_path() / "tcestd-config-XXXXXX").string();
    REQUIRE(::mkdtemp(name.data()) != nullptr);
    path_ = name;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string path() const { return path_.string(); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // A sparse file of `bytes` bytes: the size check must refuse it without reading it.
  std::string sparse(const std::string& name, std::uintmax_t bytes) const {
    const std::string p = write(name, "");
    std::filesystem::resize_file(p, bytes);
    return p;
  }

 private:
  std::filesystem::path path_;
};

// The example's DBC by its absolute path, for configurations written elsewhere.
const std::string kExampleDbc = TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc";

}  // namespace

TEST_CASE("the example configuration loads with its DBC", "[config]") {
  const auto res = load_config(kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& c = res.config;
  REQUIRE(c.vehicle_name == "example-4wd-pickup");
  REQUIRE(c.interfaces == std::vector<std::string>{"can0"});
  const auto& fl = c.role(Role::kWheelSpeedFl);
  REQUIRE(fl.configured);
  REQUIRE(fl.source.id == 0x0B0);
  REQUIRE(fl.source.layout.length == 16);
  REQUIRE(fl.source.period_ns == 10'000'000);    // GenMsgCycleTime
  REQUIRE(fl.source.timeout_ns == 100'000'000);  // ten periods by default
  REQUIRE(c.role(Role::kAccelX).source.timeout_ns == 50'000'000);
  const auto& cam = c.role(Role::kCamPosition);
  REQUIRE(cam.source.layout.order == tcestd::can::ByteOrder::kMotorola);
  const auto& tp = c.role(Role::kTirePressureFront);
  REQUIRE(tp.source.si_scale == Approx(1000.0));  // kPa -> Pa
  REQUIRE(c.role(Role::kBrakeSwitch).source.layout.start_bit == 48);
  REQUIRE(c.pipeline.speed.mass_kg == 2949.0);
  REQUIRE(c.pipeline.tire.mass_kg == 2949.0);
  REQUIRE(c.pipeline.driveline.gear_count == 8);
  REQUIRE(c.actuator.ramp_angle_rad == Approx(5.0 * 3.14159265358979 / 180.0));
  REQUIRE(c.tick.period_ns == 10'000'000);
  REQUIRE_FALSE(c.tick.triggered);
}

TEST_CASE("unknown keys are errors at their position", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kgs: 2949");
  const auto e = one_error(t, "unknown key 'mass_kgs' in 'vehicle'");
  REQUIRE(e.line == line_of(t, "mass_kgs"));
  REQUIRE(e.column == 3);
}

TEST_CASE("wrong types say what was expected", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kg: heavy");
  const auto e = one_error(t, "expected a number for 'vehicle.mass_kg'");
  REQUIRE(e.line == line_of(t, "heavy"));
  REQUIRE(e.column == 12);
  one_error(mutate("    signed: false", "    signed: maybe"), "expected true or false");
  one_error(mutate("  interfaces: [can0]", "  interfaces: can0"), "non-empty list");
}

TEST_CASE("missing required roles are named", "[config]") {
  const std::string t =
      mutate("  wheel_speed_rl: {message: WHEEL_SPEEDS, signal: WHL_SPD_RL}\n", "");
  one_error(t, "missing required input 'wheel_speed_rl'");
  one_error(mutate("  accel_x: {message: VEH_DYNAMICS, signal: LONG_ACCEL, timeout_ms: 50}",
                   "  accel_x: absent"),
            "'accel_x' is required and cannot be absent");
}

TEST_CASE("optional roles may be declared absent", "[config]") {
  const auto res =
      load_config_text(mutate("  cam_position: {message: TC_ACTUATOR, signal: CAM_POSITION}",
                              "  cam_position: absent"),
                       kExample);
  REQUIRE(res.ok());
  REQUIRE_FALSE(res.config.role(Role::kCamPosition).configured);
}

TEST_CASE("overlapping signals in one frame are rejected", "[config]") {
  // brake_switch by hand at bit 48 of 0x0C0; move it onto STEER_ANGLE's bits 32..47.
  const std::string t = mutate("    start_bit: 48", "    start_bit: 40");
  const auto e =
      one_error(t, "input 'brake_switch' overlaps input 'steering_angle' in frame 0xC0 at bit 40");
  REQUIRE(e.line == line_of(t, "  brake_switch:"));
}

TEST_CASE("bits outside the frame are rejected", "[config]") {
  const std::string t = mutate("    length: 1\n", "    length: 17\n");
  one_error(t, "signal bits outside the frame (8 bytes)");
  one_error(mutate("    length: 1\n", "    length: 65\n"), "expected an integer 0..64");
  one_error(mutate("    start_bit: 48", "    start_bit: 48\n    dlc: 6"),
            "outside the frame (6 bytes)");
}

TEST_CASE("a DBC signal or message that does not exist is named with what exists", "[config]") {
  std::string t = mutate("signal: WHL_SPD_RR}", "signal: WHL_SPD_RX}");
  auto e =
      one_error(t, "signal 'WHL_SPD_RX' not found in message 'WHEEL_SPEEDS' (it has: WHL_SPD_FL");
  REQUIRE(e.line == line_of(t, "WHL_SPD_RX"));
  one_error(mutate("{message: ENGINE, signal: GEAR}", "{message: ENGINES, signal: GEAR}"),
            "message 'ENGINES' not found in example_4wd.dbc");
}

TEST_CASE("nonsensical parameters are refused", "[config]") {
  one_error(mutate("  mass_kg: 2949", "  mass_kg: -2949"),
            "expected a positive number for 'vehicle.mass_kg'");
  one_error(mutate("  period_ms: 10                 #", "  period_ms: 0                 #"),
            "expected a number in [0.5, 1000] for 'tick.period_ms', got 0");
  one_error(mutate("    period_ms: 10\n", "    period_ms: 0\n"),
            "expected a positive number for 'inputs.brake_switch.period_ms'");
  one_error(mutate("  reduction_efficiency: 0.9", "  reduction_efficiency: 1.5"),
            "expected a number in (0, 1]");
  one_error(mutate("    timeout_ms: 100\n", "    timeout_ms: 5\n"),
            "must not be shorter than its period");
  one_error(mutate("    hysteresis_rpm: 1.0", "    hysteresis_rpm: 6.0"), "must be below");
  one_error(mutate("  mass_kg: 2949", "  mass_kg: .nan"), "expected a finite number");
}

TEST_CASE("numbers have upper bounds as well as lower ones", "[config]") {
  const std::string tick = "  period_ms: 10                 #";
  // 1e12 ms would give no tick at all over a log; 0.4 ms is faster than the loop can run.
  auto t = mutate(tick, "  period_ms: 1e12                 #");
  auto e = one_error(t, "expected a number in [0.5, 1000] for 'tick.period_ms', got 1e12");
  CHECK(e.line == line_of(t, "  period_ms: 1e12"));
  CHECK(e.column == 14);
  one_error(mutate(tick, "  period_ms: 0.4                 #"),
            "expected a number in [0.5, 1000] for 'tick.period_ms', got 0.4");
  for (const char* edge : {"0.5", "1000"}) {
    const auto res =
        load_config_text(mutate(tick, std::string("  period_ms: ") + edge + " #"), kExample);
    for (const auto& err : res.errors) UNSCOPED_INFO(err.to_string());
    CHECK(res.ok());
  }
  one_error(
      mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: 1e308"),
      "expected a number in [1e-06, 100] for 'estimators.ekf_ui.process_sd_v_mps', got 1e308");
  // Below the lower end the words say what the number is; a denormal SD is refused too.
  one_error(mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: -1"),
            "expected a standard deviation of at least 1e-06 for "
            "'estimators.ekf_ui.process_sd_v_mps', got -1");
  one_error(mutate("    process_sd_v_mps: 3.1623", "    process_sd_v_mps: 1e-320"),
            "expected a standard deviation of at least 1e-06 for "
            "'estimators.ekf_ui.process_sd_v_mps', got 1e-320");
  one_error(mutate("  mass_kg: 2949", "  mass_kg: 2949e3"),
            "expected a number in (0, 100000] for 'vehicle.mass_kg', got 2949e3");
  one_error(mutate("  front_inertia_kgm2: 1.6", "  front_inertia_kgm2: 1.6e4"),
            "expected a number in (0, 1000] for 'vehicle.front_inertia_kgm2'");
  one_error(mutate("  undeformed_radius_front_m: 0.407", "  undeformed_radius_front_m: 407"),
            "expected a number in (0, 5] for 'tires.undeformed_radius_front_m', got 407");
  one_error(mutate("    timeout_ms: 100\n", "    timeout_ms: 1e9\n"),
            "expected a number in (0, 600000] for 'inputs.brake_switch.timeout_ms'");
  one_error(mutate("    initial_torque_nm: 0.0", "    initial_torque_nm: -1e6"),
            "expected a number in [-100000, 100000] for 'estimators.ekf_ui.initial_torque_nm'");
  one_error(mutate("      slip_min_rpm: -5 ", "      slip_min_rpm: -5e5 "),
            "expected a number in [-100000, 100000] for "
            "'estimators.touchpoint.trigger.slip_min_rpm'");
  one_error(mutate("  gear_ratios: [4.70,", "  gear_ratios: [470,"),
            "expected a gear ratio in (0, 100]");
  one_error(mutate("      nodes_rpm: [0, 5, 10, 15]", "      nodes_rpm: [0, 5, 10, 1e6]"),
            "strictly increasing numbers in [0, 100000]");
  one_error(example_text() + "\nlive:\n  state_save_period_s: 1e7\n",
            "expected a number in (0, 86400] for 'live.state_save_period_s'");
}

TEST_CASE("NaN and infinities are refused by every number key", "[config]") {
  for (const char* value : {".nan", ".inf", "-.inf", ".NaN", "+.Inf"}) {
    INFO(value);
    const std::string v(value);
    one_error(mutate("  mass_kg: 2949", "  mass_kg: " + v),
              "expected a finite number for 'vehicle.mass_kg'");
    one_error(mutate("    on_mps2: 0.15", "    on_mps2: " + v),
              "expected a finite number for 'estimators.acceleration_phase.on_mps2'");
    one_error(mutate("  period_ms: 10                 #", "  period_ms: " + v + " #"),
              "expected a finite number for 'tick.period_ms'");
    one_error(mutate("    n_f1_s4_per_m: ", "    n_f1_s4_per_m: " + v + " #"),
              "expected a finite number for 'estimators.radius_compensation.n_f1_s4_per_m'");
    one_error(mutate("  gear_ratios: [4.70,", "  gear_ratios: [" + v + ","),
              "expected a gear ratio in (0, 100]");
  }
}

TEST_CASE("units are checked against the role's dimension", "[config]") {
  one_error(mutate("    unit: \"1\"", "    unit: furlong"),
            "unknown unit 'furlong' for input 'brake_switch'");
  one_error(mutate("signal: LONG_ACCEL, timeout_ms: 50}",
                   "signal: LONG_ACCEL, timeout_ms: 50, unit: rpm}"),
            "unit 'rpm' of input 'accel_x' is not acceleration");
}

TEST_CASE("hand layouts need an identifier in range", "[config]") {
  one_error(mutate("    id: 0x0C0", "    id: 0x8C0"),
            "identifier above 0x7FF needs 'extended: true'");
  one_error(mutate("    id: 0x0C0", "    id: 0xZZ"), "expected an integer");
  one_error(mutate("    byte_order: intel", "    byte_order: middle"),
            "expected 'intel' or 'motorola'");
  one_error(mutate("    id: 0x0C0\n", ""), "missing required key 'inputs.brake_switch.id'");
}

TEST_CASE("DBC keys and hand layout keys do not mix", "[config]") {
  one_error(
      mutate("{message: ENGINE, signal: GEAR}", "{message: ENGINE, signal: GEAR, start_bit: 3}"),
      "'start_bit' cannot be combined with message/signal");
}

TEST_CASE("YAML syntax errors carry their position", "[config]") {
  const std::string t = mutate("  mass_kg: 2949", "  mass_kg: [2949");
  const auto res = load_config_text(t, kExample);
  REQUIRE_FALSE(res.ok());
  REQUIRE(res.errors.front().line > 0);
  REQUIRE(res.errors.front().to_string().find("expected valid YAML") != std::string::npos);
}

TEST_CASE("nesting too deep for the parser is one error at its position", "[config]") {
  const std::string t =
      example_text() + "deep: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  const auto e = one_error(t, "expected valid YAML: nested too deeply");
  CHECK(e.line == line_of(t, "deep: "));
  // Nesting within the parser's limit reaches the loader, which names the key.
  one_error(example_text() + "deep: " + std::string(300, '[') + std::string(300, ']') + "\n",
            "unknown key 'deep' in 'configuration'");
}

TEST_CASE("a missing DBC file and DBC errors are reported", "[config]") {
  one_error(mutate("dbc: example_4wd.dbc", "dbc: nowhere.dbc"), "cannot read DBC file");
}

TEST_CASE("a configuration is read only from a regular file of at most 1 MiB", "[config]") {
  const TempDir tmp;
  const auto only_error = [](const std::string& path) {
    const auto res = load_config(path);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.errors.size() == 1);
    return res.errors.front().to_string();
  };
  CHECK(only_error(tmp.path()) == tmp.path() + ": is a directory, expected a regular file");
  CHECK(only_error("/dev/zero") == "/dev/zero: is a character device, expected a regular file");
  const std::string fifo = tmp.path() + "/fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(only_error(fifo) == fifo + ": is a fifo, expected a regular file");
  const std::string big = tmp.sparse("big.yaml", (1u << 20) + 1);
  CHECK(only_error(big) ==
        big + ": is 1048577 bytes, above the 1 MiB limit for a configuration file");
  // 1 MiB exactly is within the limit.
  std::string text = replace_in(example_text(), "dbc: example_4wd.dbc", "dbc: " + kExampleDbc);
  text += "#" + std::string((1u << 20) - text.size() - 2, '-') + "\n";
  REQUIRE(text.size() == 1u << 20);
  const auto fits = load_config(tmp.write("fits.yaml", text));
  for (const auto& e : fits.errors) UNSCOPED_INFO(e.to_string());
  CHECK(fits.ok());
  // Text already in memory obeys the same limit.
  const auto res = load_config_text(text + "#\n", kExample);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors.front().message ==
        "is 1048578 bytes, above the 1 MiB limit for a configuration file");
}

TEST_CASE("the size limit holds while reading, not only by the file's stated size", "[config]") {
  using tcestd::config::FileText;
  using tcestd::config::read_regular_file;
  // Files of /proc state a size of 0 and yet have contents: what is read counts.
  const FileText whole = read_regular_file("/proc/self/status", tcestd::config::kMaxConfigBytes);
  REQUIRE(whole.ok());
  REQUIRE(whole.text.size() > 64);
  const FileText cut = read_regular_file("/proc/self/status", 64);
  CHECK(cut.outcome == FileText::Outcome::kTooLarge);
  CHECK(cut.why == "grows beyond the 64 bytes limit while being read");
  CHECK(cut.text.empty());
  const FileText missing = read_regular_file("/nonexistent/x.yaml", 64);
  CHECK(missing.outcome == FileText::Outcome::kCannotOpen);
  CHECK(missing.why == "No such file or directory");
}

TEST_CASE("a DBC path that is not a regular file of at most 32 MiB is one error", "[config]") {
  const TempDir tmp;
  const std::string dbc_line = "dbc: example_4wd.dbc";
  const auto check = [&](const std::string& path, const std::string& what) {
    const std::string t = mutate(dbc_line, "dbc: " + path);
    // One error at the configuration line that names the file, and no "message not found"
    // for each input that names a message of it.
    const auto e = one_error(t, "DBC file '" + path + "' " + what);
    CHECK(e.line == line_of(t, "dbc: " + path));
    CHECK(e.column == 6);
  };
  check("/dev/zero", "is a character device, expected a regular file");
  check(tmp.path(), "is a directory, expected a regular file");
  const std::string fifo = tmp.path() + "/fifo.dbc";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  check(fifo, "is a fifo, expected a regular file");
  check(tmp.sparse("big.dbc", (std::uintmax_t{32} << 20) + 1),
        "is 33554433 bytes, above the 32 MiB limit");
  // The limit is forty times the largest real DBC file known (0.8 MB): a DBC of 32 MiB exactly
  // is read. A copy of the example padded with a comment reaches it.
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  std::string dbc = s.str();
  dbc += "\nCM_ \"" + std::string((std::size_t{32} << 20) - dbc.size() - 9, 'x') + "\";\n";
  REQUIRE(dbc.size() == std::size_t{32} << 20);
  const std::string full = tmp.write("full.dbc", dbc);
  const auto res = load_config_text(mutate(dbc_line, "dbc: " + full), kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  CHECK(res.ok());
}

TEST_CASE("a key given twice in one mapping is refused with both positions", "[config]") {
  // yaml-cpp keeps both and a lookup finds the first: the -5 would be silently lost.
  std::string t = mutate("  mass_kg: 2949", "  mass_kg: 2949\n  mass_kg: -5");
  const int first = line_of(t, "  mass_kg: 2949");
  auto e = one_error(t, "duplicate key 'mass_kg' in 'vehicle' (first at line " +
                            std::to_string(first) + ", column 3)");
  CHECK(e.line == first + 1);
  CHECK(e.column == 3);
  CHECK(e.to_string() == kExample + ":" + std::to_string(first + 1) +
                             ":3: duplicate key 'mass_kg' in 'vehicle' (first at line " +
                             std::to_string(first) + ", column 3)");
  // At the top, in a flow mapping, and deeper.
  t = example_text() + "tick:\n  period_ms: 20\n";
  e = one_error(t, "duplicate key 'tick' in 'configuration' (first at line " +
                       std::to_string(line_of(t, "tick:")) + ", column 1)");
  CHECK(e.line == line_of(t, "  period_ms: 20") - 1);
  one_error(mutate("{message: WHEEL_SPEEDS, signal: WHL_SPD_FL}",
                   "{message: WHEEL_SPEEDS, signal: WHL_SPD_FL, signal: WHL_SPD_FR}"),
            "duplicate key 'signal' in 'inputs.wheel_speed_fl' (first at line");
  one_error(mutate("    max_gap_s: 0.1", "    max_gap_s: 0.1\n    max_gap_s: 0.2"),
            "duplicate key 'max_gap_s' in 'estimators.ekf_ui'");
}

TEST_CASE("ten thousand duplicate keys are counted, the first twenty listed", "[config]") {
  std::string t = example_text() + "live:\n";
  const int first = static_cast<int>(std::count(t.begin(), t.end(), '\n')) + 1;
  for (int i = 0; i <= 10'000; ++i) t += "  lock_memory: true\n";
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 21);
  for (int i = 0; i < 20; ++i) {
    INFO(res.errors[i].to_string());
    CHECK(res.errors[i].line == first + 1 + i);
    CHECK(res.errors[i].message == "duplicate key 'lock_memory' in 'live' (first at line " +
                                       std::to_string(first) + ", column 3)");
  }
  CHECK(res.errors[20].line == first + 21);
  CHECK(res.errors[20].message ==
        "and 9980 more duplicate keys from here on (the first 20 are listed)");
}

TEST_CASE("duplicates are found once through aliases, and aliases do not multiply the walk",
          "[config]") {
  // Nine levels of ten aliases each: 10^9 paths to a naive walk of the tree, ten nodes a level
  // to a walk that visits each node once.
  std::string t = example_text() + "laughs:\n  - &l0 {k: 1, k: 2}\n";
  for (int level = 1; level <= 9; ++level) {
    t += "  - &l" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) t += (i ? ", *l" : "*l") + std::to_string(level - 1);
    t += "]\n";
  }
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 2);
  CHECK(res.errors[0].message == "duplicate key 'k' in 'laughs[0]' (first at line " +
                                     std::to_string(line_of(t, "{k: 1")) + ", column 10)");
  CHECK(res.errors[1].message.find("unknown key 'laughs'") == 0);
}

TEST_CASE("an input or trigger naming a DBC message above 0x7FF without the flag is refused",
          "[config]") {
  // The DBC reader keeps such ids as written (real files have them); no frame carries one.
  const TempDir tmp;
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  std::string dbc = replace_in(s.str(), "BO_ 176 WHEEL_SPEEDS", "BO_ 1073741999 WHEEL_SPEEDS");
  dbc = replace_in(dbc, "BO_ 176 10;", "BO_ 1073741999 10;");
  const std::string path = tmp.write("gateway.dbc", dbc);
  std::string t = mutate("dbc: example_4wd.dbc", "dbc: " + path);
  t = replace_in(t, "  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS}");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 5);  // the trigger and the four wheel speeds
  CHECK(res.errors[0].line == line_of(t, "  trigger: {message: WHEEL_SPEEDS}"));
  CHECK(res.errors[1].line == line_of(t, "  wheel_speed_fl:"));
  for (const auto& e : res.errors)
    CHECK(e.message ==
          "message 'WHEEL_SPEEDS' (DBC line 13) has id 1073741999 (0x400000AF) "
          "without the extended flag (bit 31): expected at most 0x7FF for a "
          "standard frame");
}

TEST_CASE("interface names follow the kernel's rule and are listed once", "[config]") {
  const std::string rule =
      "expected an interface name of 1 to 15 bytes, not '.' or '..', without '/', ':' or "
      "whitespace, for ";
  for (const std::string bad : {"../etc", "\"can 0\"", "can0123456789abc", "\".\"", "\"..\"",
                                "\"can0:1\"", "\"\"", "\"can\\t0\"", "\"can\\00\""}) {
    INFO(bad);
    const std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0, " + bad + "]");
    const auto e = one_error(t, rule + "'can.interfaces[1]'");
    CHECK(e.line == line_of(t, "  interfaces: [can0, "));
    CHECK(e.column == 22);
    const std::string o = mutate("  interface: can0", "  interface: " + bad);
    CHECK(one_error(o, rule + "'outputs.interface'").line == line_of(o, "  interface: " + bad));
  }
  one_error(mutate("  interfaces: [can0]", "  interfaces: [can0, [can1]]"),
            rule + "'can.interfaces[1]'");
  CHECK(
      one_error(mutate("  interfaces: [can0]", "  interfaces: [../etc]"), "got '../etc'").column ==
      16);
  // A control byte or a NUL is shown as \xHH: the message keeps its closing quote.
  const auto nul =
      one_error(mutate("  interfaces: [can0]", "  interfaces: [\"can\\0x\"]"), "got 'can\\x00x'");
  CHECK(nul.message.find('\0') == std::string::npos);
  one_error(mutate("  interfaces: [can0]", "  interfaces: [\"can\\t0\"]"), "got 'can\\x090'");
  // 15 bytes, and every other byte the kernel allows.
  const auto ok = load_config_text(
      mutate("  interfaces: [can0]", "  interfaces: [can0, can0123456789ab, vcan-x_1.2, \"c@n#\"]"),
      kExample);
  for (const auto& e : ok.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(ok.ok());
  CHECK(ok.config.interfaces ==
        std::vector<std::string>{"can0", "can0123456789ab", "vcan-x_1.2", "c@n#"});
  const std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0, can1, can0]");
  const auto e = one_error(t,
                           "interface 'can0' is listed twice in 'can.interfaces' (first at "
                           "line " +
                               std::to_string(line_of(t, "  interfaces:")) + ", column 16)");
  CHECK(e.column == 28);
}

TEST_CASE("output identifiers must not collide with inputs", "[config]") {
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x0AE"), "collide with the frame of input");
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x7FE"), "must fit in 11 bits");
  // Six frames (BUS at base_id + 4, FRICTION at + 5): 0x0AB..0x0B0 reaches WHEEL_SPEEDS,
  // 0x7FB..0x800 overflows.
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x0AB"), "'outputs.base_id'..+5 collide");
  one_error(mutate("  base_id: 0x6A0", "  base_id: 0x7FB"), "'outputs.base_id' + 5 must fit");
  CHECK(load_config_text(mutate("  base_id: 0x6A0", "  base_id: 0x0AA"), kExample).ok());
}

TEST_CASE("the live keys: can.fd, tick.trigger_timeout_ms, live", "[config]") {
  const auto def = load_config(kExample);
  REQUIRE(def.ok());
  CHECK_FALSE(def.config.can_fd);
  CHECK(def.config.tick.trigger_timeout() == 10 * def.config.tick.period_ns);
  CHECK_FALSE(def.config.live.lock_memory);
  CHECK(def.config.live.realtime_priority == 0);
  std::string t = mutate("  interfaces: [can0]", "  interfaces: [can0]\n  fd: true");
  t = replace_in(t, "  max_gap_s: 5", "  max_gap_s: 5\n  trigger_timeout_ms: 250");
  t += "\nlive:\n  lock_memory: true\n  realtime_priority: 40\n  restart_bus_off: true\n"
       "  state_save_period_s: 15.5\n  rx_buffer_bytes: 0x100000\n";
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) INFO(e.to_string());
  REQUIRE(res.ok());
  CHECK(res.config.can_fd);
  CHECK(res.config.tick.trigger_timeout() == 250'000'000);
  CHECK(res.config.live.lock_memory);
  CHECK(res.config.live.realtime_priority == 40);
  CHECK(res.config.live.restart_bus_off);
  CHECK(def.config.live.state_save_period_s == 60.0);
  CHECK(res.config.live.state_save_period_s == 15.5);
  CHECK(def.config.live.rx_buffer_bytes == 0);
  CHECK(res.config.live.rx_buffer_bytes == 0x100000);
  one_error(example_text() + "\nlive:\n  realtime_priority: 100\n", "expected an integer 0..99");
  // file:line:col of the value, and what was expected.
  const auto e = one_error(example_text() + "\nlive:\n  state_save_period_s: 0\n",
                           "expected a positive number for 'live.state_save_period_s', got 0");
  CHECK(e.line > 200);
  one_error(example_text() + "\nlive:\n  state_save_period_s: .nan\n",
            "expected a finite number for 'live.state_save_period_s'");
  one_error(example_text() + "\nlive:\n  rx_buffer_bytes: 1000000000\n",
            "expected an integer 0..268435456 for 'live.rx_buffer_bytes'");
  one_error(example_text() + "\nlive:\n  lock_memroy: true\n", "unknown key 'lock_memroy'");
}

TEST_CASE("a trigger frame is named by message or id", "[config]") {
  auto res = load_config_text(
      mutate("  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS}"),
      kExample);
  REQUIRE(res.ok());
  REQUIRE(res.config.tick.triggered);
  REQUIRE(res.config.tick.trigger_id == 0x0B0);
  one_error(
      mutate("  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: WHEEL_SPEEDS, id: 3}"),
      "exactly one of 'message' or 'id'");
}

TEST_CASE("all errors of a file are reported in one pass", "[config]") {
  std::string t = mutate("  mass_kg: 2949", "  mass_kg: -1\n  colour: red");
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 2);
}

TEST_CASE("an unreadable file is an error, not an exception", "[config]") {
  const auto res = load_config("/nonexistent/vehicle.yaml");
  REQUIRE(res.errors.size() == 1);
  REQUIRE(res.errors[0].to_string().find("cannot read configuration") != std::string::npos);
}

TEST_CASE("the torque model and its parameters load and are checked", "[config][torque]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& p = res.config.pipeline;
  REQUIRE(p.torque.model == tcestd::est::TorqueModel::kEkfUi);
  REQUIRE(p.radius_comp.n_f1_s4_per_m == Approx(3.0e-4));
  REQUIRE(p.slip_comp.slip_speed_factor == Approx(0.5));
  REQUIRE(p.ekf.model.slip_speed_factor == Approx(0.5));  // shared with the EKF-UI's (5.10)
  REQUIRE(p.ekf.model.mass_kg == 2949.0);                 // shared from 'vehicle'
  REQUIRE(p.ekf.model.rear_inertia_kgm2 == Approx(1.6));
  REQUIRE(p.ekf.sample_time_s == Approx(0.01));  // from the tick period
  for (const char* m : {"ctm1", "ctm2", "ctm3"}) {
    const auto r = load_config_text(
        mutate("    model: ekf_ui ", std::string("    model: ") + m + " "), kExample);
    REQUIRE(r.ok());
    REQUIRE(r.config.pipeline.torque.model != tcestd::est::TorqueModel::kEkfUi);
  }
  // Coefficients of (4.19) are free in sign (seed-notes 13).
  const auto neg =
      load_config_text(mutate("    n_f1_s4_per_m: 3.0e-4", "    n_f1_s4_per_m: -2.0e-4"), kExample);
  REQUIRE(neg.ok());
  REQUIRE(neg.config.pipeline.radius_comp.n_f1_s4_per_m == Approx(-2.0e-4));
  // The EKF-UI's input model: the published recursion by default, the random walk on request.
  REQUIRE(p.ekf.input_model == tcestd::est::EkfInputModel::kUnknownInput);
  REQUIRE(p.ekf.sd_model_error_rel == 0.0);
  const auto rw = load_config_text(
      mutate("    input_model: unknown_input ", "    input_model: random_walk "), kExample);
  REQUIRE(rw.ok());
  REQUIRE(rw.config.pipeline.ekf.input_model == tcestd::est::EkfInputModel::kRandomWalk);
  REQUIRE(rw.config.pipeline.ekf.process_sd_t_f_nm == Approx(20.0));
  REQUIRE(rw.config.pipeline.ekf.initial_sd_t_f_nm == Approx(500.0));
}

TEST_CASE("torque configuration mistakes are errors at their position", "[config][torque]") {
  const std::string t = mutate("    model: ekf_ui ", "    model: ekf ");
  const auto e = one_error(t,
                           "unknown torque model 'ekf' for 'estimators.torque.model' "
                           "(expected ctm1 | ctm2 | ctm3 | ekf_ui)");
  REQUIRE(e.line == line_of(t, "model: ekf "));
  one_error(mutate("    off_mps2: 0.05", "    off_mps2: 0.5"), "must not exceed 'on_mps2'");
  one_error(
      mutate("    meas_sd_v_mps: 1.0e-3", "    meas_sd_v_mps: 0"),
      "expected a standard deviation of at least 1e-06 for 'estimators.ekf_ui.meas_sd_v_mps'");
  one_error(mutate("    max_consecutive_rejections: 10", "    max_consecutive_rejections: 2.5"),
            "expected a whole number");
  one_error(mutate("    input_model: unknown_input ", "    input_model: randomwalk "),
            "expected one of unknown_input | random_walk for 'estimators.ekf_ui.input_model'");
  one_error(
      mutate("    process_sd_t_f_nm: 20.0", "    process_sd_t_f_nm: 0"),
      "expected a standard deviation of at least 1e-06 for 'estimators.ekf_ui.process_sd_t_f_nm'");
  one_error(mutate("    sd_model_error_rel: 0.0", "    sd_model_error_rel: -0.1"),
            "expected a number >= 0 for 'estimators.ekf_ui.sd_model_error_rel'");
  one_error(mutate("    slip_speed_factor: 0.5", "    slip_speed_factor: -1"),
            "expected a number >= 0 for 'estimators.slip_compensation.slip_speed_factor'");
  one_error(mutate("    innovation_gate_sd: 5.0", "    innovation_gate_sds: 5.0"),
            "unknown key 'innovation_gate_sds' in 'estimators.ekf_ui'");
  one_error(mutate("  rear_inertia_kgm2: 1.6", "  rear_inertia_kgm2: 0"),
            "expected a positive number for 'vehicle.rear_inertia_kgm2'");
}

TEST_CASE("the fused torque's parameters load and are checked", "[config][friction]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& f = res.config.pipeline.friction;
  CHECK(f.fuse);
  CHECK(f.fusion.min_slip_rpm == Approx(1.0));
  CHECK(f.fusion.initial_bias_sd_nm == Approx(200.0));
  CHECK(f.fusion.min_bias_sd_nm == Approx(5.0));
  CHECK(f.fusion.bias_time_constant_samples == Approx(2000.0));
  const auto m =
      load_config_text(mutate("      min_bias_sd_nm: 5 ", "      min_bias_sd_nm: 12 "), kExample);
  REQUIRE(m.ok());
  CHECK(m.config.pipeline.friction.fusion.min_bias_sd_nm == Approx(12.0));
  const std::string t = mutate("      initial_bias_sd_nm: 200 ", "      initial_bias_sd_nm: -3 ");
  const auto e = one_error(t,
                           "expected a number >= 0 for "
                           "'estimators.friction.fusion.initial_bias_sd_nm'");
  REQUIRE(e.line == line_of(t, "initial_bias_sd_nm: -3"));
  one_error(
      mutate("      bias_time_constant_samples: 2000 ", "      bias_time_constant_samples: 0.5 "),
      "'estimators.friction.fusion.bias_time_constant_samples' must be at least 1");
}

TEST_CASE("the touchpoint section loads into the pipeline parameters", "[config][touchpoint]") {
  const auto res = load_config(kExample);
  REQUIRE(res.ok());
  const auto& tp = res.config.pipeline.touchpoint;
  CHECK(tp.scheme == tcestd::est::TouchpointScheme::kAdaptive);
  CHECK(tp.friction.model == tcestd::est::FrictionModel::kMgkf);
  CHECK(tp.friction.static_velocity_mps == Approx(2e-5));
  // K identified by calibrate-actuator overrides (2.15) (docs/touchpoint.md).
  CHECK(tp.actuator.load_stiffness_nm_per_rad == Approx(0.0398));
  // The cam's profile (3.3) and the tangent's angle (docs/touchpoint.md).
  CHECK(tp.actuator.cam_poly_m[1] == Approx(0.016));
  CHECK(tp.actuator.cam_poly_m[3] == Approx(0.002315));
  CHECK(tp.actuator.operating_cam_rad == Approx(0.6795));
  CHECK(tp.trigger.slip_max_rpm == Approx(300.0));
  CHECK(tp.adaptive.gamma == Approx(0.05));
  CHECK(tp.backstepping.forgetting == Approx(0.99));
  CHECK(tp.period_s == Approx(0.01));
  // The actuator section reaches the stage.
  CHECK(tp.actuator.cam_sensor_gain_v_per_rad == Approx(3.0));
  const auto bs =
      load_config_text(mutate("    scheme: adaptive ", "    scheme: backstepping "), kExample);
  REQUIRE(bs.ok());
  CHECK(bs.config.pipeline.touchpoint.scheme == tcestd::est::TouchpointScheme::kBackstepping);
  const auto poly = load_config_text(mutate("      # cam_poly_m: [0.0, 0.01, 0.0, 0.0]",
                                            "      cam_poly_m: [0.0, 0.01, 1.0e-4, 0.0]"),
                                     kExample);
  REQUIRE(poly.ok());
  CHECK(poly.config.pipeline.touchpoint.backstepping.cam_poly[2] == Approx(1e-4));
}

TEST_CASE("touchpoint mistakes are refused at their position", "[config][touchpoint]") {
  std::string t = mutate("    scheme: adaptive ", "    scheme: adaptiv ");
  auto e = one_error(t,
                     "expected one of adaptive | backstepping | direct | off for "
                     "'estimators.touchpoint.scheme', got 'adaptiv'");
  CHECK(e.line == line_of(t, "    scheme: adaptiv "));
  one_error(
      mutate("      model: mgkf", "      model: stribeck"),
      "expected one of none | coulomb | gkf | mgkf for 'estimators.touchpoint.friction.model'");
  t = mutate("      gamma: 0.05", "      gamma: 2.0");
  e = one_error(t, "'estimators.touchpoint.adaptive.gamma' in (0, 2)");
  CHECK(e.line == line_of(t, "      gamma: 2.0"));
  one_error(mutate("      gamma: 0.05", "      gamma: 0"), "expected a positive number");
  t = mutate("      slip_max_rpm: 300", "      slip_max_rpm: -6");
  e = one_error(t, "trigger.slip_min_rpm' must be below 'slip_max_rpm'");
  CHECK(e.line == line_of(t, "      slip_max_rpm: -6"));
  one_error(mutate("  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]", "  cam_poly_m: [0.0, 0.016]"),
            "expected four finite numbers [h0 (m), h1 (m/rad) > 0");
  one_error(mutate("  cam_poly_m: [0.0, 0.016, -0.006917, 0.002315]",
                   "  cam_poly_m: [0.0, -0.016, 0, 0]"),
            "for 'actuator.cam_poly_m'");
  one_error(mutate("  operating_cam_rad: 0.6795", "  operating_cam_rad: -1"),
            "expected a positive number for 'actuator.operating_cam_rad'");
  one_error(mutate("  load_stiffness_nm_per_rad: 0.0398", "  load_stiffness_nm_per_rad: -0.03"),
            "expected a number >= 0 for 'actuator.load_stiffness_nm_per_rad'");
  one_error(mutate("      motor_voltage_max_v: 12.0", "      motor_voltage_max_v: -20.0"),
            "must not exceed 'motor_voltage_max_v'");
  one_error(mutate("      forgetting: 0.99 ", "      forgetting: 1.2 "), "a number in (0, 1]");
  one_error(mutate("    touchpoint_max_m: 2.5e-3", "    touchpoint_max_m: 0.9e-3"),
            "'estimators.touchpoint.touchpoint_min_m' must be below 'touchpoint_max_m'");
  one_error(mutate("    touchpoint_max_m: 2.5e-3", "    touchpoint_max_m: 1.4e-3"),
            "'actuator.nominal_touchpoint_m' lies outside");
  one_error(mutate("    # initial_touchpoint_m: 1.5e-3", "    initial_touchpoint_m: 3.0e-3"),
            "must lie within");
  one_error(mutate("      # cam_poly_m: [0.0, 0.01, 0.0, 0.0]", "      cam_poly_m: [0.0, 0.01]"),
            "expected four finite numbers");
  one_error(mutate("      stribeck_exponent: 2", "      stribeck_exponet: 2"),
            "unknown key 'stribeck_exponet' in 'estimators.touchpoint.friction'");
  t = mutate("      mode: table ", "      mode: release ");
  e = one_error(t, "expected one of table | release_slip for 'estimators.touchpoint.trigger.mode'");
  CHECK(e.line == line_of(t, "      mode: release "));
  one_error(mutate("      min_release_speed_mps: 2.0e-5", "      min_release_speed_mps: -2.0e-5"),
            "'estimators.touchpoint.trigger.min_release_speed_mps'");
  one_error(mutate("      ball_beyond_estimate_m: 0.0", "      ball_beyond_estimate_m: 0.01"),
            "'estimators.touchpoint.trigger.ball_beyond_estimate_m'");
  one_error(mutate("      settle_tau_s: 0.0 ", "      settle_tau_s: -0.02 "),
            "'estimators.touchpoint.adaptive.settle_tau_s'");
}

TEST_CASE("the release-slip trigger and the settling filter load from their keys",
          "[config][touchpoint]") {
  const auto base = load_config(kExample);
  REQUIRE(base.ok());
  CHECK(base.config.pipeline.touchpoint.trigger.mode == tcestd::est::TriggerMode::kTable);
  CHECK(base.config.pipeline.touchpoint.adaptive.settle_tau_s == 0.0);
  const std::string t = replace_in(mutate("      mode: table ", "      mode: release_slip "),
                                   "      settle_tau_s: 0.0 ", "      settle_tau_s: 0.02 ");
  const auto res = load_config_text(t, kExample);
  REQUIRE(res.ok());
  const auto& tp = res.config.pipeline.touchpoint;
  CHECK(tp.trigger.mode == tcestd::est::TriggerMode::kReleaseSlip);
  CHECK(tp.trigger.min_release_speed_mps == Approx(2e-5));
  CHECK(tp.adaptive.settle_tau_s == Approx(0.02));
}

// ---- tolerant DBC reading with a strict core (docs/dbc.md)
// ---------------------------------------

namespace {

std::string example_dbc_text() {
  std::ifstream f(kExampleDbc, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The example with a second DBC file beside its own.
std::string with_second_dbc(const std::string& path) {
  return mutate("dbc: example_4wd.dbc", "dbc: [example_4wd.dbc, " + path + "]");
}

struct DbcCase {
  const char* category;
  const char* text;  // messages the example configuration does not use
  std::size_t problems;
  const char* first;  // part of the first warning
};

// One small case per kind of departure real files show (the categories of docs/dbc.md).
const DbcCase kDbcCases[] = {
    {"a name that begins with a digit",
     "BO_ 1275 2017_5: 8 XXX\n SG_ 5_SEC_DISABLE_TIMER : 45|3@0+ (1,0) [0|7] \"\" XXX\n", 2,
     "'2017_5' begins with a digit"},
    {"a signal outside its frame",
     "BO_ 1300 MZ: 8 XXX\n SG_ NEW_SIGNAL_4 : 56|5@0+ (1,0) [0|255] \"\" XXX\n", 1,
     "'NEW_SIGNAL_4' is dropped"},
    {"CM_ and VAL_ about what the file lacks",
     "BO_ 1301 CH: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\n"
     "CM_ SG_ 1492 LEAD_CAR \"x\";\nVAL_ 1301 B 1 \"x\" ;\n",
     2, "no message has id 1492"},
    {"a CM_ without its ';'",
     "BO_ 1302 CMV: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nCM_ SG_ 1302 A \"text\"\n", 1,
     "expected ';' at the end of the CM_ statement"},
    {"a VAL_ without its ';'",
     "BO_ 1303 VV: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nVAL_ 1303 A 0 \"off\" 1 \"on\"\n",
     1, "expected ';' at the end of the VAL_ statement"},
    {"a statement of an unknown keyword",
     "BO_ 1304 UK: 8 XXX\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" XXX\nFOO_ 1304 \"x\";\n", 1,
     "expected a DBC keyword"},
    {"a lowercase multiplexor",
     "BO_ 1305 MX: 8 XXX\n SG_ Mp m : 6|2@1+ (1,0) [0|3] \"\" XXX\n"
     " SG_ Code m2 : 0|6@1+ (1,0) [0|63] \"\" XXX\n",
     1, "a lowercase 'm' without a value is read as 'M'"},
};

}  // namespace

TEST_CASE("a DBC problem no input uses is a warning; strict mode keeps it an error",
          "[config][dbc]") {
  const TempDir tmp;
  for (const DbcCase& k : kDbcCases) {
    INFO(k.category);
    const std::string path = tmp.write("extra.dbc", k.text);
    const std::string t = with_second_dbc(path);
    const auto res = load_config_text(t, kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.ok());
    REQUIRE(res.warnings.size() == k.problems);
    CHECK(res.warnings[0].file == path);
    CHECK(res.warnings[0].line >= 1);
    CHECK(res.warnings[0].message.find(k.first) != std::string::npos);
    REQUIRE(res.config.dbc_warnings.size() == 2);
    CHECK(res.config.dbc_warnings[1].warnings.size() == k.problems);
    CHECK(tcestd::config::dbc_warning_summary(res.config) ==
          std::vector<std::string>{path + ": " + std::to_string(k.problems) + " DBC warning" +
                                   (k.problems == 1 ? "" : "s") + " (check-config lists them)"});
    // --strict-dbc and the configuration key: every problem is an error, as it always was.
    const auto strict = load_config_text(t, kExample, {true});
    CHECK_FALSE(strict.ok());
    CHECK(strict.errors.size() == k.problems);
    CHECK(strict.errors.at(0).message.find(k.first) != std::string::npos);
    CHECK(strict.warnings.empty());
    const auto keyed = load_config_text("strict_dbc: true\n" + t, kExample);
    CHECK(keyed.errors.size() == k.problems);
    CHECK(keyed.config.strict_dbc);
  }
  const auto clean = load_config_text(
      mutate("dbc: example_4wd.dbc", "strict_dbc: false\ndbc: example_4wd.dbc"), kExample);
  CHECK(clean.ok());
  CHECK(clean.warnings.empty());
  CHECK(tcestd::config::dbc_warning_summary(clean.config).empty());
  one_error(mutate("dbc: example_4wd.dbc", "strict_dbc: maybe\ndbc: example_4wd.dbc"),
            "strict_dbc");
}

TEST_CASE("a DBC problem in a message an input or the trigger uses is an error", "[config][dbc]") {
  const TempDir tmp;
  // A dropped signal beside the one the input reads: the message is read strictly.
  std::string dbc = replace_in(example_dbc_text(), " SG_ WHL_SPD_FL :",
                               " SG_ OUTSIDE : 60|8@1+ (1,0) [0|0] \"\" TCESTD\n SG_ WHL_SPD_FL :");
  // A digit name in a message nothing uses: a warning.
  dbc = replace_in(dbc, " SG_ GNSS_SPEED :",
                   " SG_ 9LIVES : 16|8@1+ (1,0) [0|0] \"\" X\n"
                   " SG_ GNSS_SPEED :");
  const std::string path = tmp.write("used.dbc", dbc);
  std::string t = mutate("dbc: example_4wd.dbc", "dbc: " + path);
  auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == path);
  CHECK(res.errors[0].line == line_of(dbc, " SG_ OUTSIDE"));
  CHECK(res.errors[0].message.find("'OUTSIDE' is dropped (in message 'WHEEL_SPEEDS', which the "
                                   "configuration uses)") != std::string::npos);
  REQUIRE(res.warnings.size() == 1);
  CHECK(res.warnings[0].line == line_of(dbc, " SG_ 9LIVES"));

  // The tick trigger uses the message too.
  t = replace_in(t, "  # trigger: {message: WHEEL_SPEEDS}", "  trigger: {message: GNSS_REF}");
  res = load_config_text(t, kExample);
  REQUIRE(res.errors.size() == 2);
  CHECK(res.errors[1].message.find("in message 'GNSS_REF', which the configuration uses") !=
        std::string::npos);
  CHECK(res.warnings.empty());
}

TEST_CASE("a calibration reference into a message with a DBC problem is refused", "[config][dbc]") {
  const TempDir tmp;
  const std::string dbc = replace_in(example_dbc_text(), " SG_ GNSS_SPEED :",
                                     " SG_ 9LIVES : 16|8@1+ (1,0) [0|0] \"\" X\n SG_ GNSS_SPEED :");
  const std::string path = tmp.write("ref.dbc", dbc);
  const auto res = load_config_text(mutate("dbc: example_4wd.dbc", "dbc: " + path), kExample);
  REQUIRE(res.ok());
  REQUIRE(res.warnings.size() == 1);
  std::string why;
  CHECK_FALSE(tcestd::config::find_dbc_signal(res.config, "GNSS_REF", "GNSS_SPEED", why));
  CHECK(why.find(path + ":" + std::to_string(line_of(dbc, " SG_ 9LIVES")) + ":6: ") == 0);
  CHECK(why.find("in message 'GNSS_REF', which the reference uses") != std::string::npos);
  CHECK(tcestd::config::find_dbc_signal(res.config, "TC_TORQUE_SENSOR", "FRONT_SHAFT_TORQUE", why));
}

TEST_CASE("every DBC of the corpus loads beside the example, with its counted warnings",
          "[config][dbc][real]") {
  // The counts are those of tests/dbc/corpus_warnings.txt; the inputs name the example's DBC,
  // so messages of the same name in a corpus file do not make them ambiguous.
  std::ifstream table(TCESTD_SOURCE_DIR "/tests/dbc/corpus_warnings.txt");
  REQUIRE(table.good());
  std::string t = example_text();
  for (auto pos = t.find("{message: "); pos != std::string::npos;
       pos = t.find("{message: ", pos + 1))
    t.replace(pos, 10, "{dbc: example_4wd.dbc, message: ");
  std::string line;
  std::size_t files = 0;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string file;
    std::size_t count = 0;
    REQUIRE(ss >> file >> count);
    const std::string path = TCESTD_SHARED_DIR "/data/" + file;
    INFO(path);
    const auto res = load_config_text(
        replace_in(t, "dbc: example_4wd.dbc", "dbc: [example_4wd.dbc, " + path + "]"), kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    CHECK(res.ok());
    CHECK(res.warnings.size() == count);
    ++files;
  }
  CHECK(files >= 42);
}

// --- Layers: a file over its `base` (docs/configuration.md, "Layers") ---

TEST_CASE("a calibration over its base takes its values and keeps the rest") {
  const TempDir tmp;
  const std::string cal = tmp.write(
      "cal.yaml", "schema_version: 1\nbase: " + kExample +
                      "\nprovenance:\n  tcestd_version: 0.1\n  logs:\n    - {path: cal.log, "
                      "sha256: ab12}\ntires:\n  longitudinal_stiffness_front_n: 1.9e5\n"
                      "estimators:\n  clutch_state:\n    slip_threshold_rpm: 7.5\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& c = res.config;
  CHECK(c.pipeline.ctm1.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.ekf.model.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.clutch.slip_threshold_rpm == 7.5);
  // The rest from the base: its other clutch-state key, its rear stiffness, its DBC.
  const auto base = load_config(kExample);
  REQUIRE(base.ok());
  CHECK(c.pipeline.clutch.hysteresis_rpm == base.config.pipeline.clutch.hysteresis_rpm);
  CHECK(c.pipeline.ekf.model.stiffness_rear_n == base.config.pipeline.ekf.model.stiffness_rear_n);
  CHECK(c.pipeline.ctm1.stiffness_front_n != base.config.pipeline.ctm1.stiffness_front_n);
  // The base names no pair of the speed's own (4.10)-(4.11): the speed follows the torque pair.
  CHECK(c.pipeline.speed.stiffness_front_n == 1.9e5);
  CHECK(c.pipeline.speed.stiffness_rear_n == base.config.pipeline.speed.stiffness_rear_n);
  CHECK(c.role(Role::kCamPosition).configured);
  REQUIRE(c.layers.size() == 2);
  CHECK(c.layers[0].path == cal);
  CHECK(c.layers[1].path == kExample);
  CHECK(c.layers[1].provenance.empty());
  const std::vector<std::string> want{"tcestd_version: 0.1", "logs[0].path: cal.log",
                                      "logs[0].sha256: ab12"};
  CHECK(c.layers[0].provenance == want);
  CHECK(base.config.layers.size() == 1);
}

TEST_CASE("rolling resistance at the wheels and the differentials' efficiencies") {
  const auto body = load_config(kExample);
  REQUIRE(body.ok());
  const auto& pb = body.config.pipeline;
  CHECK(!pb.driveline.rolling_at_wheels);
  CHECK(pb.speed.rolling_a == 0.0136);
  CHECK(pb.ekf.model.front_rolling_a_n == 0.0);
  std::string text =
      replace_in(example_text(), "rolling_resistance: body", "rolling_resistance: wheels");
  text = replace_in(text, "front_diff_efficiency: 1.0", "front_diff_efficiency: 0.97");
  const auto res = load_config_text(text, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& p = res.config.pipeline;
  // (4.7) per axle at the static loads (L_f 1.60, L_r 1.95 m), none on the body.
  const double fz_f = 2949.0 * 9.80665 * 1.95 / 3.55, fz_r = 2949.0 * 9.80665 - fz_f;
  CHECK(p.speed.rolling_a == 0.0);
  CHECK(p.ekf.model.rolling_a == 0.0);
  CHECK(p.ekf.model.front_rolling_a_n == Approx(0.0136 * fz_f));
  CHECK(p.ctm1.front_rolling_a_n == Approx(0.0136 * fz_f));
  CHECK(p.ekf.model.rear_rolling_a_n == Approx(0.0136 * fz_r));
  CHECK(p.ekf.model.rear_rolling_b_n_s2_per_m2 == Approx(5.18e-7 * fz_r));
  CHECK(p.ctm1.front_diff_efficiency == 0.97);
  CHECK(p.ekf.model.front_diff_efficiency == 0.97);
  CHECK(p.ekf.model.rear_diff_efficiency == 1.0);
  one_error(replace_in(example_text(), "rolling_resistance: body", "rolling_resistance: axle"),
            "expected one of body | wheels for 'vehicle.rolling_resistance', got 'axle'");
  one_error(replace_in(example_text(), "rear_diff_efficiency: 1.0", "rear_diff_efficiency: 1.2"),
            "rear_diff_efficiency");
}

TEST_CASE("the speed (4.11) takes the torque pair unless it has a pair of its own") {
  auto load_text = [](const std::string& text) {
    const auto res = load_config_text(text, kExample);
    for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
    REQUIRE(res.ok());
    return res.config.pipeline;
  };
  std::string text = replace_in(example_text(), "longitudinal_stiffness_front_n: 2.5e5",
                                "longitudinal_stiffness_front_n: 1.1e5");
  text = replace_in(text, "longitudinal_stiffness_rear_n: 2.5e5",
                    "longitudinal_stiffness_rear_n: 1.2e5");
  text = replace_in(text, "wheel_speed_lag_s: 0.0", "wheel_speed_lag_s: 0.02");
  const auto own = load_text(replace_in(text, "longitudinal_stiffness_rear_n: 1.2e5",
                                        "longitudinal_stiffness_rear_n: 1.2e5\n"
                                        "  speed_stiffness_front_n: 2.1e5\n"
                                        "  speed_stiffness_rear_n: 2.2e5\n"));
  CHECK(own.speed.stiffness_front_n == 2.1e5);
  CHECK(own.speed.stiffness_rear_n == 2.2e5);
  CHECK(own.ctm1.stiffness_front_n == 1.1e5);
  CHECK(own.ekf.model.stiffness_front_n == 1.1e5);
  CHECK(own.ekf.model.stiffness_rear_n == 1.2e5);
  CHECK(own.speed.wheel_speed_lag_s == 0.02);
  const auto shared = load_text(text);
  CHECK(shared.speed.stiffness_front_n == 1.1e5);
  CHECK(shared.speed.stiffness_rear_n == 1.2e5);
  CHECK(shared.ekf.model.stiffness_rear_n == 1.2e5);
}
TEST_CASE("an error in a layer names that layer's file and its own line") {
  const TempDir tmp;
  // The base is the example with a bad value; the overlay has its own bad value further down.
  const std::string bad_base =
      replace_in(example_text(), "  rolling_a: 0.0136 ", "  rolling_a: -1 ");
  const std::string base = tmp.write("design.yaml", bad_base);
  std::filesystem::copy_file(TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc",
                             tmp.path() + "/example_4wd.dbc");
  const std::string cal =
      tmp.write("cal.yaml", "base: design.yaml\ntires:\n  longitudinal_stiffness_rear_n: -5\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.errors.size() == 2);
  const auto in = [&](const std::string& file) {
    return std::find_if(res.errors.begin(), res.errors.end(),
                        [&](const auto& e) { return e.file == file; });
  };
  REQUIRE(in(base) != res.errors.end());
  CHECK(in(base)->line == line_of(bad_base, "  rolling_a: -1"));
  CHECK(in(base)->message.find("rolling_a") != std::string::npos);
  REQUIRE(in(cal) != res.errors.end());
  CHECK(in(cal)->line == 3);
  CHECK(in(cal)->message.find("longitudinal_stiffness_rear_n") != std::string::npos);
}

TEST_CASE("an unknown or duplicate key in a layer is reported in that layer") {
  const TempDir tmp;
  const std::string cal = tmp.write(
      "cal.yaml", "base: " + kExample + "\ntires:\n  longitudinal_stifness_front_n: 2e5\n");
  const auto res = load_config(cal);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == cal);
  CHECK(res.errors[0].line == 3);
  CHECK(res.errors[0].message.find("unknown key 'longitudinal_stifness_front_n'") !=
        std::string::npos);
  const std::string dup =
      tmp.write("dup.yaml", "base: " + kExample + "\ntires:\n  rolling_x: 1\n  rolling_x: 2\n");
  const auto r2 = load_config(dup);
  REQUIRE(!r2.ok());
  CHECK(r2.errors[0].file == dup);
  CHECK(r2.errors[0].line == 4);
  CHECK(r2.errors[0].message.find("first at line 3") != std::string::npos);
}

TEST_CASE("a chain of bases that returns to itself, a missing base and a bad base are refused") {
  const TempDir tmp;
  const std::string a = tmp.write("a.yaml", "base: b.yaml\n");
  tmp.write("b.yaml", "# the second file\nbase: a.yaml\n");
  auto res = load_config(a);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].file == tmp.path() + "/b.yaml");
  CHECK(res.errors[0].line == 2);
  CHECK(res.errors[0].message.find("already in this chain of bases") != std::string::npos);

  const std::string self = tmp.write("self.yaml", "base: self.yaml\n");
  CHECK(!load_config(self).ok());

  const std::string missing = tmp.write("m.yaml", "inputs: {}\nbase: nowhere.yaml\n");
  res = load_config(missing);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].line == 2);
  CHECK(res.errors[0].message.find("cannot read base configuration") != std::string::npos);
  CHECK(res.errors[0].message.find("nowhere.yaml") != std::string::npos);

  const std::string list = tmp.write("l.yaml", "base: [x.yaml]\n");
  res = load_config(list);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message == "expected a configuration file name for 'base'");

  const std::string dir = tmp.write("d.yaml", "base: " + tmp.path() + "\n");
  res = load_config(dir);
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message.find("expected a regular file") != std::string::npos);

  // Nine files in a chain: one more than kMaxConfigLayers.
  for (int i = 0; i < 9; ++i)
    tmp.write("c" + std::to_string(i) + ".yaml", "base: c" + std::to_string(i + 1) + ".yaml\n");
  res = load_config(tmp.path() + "/c0.yaml");
  REQUIRE(res.errors.size() == 1);
  CHECK(res.errors[0].message.find("more than 8 files") != std::string::npos);
}

TEST_CASE("a schema_version newer than this tcestd reads is refused, never misread") {
  auto e = one_error("schema_version: 2\n" + example_text(), "written for a newer tcestd");
  CHECK(e.line == 1);
  e = one_error("schema_version: one\n" + example_text(), "expected a whole number from 1");
  CHECK(e.line == 1);
  const auto res = load_config_text("schema_version: 1\n" + example_text(), kExample);
  CHECK(res.ok());
  // In a base too, named with its file.
  const TempDir tmp;
  const std::string base = tmp.write("base.yaml", "schema_version: 7\nbase: " + kExample + "\n");
  const std::string top = tmp.write("top.yaml", "base: base.yaml\n");
  const auto r2 = load_config(top);
  REQUIRE(r2.errors.size() == 1);
  CHECK(r2.errors[0].file == base);
  CHECK(r2.errors[0].line == 1);
}

TEST_CASE("a base's DBC file is found beside the base, wherever the overlay lies") {
  const TempDir tmp;
  std::filesystem::create_directory(tmp.path() + "/vehicle");
  const std::string dbc = TCESTD_SOURCE_DIR "/config/examples/example_4wd.dbc";
  std::filesystem::copy_file(dbc, tmp.path() + "/vehicle/example_4wd.dbc");
  tmp.write("vehicle/design.yaml", example_text());
  const std::string cal = tmp.write("cal.yaml", "base: vehicle/design.yaml\n");
  const auto res = load_config(cal);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  REQUIRE(res.config.dbc_paths.size() == 1);
  CHECK(res.config.dbc_paths[0] == tmp.path() + "/vehicle/example_4wd.dbc");
  // An overlay that names a DBC names it beside itself.
  const std::string cal2 =
      tmp.write("cal2.yaml", "base: vehicle/design.yaml\ndbc: example_4wd.dbc\n");
  const auto r2 = load_config(cal2);
  REQUIRE(!r2.ok());
  CHECK(r2.errors[0].file == cal2);
  CHECK(r2.errors[0].message.find(tmp.path() + "/example_4wd.dbc") != std::string::npos);
}

TEST_CASE("per-wheel TPMS roles load as pressures in kPa") {
  const std::string roles =
      "  tire_pressure_fl: {id: 0x3E1, start_bit: 0, length: 16, byte_order: intel, signed: false,"
      " factor: 0.1, offset: 0, unit: kPa, period_ms: 1000}\n"
      "  tire_pressure_rr: {id: 0x3E1, start_bit: 16, length: 16, byte_order: intel, signed: false,"
      " factor: 0.1, offset: 0, unit: kPa, period_ms: 1000}\n";
  const auto res =
      load_config_text(mutate("  brake_switch:\n", roles + "  brake_switch:\n"), kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& fl = res.config.role(Role::kTirePressureFl);
  REQUIRE(fl.configured);
  CHECK(fl.source.si_scale == Approx(1000.0));
  CHECK(res.config.role(Role::kTirePressureRr).configured);
  CHECK_FALSE(res.config.role(Role::kTirePressureFr).configured);
  // A pressure role with a speed unit is refused, as for the axle roles.
  std::string bad = roles;
  bad.replace(bad.find("unit: kPa"), 9, "unit: m/s");
  CHECK(!load_config_text(mutate("  brake_switch:\n", bad + "  brake_switch:\n"), kExample).ok());
}

namespace {
// The example with an `integrity` list for ENGINE (0x1A0: ENG_TORQUE, TORQUE_RATIO, GEAR in
// bits 0-35), `entry` being the list's text.
std::string with_integrity(const std::string& entry) {
  return example_text() + "\nintegrity:\n" + entry;
}
const std::string kEngineEntry =
    "  - message: ENGINE\n"
    "    counter: {start_bit: 40, length: 4}\n"
    "    checksum: {algorithm: crc8_sae_j1850, start_bit: 56, length: 8, data_id: 0x1A0}\n";
}  // namespace

TEST_CASE("message integrity loads per message with the algorithm's defaults", "[config]") {
  const std::string t = with_integrity(
      kEngineEntry +
      "  - {id: 0x2C0, counter: {start_bit: 40, length: 4, wrap: 14},\n"
      "     checksum: {algorithm: sum, start_bit: 63, length: 8, byte_order: motorola,\n"
      "                init: 0x21, bytes: [0, 5], include_id: true, include_length: true}}\n");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& in = res.config.integrity;
  REQUIRE(in.size() == 2);
  CHECK(in[0].name == "ENGINE");
  CHECK(in[0].id == 0x1A0);
  CHECK(in[0].spec.counter.present);
  CHECK(in[0].spec.counter.wrap == 15);
  CHECK(in[0].spec.checksum.algorithm == tcestd::can::ChecksumAlgorithm::kCrc8SaeJ1850);
  CHECK(in[0].spec.checksum.init == 0xFF);
  CHECK(in[0].spec.checksum.xor_out == 0xFF);
  CHECK(in[0].spec.checksum.covered_bytes == 0x7F);
  CHECK(in[0].spec.checksum.has_data_id);
  CHECK(in[1].name == "0x2C0");
  CHECK(in[1].spec.counter.wrap == 14);
  CHECK(in[1].spec.checksum.init == 0x21);
  CHECK(in[1].spec.checksum.covered_bytes == 0x3F);
  CHECK(in[1].spec.checksum.include_id);
  CHECK(res.config.outputs.integrity);
  CHECK(res.config.outputs.integrity_id == 0x6A7);
}

TEST_CASE("bad message integrity stops at file:line:col", "[config]") {
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n"
        "    counter: {start_bit: 56, length: 4}\n"
        "    checksum: {algorithm: crc8_h2f, start_bit: 56, length: 8}\n");
    const auto e = one_error(t, "'integrity[0]' of ENGINE: the counter overlaps the checksum");
    CHECK(e.line == line_of(t, "    counter: {start_bit: 56"));
    CHECK(e.column == 14);
  }
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n    checksum: {algorithm: crc32, start_bit: 56, length: 8}\n");
    const auto e = one_error(t,
                             "expected one of sum | xor | crc8_sae_j1850 | crc8_h2f | "
                             "crc16_ccitt for 'integrity[0].checksum.algorithm', got 'crc32'");
    CHECK(e.line == line_of(t, "algorithm: crc32"));
  }
  one_error(with_integrity("  - message: ENGINE\n"
                           "    checksum: {algorithm: crc16_ccitt, start_bit: 56, length: 8}\n"),
            "a CRC-16 needs a checksum field of 16 bits (8 bytes)");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4, wrap: 16}\n"),
            "the counter's wrap does not fit its width");
  {
    const std::string t = with_integrity(
        "  - message: ENGINE\n"
        "    counter: {start_bit: 32, length: 4}\n");
    const auto e = one_error(t, "the counter of ENGINE overlaps input 'gear' at bit 32");
    CHECK(e.line == line_of(t, "    counter: {start_bit: 32"));
  }
  one_error(
      with_integrity("  - message: ENGINE\n"
                     "    checksum: {algorithm: sum, start_bit: 56, length: 8, bytes: [0, 7]}\n"),
      "the covered bytes hold the checksum's own bits");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4}\n"
                           "    checksum: {algorithm: crc8_h2f, start_bit: 56, length: 8,\n"
                           "               data_id_list: [1, 2, 3]}\n"),
            "expected a list of 16 data IDs");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {signal: COUNTER}\n"),
            "signal 'COUNTER' not found in message 'ENGINE'");
  one_error(with_integrity("  - {id: 0x2C0, counter: {signal: C}}\n"),
            "needs the entry to name a DBC 'message'");
  one_error(with_integrity("  - {message: ENGINE}\n"), "needs a 'counter', a 'checksum' or both");
  one_error(with_integrity(kEngineEntry + "  - {id: 0x1A0, counter: {start_bit: 44, length: 4}}\n"),
            "frame 0x1A0 is listed twice in 'integrity'");
  one_error(with_integrity("  - {id: 0x1A0, dlc: 6, counter: {start_bit: 40, length: 4}}\n"),
            "frame 0x1A0 has 6 bytes here but 8 for input 'engine_torque'");
  one_error(with_integrity("  - message: ENGINE\n"
                           "    counter: {start_bit: 40, length: 4, colour: red}\n"),
            "colour");
  one_error(
      mutate("outputs:\n", "outputs:\n  integrity_id: 0x6A2\n") + "\nintegrity:\n" + kEngineEntry,
      "'outputs.integrity_id' (default base_id + 7) lies inside the estimate frames");
}

namespace {
// The example with a vehicle.converter block after its gear ratios.
std::string with_converter(const std::string& block) {
  const std::string gears = "  gear_ratios: [4.70, 2.99, 2.15, 1.77, 1.52, 1.28, 1.00, 0.85]";
  return mutate(gears, gears + "\n  converter:\n" + block);
}
}  // namespace

TEST_CASE("the converter characteristic and its input roles load", "[config]") {
  const std::string t = replace_in(
      with_converter("    speed_ratio: [0, 0.5, 0.85, 1]\n    torque_ratio: [2.1, 1.5, 1, 1]\n"),
      "  brake_switch:\n",
      "  engine_speed: {message: TRANS_SPEEDS, signal: ENG_SPEED}\n"
      "  turbine_speed: {message: TRANS_SPEEDS, signal: TURBINE_SPEED}\n"
      "  converter_locked: {message: TRANS_SPEEDS, signal: TCC_LOCKED}\n"
      "  brake_switch:\n");
  const auto res = load_config_text(t, kExample);
  for (const auto& e : res.errors) UNSCOPED_INFO(e.to_string());
  REQUIRE(res.ok());
  const auto& cv = res.config.pipeline.driveline.converter;
  REQUIRE(cv.points == 4);
  REQUIRE(cv.speed_ratio[2] == 0.85);
  REQUIRE(cv.torque_ratio[0] == 2.1);
  const auto& es = res.config.role(Role::kEngineSpeed);
  REQUIRE(es.configured);
  REQUIRE(es.source.id == 0x1A4);
  REQUIRE(es.source.si_scale == Approx(2.0 * 3.14159265358979 / 60.0));  // rpm -> rad/s
  REQUIRE(res.config.role(Role::kTurbineSpeed).source.layout.start_bit == 16);
  REQUIRE(res.config.role(Role::kConverterLocked).source.layout.length == 1);
  // An engine speed in volts is not an angular velocity.
  one_error(
      replace_in(example_text(), "  brake_switch:\n",
                 "  engine_speed: {id: 0x1A8, start_bit: 0, length: 16, byte_order: intel, "
                 "signed: false, factor: 1, offset: 0, unit: V, period_ms: 20}\n  brake_switch:\n"),
      "unit 'V' of input 'engine_speed' is not angular velocity");
}

TEST_CASE("a bad converter characteristic is refused where it is", "[config]") {
  const auto refused = [](const std::string& sr, const std::string& tr, const std::string& what,
                          const std::string& at) {
    const std::string t =
        with_converter("    speed_ratio: " + sr + "\n    torque_ratio: " + tr + "\n");
    const auto e = one_error(t, what);
    REQUIRE(e.line == line_of(t, at));
    return e;
  };
  // Not increasing: at the point that breaks the order.
  auto e = refused("[0, 0.5, 0.4, 1]", "[2, 1.5, 1.2, 1]",
                   "'vehicle.converter.speed_ratio' strictly increasing: 0.4 follows 0.5",
                   "speed_ratio: [");
  REQUIRE(e.column == 27);
  refused("[0, 0.5, 0.5, 1]", "[2, 1.5, 1.2, 1]", "strictly increasing", "speed_ratio: [");
  // Out of range: SR outside [0, 1], TR below 1 or above 10.
  e = refused("[0, 0.5, 1.2]", "[2, 1.5, 1]",
              "expected a speed ratio (turbine / engine speed) in [0, 1]", "speed_ratio: [");
  REQUIRE(e.column == 27);
  refused("[-0.1, 0.5, 1]", "[2, 1.5, 1]", "speed ratio (turbine / engine speed) in [0, 1]",
          "speed_ratio: [");
  e = refused("[0, 0.5, 1]", "[2, 0.9, 1]",
              "expected a torque ratio (turbine / pump torque) in [1, 10]", "torque_ratio: [");
  REQUIRE(e.column == 23);
  refused("[0, 0.5, 1]", "[20, 1.5, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  refused("[0, 0.5, 1]", "[2, .nan, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  refused("[0, 0.5, 1]", "[2, fast, 1]", "torque ratio (turbine / pump torque) in [1, 10]",
          "torque_ratio: [");
  // Lengths differ; fewer than 2 points; more than 16.
  refused("[0, 0.5, 1]", "[2, 1]",
          "expected as many torque ratios as speed ratios (3) in 'vehicle.converter', got 2",
          "torque_ratio: [");
  refused("[0]", "[2, 1]", "expected a list of 2 to 16 numbers for 'vehicle.converter.speed_ratio'",
          "speed_ratio: [");
  std::string many = "[0";
  for (int k = 1; k <= 16; ++k) many += ", " + std::to_string(k / 16.0);
  refused(many + "]", "[2, 1]", "expected a list of 2 to 16 numbers", "speed_ratio: [");
  // Both keys are required, no other is known.
  refused("[0, 1]\n    torque_ratios: [2, 1]", "[2, 1]",
          "unknown key 'torque_ratios' in 'vehicle.converter'", "torque_ratios");
  const std::string t = with_converter("    speed_ratio: [0, 1]\n");
  one_error(t, "missing required key 'vehicle.converter.torque_ratio'");
}
