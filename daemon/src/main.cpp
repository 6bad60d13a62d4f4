// tcestd: transfer-case clutch estimation daemon. Subcommands:
//   run -c CONFIG [--state-dir DIR]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--skip-bad-lines] [--quiet]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--state FILE] [--skip-bad-lines]
//          [--channel-map N=IFACE,...] [--quiet]
//   check-config FILE
//   dbc [-c CONFIG]
//   dbc-dump FILE [--json]
//   state show|reset|export|import ...
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/dbc_dump.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"
#include "tcestd/daemon/calibrate_actuator.hpp"
#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/live.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/output_schedule.hpp"
#include "tcestd/daemon/provenance.hpp"
#include "tcestd/daemon/replay.hpp"
#include "tcestd/daemon/state_command.hpp"
#include "tcestd/daemon/state_store.hpp"

namespace {

// Exit codes, the same for every command (README, "Exit codes").
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  ///< failed at run time (a log, a file, the bus)
constexpr int kExitUsage = 2;    ///< the command line or the configuration is invalid
constexpr int kExitNoFit = 3;    ///< calibrate: ran, but fitted nothing

constexpr const char* kUsage =
    "usage: tcestd <command> [options]\n"
    "\n"
    "commands:\n"
    "  run -c CONFIG [--state-dir DIR] [--listen-only]\n"
    "        the live daemon: read the configured SocketCAN interfaces, estimate, publish\n"
    "        the output frames; SIGTERM/SIGINT stop, SIGHUP reloads CONFIG (docs/live.md).\n"
    "        --listen-only (or outputs.listen_only) estimates but never transmits.\n"
    "        Learned state lives in DIR/learned.state (default $STATE_DIRECTORY, else none).\n"
    "  replay LOG -c CONFIG [--out FILE] [--csv FILE] [--skip-bad-lines] [--quiet]\n"
    "  replay LOG -c CONFIG [--out FILE] [--csv FILE] [--state FILE] [--skip-bad-lines]\n"
    "         [--channel-map N=IFACE,...] [--quiet]\n"
    "        run the estimators over a log as fast as possible: a candump log (candump -l\n"
    "        format), a Vector ASC or BLF file, told apart by their content. ASC and BLF\n"
    "        channel N is interface can<N-1> unless --channel-map names it (1=can0,2=vcan1).\n"
    "        --out writes the output frames as a candump log, --csv one row per tick.\n"
    "        A malformed log line (BLF object) stops the replay unless --skip-bad-lines is\n"
    "        given.\n"
    "        --state loads the learned state from FILE at the start (a bad file is moved\n"
    "        aside) and saves it after each engagement and at the end.\n"
    "  check-config FILE\n"
    "        validate a vehicle configuration and the DBC files it names; exit 2 if invalid\n"
    "  dbc [-c CONFIG]\n"
    "        print the DBC describing the output frames (identifiers from CONFIG)\n"
    "  dbc-dump FILE [--json]\n"
    "        what the DBC reader makes of FILE: per message its id, name, length, cycle time\n"
    "        and transmitter, per signal its layout, range, unit, multiplexing and value\n"
    "        table, then the warnings (file:line:col); --json as one object (docs/dbc.md)\n"
    "  calibrate LOG... -c CONFIG --speed-ref MSG.SIG [--torque-ref MSG.SIG]\n"
    "            [--torque-at wheels|shaft] [--driven front|rear|both] [-o FRAGMENT.yaml]\n"
    "            [--hold-back FRACTION | --validate LOG]\n"
    "        fit rolling radii, tire stiffness and the (4.19) coefficients by least squares\n"
    "        against the car's own signals; prints a configuration fragment. With --driven\n"
    "        both the last FRACTION of the ticks (0.25; 0 = none), or the drive LOG, is held\n"
    "        back and the published T_f scored on it (docs/torque.md, calibration)\n"
    "  calibrate-actuator LOG... -c CONFIG [--at-cam-rad THETA2] [--no-friction]\n"
    "            [--straight] [-o FRAGMENT.yaml]\n"
    "        the actuator's spring K (2.16) and ball-ramp friction levels (2.32)-(2.33),\n"
    "        fitted apart from the engaging and back-driven samples of a bench drive;\n"
    "        --no-friction: K from the back-driven samples alone (docs/touchpoint.md)\n"
    "  state show FILE|--instance NAME [--state-root DIR] [--json] [-c CONFIG]\n"
    "        every learned value with its sigma, the file's age and what wrote it;\n"
    "        -c CONFIG adds x_ct in mm (its actuator model); --instance NAME is\n"
    "        DIR/NAME/learned.state, DIR /var/lib/tcestd (the unit's StateDirectory=)\n"
    "  state reset FILE|--instance NAME [--part touchpoint|table|torque]\n"
    "        after a clutch pack or sensor replacement: the old file is kept as\n"
    "        FILE.reset-<UTC time>; a whole reset removes FILE, --part rewrites it with that\n"
    "        part cleared. Refused while a tcestd run holds the folder (docs/files.md)\n"
    "  state export FILE|--instance NAME [-o OUT.json]\n"
    "  state import IN.json FILE|--instance NAME\n"
    "        the file as versioned JSON and back (the same bytes); import checks every key,\n"
    "        type and range (file:line:col) and keeps an old FILE as FILE.import-<UTC time>\n"
    "  version\n"
    "\n"
    "LOG may be '-' (standard input); --out, --csv and -o may be '-' (standard output).\n"
    "Outputs are written to a temporary file beside them and put in place only when the\n"
    "command succeeds; an output that is the same file as an input is refused.\n"
    "\n"
    "exit codes: 0 done; 1 failed at run time (nothing replaced); 2 usage or configuration\n"
    "error (nothing started); 3 calibrate or calibrate-actuator ran but fitted nothing;\n"
    "128+N stopped by signal N (130 SIGINT, 143 SIGTERM; for run, SIGTERM is the normal\n"
    "stop and exits 0).\n"
    "\n"
    "run, replay, check-config, calibrate and calibrate-actuator take --strict-dbc: every\n"
    "departure of a DBC file from the format is an error, not only in the messages the\n"
    "configuration uses (docs/dbc.md).\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "tcestd: %s\n%s", msg.c_str(), kUsage);
  return kExitUsage;
}

