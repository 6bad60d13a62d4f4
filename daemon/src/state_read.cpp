// The learned-state file a `tcestd state` subcommand names, read and checked.
#include "state_subcommands.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/daemon/state_store.hpp"

namespace tcestd::daemon::state_cli {

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// The file named on the command line or the instance's.
std::string target(const Args& a, std::size_t positional) {
  if (!a.instance.empty()) return a.state_root + "/" + a.instance + "/" + kLearnedStateFileName;
  return a.files.size() > positional ? a.files[positional] : std::string();
}

ReadState read_state(const std::string& path) {
  ReadState r;
  const config::FileText f = config::read_regular_file(path, kMaxStateBytes);
  if (!f.ok()) {
    r.why = f.failure("learned-state file '" + path + "'");
    return r;
  }
  ::stat(path.c_str(), &r.st);
  r.mtime_ns = static_cast<std::int64_t>(r.st.st_mtim.tv_sec) * 1000000000 + r.st.st_mtim.tv_nsec;
  r.bytes.assign(f.text.begin(), f.text.end());
  r.d = decode_learned_state_file(r.bytes.data(), r.bytes.size());
  if (!r.d.ok) {
    r.why = path + ": " + r.d.why +
            " (the daemon moves such a file aside and starts from the "
            "configuration)";
    return r;
  }
  r.ok = true;
  return r;
}

}  // namespace tcestd::daemon::state_cli
