// tcestd: transfer-case clutch estimation daemon. Subcommands:
//   run -c CONFIG [--state-dir DIR]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--skip-bad-lines] [--quiet]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--state FILE] [--skip-bad-lines] [--quiet]
//   check-config FILE
//   dbc [-c CONFIG]
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"
#include "tcestd/daemon/learned_state.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/daemon/live.hpp"
#include "tcestd/daemon/calibrate_actuator.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/replay.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;  ///< also: the configuration is invalid

constexpr const char* kUsage =
    "usage: tcestd <command> [options]\n"
    "\n"
    "commands:\n"
    "  run -c CONFIG [--state-dir DIR]\n"
    "        the live daemon: read the configured SocketCAN interfaces, estimate, publish\n"
    "        the output frames; SIGTERM/SIGINT stop, SIGHUP reloads CONFIG (docs/live.md).\n"
    "        Learned state lives in DIR/learned.state (default $STATE_DIRECTORY, else none).\n"
    "  replay LOG -c CONFIG [--out FILE] [--csv FILE] [--skip-bad-lines] [--quiet]\n"
    "  replay LOG -c CONFIG [--out FILE] [--csv FILE] [--state FILE] [--skip-bad-lines]\n"
    "         [--quiet]\n"
    "        run the estimators over a candump log (candump -l format) as fast as possible;\n"
    "        --out writes the output frames as a candump log, --csv one row per tick.\n"
    "        A malformed log line stops the replay unless --skip-bad-lines is given.\n"
    "        --state loads the learned state from FILE at the start (a bad file is moved\n"
    "        aside) and saves it after each engagement and at the end.\n"
    "  check-config FILE\n"
    "        validate a vehicle configuration and the DBC files it names; exit 2 if invalid\n"
    "  dbc [-c CONFIG]\n"
    "        print the DBC describing the output frames (identifiers from CONFIG)\n"
    "  calibrate LOG... -c CONFIG --speed-ref MSG.SIG [--torque-ref MSG.SIG]\n"
    "            [--torque-at wheels|shaft] [--driven front|rear|both] [-o FRAGMENT.yaml]\n"
    "        fit rolling radii, tire stiffness and the (4.19) coefficients by least squares\n"
    "        against the car's own signals; prints a configuration fragment\n"
    "  calibrate-actuator LOG... -c CONFIG [--at-cam-rad THETA2] [--no-friction]\n"
    "            [--straight] [-o FRAGMENT.yaml]\n"
    "        the actuator's load stiffness K (2.16) from a bench drive (docs/touchpoint.md)\n"
    "  version\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "tcestd: %s\n%s", msg.c_str(), kUsage);
  return kExitUsage;
}

// Loads a configuration, printing each error as one `file:line:col: message` line.
bool load(const std::string& path, tcestd::config::Config& out) {
  tcestd::config::LoadResult res = tcestd::config::load_config(path);
  for (const auto& e : res.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!res.ok()) return false;
  out = std::move(res.config);
  return true;
}

int cmd_check_config(const std::vector<std::string>& args) {
  if (args.size() != 1) return usage_error("check-config takes one configuration file");
  tcestd::config::Config c;
  if (!load(args[0], c)) return kExitUsage;
  std::size_t roles = 0;
  for (const auto& r : c.inputs) roles += r.configured ? 1 : 0;
  std::printf("%s: valid (%zu input roles, tick %s)\n", args[0].c_str(), roles,
              c.tick.triggered ? "on a trigger frame" : "at a fixed period");
  return kExitOk;
}

int cmd_dbc(const std::vector<std::string>& args) {
  tcestd::config::OutputConfig out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-c" || args[i] == "--config") && i + 1 < args.size()) {
      tcestd::config::Config c;
      if (!load(args[++i], c)) return kExitUsage;
      out = c.outputs;
    } else {
      return usage_error("unknown option for dbc: " + args[i]);
    }
  }
  const tcestd::daemon::OutputFrames frames(out);
  std::fputs(tcestd::can::format_dbc(frames.dbc()).c_str(), stdout);
  return kExitOk;
}

