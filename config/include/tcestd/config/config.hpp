// A vehicle configuration, loaded from YAML (and the DBC files it names) and validated once
// at start-up. Nothing here is touched by the loop except through the resolved structs.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/can/integrity.hpp"
#include "tcestd/can/signal_codec.hpp"
#include "tcestd/estimators/inputs.hpp"
#include "tcestd/estimators/pipeline.hpp"
#include "tcestd/estimators/touchpoint/actuator_params.hpp"

namespace tcestd::config {

/// Frames published from outputs.base_id: TORQUE, SPEED, CLUTCH, HEALTH, BUS.
inline constexpr std::uint32_t kOutputFrameCount =
    6;  // torque, speed, clutch, health, bus, friction

/// Where an input role's value lives on the bus, and how to turn it into SI.
struct SignalSource {
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t frame_len = 8;  ///< expected payload bytes (the DBC message length)
  can::SignalLayout layout;
  std::string unit;       ///< as written (after the DBC's, if overridden)
  double si_scale = 1.0;  ///< si = physical * si_scale + si_offset
  double si_offset = 0.0;
  double speed_radius_m = 0.0;  ///< > 0: a wheel speed sent as a linear speed at this radius
  bool has_range = false;       ///< physical [minimum, maximum] checked per frame
  double minimum = 0.0;
  double maximum = 0.0;
  std::int64_t period_ns = 0;   ///< expected period
  std::int64_t timeout_ns = 0;  ///< older than this: invalid
  std::string message;          ///< DBC message and signal, when named by DBC
  std::string signal;
  int line = 0;  ///< configuration line that declared it
};

struct InputRole {
  bool configured = false;  ///< false: the vehicle does not provide it (absent)
  SignalSource source;
};

/// A message whose frames carry a counter and/or a checksum (`integrity`, docs/configuration.md
/// "Message integrity"): a frame that fails the check updates none of its signals.
struct MessageIntegrity {
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t frame_len = 8;  ///< the DBC message length, or `dlc`
  std::string name;            ///< the DBC message's name, or the identifier as written ("0x0C0")
  can::IntegritySpec spec;
  int line = 0;  ///< configuration line of its entry
};

struct TickConfig {
  std::int64_t period_ns = 10'000'000;  ///< fixed period in log time (replay) or monotonic time
  bool triggered = false;               ///< tick on each arrival of the trigger frame instead
  std::uint32_t trigger_id = 0;
  bool trigger_extended = false;
  std::int64_t max_gap_ns = 5'000'000'000;  ///< longer silences in a log are skipped, not ticked
  /// Triggered ticks: a trigger silence longer than this is not one period of estimator time
  /// but its measured length, and live the daemon ticks by its timer until the trigger
  /// returns (docs/live.md). 0 = 10 periods.
  std::int64_t trigger_timeout_ns = 0;
  std::int64_t trigger_timeout() const {
    return trigger_timeout_ns > 0 ? trigger_timeout_ns : 10 * period_ns;
  }
};

/// A log level (`logging.level`, `--log-level`): lines below it are not written; kOff writes
/// none (docs/live.md "Logs").
enum class LogLevel : std::uint8_t { kTrace, kDebug, kInfo, kWarning, kError, kOff };
/// The level's name as the configuration and the command line write it ("warning").
const char* log_level_name(LogLevel level);
/// The level named `word`; false (and `out` unchanged) when no level has that name.
bool parse_log_level(std::string_view word, LogLevel& out);
/// "trace | debug | info | warning | error | off", for messages.
const std::string& log_level_list();

/// `logging`: the log of every command that loads this file (docs/configuration.md).
struct LoggingConfig {
  bool level_given = false;          ///< `logging.level` is in the file
  LogLevel level = LogLevel::kInfo;  ///< the command line's --log-level wins over it
};

/// `tcestd run` only: how the process runs (docs/live.md).
struct LiveConfig {
  bool lock_memory = false;      ///< mlockall(MCL_CURRENT|MCL_FUTURE) after start-up
  int realtime_priority = 0;     ///< SCHED_FIFO priority 1..99; 0 = normal scheduling
  bool restart_bus_off = false;  ///< can_do_restart after bus-off (when restart-ms is 0)
  /// (s) the learned state is saved this often (and after each engagement, and on stop);
  /// openpilot's paramsd caches its learned values every 60 s.
  double state_save_period_s = 60.0;
  /// (bytes) SO_RCVBUF of each receiving socket; 0 = the kernel's default (net.core.
  /// rmem_default). Larger rides out longer stalls of the loop without dropping frames; the
  /// kernel caps it at net.core.rmem_max and reserves twice the value for its bookkeeping.
  std::uint32_t rx_buffer_bytes = 0;
};

/// One quantity placed in a signal of an output message (`outputs.messages[].signals`).
struct OutputSignalMap {
  std::string quantity;   ///< a signal name of tcestd's own layout (TcTorqueFront, ...)
  bool validity = false;  ///< `QUANTITY.valid`: 1 when the quantity is valid, else 0
  can::DbcSignal signal;  ///< the integrator's signal
  std::string file;       ///< where the mapping is written
  int line = 0, column = 0;
};

/// An output message's schedule and, for the integrator's DBC, its signals and protection.
struct OutputMessage {
  can::DbcMessage message;              ///< as the DBC declares it (tcestd's own: name only)
  std::int64_t period_ticks = 1;        ///< sent every N ticks (on change: at least every N ticks)
  double period_ms = 10.0;              ///< period_ticks in ms of the tick period
  bool on_change = false;               ///< sent when its content changes
  std::int64_t min_interval_ticks = 1;  ///< on change: not more often than every N ticks
  std::vector<OutputSignalMap> signals;
  can::IntegritySpec integrity;  ///< counter and checksum tcestd writes into each frame
  std::string file;
  int line = 0, column = 0;
};

struct OutputConfig {
  std::string interface = "can0";
  std::uint32_t base_id = 0x6A0;  ///< kOutputFrameCount consecutive identifiers from here
  bool extended = false;
  /// TCESTD_COMMAND's identifier (control mode only); default base_id + kOutputFrameCount.
  std::uint32_t command_id = 0x6A0 + 6;
  bool command = false;  ///< send TCESTD_COMMAND (set from estimators...backstepping.control)
  /// TCESTD_INTEGRITY's identifier (sent when the configuration lists `integrity`); default
  /// base_id + kOutputFrameCount + 1.
  std::uint32_t integrity_id = 0x6A0 + 7;
  bool integrity = false;  ///< send TCESTD_INTEGRITY (set from a non-empty `integrity`)

