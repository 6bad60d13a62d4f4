// `tcestd replay`: a log through the engine, its files checked before it runs.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/replay.hpp"

namespace cli {

int cmd_replay(const std::vector<std::string>& args) {
  tcestd::daemon::ReplayOptions opt;
  std::string config_path;
  bool quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& dst) { return take_value(args, i, dst); };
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
      log::error("{}", same);
      return kExitUsage;
    }
    // The state file: a regular file or a free name in a folder of the user's own, checked
    // here so that a replay never ends unable to save, nor moves aside what is not a file.
    if (!opt.state_path.empty()) {
      const std::string bad = tcestd::daemon::check_state_path(opt.state_path);
      if (!bad.empty()) {
        log::error("{}", bad);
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
    log::error("{}", report.error);
    return kExitUsage;
  }
  if (!quiet) {
    const std::string summary = tcestd::daemon::format_summary(c, opt, report);
    std::fputs(summary.c_str(), stdout);
  }
  // A learned-state file moved aside or unreadable is reported even with --quiet.
  if (tcestd::daemon::learned_file_refused(report.learned_status))
    log::warning("{}", report.learned_message);
  if (rc != 0) {
    log::located(log::Level::kError, report.error);
    return kExitFailure;
  }
  if (report.log.bad_lines > 0)
    log::warning("{} bad log {} skipped", report.log.bad_lines,
                 report.log.format == tcestd::can::LogFormat::kBlf ? "objects" : "lines");
  return kExitOk;
}

}  // namespace cli
