// The head of a calibration file (docs/configuration.md, "Layers"): the schema it is written
// for, the configuration it lies over, and where it came from, so that the calibration is a
// file of its own over the user's design file, which is never rewritten.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/daemon/learned_state.hpp"

namespace tcestd::daemon {

struct CalibrationOrigin {
  std::string command;         ///< e.g. "calibrate" or "calibrate-actuator"
  std::string tcestd_version;  ///< the version of the tcestd that fitted it
  std::string config_path;     ///< the configuration given with -c: the base
  std::string out_path;        ///< -o, or empty / "-" for standard output
  std::vector<std::string> logs;
};

/// SHA-256 of a regular file in lower-case hex, or a reason it has none ("standard input",
/// "not a regular file", "cannot read: ...") starting with "not hashed".
std::string file_sha256(const std::string& path);

/// `schema_version`, `base` (the configuration relative to -o's folder, absolute when the
/// calibration goes to standard output) and `provenance` (command, version, UTC time, each
/// log with its size and SHA-256). Every provenance value is quoted: no tool that reads the
/// fitted values of a fragment takes it for a parameter.
std::string calibration_header(const CalibrationOrigin& o);

/// SHA-256 over the files configuration `c` was read from, in order: the file given, its
/// base layers, the DBC files; each as its length (u64, little-endian) and its bytes. Zero
/// when one of them cannot be read any more.
std::array<std::uint8_t, 32> config_sha256(const config::Config& c);

/// The provenance a learned-state file written by `writer` under `c` carries: the
/// configuration's hash and this tcestd's version (learned_until_unix_ns left 0).
LearnedStateProvenance learned_state_provenance(StateWriter writer, const config::Config& c);

}  // namespace tcestd::daemon