// Options that take a value may be given once, with a value that is not empty: the last of
// two `-c` would otherwise win silently, and `--out ''` would write nothing without a word.
std::string repeated_or_empty(const std::vector<std::string>& args) {
  static const std::vector<std::vector<std::string>> kValueOptions = {
      {"-c", "--config"}, {"--out"},        {"--csv"},       {"--state"},  {"-o"},
      {"--speed-ref"},    {"--torque-ref"}, {"--torque-at"}, {"--driven"}, {"--at-cam-rad"},
      {"--state-dir"},    {"--hold-back"},  {"--validate"}};
  std::vector<bool> seen(kValueOptions.size(), false);
  for (std::size_t i = 0; i < args.size(); ++i) {
    for (std::size_t g = 0; g < kValueOptions.size(); ++g) {
      const auto& names = kValueOptions[g];
      if (std::find(names.begin(), names.end(), args[i]) == names.end()) continue;
      if (seen[g]) return args[i] + " given twice";
      seen[g] = true;
      if (i + 1 < args.size() && args[i + 1].empty()) return args[i] + " needs a value, got ''";
      ++i;
      break;
    }
  }
  return {};
}

// --strict-dbc, taken out of the arguments of the commands that load a configuration.
bool g_strict_dbc = false;

std::vector<std::string> take_strict_dbc(std::vector<std::string> args) {
  const auto end = std::remove(args.begin(), args.end(), std::string("--strict-dbc"));
  g_strict_dbc = end != args.end();
  args.erase(end, args.end());
  return args;
}