  /// Messages of the integrator's DBC (`outputs.dbc`) that carry the outputs; empty: tcestd's
  /// own frames (docs/outputs.md "Outputs on the integrator's DBC").
  std::vector<OutputMessage> mapped;
  std::string mapped_dbc;  ///< the `dbc` name of their file, empty for tcestd's own frames
  /// Period and mode per frame of tcestd's own layout, by message name (`outputs.messages`
  /// without `outputs.dbc`); a frame not listed is sent every tick.
  std::vector<OutputMessage> own_schedule;
  bool listen_only = false;              ///< estimate but never transmit (`tcestd run`)
  double bitrate_bps = 500'000.0;        ///< nominal (arbitration) bit rate of the output bus
  double data_bitrate_bps = 0.0;         ///< CAN FD data phase; 0: the nominal bit rate
  double bus_load_limit_percent = 50.0;  ///< the configured load above this is refused
  double tick_period_ms = 10.0;          ///< tick.period_ms (the period of an unlisted frame)
  std::string file;                      ///< where `outputs` is written (for errors)
  int line = 0, column = 0;
};

/// What the tolerant DBC reader stepped over in one file (docs/dbc.md): problems in statements
/// that no input role, tick trigger or find_dbc_signal lookup uses.
struct DbcFileWarnings {
  std::string name;  ///< as written under 'dbc'
  std::string path;
  std::vector<can::DbcError> warnings;
};

/// How a configuration is loaded.
struct LoadOptions {
  /// Every departure of a DBC file from the format is an error, whichever message it concerns
  /// (`--strict-dbc`; the configuration's top-level `strict_dbc: true` asks the same).
  bool strict_dbc = false;
};

/// One file of a layered configuration (config/layers.hpp).
struct ConfigLayer {
  std::string path;
  /// Its `provenance` mapping flattened to `key: value` lines ("logs[0].sha256: ..."), in
  /// file order; empty when the file has none.
  std::vector<std::string> provenance;
};

struct Config {
  std::string path;  ///< the YAML file
  /// The files it was read from: `path` first, then its base, and so on (one for a file
  /// without `base`).
  std::vector<ConfigLayer> layers;
  std::string vehicle_name;
  std::vector<std::string> interfaces;
  bool can_fd = false;  ///< open the sockets with CAN FD frames enabled
  std::array<InputRole, est::kRoleCount> inputs{};
  /// Messages checked for counter and checksum, in file order (at most one entry per frame).
  std::vector<MessageIntegrity> integrity;
  TickConfig tick;
  OutputConfig outputs;
  LiveConfig live;
  LoggingConfig logging;
  est::PipelineParams pipeline;
  est::ActuatorParams actuator;
  /// The DBC files it names, kept for tools that decode further signals (calibrate).
  std::vector<can::DbcDatabase> dbcs;
  /// The paths of those DBC files, as opened (for the checks that no output replaces one).
  std::vector<std::string> dbc_paths;
  /// Beside dbcs, one entry per file: the problems its reader stepped over.
  std::vector<DbcFileWarnings> dbc_warnings;
  bool strict_dbc = false;  ///< the DBC files were read strictly (LoadOptions, 'strict_dbc')

  const InputRole& role(est::Role r) const { return inputs[static_cast<std::size_t>(r)]; }
};

struct ConfigError {
  std::string file;
  int line = 0;    ///< 1-based, 0 when the error concerns the file as a whole
  int column = 0;  ///< 1-based
  std::string message;
  /// `file:line:column: message`
  std::string to_string() const;
};

struct LoadResult {
  Config config;
  std::vector<ConfigError> errors;
  /// Problems of the DBC files in statements the configuration does not use, in file order.
  std::vector<ConfigError> warnings;
  /// Keys accepted under an old name (docs/configuration.md "Old keys"), each at its position
  /// and saying what to write instead.
  std::vector<ConfigError> key_warnings;
  bool ok() const { return errors.empty(); }
};

/// A signal of one of the configuration's DBC files as a SignalSource (SI conversion from its
/// unit when known, else 1:1); nullopt with `why` set when it does not exist, or when a problem
/// of its DBC file concerns its message (the strict core of docs/dbc.md).
std::optional<SignalSource> find_dbc_signal(const Config& c, const std::string& message,
                                            const std::string& signal, std::string& why);

/// Load and validate a configuration file; DBC paths are relative to its folder.
LoadResult load_config(const std::string& path, const LoadOptions& options = {});

/// The same from text already in memory (tests, fuzzing); `path` names it in errors and
/// sets the folder DBC paths are relative to.
LoadResult load_config_text(const std::string& text, const std::string& path,
                            const LoadOptions& options = {});

/// One line per DBC file with warnings: "example.dbc: 3 DBC warnings (check-config lists
/// them)", for replay and run.
std::vector<std::string> dbc_warning_summary(const Config& c);

}  // namespace tcestd::config
