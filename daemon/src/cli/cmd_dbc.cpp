// `tcestd dbc` (the output layout as a DBC) and `tcestd dbc-dump` (a DBC file as read).
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/can/dbc.hpp"
#include "tcestd/can/dbc_dump.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/output_frames.hpp"

namespace cli {

int cmd_dbc_dump(const std::vector<std::string>& args) {
  std::string path;
  bool json = false;
  for (const std::string& a : args) {
    if (a == "--json")
      json = true;
    else if (!a.empty() && a[0] == '-')
      return usage_error("unknown option for dbc-dump: " + a);
    else if (path.empty())
      path = a;
    else
      return usage_error("dbc-dump takes one DBC file");
  }
  if (path.empty()) return usage_error("dbc-dump needs a DBC file");
  const tcestd::config::FileText file =
      tcestd::config::read_regular_file(path, tcestd::config::kMaxDbcBytes);
  if (!file.ok()) {
    log::located(log::Level::kError, path + ": " + file.why);
    return kExitFailure;
  }
  const tcestd::can::DbcParseResult r = tcestd::can::parse_dbc(file.text);
  std::fputs((json ? tcestd::can::dump_dbc_json(r) : tcestd::can::dump_dbc_text(r, path)).c_str(),
             stdout);
  return kExitOk;
}

int cmd_dbc(const std::vector<std::string>& args) {
  tcestd::config::OutputConfig out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-c" || args[i] == "--config") && i + 1 < args.size()) {
      tcestd::config::Config c;
      if (!load(args[++i], c)) return kExitUsage;
      out = c.outputs;
    } else {
      return usage_error("unknown option for dbc: " + args[i]);
    }
  }
  const tcestd::daemon::OutputFrames frames(out);
  std::fputs(tcestd::can::format_dbc(frames.dbc()).c_str(), stdout);
  return kExitOk;
}

}  // namespace cli