// Loads a configuration, printing each error as one `file:line:col: message` line.
// `listen_only`: as `outputs.listen_only: true` (run --listen-only), before the outputs'
// checks, so that a bus load a listening daemon never makes is not refused.
bool load(const std::string& path, tcestd::config::Config& out,
          std::vector<tcestd::config::ConfigError>* warnings = nullptr, bool listen_only = false) {
  tcestd::config::LoadResult res = tcestd::config::load_config(path, {g_strict_dbc});
  for (const auto& e : res.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!res.ok()) return false;
  if (listen_only) res.config.outputs.listen_only = true;
  // What the outputs ask of their frames and their bus (docs/outputs.md).
  const std::vector<tcestd::config::ConfigError> bad =
      tcestd::daemon::check_outputs(res.config.outputs);
  for (const auto& e : bad) std::fprintf(stderr, "%s\n", e.to_string().c_str());
  if (!bad.empty()) return false;
  if (warnings) *warnings = std::move(res.warnings);
  out = std::move(res.config);
  return true;
}

// The files a configuration was read from, for the same-file checks.
std::vector<tcestd::daemon::NamedPath> config_inputs(const tcestd::config::Config& c) {
  std::vector<tcestd::daemon::NamedPath> v{{"the configuration", c.path}};
  for (std::size_t i = 1; i < c.layers.size(); ++i)
    v.push_back({"the base configuration", c.layers[i].path});
  for (const std::string& d : c.dbc_paths) v.push_back({"the DBC file", d});
  return v;
}

