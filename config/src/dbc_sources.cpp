#include "dbc_sources.hpp"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "tcestd/config/bounded_file.hpp"

namespace tcestd::config {
namespace detail {

std::vector<LoadedDbc> load_dbcs(const Ctx& ctx, const YAML::Node& node, bool strict) {
  std::vector<LoadedDbc> out;
  if (!node) return out;
  std::vector<YAML::Node> items;
  if (node.IsScalar()) {
    items.push_back(node);
  } else if (node.IsSequence()) {
    for (const auto& n : node) items.push_back(n);
  } else {
    ctx.error(node.Mark(), "expected a DBC file name or a list of them for 'dbc'");
    return out;
  }
  for (const auto& n : items) {
    if (!n.IsScalar()) {
      ctx.error(n.Mark(), "expected a DBC file name");
      continue;
    }
    const std::string name = n.Scalar();
    // Relative to the file that names it (a layer's base may lie elsewhere).
    const std::filesystem::path p =
        std::filesystem::path(name).is_absolute()
            ? std::filesystem::path(name)
            : std::filesystem::path(ctx.file_of(n.Mark())).parent_path() / name;
    const FileText file = read_regular_file(p.string(), kMaxDbcBytes);
    if (!file.ok()) {
      ctx.error(n.Mark(), file.failure("DBC file '" + p.string() + "'"));
      // Marked failed: lookups in it stay quiet instead of repeating "message not found".
      out.push_back(LoadedDbc{name, p.string(), {}, true, {}, {}});
      continue;
    }
    can::DbcParseResult parsed = can::parse_dbc(file.text);
    if (!strict) {
      out.push_back(
          LoadedDbc{name, p.string(), std::move(parsed.db), false, std::move(parsed.errors), {}});
      continue;
    }
    for (const auto& e : parsed.errors)
      ctx.errors->push_back({p.string(), e.line, e.column, e.message});
    out.push_back(LoadedDbc{name, p.string(), std::move(parsed.db), !parsed.ok(), {}, {}});
  }
  return out;
}

// The strict core of a tolerant read (docs/dbc.md): a problem that concerns a message the
// configuration uses is an error, any other a warning kept beside the database.
void sort_dbc_problems(const Ctx& ctx, const std::vector<LoadedDbc>& dbcs, LoadResult& res) {
  for (const LoadedDbc& d : dbcs) {
    if (d.failed) continue;
    DbcFileWarnings w{d.name, d.path, {}};
    for (const can::DbcError& e : d.problems) {
      const auto used = std::find_if(e.messages.begin(), e.messages.end(),
                                     [&](const std::string& m) { return d.used.count(m) > 0; });
      if (used != e.messages.end()) {
        ctx.errors->push_back(
            {d.path, e.line, e.column,
             e.message + " (in message '" + *used + "', which the configuration uses)"});
      } else {
        res.warnings.push_back({d.path, e.line, e.column, e.message});
        w.warnings.push_back(e);
      }
    }
    res.config.dbc_warnings.push_back(std::move(w));
  }
}

}  // namespace detail

std::vector<std::string> dbc_warning_summary(const Config& c) {
  std::vector<std::string> lines;
  for (const DbcFileWarnings& w : c.dbc_warnings) {
    if (w.warnings.empty()) continue;
    lines.push_back(w.name + ": " + std::to_string(w.warnings.size()) + " DBC warning" +
                    (w.warnings.size() == 1 ? "" : "s") + " (check-config lists them)");
  }
  return lines;
}

}  // namespace tcestd::config
