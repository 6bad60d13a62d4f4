// The DBC files a configuration names (docs/dbc.md): read beside the file that names them,
// their problems sorted into errors and warnings, their messages looked up by name.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "tcestd/can/dbc.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/config/yaml_map.hpp"

namespace tcestd::config::detail {

using Ctx = yaml::ErrorSink;

struct LoadedDbc {
  std::string name;  ///< as written in the configuration
  std::string path;
  can::DbcDatabase db;
  bool failed = false;  ///< unreadable or invalid: its errors are reported, lookups stay quiet
  /// Read tolerantly: the reader's problems, sorted once the messages in use are known.
  std::vector<can::DbcError> problems;
  /// Names looked up in it by an input role or the tick trigger (found or not).
  mutable std::set<std::string> used;
};

/// The files of `dbc:` (a name or a list of them). Strict: every problem of a file is an
/// error; else the problems are kept for sort_dbc_problems.
std::vector<LoadedDbc> load_dbcs(const Ctx& ctx, const YAML::Node& node, bool strict);

// The strict core of a tolerant read (docs/dbc.md): a problem that concerns a message the
// configuration uses is an error, any other a warning kept beside the database.
void sort_dbc_problems(const Ctx& ctx, const std::vector<LoadedDbc>& dbcs, LoadResult& res);

// Find a DBC message by name: in the file named by `dbc:` if given, else in all of them.
const can::DbcMessage* find_message(const Ctx& ctx, const std::vector<LoadedDbc>& dbcs,
                                    const YAML::Node& msg_node, const std::string& dbc_name,
                                    const std::string& name);

// A DBC may keep an id above 0x7FF without the extended flag (dbc.hpp): no frame carries it,
// so an input or trigger that names the message could never be received.
bool receivable(const Ctx& ctx, const YAML::Node& msg_node, const can::DbcMessage& m);

}  // namespace tcestd::config::detail