// Writes a fragment to `f` (opened by check_calibrate_files, or standard output).
int write_fragment(tcestd::daemon::OutputFile& f, const std::string& text) {
  std::string error;
  if (!f.is_open() && !f.open("-", error, 0)) {
    std::fprintf(stderr, "tcestd: %s\n", error.c_str());
    return kExitFailure;
  }
  if (std::fputs(text.c_str(), f.get()) < 0) f.note_write_error(errno);
  if (!f.commit(error)) {
    std::fprintf(stderr, "tcestd: %s\n", error.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

// The first DBC warnings of check-config, then how many there are in all.
void print_dbc_warnings(const std::vector<tcestd::config::ConfigError>& warnings) {
  constexpr std::size_t kListed = 10;
  for (std::size_t i = 0; i < warnings.size() && i < kListed; ++i)
    std::printf("%s:%d:%d: warning: %s\n", warnings[i].file.c_str(), warnings[i].line,
                warnings[i].column, warnings[i].message.c_str());
  if (warnings.size() > kListed) std::printf("... and %zu more\n", warnings.size() - kListed);
  if (!warnings.empty())
    std::printf(
        "%zu DBC warnings in statements the configuration does not use "
        "(--strict-dbc makes them errors)\n",
        warnings.size());
}

int cmd_dbc_dump(const std::vector<std::string>& args) {
  std::string path;
  bool json = false;
  for (const std::string& a : args) {
    if (a == "--json")
      json = true;
    else if (!a.empty() && a[0] == '-')
      return usage_error("unknown option for dbc-dump: " + a);
    else if (path.empty())
      path = a;
    else
      return usage_error("dbc-dump takes one DBC file");
  }
  if (path.empty()) return usage_error("dbc-dump needs a DBC file");
  const tcestd::config::FileText file =
      tcestd::config::read_regular_file(path, tcestd::config::kMaxDbcBytes);
  if (!file.ok()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), file.why.c_str());
    return kExitFailure;
  }
  const tcestd::can::DbcParseResult r = tcestd::can::parse_dbc(file.text);
  std::fputs((json ? tcestd::can::dump_dbc_json(r) : tcestd::can::dump_dbc_text(r, path)).c_str(),
             stdout);
  return kExitOk;
}

int cmd_check_config(const std::vector<std::string>& args) {
  if (args.size() != 1) return usage_error("check-config takes one configuration file");
  tcestd::config::Config c;
  std::vector<tcestd::config::ConfigError> warnings;
  if (!load(args[0], c, &warnings)) return kExitUsage;
  print_dbc_warnings(warnings);
  std::size_t roles = 0;
  for (const auto& r : c.inputs) roles += r.configured ? 1 : 0;
  // The layers, the named file first: what lies over what, and where each came from.
  for (std::size_t i = 1; i < c.layers.size(); ++i)
    std::printf("%s: over base %s\n", c.layers[i - 1].path.c_str(), c.layers[i].path.c_str());
  for (const auto& layer : c.layers)
    for (const std::string& line : layer.provenance)
      std::printf("%s: provenance: %s\n", layer.path.c_str(), line.c_str());
  std::printf("%s: valid (%zu input roles, tick %s)\n", args[0].c_str(), roles,
              c.tick.triggered ? "on a trigger frame" : "at a fixed period");
  // The outputs: their messages and the load they put on their bus.
  {
    const tcestd::daemon::OutputFrames frames(c.outputs);
    if (c.outputs.listen_only)
      std::printf("%s: outputs: listen-only, nothing is sent on %s\n", args[0].c_str(),
                  c.outputs.interface.c_str());
    else
      std::printf(
          "%s: outputs: %zu messages on %s (%s), bus load %.1f %% of %.0f bit/s "
          "(limit %g %%)\n",
          args[0].c_str(), frames.count(), c.outputs.interface.c_str(),
          c.outputs.mapped.empty() ? "tcestd's own layout"
                                   : ("DBC " + c.outputs.mapped_dbc).c_str(),
          tcestd::daemon::output_bus_load_percent(c.outputs, frames.dbc()), c.outputs.bitrate_bps,
          c.outputs.bus_load_limit_percent);
    for (const tcestd::config::OutputMessage& m : c.outputs.mapped)
      for (const tcestd::can::DbcSignal& sig : m.message.signals) {
        const bool placed = std::any_of(m.signals.begin(), m.signals.end(),
                                        [&](const auto& x) { return x.signal.name == sig.name; });
        const bool sealed =
            (m.integrity.counter.present &&
             m.integrity.counter.field.start_bit == sig.layout.start_bit &&
             m.integrity.counter.field.length == sig.layout.length) ||
            (m.integrity.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone &&
             m.integrity.checksum.field.start_bit == sig.layout.start_bit &&
             m.integrity.checksum.field.length == sig.layout.length);
        if (!placed && !sealed)
          std::printf("%s: outputs: %s.%s carries no quantity: sent as raw 0\n", args[0].c_str(),
                      m.message.name.c_str(), sig.name.c_str());
      }
  }
  // What each checked message carries (docs/configuration.md "Message integrity").
  for (const tcestd::config::MessageIntegrity& m : c.integrity)
    std::printf(
        "%s: integrity of %s (0x%X): %s%s%s\n", args[0].c_str(), m.name.c_str(), m.id,
        m.spec.counter.present ? "counter" : "",
        m.spec.counter.present && m.spec.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone
            ? " and "
            : "",
        m.spec.checksum.algorithm != tcestd::can::ChecksumAlgorithm::kNone
            ? tcestd::can::checksum_algorithm_name(m.spec.checksum.algorithm)
            : "");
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
    else if (args[i] == "--listen-only")
      opt.listen_only = true;
    else
      return usage_error("unknown option for run: " + args[i]);
  }
  if (opt.config_path.empty()) return usage_error("run needs -c CONFIG");
  opt.strict_dbc = g_strict_dbc;
  opt.state_dir = tcestd::daemon::live_state_dir(opt.state_dir, std::getenv("STATE_DIRECTORY"));
  tcestd::config::Config c;
  if (!load(opt.config_path, c, nullptr, opt.listen_only)) return kExitUsage;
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
    } else if (a == "--channel-map") {
      std::string map;
      if (!value(map)) return usage_error("--channel-map needs CHANNEL=INTERFACE[,...]");
      const std::string bad = tcestd::daemon::parse_channel_map(map, opt.channels);
      if (!bad.empty()) return usage_error(bad);
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (a.size() > 1 && a[0] == '-') {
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
  {
    std::vector<tcestd::daemon::NamedPath> inputs = config_inputs(c);
    inputs.insert(inputs.begin(), {"the log", opt.log_path});
    std::vector<tcestd::daemon::NamedPath> outputs;
    if (!opt.out_log.empty()) outputs.push_back({"--out", opt.out_log});
    if (!opt.csv_path.empty()) outputs.push_back({"--csv", opt.csv_path});
    // The state file is read and written: it must be none of the other files.
    if (!opt.state_path.empty()) outputs.push_back({"--state", opt.state_path});
    if (opt.state_path == "-") return usage_error("--state needs a file, not '-'");
    const std::string same = tcestd::daemon::check_distinct_files(inputs, outputs);
    if (!same.empty()) {
      std::fprintf(stderr, "tcestd: %s\n", same.c_str());
      return kExitUsage;
    }
    // The state file: a regular file or a free name in a folder of the user's own, checked
    // here so that a replay never ends unable to save, nor moves aside what is not a file.
    if (!opt.state_path.empty()) {
      const std::string bad = tcestd::daemon::check_state_path(opt.state_path);
      if (!bad.empty()) {
        std::fprintf(stderr, "tcestd: %s\n", bad.c_str());
        return kExitUsage;
      }
    }
    const bool stdout_taken = opt.out_log == "-" || opt.csv_path == "-";
    if (stdout_taken) quiet = true;  // the summary would mix with the output
  }
  opt.progress = !quiet && ::isatty(STDERR_FILENO);

  tcestd::daemon::ReplayReport report;
  const int rc = tcestd::daemon::run_replay(c, opt, report);
  if (rc == 2) {  // an output that cannot be written: nothing ran
    std::fprintf(stderr, "tcestd: %s\n", report.error.c_str());
    return kExitUsage;
  }
  if (!quiet) {
    const std::string summary = tcestd::daemon::format_summary(c, opt, report);
    std::fputs(summary.c_str(), stdout);
  }
  // A learned-state file moved aside or unreadable is reported even with --quiet.
  if (tcestd::daemon::learned_file_refused(report.learned_status))
    std::fprintf(stderr, "tcestd: %s\n", report.learned_message.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "%s\n", report.error.c_str());
    return kExitFailure;
  }
  if (report.log.bad_lines > 0)
    std::fprintf(stderr, "tcestd: %llu bad log %s skipped\n",
                 static_cast<unsigned long long>(report.log.bad_lines),
                 report.log.format == tcestd::can::LogFormat::kBlf ? "objects" : "lines");
  return kExitOk;
}

