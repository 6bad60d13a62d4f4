#include "tcestd/config/yaml_map.hpp"

#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <deque>
#include <set>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace tcestd::config::yaml {

namespace {

const SourceLayer* layer_of(const std::vector<SourceLayer>& layers, const YAML::Mark& m) {
  const SourceLayer* found = nullptr;
  for (const SourceLayer& l : layers)
    if (l.first_line <= m.line) found = &l;
  return found;
}

}  // namespace

bool scalar_number(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  try {
    out = n.as<double>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

const std::string& ErrorSink::file_of(const YAML::Mark& m) const {
  if (m.is_null()) return file;
  const SourceLayer* l = layer_of(layers, m);
  return l ? l->file : file;
}

int ErrorSink::line_in_file(const YAML::Mark& m) const {
  const SourceLayer* l = m.is_null() ? nullptr : layer_of(layers, m);
  return l ? m.line - l->first_line : m.line;
}

namespace {

void report(const ErrorSink& sink, std::vector<ConfigError>& to, const YAML::Mark& m,
            const std::string& msg) {
  if (m.is_null())
    to.push_back({sink.file, 0, 0, msg});
  else
    to.push_back({sink.file_of(m), sink.line_in_file(m) + 1, m.column + 1, msg});
}

}  // namespace

void ErrorSink::error(const YAML::Mark& m, const std::string& msg) const {
  report(*this, *errors, m, msg);
}

void ErrorSink::warning(const YAML::Mark& m, const std::string& msg) const {
  if (warnings) report(*this, *warnings, m, msg);
}

YAML::Node parse(const std::string& text, const ErrorSink& sink) {
  try {
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message for it is "bad file".
    sink.error(e.mark, "expected valid YAML: nested too deeply");
  } catch (const YAML::ParserException& e) {
    sink.error(e.mark, "expected valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    sink.error(e.mark, std::string("expected valid YAML: ") + e.what());
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

namespace {

struct Duplicate {
  YAML::Mark at;
  YAML::Mark first;
  std::string key;
  std::string where;
};

// A key as messages quote it: a pasted blob would drown the message.
std::string quoted_key(const std::string& key) {
  constexpr std::size_t kMax = 60;
  return "'" + (key.size() <= kMax ? key : key.substr(0, kMax) + "...") + "'";
}

}  // namespace

void check_duplicate_keys(const YAML::Node& root, const std::string& where, const ErrorSink& sink,
                          std::size_t max_reported) {
  std::vector<Duplicate> found;
  // An explicit queue: the document's nesting must not become this function's recursion, and
  // breadth first names a node shared through aliases by its shortest path.
  std::deque<std::pair<YAML::Node, std::string>> todo{{root, where}};
  // Containers already walked, by position and kind: an alias shares its anchor's node, and
  // walking it again per reference would grow exponentially with nested aliases.
  std::set<std::pair<std::size_t, bool>> walked;
  const auto child_path = [&](const std::string& parent, const std::string& part) {
    return parent == where ? part : parent + "." + part;
  };
  while (!todo.empty()) {
    const auto [node, path] = std::move(todo.front());
    todo.pop_front();
    if (!node.IsMap() && !node.IsSequence()) continue;
    const YAML::Mark m = node.Mark();
    if (!m.is_null() && !walked.insert({static_cast<std::size_t>(m.pos), node.IsMap()}).second)
      continue;
    if (node.IsSequence()) {
      std::size_t i = 0;
      for (const auto& item : node) {
        todo.emplace_back(item, path + "[" + std::to_string(i) + "]");
        ++i;
      }
      continue;
    }
    std::unordered_map<std::string, YAML::Mark> keys;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        todo.emplace_back(kv.first, child_path(path, "?"));
        todo.emplace_back(kv.second, child_path(path, "?"));
        continue;
      }
      const std::string& key = kv.first.Scalar();
      const auto [it, inserted] = keys.emplace(key, kv.first.Mark());
      if (!inserted) found.push_back({kv.first.Mark(), it->second, key, path});
      todo.emplace_back(kv.second, child_path(path, key));
    }
  }
  // In the order of the file, whatever order the walk took.
  std::sort(found.begin(), found.end(), [](const Duplicate& a, const Duplicate& b) {
    return std::tie(a.at.line, a.at.column) < std::tie(b.at.line, b.at.column);
  });
  for (std::size_t i = 0; i < found.size() && i < max_reported; ++i) {
    const Duplicate& d = found[i];
    sink.error(d.at, "duplicate key " + quoted_key(d.key) + " in '" + d.where +
                         "' (first at line " + std::to_string(sink.line_in_file(d.first) + 1) +
                         ", column " + std::to_string(d.first.column + 1) + ")");
  }
  if (found.size() > max_reported)
    sink.error(found[max_reported].at, "and " + std::to_string(found.size() - max_reported) +
                                           " more duplicate keys from here on (the first " +
                                           std::to_string(max_reported) + " are listed)");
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
