// `tcestd run`: the live daemon on its configuration.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/live.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/daemon/status_server.hpp"

namespace cli {

int cmd_run(const std::vector<std::string>& args) {
  tcestd::daemon::LiveOptions opt;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if ((args[i] == "-c" || args[i] == "--config") && i + 1 < args.size())
      opt.config_path = args[++i];
    else if (args[i] == "--state-dir" && i + 1 < args.size())
      opt.state_dir = args[++i];
    else if (args[i] == "--status-socket" && i + 1 < args.size())
      opt.status_socket = args[++i];
    else if (args[i] == "--listen-only")
      opt.listen_only = true;
    else
      return usage_error("unknown option for run: " + args[i]);
  }
  if (opt.config_path.empty()) return usage_error("run needs -c CONFIG");
  opt.strict_dbc = g_strict_dbc;
  opt.state_dir = tcestd::daemon::live_state_dir(opt.state_dir, std::getenv("STATE_DIRECTORY"));
  opt.status_socket =
      tcestd::daemon::status_socket_path(opt.status_socket, std::getenv("RUNTIME_DIRECTORY"));
  tcestd::config::Config c;
  if (!load(opt.config_path, c, nullptr, opt.listen_only)) return kExitUsage;
  return tcestd::daemon::run_live(std::move(c), opt);
}

}  // namespace cli
