// The head of a calibration file (docs/configuration.md, "Layers"): the schema it is written
// for, the configuration it lies over, and where it came from, so that the calibration is a
// file of its own over the user's design file, which is never rewritten.
#pragma once

#include <string>
#include <vector>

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

}  // namespace tcestd::daemon
