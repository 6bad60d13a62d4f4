// `tcestd state reset`: the whole learned state or one part of it back to the configuration's.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "state_subcommands.hpp"

namespace tcestd::daemon::state_cli {

int cmd_reset(const Args& a, const char* text) {
  const std::string path = target(a, 0);
  if (path.empty()) return usage(text, "state reset needs FILE or --instance NAME");
  if (a.files.size() > (a.instance.empty() ? 1u : 0u))
    return usage(text, "state reset takes one file");
  std::uint8_t mask = learned_part::kAll;
  if (!a.part.empty()) {
    if (a.part == "touchpoint")
      mask = learned_part::kTouchpoint;
    else if (a.part == "table")
      mask = learned_part::kTable;
    else if (a.part == "torque")
      mask = learned_part::kTorque;
    else
      return usage(text, "--part takes touchpoint, table or torque, got '" + a.part + "'");
  }
  StateDirLock lock;
  bool exists = false, chown_needed = false;
  FileOwner owner;
  if (const int rc = prepare_write(a, path, lock, exists, owner, chown_needed); rc != kOk)
    return rc;
  if (!exists) {
    log::error(
        "{}: no learned-state file: nothing to reset (the daemon starts from the configuration)",
        path);
    return kFailed;
  }
  std::string error;
  if (mask == learned_part::kAll) {
    // A whole reset: the file goes aside under its new name and no file is left, so the
    // daemon starts from the configuration (TcLearnedState 2, as with no file).
    const std::string aside = keep_aside(path, "reset", error);
    if (aside.empty() || ::unlink(path.c_str()) != 0) {
      log::error("{}; nothing changed", aside.empty() ? error : std::strerror(errno));
      return kFailed;
    }
    const int dfd = ::open(dir_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
    std::printf(
        "%s: reset: the whole learned state is kept as %s and the file removed; the "
        "daemon starts from the configuration\n",
        path.c_str(), aside.c_str());
    return kOk;
  }
  const ReadState r = read_state(path);
  if (!r.ok) {
    log::error("{}; a part cannot be reset in it: reset it whole (without --part)", r.why);
    return kFailed;
  }
  LearnedStateFile f = r.d.file;
  clear_learned_parts(f.state, mask);
  // A cleared part exists in schema 5 only; the provenance says a reset wrote it, keeps the
  // configuration's hash and the time the rest was learned up to.
  if (f.version < 5) f.provenance = {};
  f.version = kLearnedStateVersion;
  f.sequence += 1;
  f.provenance.writer = StateWriter::kReset;
  set_provenance_version(f.provenance, TCESTD_VERSION);
  const std::vector<std::uint8_t> bytes = encode_learned_state_file(f);
  const std::string aside = keep_aside(path, "reset", error);
  if (aside.empty()) {
    log::error("{}; nothing changed", error);
    return kFailed;
  }
  if (const int rc = write_bytes(path, bytes, owner, chown_needed); rc != kOk) return rc;
  std::printf(
      "%s: reset the %s part (kept: the other parts; sequence %llu); the old file is kept "
      "as %s\n",
      path.c_str(), a.part.c_str(), static_cast<unsigned long long>(f.sequence), aside.c_str());
  return kOk;
}

}  // namespace tcestd::daemon::state_cli
