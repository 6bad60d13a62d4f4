// The asking side of the status socket (docs/live.md, "Status"), as `tcestd status` uses it:
// which instances run under the runtime root, and one request with a deadline over the whole
// exchange.
#pragma once

#include <string>
#include <vector>

namespace tcestd::daemon {

/// The instances under `root`, sorted: each subfolder that holds a status socket, or that this
/// user may not look into (a 0750 runtime folder of a group the user is not in: connecting
/// then says why). A subfolder without a socket is no instance.
std::vector<std::string> status_instances(const std::string& root);

/// Connects to the socket at `path`, sends `request` and reads the reply into `reply` until
/// the server closes, all within `timeout_ms`. "" when a whole reply came (not empty, ending
/// in '\n'), else why not: the connection's error with a hint (is the daemon running, who may
/// ask), "no reply within N s", or an empty or cut-off reply.
std::string ask_status(const std::string& path, const std::string& request, int timeout_ms,
                       std::string& reply);

}  // namespace tcestd::daemon
