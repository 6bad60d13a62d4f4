// Checked YAML mappings, shared by every loader of the project's YAML files (vehicle
// configuration, tcsim scenarios): errors are collected as `file:line:col: what was
// expected`, and every key a reader asks for becomes known, so that finish() reports the ones
// nobody asked for (a misspelt key must not be silently ignored).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "tcestd/config/config.hpp"

namespace tcestd::config::yaml {

/// A file of a layered document (config/src/layers.cpp): its lines were parsed from
/// `first_line` (0-based) on, so that a position names its file.
struct SourceLayer {
  int first_line = 0;
  std::string file;
};

/// Where errors of one file (or of one layered document) go.
struct ErrorSink {
  std::string file;
  std::vector<ConfigError>* errors;
  /// Empty for a single file; else every file of the document, by first_line ascending.
  std::vector<SourceLayer> layers{};
  /// Where warnings go (a key read under an old name); nullptr: they are dropped.
  std::vector<ConfigError>* warnings = nullptr;

  void error(const YAML::Mark& m, const std::string& msg) const;
  void warning(const YAML::Mark& m, const std::string& msg) const;
  /// The file a position lies in (`file` for a null position or a single file).
  const std::string& file_of(const YAML::Mark& m) const;
  /// The 0-based line of a position within its own file.
  int line_in_file(const YAML::Mark& m) const;
};

/// Parse YAML text; on a syntax error (or any yaml-cpp exception) reports it with its position
/// and returns an undefined node.
YAML::Node parse(const std::string& text, const ErrorSink& sink);

/// Report each key that a mapping anywhere under `root` holds twice, with both positions:
/// yaml-cpp keeps both pairs and a lookup finds the first, so a later correction would be
/// silently lost. `where` names `root` in messages; nested mappings are named by their path
/// ("vehicle", "estimators.ekf_ui", "segments[3]"). Linear in the size of the document, also
/// when aliases share nodes; beyond `max_reported` duplicates one more error gives the count.
void check_duplicate_keys(const YAML::Node& root, const std::string& where, const ErrorSink& sink,
                          std::size_t max_reported = 20);

/// Whether `n` is a scalar that reads as a number; its value into `out` then (`out` is left
/// as it was otherwise). Range and finiteness are the caller's to check.
bool scalar_number(const YAML::Node& n, double& out);

class MapView {
 public:
  /// `where` names the mapping in messages, e.g. "vehicle" or "segments[3]". A node that is
  /// present but not a mapping is an error; an absent one reads as empty.
  MapView(const ErrorSink& sink, const YAML::Node& node, std::string where);

  /// The value under `key` (undefined when absent); the key becomes known.
  YAML::Node take(const std::string& key);
  bool has(const std::string& key) const;
  /// Report every key of the mapping that no take() asked for.
  void finish() const;

  const YAML::Node& node() const { return node_; }
  const std::string& where() const { return where_; }
  const ErrorSink& ctx() const { return sink_; }
  YAML::Mark mark() const { return node_ ? node_.Mark() : YAML::Mark::null_mark(); }

 private:
  const ErrorSink& sink_;
  YAML::Node node_;
  std::string where_;
  std::vector<std::string> known_;
  bool usable_ = true;
};

}  // namespace tcestd::config::yaml
