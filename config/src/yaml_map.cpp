#include "tcestd/config/yaml_map.hpp"

#include <algorithm>

namespace tcestd::config::yaml {

void ErrorSink::error(const YAML::Mark& m, const std::string& msg) const {
  if (m.is_null())
    errors->push_back({file, 0, 0, msg});
  else
    errors->push_back({file, m.line + 1, m.column + 1, msg});
}

YAML::Node parse(const std::string& text, const ErrorSink& sink) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    sink.error(e.mark, "expected valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    sink.error(e.mark, std::string("expected valid YAML: ") + e.what());
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

MapView::MapView(const ErrorSink& sink, const YAML::Node& node, std::string where)
    : sink_(sink), node_(node), where_(std::move(where)) {
  if (node_ && !node_.IsMap() && !node_.IsNull()) {
    sink_.error(node_.Mark(), "'" + where_ + "' must be a mapping of keys to values");
    usable_ = false;
  }
}

YAML::Node MapView::take(const std::string& key) {
  known_.push_back(key);
  if (!usable_ || !node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

bool MapView::has(const std::string& key) const {
  return usable_ && node_ && node_.IsMap() && node_[key];
}

void MapView::finish() const {
  if (!usable_ || !node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string expected;
    for (const auto& k : known_) expected += (expected.empty() ? "" : ", ") + k;
    sink_.error(kv.first.Mark(), "unknown key '" + key + "' in '" + where_ +
                                     "' (expected one of: " + expected + ")");
  }
}

}  // namespace tcestd::config::yaml
