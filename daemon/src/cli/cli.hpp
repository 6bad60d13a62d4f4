// The commands of the tcestd binary (main.cpp dispatches to them) and what they share: the
// exit codes, the usage text, the option checks and the configuration's load.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/log.hpp"
#include "tcestd/daemon/output_file.hpp"

namespace cli {

namespace log = tcestd::daemon::log;

// Exit codes, the same for every command (README, "Exit codes").
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  ///< failed at run time (a log, a file, the bus)
constexpr int kExitUsage = 2;    ///< the command line or the configuration is invalid
constexpr int kExitNoFit = 3;    ///< calibrate: ran, but fitted nothing

/// The usage text (main.cpp), printed by `help` and after a usage error.
extern const char* const kUsage;

/// `msg` and the usage text on standard error; returns kExitUsage.
int usage_error(const std::string& msg);
/// The value of the option at `args[i]`: the next argument, into `dst`, with `i` moved onto
/// it; false when the option is the last argument.
bool take_value(const std::vector<std::string>& args, std::size_t& i, std::string& dst);
/// Why `args` give an option that takes a value twice or with an empty value ("" when not).
std::string repeated_or_empty(const std::vector<std::string>& args);
/// --strict-dbc, as take_strict_dbc found it.
extern bool g_strict_dbc;
/// `args` without --strict-dbc (g_strict_dbc says whether it was there).
std::vector<std::string> take_strict_dbc(std::vector<std::string> args);
/// `args` without `--log-level LEVEL`, whose level is set as the command line's (it wins over
/// the configuration's); `error` says why the option is refused, "" when it is not.
std::vector<std::string> take_log_level(std::vector<std::string> args, std::string& error);
/// Loads a configuration and checks its outputs, logging each error as one
/// `file:line:col: message` line; applies its `logging.level`; `listen_only` as
/// `run --listen-only`.
bool load(const std::string& path, tcestd::config::Config& out,
          std::vector<tcestd::config::ConfigError>* warnings = nullptr, bool listen_only = false);
/// The files a configuration was read from, for the same-file checks.
std::vector<tcestd::daemon::NamedPath> config_inputs(const tcestd::config::Config& c);

int cmd_dbc_dump(const std::vector<std::string>& args);
int cmd_dbc(const std::vector<std::string>& args);
int cmd_check_config(const std::vector<std::string>& args);
int cmd_run(const std::vector<std::string>& args);
int cmd_status(const std::vector<std::string>& args);
int cmd_replay(const std::vector<std::string>& args);
int cmd_calibrate(const std::vector<std::string>& args);
int cmd_calibrate_actuator(const std::vector<std::string>& args);

}  // namespace cli