// Before a calibration runs: -o must replace none of its inputs, and is opened (its
// temporary created) so that an output that cannot be written stops it before the fit and
// an interrupt names it.
int check_calibrate_files(const tcestd::config::Config& c, const std::vector<std::string>& logs,
                          const std::string& out_path, tcestd::daemon::OutputFile& out) {
  std::vector<tcestd::daemon::NamedPath> inputs = config_inputs(c);
  for (const std::string& l : logs) inputs.push_back({"the log", l});
  if (out_path.empty()) return kExitOk;
  const std::string same = tcestd::daemon::check_distinct_files(inputs, {{"-o", out_path}});
  std::string error;
  if (!same.empty() || !out.open(out_path, error, 0)) {
    std::fprintf(stderr, "tcestd: %s\n", same.empty() ? error.c_str() : same.c_str());
    return kExitUsage;
  }
  return kExitOk;
}

// After a calibration: the fragment goes to -o (or standard output). A fragment that fitted
// nothing holds only refusals: with -o it is printed on standard error and the file (perhaps
// a good earlier calibration) is left as it is; the exit code says "nothing fitted".
int finish_calibration(tcestd::daemon::OutputFile& out, const std::string& fragment, bool any) {
  if (!any) {
    if (!out.is_open()) {
      if (write_fragment(out, fragment) != kExitOk) return kExitFailure;
    } else {
      std::fputs(fragment.c_str(), stderr);
      std::fprintf(stderr, "tcestd: nothing fitted: %s not written\n", out.path().c_str());
      out.discard();
    }
    return kExitNoFit;
  }
  return write_fragment(out, fragment);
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
    } else if (a == "--hold-back") {
      char* end = nullptr;
      if (!value(v)) return usage_error("--hold-back needs a fraction from 0 to 0.5");
      opt.hold_back = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(opt.hold_back >= 0.0 && opt.hold_back <= 0.5))
        return usage_error("--hold-back needs a fraction from 0 to 0.5, got '" + v + "'");
    } else if (a == "--validate") {
      if (!value(opt.validation_log)) return usage_error("--validate needs a log");
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error("unknown option for calibrate: " + a);
    } else {
      opt.logs.push_back(a);
    }
  }
  if (opt.logs.empty()) return usage_error("calibrate needs at least one log");
  if (config_path.empty()) return usage_error("calibrate needs -c CONFIG");
  if (!opt.validation_log.empty() && !opt.four_wheel)
    return usage_error("--validate needs --driven both (the published T_f is scored)");
  tcestd::config::Config c;
  if (!load(config_path, c)) return kExitUsage;
  tcestd::daemon::OutputFile out;
  std::vector<std::string> inputs = opt.logs;
  if (!opt.validation_log.empty()) inputs.push_back(opt.validation_log);
  if (int rc = check_calibrate_files(c, inputs, out_path, out); rc != kExitOk) return rc;
  tcestd::daemon::CalibrateReport report;
  std::string error;
  if (tcestd::daemon::run_calibrate(c, opt, report, error) != 0) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return error.rfind("reference", 0) == 0 || error.rfind("calibrate needs", 0) == 0
               ? kExitUsage
               : kExitFailure;
  }
  // On the terminal (standard error: the fragment may be on standard output) what was
  // refused and why, and the held-back validation's figures.
  bool any = false;
  for (const auto& f : report.fits) {
    any |= f.fitted;
    if (!f.fitted)
      std::fprintf(stderr, "tcestd: calibrate: not fitted: %s: %s\n", f.key.c_str(),
                   f.note.c_str());
  }
  if (!report.validation.note.empty())
    std::fprintf(stderr, "tcestd: calibrate: held-back validation: %s\n",
                 report.validation.note.c_str());
  const std::string head = tcestd::daemon::calibration_header(
      {"calibrate", TCESTD_VERSION, config_path, out_path, opt.logs});
  return finish_calibration(out, head + report.fragment, any);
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
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error("unknown option for calibrate-actuator: " + a);
    } else {
      logs.push_back(a);
    }
  }
  if (logs.empty()) return usage_error("calibrate-actuator needs at least one log");
  if (config_path.empty()) return usage_error("calibrate-actuator needs -c CONFIG");
  tcestd::config::Config c;
  if (!load(config_path, c)) return kExitUsage;
  tcestd::daemon::OutputFile out;
  if (int rc = check_calibrate_files(c, logs, out_path, out); rc != kExitOk) return rc;
  tcestd::daemon::CalibrateActuatorReport report;
  std::string error;
  if (tcestd::daemon::run_calibrate_actuator(c, logs, opt, report, error) != 0) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return kExitFailure;
  }
  const std::string head = tcestd::daemon::calibration_header(
      {"calibrate-actuator", TCESTD_VERSION, config_path, out_path, logs});
  return finish_calibration(out, head + report.fragment, report.fit.ok);
}

