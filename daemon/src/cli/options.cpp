// The option checks and the configuration load every command of the tcestd binary shares.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/output_frames.hpp"
#include "tcestd/daemon/output_schedule.hpp"

namespace cli {

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "tcestd: %s\n%s", msg.c_str(), kUsage);
  return kExitUsage;
}

// Options that take a value may be given once, with a value that is not empty: the last of
// two `-c` would otherwise win silently, and `--out ''` would write nothing without a word.
bool take_value(const std::vector<std::string>& args, std::size_t& i, std::string& dst) {
  if (i + 1 >= args.size()) return false;
  dst = args[++i];
  return true;
}

std::string repeated_or_empty(const std::vector<std::string>& args) {
  static const std::vector<std::vector<std::string>> kValueOptions = {
      {"-c", "--config"}, {"--out"},        {"--csv"},       {"--state"},         {"-o"},
      {"--speed-ref"},    {"--torque-ref"}, {"--torque-at"}, {"--driven"},        {"--at-cam-rad"},
      {"--state-dir"},    {"--hold-back"},  {"--validate"},  {"--status-socket"}, {"--socket"},
      {"--log-level"}};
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

std::vector<std::string> take_log_level(std::vector<std::string> args, std::string& error) {
  const auto at = std::find(args.begin(), args.end(), std::string("--log-level"));
  if (at == args.end()) return args;
  log::Level level = log::Level::kInfo;
  if (at + 1 == args.end()) {
    error = "--log-level needs a level (" + tcestd::config::log_level_list() + ")";
  } else if (!tcestd::config::parse_log_level(*(at + 1), level)) {
    error = "--log-level: expected one of " + tcestd::config::log_level_list() + ", got '" +
            *(at + 1) + "'";
  } else {
    log::set_level(level, log::LevelSource::kCommandLine);
    args.erase(at, at + 2);
  }
  return args;
}

// Loads a configuration, logging each error as one `file:line:col: message` line and each
// warning of an old key as `file:line:col: warning: message`, after the configuration's
// `logging.level` is applied (the command line's --log-level wins).
// `listen_only`: as `outputs.listen_only: true` (run --listen-only), before the outputs'
// checks, so that a bus load a listening daemon never makes is not refused.
bool load(const std::string& path, tcestd::config::Config& out,
          std::vector<tcestd::config::ConfigError>* warnings, bool listen_only) {
  tcestd::config::LoadResult res = tcestd::config::load_config(path, {g_strict_dbc});
  if (res.ok()) log::set_level_from(res.config.logging);
  for (const auto& e : res.errors) log::located(log::Level::kError, e.to_string());
  for (const auto& w : res.key_warnings)
    log::located(log::Level::kWarning,
                 fmt::format("{}:{}:{}: warning: {}", w.file, w.line, w.column, w.message));
  if (!res.ok()) return false;
  if (listen_only) res.config.outputs.listen_only = true;
  // What the outputs ask of their frames and their bus (docs/outputs.md).
  const std::vector<tcestd::config::ConfigError> bad =
      tcestd::daemon::check_outputs(res.config.outputs);
  for (const auto& e : bad) log::located(log::Level::kError, e.to_string());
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

}  // namespace cli
