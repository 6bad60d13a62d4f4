// `tcestd status`: asks a running `tcestd run` on its status socket and prints the reply
// (docs/live.md, "Status").
#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "tcestd/daemon/status_client.hpp"
#include "tcestd/daemon/status_server.hpp"

namespace cli {
namespace {

constexpr int kTimeoutMs = 5000;  ///< for the whole exchange, the connection included

int fail(const std::string& path, const std::string& why) {
  std::fprintf(stderr, "tcestd: status %s: %s\n", path.c_str(), why.c_str());
  return kExitFailure;
}

}  // namespace

int cmd_status(const std::vector<std::string>& args) {
  bool json = false;
  std::string path, instance;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json")
      json = true;
    else if (args[i] == "--socket" && take_value(args, i, path))
      continue;
    else if (!args[i].empty() && args[i][0] != '-' && instance.empty())
      instance = args[i];
    else
      return usage_error("unknown option for status: " + args[i]);
  }
  if (!path.empty() && !instance.empty())
    return usage_error("status takes --socket PATH or an INSTANCE, not both");
  if (instance.find('/') != std::string::npos)
    return usage_error("status: an INSTANCE is a name (tcestd@NAME), not a path: " + instance);
  if (path.empty() && instance.empty()) {
    const std::vector<std::string> found =
        tcestd::daemon::status_instances(tcestd::daemon::kStatusRuntimeRoot);
    if (found.empty())
      return fail(tcestd::daemon::kStatusRuntimeRoot,
                  "no instance has a status socket (is tcestd@NAME running?)");
    if (found.size() > 1) {
      std::string names;
      for (const std::string& n : found) names += " " + n;
      return usage_error("status: several instances run, name one:" + names);
    }
    instance = found.front();
  }
  if (path.empty()) path = tcestd::daemon::status_socket_of_instance(instance);
  std::string reply;
  const std::string why =
      tcestd::daemon::ask_status(path, json ? "json\n" : "status\n", kTimeoutMs, reply);
  if (!why.empty()) return fail(path, why);
  if (reply.rfind("error: ", 0) == 0) return fail(path, reply.substr(7, reply.find('\n') - 7));
  std::fputs(reply.c_str(), stdout);
  return kExitOk;
}

}  // namespace cli
