// The drives a calibration is made from: each log read once into memory, the reference signals
// resolved in the configuration's DBCs, and every replay of the logs through the engine (as
// `tcestd replay` runs it) turned into a Row per tick.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tcestd/can/frame.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/calibrate.hpp"

namespace tcestd::daemon::calibration {

// One tick of a log, with the reference values current at it and what the pipeline made of
// it with the configuration of the pass that collected it.
struct Row {
  std::size_t log = 0;
  double t_s = 0.0;
  std::int64_t t_ns = 0;  ///< the tick's time as the log gives it
  double gear = 0.0;      ///< the gear input (Role::kGear), when gear_ok
  bool gear_ok = false;
  double w_f = 0.0, w_r = 0.0, a = 0.0;
  bool inputs_ok = false;
  double v_ref = 0.0, t_ref = 0.0;
  bool v_ok = false, t_ok = false;
  double t_to = 0.0;  ///< transmission output torque as the ECM reports it (unscaled)
  bool t_to_ok = false;
  double v_est = 0.0;  ///< the pipeline's vehicle speed (4.11)
  bool v_est_ok = false;
  /// Axle accelerations as the replay filters them: CTM-1's w-dot of (4.2) (backward
  /// difference through its first-order low-pass, estimators.ctm1.accel_filter_tau_s), per axle.
  double wd_f = 0.0, wd_r = 0.0;
  double t_f = 0.0;  ///< the T_f the pipeline publishes
  bool t_f_ok = false;
  double t_f_sd = 0.0;  ///< its published standard deviation (0 when there is none)
  bool scored = false;  ///< accelerating with the clutch engaged, v >= 1 m/s: the (4.30) window
  bool held = false;    ///< held back from the fits for the validation
};

struct Reference {
  config::SignalSource src;
  double value = 0.0;
  std::int64_t time_ns = 0;
  bool received = false;

  bool fresh(std::int64_t now) const {
    const std::int64_t timeout = src.timeout_ns > 0 ? src.timeout_ns : 500'000'000;
    return received && now - time_ns <= timeout;
  }
};

// A log read once into memory: every pass replays it (a log on standard input cannot be
// read twice).
struct TimedFrame {
  can::Frame frame;
  std::int64_t time_ns = 0;
};
struct LogData {
  std::vector<TimedFrame> frames;
  double span_s = 0.0;
};

/// The logs, the references and the replay with the design values (the configuration given),
/// with the ticks held back for the validation marked.
struct Drives {
  std::vector<LogData> logs;  ///< the calibration logs, then the validation drive if any
  std::optional<Reference> speed_ref, torque_ref;
  std::vector<Row> rows;  ///< the replay with the design values
  std::size_t n_fit_logs = 0;
  std::size_t n_fit_rows = 0;
  bool validate_log = false;  ///< a validation drive is given (4WD only)
  bool hold = false;          ///< the last hold_back of the calibration ticks are held back
  std::size_t split = 0;      ///< the first held-back tick of `rows`
  double span_s = 0.0;        ///< seconds of calibration data

  /// Replay the logs with configuration `cc` into `rs`, the held-back ticks marked; false when
  /// the replay's ticks differ from the design replay's.
  bool replay(const config::Config& cc, std::vector<Row>& rs);
  /// Mark the held-back ticks of `rs`; false when `rs` has not the design replay's ticks.
  bool mark(std::vector<Row>& rs) const;
};

/// Resolve the references, read every log once and replay it with the design values.
/// Returns false with `error` set (unknown reference, unreadable log, a usage error).
bool read_drives(const config::Config& c, const CalibrateOptions& opt, Drives& d,
                 std::string& error);

}  // namespace tcestd::daemon::calibration