int cmd_run(const std::vector<std::string>& args) {
  tcestd::daemon::LiveOptions opt;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-c" || args[i] == "--config") && i + 1 < args.size())
      opt.config_path = args[++i];
    else if (args[i] == "--state-dir" && i + 1 < args.size())
      opt.state_dir = args[++i];
    else
      return usage_error("unknown option for run: " + args[i]);
  }
  if (opt.config_path.empty()) return usage_error("run needs -c CONFIG");
  opt.state_dir = tcestd::daemon::live_state_dir(opt.state_dir, std::getenv("STATE_DIRECTORY"));
  tcestd::config::Config c;
  if (!load(opt.config_path, c)) return kExitUsage;
  return tcestd::daemon::run_live(std::move(c), opt);
}

int cmd_replay(const std::vector<std::string>& args) {
  tcestd::daemon::ReplayOptions opt;
  std::string config_path;
  bool quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& dst) {
      if (i + 1 >= args.size()) return false;
      dst = args[++i];
      return true;
    };
    if (a == "-c" || a == "--config") {
      if (!value(config_path)) return usage_error("-c needs a configuration file");
    } else if (a == "--out") {
      if (!value(opt.out_log)) return usage_error("--out needs a file");
    } else if (a == "--csv") {
      if (!value(opt.csv_path)) return usage_error("--csv needs a file");
    } else if (a == "--state") {
      if (!value(opt.state_path)) return usage_error("--state needs a file");
    } else if (a == "--skip-bad-lines") {
      opt.skip_bad_lines = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option for replay: " + a);
    } else if (opt.log_path.empty()) {
      opt.log_path = a;
    } else {
      return usage_error("replay takes one log file");
    }
  }
  if (opt.log_path.empty()) return usage_error("replay needs a log file");
  if (config_path.empty()) return usage_error("replay needs -c CONFIG");
  tcestd::config::Config c;
  if (!load(config_path, c)) return kExitUsage;
  opt.progress = !quiet && ::isatty(STDERR_FILENO);

  tcestd::daemon::ReplayReport report;
  const int rc = tcestd::daemon::run_replay(c, opt, report);
  if (!quiet) std::fputs(tcestd::daemon::format_summary(c, opt, report).c_str(), stdout);
  // A learned-state file moved aside or unreadable is reported even with --quiet.
  if (report.learned_status >= 2)
    std::fprintf(stderr, "tcestd: %s\n", report.learned_message.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "%s\n", report.error.c_str());
    return kExitFailure;
  }
  if (report.log.bad_lines > 0)
    std::fprintf(stderr, "tcestd: %llu bad log lines skipped\n",
                 static_cast<unsigned long long>(report.log.bad_lines));
  return kExitOk;
}

