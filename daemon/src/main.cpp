// tcestd: transfer-case clutch estimation daemon. Subcommands:
//   run -c CONFIG [--state-dir DIR] [--status-socket PATH]
//   status [--json] [--socket PATH] [INSTANCE]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--skip-bad-lines] [--quiet]
//   replay LOG -c CONFIG [--out FILE] [--csv FILE] [--state FILE] [--skip-bad-lines]
//          [--channel-map N=IFACE,...] [--quiet]
//   check-config FILE
//   dbc [-c CONFIG]
//   dbc-dump FILE [--json]
//   state show|reset|export|import ...
// Every command takes --log-level LEVEL (log.hpp).

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "tcestd/daemon/log.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/state_command.hpp"

#include "cli/cli.hpp"

namespace cli {

const char* const kUsage =
    "usage: tcestd <command> [options]\n"
    "\n"
    "commands:\n"
    "  run -c CONFIG [--state-dir DIR] [--listen-only] [--status-socket PATH]\n"
    "        the live daemon: read the configured SocketCAN interfaces, estimate, publish\n"
    "        the output frames; SIGTERM/SIGINT stop, SIGHUP reloads CONFIG (docs/live.md).\n"
    "        --listen-only (or outputs.listen_only) estimates but never transmits.\n"
    "        Learned state lives in DIR/learned.state (default $STATE_DIRECTORY, else none).\n"
    "        `tcestd status` asks it on PATH (default $RUNTIME_DIRECTORY/status.sock, else\n"
    "        none).\n"
    "  status [--json] [--socket PATH] [INSTANCE]\n"
    "        what a running `tcestd run` is doing: estimates with validity and sd, health,\n"
    "        stale inputs, bus counters, overruns, learned state, configuration and its hash,\n"
    "        uptime; --json as one object. INSTANCE NAME asks /run/tcestd/NAME/status.sock\n"
    "        (the unit tcestd@NAME); with neither, the only instance running (docs/live.md)\n"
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
    "configuration uses (docs/dbc.md).\n"
    "\n"
    "every command takes --log-level trace|debug|info|warning|error|off: log lines below\n"
    "the level are not written (default info, or the configuration's logging.level; the\n"
    "command line wins). Log lines go to standard error, or to the journal with fields\n"
    "INTERFACE=, TCESTD_TICKS= and TCESTD_CONFIG_FILE= when standard error is the\n"
    "journal's stream (a systemd service; docs/live.md).\n";

}  // namespace cli

namespace {

using namespace cli;

int dispatch(int argc, char** argv) {
  if (argc < 2) return usage_error("no command given");
  const std::string cmd = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  if (cmd == "run" || cmd == "replay" || cmd == "check-config" || cmd == "calibrate" ||
      cmd == "calibrate-actuator")
    args = take_strict_dbc(std::move(args));
  if (const std::string bad = repeated_or_empty(args); !bad.empty()) return usage_error(bad);
  std::string bad_level;
  args = take_log_level(std::move(args), bad_level);
  if (!bad_level.empty()) return usage_error(bad_level);
  if (cmd == "dbc-dump") return cmd_dbc_dump(args);
  if (cmd == "run") return cmd_run(args);
  if (cmd == "status") return cmd_status(args);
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
  namespace log = tcestd::daemon::log;
  log::init();
  int rc = kExitFailure;
  try {
    rc = dispatch(argc, argv);
  } catch (const std::bad_alloc&) {
    log::write(log::Level::kError, "out of memory");
    return kExitFailure;
  } catch (const std::exception& e) {
    log::error("{}", e.what());
    return kExitFailure;
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    // A failed command has said why already; a successful one has put its files in place,
    // and only what it printed is lost: say so.
    if (rc != kExitOk && rc != kExitNoFit) return rc;
    const int err = errno != 0 ? errno : EIO;
    log::error("standard output: write error: {} (the command's own files, if any, are written)",
               std::strerror(err));
    return kExitFailure;
  }
  return rc;
}
