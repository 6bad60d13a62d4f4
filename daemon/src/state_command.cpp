// `tcestd state`: show, reset, export and import the learned-state file (docs/files.md,
// "Learned state commands"). A file is changed only under the state folder's lock
// (StateDirLock, which `tcestd run` holds while it runs), the old file is kept aside under a
// name of its own before anything replaces it, and every write is the daemon's atomic one
// (temporary file, fsync, rename, fsync of the folder).
#include "tcestd/daemon/state_command.hpp"

#include <cstdio>

#include "state_subcommands.hpp"

namespace tcestd::daemon::state_cli {

int usage(const char* text, const std::string& msg) {
  std::fprintf(stderr, "tcestd: %s\n%s", msg.c_str(), text);
  return kUsage;
}

}  // namespace tcestd::daemon::state_cli

namespace tcestd::daemon {
namespace {

bool valid_instance(const std::string& n) {
  return !n.empty() && n != "." && n != ".." && n.find('/') == std::string::npos;
}

}  // namespace

using namespace state_cli;

int run_state_command(const std::vector<std::string>& args, const char* text) {
  if (args.empty()) return usage(text, "state needs show, reset, export or import");
  Args a;
  a.sub = args[0];
  if (a.sub != "show" && a.sub != "reset" && a.sub != "export" && a.sub != "import")
    return usage(text, "unknown state command '" + a.sub + "' (show, reset, export, import)");
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& o = args[i];
    auto value = [&](std::string& into, bool& bad) {
      if (i + 1 >= args.size() || args[i + 1].empty() || !into.empty()) {
        bad = true;
        return;
      }
      into = args[++i];
    };
    bool bad = false;
    bool root_seen = a.state_root_given;
    if (o == "--instance") {
      value(a.instance, bad);
    } else if (o == "--state-root") {
      if (root_seen) bad = true;
      a.state_root.clear();
      if (!bad) value(a.state_root, bad);
      a.state_root_given = true;
    } else if (o == "-c" || o == "--config") {
      if (a.sub != "show") return usage(text, "-c is an option of state show");
      value(a.config, bad);
    } else if (o == "-o") {
      if (a.sub != "export") return usage(text, "-o is an option of state export");
      value(a.out, bad);
    } else if (o == "--part") {
      if (a.sub != "reset") return usage(text, "--part is an option of state reset");
      value(a.part, bad);
    } else if (o == "--json") {
      if (a.sub != "show") return usage(text, "--json is an option of state show");
      a.json = true;
    } else if (o.size() > 1 && o[0] == '-') {
      return usage(text, "unknown option for state " + a.sub + ": " + o);
    } else {
      a.files.push_back(o);
    }
    if (bad) return usage(text, o + " needs one value, given once and not empty");
  }
  if (!a.instance.empty() && !valid_instance(a.instance))
    return usage(text, "--instance takes a unit instance name (no '/'), got '" + a.instance + "'");
  if (a.state_root_given && a.instance.empty())
    return usage(text, "--state-root goes with --instance");
  if (a.sub == "show") return cmd_show(a, text);
  if (a.sub == "export") return cmd_export(a, text);
  if (a.sub == "import") return cmd_import(a, text);
  return cmd_reset(a, text);
}

}  // namespace tcestd::daemon
