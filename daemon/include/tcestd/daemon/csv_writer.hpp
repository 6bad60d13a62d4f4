// One CSV row per tick. Header: `t_s` then the outputs in snake case with their unit as
// suffix. Time is written from integer nanoseconds (never through a float) and every number
// with a fixed precision, so the same outputs always give the same bytes.
#pragma once

#include <cstdio>
#include <string>

#include "tcestd/estimators/outputs.hpp"

namespace tcestd::daemon {

class CsvWriter {
 public:
  /// The header line, without newline.
  static std::string header();
  /// Append one row (with newline) to `file`; returns false on a write error.
  static bool write_row(std::FILE* file, const est::Outputs& out);
};

}  // namespace tcestd::daemon
