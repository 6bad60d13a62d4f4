#include "tcestd/config/layers.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <system_error>

#include "tcestd/config/bounded_file.hpp"

namespace tcestd::config {
namespace {

namespace fs = std::filesystem;

// A configuration is a few mappings deep; a layer nested deeper than this is no configuration.
constexpr int kMaxMergeDepth = 32;
// Provenance is for people to read: a log list of a few files, versions, dates.
constexpr std::size_t kMaxProvenanceLines = 200;

int count_lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
}

void flatten(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out,
             int depth) {
  if (out.size() >= kMaxProvenanceLines) return;
  if (depth > kMaxMergeDepth) {
    out.push_back(prefix + ": ...");
    return;
  }
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      flatten(kv.second, prefix.empty() ? key : prefix + "." + key, out, depth + 1);
    }
  } else if (n.IsSequence()) {
    std::size_t i = 0;
    for (const auto& item : n)
      flatten(item, prefix + "[" + std::to_string(i++) + "]", out, depth + 1);
  } else if (n.IsScalar()) {
    out.push_back(prefix + ": " + n.Scalar());
  } else {
    out.push_back(prefix + ": ~");
  }
}

// Lays `from` over `into`: mappings key by key, anything else replaced whole. The key node of
// `from` goes in with its value, so that messages about either name the overlying file.
bool merge(YAML::Node into, const YAML::Node& from, const yaml::ErrorSink& sink, int depth) {
  if (depth > kMaxMergeDepth) {
    sink.error(from.Mark(), "expected a configuration: nested more than " +
                                std::to_string(kMaxMergeDepth) + " mappings deep");
    return false;
  }
  for (const auto& kv : from) {
    if (!kv.first.IsScalar()) {
      into.force_insert(kv.first, kv.second);  // reported as an unknown key by the loader
      continue;
    }
    const std::string& key = kv.first.Scalar();
    const YAML::Node& read_only = into;  // the const lookup inserts nothing
    YAML::Node below = read_only[key];
    if (below && below.IsMap() && kv.second.IsMap()) {
      if (!merge(below, kv.second, sink, depth + 1)) return false;
      continue;
    }
    // Removed and inserted rather than assigned: an assignment would change every alias of
    // the base's node too.
    if (below) into.remove(key);
    into.force_insert(kv.first, kv.second);
  }
  return true;
}

// `schema_version`: absent or a whole number up to the one this tcestd reads.
void check_schema(const YAML::Node& root, const std::string& path, const yaml::ErrorSink& sink) {
  const YAML::Node v = root["schema_version"];  // const: the lookup inserts nothing
  if (!v) return;
  int n = 0;
  const std::string s = v.IsScalar() ? v.Scalar() : std::string();
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || n < 1) {
    sink.error(v.Mark(), "expected a whole number from 1 for 'schema_version'");
    return;
  }
  if (n > kConfigSchemaVersion)
    sink.error(v.Mark(), "'schema_version' " + std::to_string(n) + ": " + path +
                             " is written for a newer tcestd, which reads schema " +
                             std::to_string(kConfigSchemaVersion) +
                             " (its keys could mean something else here)");
}

}  // namespace

LayeredDocument read_layers(const std::string& text, const std::string& path,
                            yaml::ErrorSink& sink) {
  LayeredDocument doc;
  std::vector<YAML::Node> roots;
  std::vector<fs::path> seen;
  std::error_code ec;
  seen.push_back(fs::weakly_canonical(fs::path(path), ec));
  std::string cur_text = text;
  std::string cur_path = path;
  int first_line = 0;
  for (;;) {
    sink.layers.push_back({first_line, cur_path});
    // A base's lines follow its includer's, so that a position tells the file apart (yaml-cpp
    // positions carry no file name).
    YAML::Node root =
        yaml::parse(first_line == 0 ? cur_text : std::string(first_line, '\n') + cur_text, sink);
    if (!root.IsDefined()) return doc;
    if (!root.IsMap()) {
      sink.error(root.Mark(), "expected a mapping at the top of the configuration");
      return doc;
    }
    yaml::check_duplicate_keys(root, "configuration", sink);
    check_schema(root, cur_path, sink);
    ConfigLayer layer{cur_path, {}};
    const YAML::Node& read_only = root;  // the const lookups insert nothing
    if (const YAML::Node prov = read_only["provenance"]) {
      if (!prov.IsMap())
        sink.error(prov.Mark(), "expected 'provenance' as a mapping (tcestd version, logs, date)");
      else
        flatten(prov, "", layer.provenance, 0);
    }
    const YAML::Node base = read_only["base"];
    std::string base_name;
    if (base) {
      if (!base.IsScalar() || base.Scalar().empty()) {
        // The chain is broken: what the file lacks of its base would be reported as missing.
        sink.error(base.Mark(), "expected a configuration file name for 'base'");
        return doc;
      }
      base_name = base.Scalar();
    }
    root.remove("schema_version");
    root.remove("provenance");
    root.remove("base");
    doc.layers.push_back(std::move(layer));
    roots.push_back(root);
    if (base_name.empty()) break;
    const fs::path p = fs::path(base_name).is_absolute()
                           ? fs::path(base_name)
                           : fs::path(cur_path).parent_path() / base_name;
    if (doc.layers.size() >= kMaxConfigLayers) {
      sink.error(base.Mark(), "base '" + p.string() + "': more than " +
                                  std::to_string(kMaxConfigLayers) +
                                  " files in one chain of bases");
      return doc;
    }
    const fs::path canonical = fs::weakly_canonical(p, ec);
    if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) {
      sink.error(base.Mark(), "base '" + p.string() +
                                  "' is already in this chain of bases (a file cannot lie over "
                                  "itself)");
      return doc;
    }
    seen.push_back(canonical);
    const FileText file = read_regular_file(p.string(), kMaxConfigBytes);
    if (!file.ok()) {
      sink.error(base.Mark(), file.failure("base configuration '" + p.string() + "'"));
      return doc;
    }
    first_line += count_lines(cur_text);
    cur_text = file.text;
    cur_path = p.string();
  }
  YAML::Node merged = roots.back();
  for (std::size_t i = roots.size() - 1; i-- > 0;)
    if (!merge(merged, roots[i], sink, 0)) return doc;
  doc.root = merged;
  return doc;
}

}  // namespace tcestd::config
