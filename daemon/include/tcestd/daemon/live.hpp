// `tcestd run`: the live daemon on SocketCAN. One thread, one epoll over the CAN sockets, a
// timerfd and a signalfd; see docs/live.md for the loop, the time base and error handling.
#pragma once

#include <string>

#include "tcestd/config/config.hpp"

namespace tcestd::daemon {

struct LiveOptions {
  std::string config_path;    ///< reloaded from here on SIGHUP
  std::string state_dir;      ///< learned state (live_state_dir()); "" = none kept
  bool strict_dbc = false;    ///< --strict-dbc: reloads read the DBC files strictly too
  bool listen_only = false;   ///< --listen-only: as `outputs.listen_only: true`, reloads too
  std::string status_socket;  ///< `tcestd status` answers here (status_socket_path()); "" = none
};

/// Run until SIGTERM/SIGINT. Returns the process exit code: 0 after a clean stop, 1 when
/// start-up failed (the reason is logged).
int run_live(config::Config c, const LiveOptions& opt);

}  // namespace tcestd::daemon