int cmd_calibrate(const std::vector<std::string>& args) {
  tcestd::daemon::CalibrateOptions opt;
  std::string config_path, out_path;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& dst) {
      if (i + 1 >= args.size()) return false;
      dst = args[++i];
      return true;
    };
    std::string v;
    if (a == "-c" || a == "--config") {
      if (!value(config_path)) return usage_error("-c needs a configuration file");
    } else if (a == "--speed-ref") {
      if (!value(opt.speed_ref)) return usage_error("--speed-ref needs MESSAGE.SIGNAL");
    } else if (a == "--torque-ref") {
      if (!value(opt.torque_ref)) return usage_error("--torque-ref needs MESSAGE.SIGNAL");
    } else if (a == "--torque-at") {
      if (!value(v) || (v != "wheels" && v != "shaft"))
        return usage_error("--torque-at takes 'wheels' or 'shaft'");
      opt.torque_at_wheels = v == "wheels";
    } else if (a == "--driven") {
      if (!value(v) || (v != "front" && v != "rear" && v != "both"))
        return usage_error("--driven takes 'front', 'rear' or 'both'");
      opt.driven_front = v != "rear";
      opt.four_wheel = v == "both";
    } else if (a == "-o") {
      if (!value(out_path)) return usage_error("-o needs a file");
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option for calibrate: " + a);
    } else {
      opt.logs.push_back(a);
    }
  }
  if (opt.logs.empty()) return usage_error("calibrate needs at least one log");
  if (config_path.empty()) return usage_error("calibrate needs -c CONFIG");
  tcestd::config::Config c;
  if (!load(config_path, c)) return kExitUsage;
  tcestd::daemon::CalibrateReport report;
  std::string error;
  if (tcestd::daemon::run_calibrate(c, opt, report, error) != 0) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return error.rfind("reference", 0) == 0 || error.rfind("calibrate needs", 0) == 0
               ? kExitUsage
               : kExitFailure;
  }
  if (out_path.empty()) {
    std::fputs(report.fragment.c_str(), stdout);
  } else {
    std::FILE* f = std::fopen(out_path.c_str(), "w");
    if (!f || std::fputs(report.fragment.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "%s: cannot write\n", out_path.c_str());
      return kExitFailure;
    }
  }
  return kExitOk;
}

int cmd_calibrate_actuator(const std::vector<std::string>& args) {
  std::vector<std::string> logs;
  std::string config_path, out_path, at;
  tcestd::daemon::CalibrateActuatorOptions opt;
  double& operating = opt.operating_theta2_rad;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& dst) {
      if (i + 1 >= args.size()) return false;
      dst = args[++i];
      return true;
    };
    if (a == "-c" || a == "--config") {
      if (!value(config_path)) return usage_error("-c needs a configuration file");
    } else if (a == "-o") {
      if (!value(out_path)) return usage_error("-o needs a file");
    } else if (a == "--at-cam-rad") {
      char* end = nullptr;
      if (!value(at)) return usage_error("--at-cam-rad needs a cam angle in rad");
      operating = std::strtod(at.c_str(), &end);
      if (end == at.c_str() || *end != '\0' || !std::isfinite(operating))
        return usage_error("--at-cam-rad needs a cam angle in rad");
    } else if (a == "--straight") {
      opt.quadratic = false;
    } else if (a == "--no-friction") {
      opt.with_friction = false;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option for calibrate-actuator: " + a);
    } else {
      logs.push_back(a);
    }
  }
  if (logs.empty()) return usage_error("calibrate-actuator needs at least one log");
  if (config_path.empty()) return usage_error("calibrate-actuator needs -c CONFIG");
  tcestd::config::Config c;
  if (!load(config_path, c)) return kExitUsage;
  tcestd::daemon::CalibrateActuatorReport report;
  std::string error;
  if (tcestd::daemon::run_calibrate_actuator(c, logs, opt, report, error) != 0) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return kExitFailure;
  }
  if (out_path.empty()) {
    std::fputs(report.fragment.c_str(), stdout);
  } else {
    std::FILE* f = std::fopen(out_path.c_str(), "w");
    if (!f || std::fputs(report.fragment.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "%s: cannot write\n", out_path.c_str());
      return kExitFailure;
    }
  }
  return report.fit.ok ? kExitOk : kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage_error("no command given");
  const std::string cmd = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "run") return cmd_run(args);
  if (cmd == "replay") return cmd_replay(args);
  if (cmd == "check-config") return cmd_check_config(args);
  if (cmd == "dbc") return cmd_dbc(args);
  if (cmd == "calibrate") return cmd_calibrate(args);
  if (cmd == "calibrate-actuator") return cmd_calibrate_actuator(args);
  if (cmd == "version" || cmd == "--version") {
    std::printf("tcestd " TCESTD_VERSION "\n");
    return kExitOk;
  }
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  return usage_error("unknown command '" + cmd + "'");
}
