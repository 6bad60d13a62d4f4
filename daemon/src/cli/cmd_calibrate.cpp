// `tcestd calibrate` and `calibrate-actuator`: the fits, their fragment written to -o or
// standard output.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"
#include "tcestd/daemon/calibrate_actuator.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/provenance.hpp"

namespace cli {

namespace {

// Writes a fragment to `f` (opened by check_calibrate_files, or standard output).
int write_fragment(tcestd::daemon::OutputFile& f, const std::string& text) {
  std::string error;
  if (!f.is_open() && !f.open("-", error, 0)) {
    log::error("{}", error);
    return kExitFailure;
  }
  if (std::fputs(text.c_str(), f.get()) < 0) f.note_write_error(errno);
  if (!f.commit(error)) {
    log::error("{}", error);
    return kExitFailure;
  }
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
    log::error("{}", same.empty() ? error.c_str() : same);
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
      log::error("nothing fitted: {} not written", out.path());
      out.discard();
    }
    return kExitNoFit;
  }
  return write_fragment(out, fragment);
}

}  // namespace

int cmd_calibrate(const std::vector<std::string>& args) {
  tcestd::daemon::CalibrateOptions opt;
  std::string config_path, out_path;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& dst) { return take_value(args, i, dst); };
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
    log::located(log::Level::kError, error);
    return error.rfind("reference", 0) == 0 || error.rfind("calibrate needs", 0) == 0
               ? kExitUsage
               : kExitFailure;
  }
  // On the terminal (standard error: the fragment may be on standard output) what was
  // refused and why, and the held-back validation's figures.
  bool any = false;
  for (const auto& f : report.fits) {
    any |= f.fitted;
    if (!f.fitted) log::warning("calibrate: not fitted: {}: {}", f.key, f.note);
  }
  if (!report.validation.note.empty())
    log::info("calibrate: held-back validation: {}", report.validation.note);
  if (!report.validation.speed.empty())
    log::info("calibrate: held-back speed: {}", report.validation.speed);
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
    auto value = [&](std::string& dst) { return take_value(args, i, dst); };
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
    log::located(log::Level::kError, error);
    return kExitFailure;
  }
  const std::string head = tcestd::daemon::calibration_header(
      {"calibrate-actuator", TCESTD_VERSION, config_path, out_path, logs});
  return finish_calibration(out, head + report.fragment, report.fit.ok);
}

}  // namespace cli
