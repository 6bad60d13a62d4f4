// `tcestd state export` and `import`: the learned-state file as JSON and back.
#include <cerrno>
#include <cstdio>

#include "state_subcommands.hpp"
#include "tcestd/config/bounded_file.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/state_json.hpp"

namespace tcestd::daemon::state_cli {

int cmd_export(const Args& a, const char* text) {
  const std::string path = target(a, 0);
  if (path.empty()) return usage(text, "state export needs FILE or --instance NAME");
  if (a.files.size() > (a.instance.empty() ? 1u : 0u))
    return usage(text, "state export takes one file");
  const std::string out_path = a.out.empty() ? "-" : a.out;
  {
    const std::string same =
        check_distinct_files({{"the learned-state file", path}}, {{"-o", out_path}});
    if (!same.empty()) {
      log::error("{}", same);
      return kUsage;
    }
  }
  const ReadState r = read_state(path);
  if (!r.ok) {
    log::error("{}", r.why);
    return kFailed;
  }
  std::string doc, why;
  if (!learned_state_to_json(r.d.file, doc, why)) {
    log::error("{}: not exported: {}", path, why);
    return kFailed;
  }
  OutputFile out;
  std::string error;
  if (!out.open(out_path, error, 0)) {
    log::error("{}", error);
    return kUsage;
  }
  if (std::fputs(doc.c_str(), out.get()) < 0) out.note_write_error(errno);
  if (!out.commit(error)) {
    log::error("{}", error);
    return kFailed;
  }
  return kOk;
}

int cmd_import(const Args& a, const char* text) {
  if (a.files.empty()) return usage(text, "state import needs IN.json and FILE or --instance NAME");
  const std::string in = a.files[0];
  const std::string path = target(a, 1);
  if (path.empty()) return usage(text, "state import needs FILE or --instance NAME after IN.json");
  if (a.files.size() > (a.instance.empty() ? 2u : 1u))
    return usage(text, "state import takes IN.json and one file");
  const config::FileText f = config::read_regular_file(in, kMaxStateBytes);
  if (!f.ok()) {
    log::error("{}", f.failure("'" + in + "'"));
    return kFailed;
  }
  LearnedStateFile file;
  std::string error;
  if (!learned_state_from_json(f.text, in, file, error)) {
    log::located(log::Level::kError, error + "\nnothing written");
    return kFailed;
  }
  const std::vector<std::uint8_t> bytes = encode_learned_state_file(file);
  StateDirLock lock;
  bool exists = false, chown_needed = false;
  FileOwner owner;
  if (const int rc = prepare_write(a, path, lock, exists, owner, chown_needed); rc != kOk)
    return rc;
  std::string aside;
  if (exists) {
    aside = keep_aside(path, "import", error);
    if (aside.empty()) {
      log::error("{}; nothing written", error);
      return kFailed;
    }
  }
  if (const int rc = write_bytes(path, bytes, owner, chown_needed); rc != kOk) return rc;
  std::printf("%s: imported from %s (schema %u, sequence %llu, %zu bytes)%s%s\n", path.c_str(),
              in.c_str(), file.version, static_cast<unsigned long long>(file.sequence),
              bytes.size(), aside.empty() ? "" : "; the old file is kept as ", aside.c_str());
  return kOk;
}

}  // namespace tcestd::daemon::state_cli
