// A configuration in layers (docs/configuration.md, "Layers"): a file may name a `base:` file
// whose values it lays itself over, key by key. A calibration is such a file: its values over
// the vehicle's design file, which is never rewritten. Each file keeps its own positions in
// messages, its own `schema_version` and its own `provenance`.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "tcestd/config/config.hpp"
#include "tcestd/config/yaml_map.hpp"

namespace tcestd::config {

/// The schema of the configuration this tcestd reads; a file without `schema_version` is
/// read as this one.
inline constexpr int kConfigSchemaVersion = 1;
/// Files in one chain of bases, the named file included.
inline constexpr std::size_t kMaxConfigLayers = 8;

/// The layers of a document merged into one tree. `sink.layers` tells the files apart.
struct LayeredDocument {
  /// Undefined when a layer could not be read or parsed.
  YAML::Node root{YAML::NodeType::Undefined};
  std::vector<ConfigLayer> layers;  ///< the named file first, then its base, ...
};

/// Reads `text` (the file at `path`) and every base it names, checks each file on its own
/// (YAML, duplicate keys, `schema_version`, `base`, `provenance`) and merges them: a mapping
/// merges key by key, any other value (a scalar, a list) replaces the base's whole. `base`,
/// `schema_version` and `provenance` are taken out of the merged tree. Errors go to `sink`,
/// whose `layers` it fills.
LayeredDocument read_layers(const std::string& text, const std::string& path,
                            yaml::ErrorSink& sink);

}  // namespace tcestd::config