int dispatch(int argc, char** argv) {
  if (argc < 2) return usage_error("no command given");
  const std::string cmd = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "run" || cmd == "replay" || cmd == "check-config" || cmd == "calibrate" ||
      cmd == "calibrate-actuator")
    args = take_strict_dbc(std::move(args));
  if (const std::string bad = repeated_or_empty(args); !bad.empty()) return usage_error(bad);
  if (cmd == "dbc-dump") return cmd_dbc_dump(args);
  if (cmd == "run") return cmd_run(args);
  // The commands that write files remove their temporaries when interrupted.
  if (cmd == "replay" || cmd == "calibrate" || cmd == "calibrate-actuator" || cmd == "state")
    tcestd::daemon::remove_outputs_on_interrupt();
  if (cmd == "state") return tcestd::daemon::run_state_command(args, kUsage);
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

}  // namespace

// Standard output is checked at the end as every file is: `tcestd dbc > /dev/full` fails
// with the reason. No exception leaves a command: each failure is a message and an exit code.
int main(int argc, char** argv) {
  int rc = kExitFailure;
  try {
    rc = dispatch(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fputs("tcestd: out of memory\n", stderr);
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tcestd: %s\n", e.what());
    return kExitFailure;
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    // A failed command has said why already; a successful one has put its files in place,
    // and only what it printed is lost: say so.
    if (rc != kExitOk && rc != kExitNoFit) return rc;
    const int err = errno != 0 ? errno : EIO;
    std::fprintf(stderr,
                 "tcestd: standard output: write error: %s (the command's own files, if any, "
                 "are written)\n",
                 std::strerror(err));
    return kExitFailure;
  }
  return rc;
}
