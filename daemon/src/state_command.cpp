// `tcestd state`: show, reset, export and import the learned-state file (docs/files.md,
// "Learned state commands"). A file is changed only under the state folder's lock
// (StateDirLock, which `tcestd run` holds while it runs), the old file is kept aside under a
// name of its own before anything replaces it, and every write is the daemon's atomic one
// (temporary file, fsync, rename, fsync of the folder).
#include "tcestd/daemon/state_command.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "tcestd/config/bounded_file.hpp"
#include "tcestd/config/config.hpp"
#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/output_file.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/daemon/state_store.hpp"
#include "tcestd/estimators/friction/adaptive_table.hpp"
#include "tcestd/estimators/touchpoint/actuator_model.hpp"

namespace tcestd::daemon {
namespace {

constexpr int kOk = 0, kFailed = 1, kUsage = 2;
/// Far above the largest file (kLearnedStateMaxSize) and any export of it.
constexpr std::size_t kMaxStateBytes = std::size_t{1} << 20;

struct Args {
  std::string sub;
  std::vector<std::string> files;  ///< positional
  std::string instance, state_root = kDefaultStateRoot, config, out, part;
  bool json = false, state_root_given = false;
};

int usage(const char* text, const std::string& msg) {
  std::fprintf(stderr, "tcestd: %s\n%s", msg.c_str(), text);
  return kUsage;
}

std::string utc(std::int64_t unix_ns) {
  const std::time_t t = static_cast<std::time_t>(unix_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::int64_t now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// "3 d 4 h", "2 h 5 min", "42 s", "in the future" for a clock set back.
std::string age(std::int64_t then_ns, std::int64_t now) {
  const std::int64_t s = (now - then_ns) / 1000000000;
  if (s < 0) return "in the future (clock?)";
  char b[48];
  if (s < 120)
    std::snprintf(b, sizeof b, "%lld s ago", static_cast<long long>(s));
  else if (s < 7200)
    std::snprintf(b, sizeof b, "%lld min ago", static_cast<long long>(s / 60));
  else if (s < 2 * 86400)
    std::snprintf(b, sizeof b, "%lld h %lld min ago", static_cast<long long>(s / 3600),
                  static_cast<long long>(s % 3600 / 60));
  else
    std::snprintf(b, sizeof b, "%lld d %lld h ago", static_cast<long long>(s / 86400),
                  static_cast<long long>(s % 86400 / 3600));
  return b;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

bool valid_instance(const std::string& n) {
  return !n.empty() && n != "." && n != ".." && n.find('/') == std::string::npos;
}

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

struct ReadState {
  bool ok = false;
  std::string why;
  std::vector<std::uint8_t> bytes;
  struct stat st {};
  std::int64_t mtime_ns = 0;  ///< its modification time
  DecodedLearnedState d;
};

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

// SD of each node's value: sigma_e^2 (R^{-1})_kk, as the table's query at a node (6.11).
std::vector<double> node_sd(const est::AdaptiveTableState& t) {
  std::vector<double> sd(t.node_count, std::nan(""));
  for (std::size_t k = 0; k < t.node_count; ++k) {
    std::array<double, est::kMaxTableNodes> e{}, z{};
    e[k] = 1.0;
    if (!est::AdaptiveTable::solve_tridiagonal(t.node_count, t.r_diag.data(), t.r_off.data(),
                                               e.data(), z.data()))
      break;
    sd[k] = std::sqrt(t.residual_var * std::max(z[k], 0.0));
  }
  return sd;
}

// Noise part of the touchpoint's SD in N m, as AdaptiveTouchpoint::step computes it.
double touchpoint_noise_sd_nm(const est::AdaptiveTouchpoint::LearnedState& a) {
  const double v =
      a.gain > 0.0 && a.gain < 2.0 ? a.resid_var * a.gain / (2.0 - a.gain) : a.resid_var;
  return std::sqrt(v);
}

// x_ct and its SD from theta through the configuration's actuator model (2.16), with the
// prior's share (decay x the bound range / sqrt 12) as the estimator adds it.
struct Touchpoint {
  bool known = false;
  double x_ct_m = 0.0, sd_m = 0.0;
};
Touchpoint touchpoint_in_metres(const est::AdaptiveTouchpoint::LearnedState& a,
                                const config::Config* c) {
  Touchpoint t;
  if (c == nullptr) return t;
  const est::TouchpointParams& tp = c->pipeline.touchpoint;
  const est::ActuatorModel m(tp.actuator);
  const double d_lo = m.d_from_touchpoint(tp.touchpoint_max_m);
  const double d_hi = m.d_from_touchpoint(tp.touchpoint_min_m);
  const double prior = (d_hi - d_lo) / std::sqrt(12.0) * a.decay;
  const double noise = touchpoint_noise_sd_nm(a);
  t.known = true;
  t.x_ct_m = m.touchpoint_from_d(std::clamp(a.theta_nm, d_lo, d_hi));
  t.sd_m = std::sqrt(noise * noise + prior * prior) / m.d_per_touchpoint_nm_per_m();
  return t;
}

std::string provenance_line(const LearnedStateFile& f, std::int64_t now) {
  if (f.version < 5)
    return "not recorded (schema " + std::to_string(f.version) +
           " files do not say what wrote them)";
  const LearnedStateProvenance& p = f.provenance;
  const std::string version(p.tcestd_version.data(), strnlen(p.tcestd_version.data(), 16));
  std::string s = std::string("tcestd ") + state_writer_name(p.writer) + ", version " +
                  (version.empty() ? "unknown" : version) + ", configuration sha256 " +
                  hex_string(p.config_sha256.data(), 32);
  s += "\n          learned up to " +
       (p.learned_until_unix_ns > 0
            ? utc(p.learned_until_unix_ns) + " (" + age(p.learned_until_unix_ns, now) + ")"
            : std::string("an unknown time"));
  return s;
}

void print_text(const std::string& path, const ReadState& r, const config::Config* c) {
  const LearnedStateFile& f = r.d.file;
  const est::PipelineLearnedState& s = f.state;
  const std::int64_t now = now_ns();
  const std::int64_t mtime = r.mtime_ns;
  std::printf("file      %s\n", path.c_str());
  std::printf("          %zu bytes, written %s (%s)\n", r.bytes.size(), utc(mtime).c_str(),
              age(mtime, now).c_str());
  std::printf("schema    %u, sequence %llu (saves since the file was first written)\n", f.version,
              static_cast<unsigned long long>(f.sequence));
  std::printf("identity  vehicle %016llx, node axis %016llx",
              static_cast<unsigned long long>(f.id.vehicle),
              static_cast<unsigned long long>(f.id.axis));
  if (c) {
    const LearnedStateIdentity own =
        learned_state_identity(c->vehicle_name, c->pipeline.friction.table);
    std::printf(own.vehicle == f.id.vehicle && own.axis == f.id.axis
                    ? " (those of %s)\n"
                    : " (NOT those of %s: the daemon moves this file aside)\n",
                c->path.c_str());
  } else {
    std::printf("\n");
  }
  std::printf("written by %s\n", provenance_line(f, now).c_str());
  if (!s.has_touchpoint) {
    std::printf(
        "touchpoint cleared (tcestd state reset): the schemes start from the configuration\n");
  } else {
    const auto& a = s.touchpoint;
    std::printf("touchpoint adaptive (2.24): theta %s N·m, sigma %s N·m from the residual",
                num(a.theta_nm).c_str(), num(touchpoint_noise_sd_nm(a)).c_str());
    std::printf(", prior share left %s, gain %s, %u updates, %s\n", num(a.decay).c_str(),
                num(a.gain).c_str(), a.samples, a.valid ? "converged" : "not converged yet");
    const Touchpoint t = touchpoint_in_metres(a, c);
    if (t.known)
      std::printf("          x_ct %.4f mm, sigma %.4f mm (with the prior's share; %s's actuator)\n",
                  t.x_ct_m * 1e3, t.sd_m * 1e3, c->path.c_str());
    else
      std::printf(
          "          x_ct and its sigma in mm: give -c CONFIG (the actuator model, 2.16)\n");
    if (s.has_backstepping) {
      const auto& b = s.backstepping;
      std::printf(
          "          backstepping (3.13): theta %s N·m, P %s, prior share left %s, %u "
          "samples, %s\n",
          num(b.theta_nm).c_str(), num(b.p_cov).c_str(), num(b.prior_gain).c_str(), b.samples,
          b.valid ? "converged" : "not converged yet");
    } else {
      std::printf("          backstepping: none in the file (starts from its prior)\n");
    }
  }
  if (!s.has_table) {
    std::printf("table     cleared (tcestd state reset): starts from the configuration; axis");
    for (std::size_t k = 0; k < s.table.node_count; ++k)
      std::printf(" %s", num(s.table.nodes_rpm[k]).c_str());
    std::printf(" rpm\n");
  } else {
    const est::AdaptiveTableState& t = s.table;
    const std::vector<double> sd = node_sd(t);
    std::printf(
        "table     mu_c over slip (6.4), %zu nodes, %llu updates, %llu engagements, "
        "residual SD %s\n",
        t.node_count, static_cast<unsigned long long>(t.updates),
        static_cast<unsigned long long>(s.engagements), num(std::sqrt(t.residual_var)).c_str());
    std::printf("          %10s %10s %10s %8s\n", "slip rpm", "mu", "sigma", "samples");
    for (std::size_t k = 0; k < t.node_count; ++k)
      std::printf("          %10s %10.5f %10.5f %8u\n", num(t.nodes_rpm[k]).c_str(), t.theta[k],
                  sd[k], t.counts[k]);
  }
  if (std::isnan(s.fusion_mean_square_nm2))
    std::printf("torque    none (%s): the fusion starts from its prior\n",
                f.version < 2 ? "schema 1 has no m" : "cleared by tcestd state reset");
  else
    std::printf("torque    fused (F.2): m %s N²·m², RMS disagreement %s N·m\n",
                num(s.fusion_mean_square_nm2).c_str(),
                num(std::sqrt(s.fusion_mean_square_nm2)).c_str());
}

std::string json_num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void print_json(const std::string& path, const ReadState& r, const config::Config* c) {
  const LearnedStateFile& f = r.d.file;
  const est::PipelineLearnedState& s = f.state;
  const std::int64_t now = now_ns();
  const std::int64_t mtime = r.mtime_ns;
  std::string o = "{\n";
  o += "  \"path\": " + json_string(path) + ",\n";
  o += "  \"bytes\": " + std::to_string(r.bytes.size()) + ",\n";
  o += "  \"written_utc\": \"" + utc(mtime) + "\",\n";
  o += "  \"written_age_s\": " + std::to_string((now - mtime) / 1000000000) + ",\n";
  const std::int64_t learned = f.version >= 5 ? f.provenance.learned_until_unix_ns : 0;
  o += "  \"learned_until_utc\": " +
       (learned > 0 ? "\"" + utc(learned) + "\"" : std::string("null")) + ",\n";
  o += "  \"learned_age_s\": " +
       (learned > 0 ? std::to_string((now - learned) / 1000000000) : std::string("null")) + ",\n";
  o += "  \"sigma\": {\n";
  if (s.has_touchpoint) {
    const Touchpoint t = touchpoint_in_metres(s.touchpoint, c);
    o += "    \"touchpoint_theta_residual_nm\": " + json_num(touchpoint_noise_sd_nm(s.touchpoint)) +
         ",\n";
    o += "    \"touchpoint_x_ct_m\": " + (t.known ? json_num(t.x_ct_m) : "null") + ",\n";
    o += "    \"touchpoint_x_ct_sd_m\": " + (t.known ? json_num(t.sd_m) : "null") + ",\n";
  } else {
    o += "    \"touchpoint_theta_residual_nm\": null,\n    \"touchpoint_x_ct_m\": null,\n"
         "    \"touchpoint_x_ct_sd_m\": null,\n";
  }
  if (s.has_table) {
    const std::vector<double> sd = node_sd(s.table);
    o += "    \"table_mu\": [";
    for (std::size_t k = 0; k < sd.size(); ++k) o += (k ? ", " : "") + json_num(sd[k]);
    o += "],\n";
  } else {
    o += "    \"table_mu\": null,\n";
  }
  o += "    \"torque_fusion_rms_nm\": " +
       (std::isnan(s.fusion_mean_square_nm2) ? std::string("null")
                                             : json_num(std::sqrt(s.fusion_mean_square_nm2))) +
       "\n  },\n";
  std::string doc, why;
  if (learned_state_to_json(f, doc, why)) {
    doc.pop_back();  // its newline
    std::string indented;
    for (const char ch : doc) {
      indented += ch;
      if (ch == '\n') indented += "  ";
    }
    o += "  \"state\": " + indented + "\n}\n";
  } else {
    o += "  \"state\": null,\n  \"state_error\": " + json_string(why) + "\n}\n";
  }
  std::fputs(o.c_str(), stdout);
}

// A name for the old file beside it that nothing has: FILE.WHAT-YYYYMMDDTHHMMSSZ[-k]. A hard
// link, so the file keeps its name until it is replaced (link(2) never overwrites).
std::string keep_aside(const std::string& path, const char* what, std::string& error) {
  char stamp[32];
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  const std::string base = path + "." + what + "-" + stamp;
  for (int k = 0; k < 1000; ++k) {
    const std::string to = k == 0 ? base : base + "-" + std::to_string(k);
    if (::link(path.c_str(), to.c_str()) == 0) return to;
    if (errno != EEXIST) {
      error = "cannot keep " + path + " aside as " + to + ": " + std::strerror(errno);
      return {};
    }
  }
  error = "no free name to keep " + path + " aside";
  return {};
}

// What reset and import check before they write: the file a regular one or absent, its
// folder a folder nobody else may write, and the folder's lock.
int prepare_write(const Args& a, const std::string& path, StateDirLock& lock, bool& exists,
                  FileOwner& owner, bool& chown_needed) {
  const std::string dir = dir_of(path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    std::fprintf(stderr, "tcestd: %s: %s\n", dir.c_str(), std::strerror(errno));
    return kFailed;
  }
  if (!S_ISDIR(st.st_mode)) {
    std::fprintf(stderr, "tcestd: %s: %s, not a folder\n", dir.c_str(), file_kind(st.st_mode));
    return kFailed;
  }
  if ((st.st_mode & 022) != 0) {
    std::fprintf(stderr,
                 "tcestd: %s: group- or world-writable: a learned-state folder must be "
                 "writable by its owner only (docs/live.md)\n",
                 dir.c_str());
    return kFailed;
  }
  owner = FileOwner{st.st_uid, st.st_gid};
  exists = false;
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      std::fprintf(stderr, "tcestd: %s: %s: a learned-state file must be a regular file\n",
                   path.c_str(), file_kind(st.st_mode));
      return kFailed;
    }
    exists = true;
    owner = FileOwner{st.st_uid, st.st_gid};
  } else if (errno != ENOENT) {
    std::fprintf(stderr, "tcestd: %s: %s\n", path.c_str(), std::strerror(errno));
    return kFailed;
  }
  // Root writes for the daemon's user: the new file keeps the old one's owner (or the
  // folder's), so that a DynamicUser= daemon can read it.
  chown_needed = ::geteuid() == 0;
  const std::string held = lock.acquire(dir);
  if (held == kStateDirLockHeld) {
    std::string how = a.instance.empty()
                          ? std::string("stop it first")
                          : "stop it first (systemctl stop tcestd@" + a.instance + ")";
    std::fprintf(stderr,
                 "tcestd: %s: refused: a running tcestd holds this state folder's lock (tcestd run "
                 "on it); %s, then run this again: the daemon loads the file when it starts. "
                 "Nothing was changed.\n",
                 dir.c_str(), how.c_str());
    return kFailed;
  }
  if (!held.empty()) {
    std::fprintf(stderr, "tcestd: %s\n", held.c_str());
    return kFailed;
  }
  return kOk;
}

int write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                const FileOwner& owner, bool chown_needed) {
  const std::string tmp = path + ".tmp";
  const std::string dir = dir_of(path);
  SaveError e;
  if (!write_learned_state_file(path.c_str(), tmp.c_str(), dir.c_str(), bytes.data(), bytes.size(),
                                e, chown_needed ? &owner : nullptr)) {
    std::fprintf(stderr, "tcestd: %s; %s is as it was\n",
                 save_error_message(e, path, tmp, dir).c_str(), path.c_str());
    return kFailed;
  }
  return kOk;
}

int cmd_show(const Args& a, const char* text) {
  const std::string path = target(a, 0);
  if (path.empty()) return usage(text, "state show needs FILE or --instance NAME");
  if (a.files.size() > (a.instance.empty() ? 1u : 0u))
    return usage(text, "state show takes one file");
  config::Config cfg;
  const config::Config* c = nullptr;
  if (!a.config.empty()) {
    config::LoadResult res = config::load_config(a.config);
    for (const auto& e : res.errors) std::fprintf(stderr, "%s\n", e.to_string().c_str());
    if (!res.ok()) return kUsage;
    cfg = std::move(res.config);
    c = &cfg;
  }
  const ReadState r = read_state(path);
  if (!r.ok) {
    std::fprintf(stderr, "tcestd: %s\n", r.why.c_str());
    return kFailed;
  }
  if (a.json)
    print_json(path, r, c);
  else
    print_text(path, r, c);
  return kOk;
}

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
      std::fprintf(stderr, "tcestd: %s\n", same.c_str());
      return kUsage;
    }
  }
  const ReadState r = read_state(path);
  if (!r.ok) {
    std::fprintf(stderr, "tcestd: %s\n", r.why.c_str());
    return kFailed;
  }
  std::string doc, why;
  if (!learned_state_to_json(r.d.file, doc, why)) {
    std::fprintf(stderr, "tcestd: %s: not exported: %s\n", path.c_str(), why.c_str());
    return kFailed;
  }
  OutputFile out;
  std::string error;
  if (!out.open(out_path, error, 0)) {
    std::fprintf(stderr, "tcestd: %s\n", error.c_str());
    return kUsage;
  }
  if (std::fputs(doc.c_str(), out.get()) < 0) out.note_write_error(errno);
  if (!out.commit(error)) {
    std::fprintf(stderr, "tcestd: %s\n", error.c_str());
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
    std::fprintf(stderr, "tcestd: %s\n", f.failure("'" + in + "'").c_str());
    return kFailed;
  }
  LearnedStateFile file;
  std::string error;
  if (!learned_state_from_json(f.text, in, file, error)) {
    std::fprintf(stderr, "%s\nnothing written\n", error.c_str());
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
      std::fprintf(stderr, "tcestd: %s; nothing written\n", error.c_str());
      return kFailed;
    }
  }
  if (const int rc = write_bytes(path, bytes, owner, chown_needed); rc != kOk) return rc;
  std::printf("%s: imported from %s (schema %u, sequence %llu, %zu bytes)%s%s\n", path.c_str(),
              in.c_str(), file.version, static_cast<unsigned long long>(file.sequence),
              bytes.size(), aside.empty() ? "" : "; the old file is kept as ", aside.c_str());
  return kOk;
}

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
    std::fprintf(stderr,
                 "tcestd: %s: no learned-state file: nothing to reset (the daemon starts "
                 "from the configuration)\n",
                 path.c_str());
    return kFailed;
  }
  std::string error;
  if (mask == learned_part::kAll) {
    // A whole reset: the file goes aside under its new name and no file is left, so the
    // daemon starts from the configuration (TcLearnedState 2, as with no file).
    const std::string aside = keep_aside(path, "reset", error);
    if (aside.empty() || ::unlink(path.c_str()) != 0) {
      std::fprintf(stderr, "tcestd: %s; nothing changed\n",
                   aside.empty() ? error.c_str() : std::strerror(errno));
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
    std::fprintf(stderr,
                 "tcestd: %s; a part cannot be reset in it: reset it whole (without "
                 "--part)\n",
                 r.why.c_str());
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
    std::fprintf(stderr, "tcestd: %s; nothing changed\n", error.c_str());
    return kFailed;
  }
  if (const int rc = write_bytes(path, bytes, owner, chown_needed); rc != kOk) return rc;
  std::printf(
      "%s: reset the %s part (kept: the other parts; sequence %llu); the old file is kept "
      "as %s\n",
      path.c_str(), a.part.c_str(), static_cast<unsigned long long>(f.sequence), aside.c_str());
  return kOk;
}

}  // namespace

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
