#include "tcestd/daemon/provenance.hpp"

#include <fcntl.h>
#include <nettle/sha2.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace tcestd::daemon {
namespace {

namespace fs = std::filesystem;

// A YAML double-quoted scalar: a path may hold anything.
std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += static_cast<char>(ch);
    } else if (ch < 0x20 || ch == 0x7F) {
      static const char* hex = "0123456789ABCDEF";
      out += "\\x";
      out += hex[ch >> 4];
      out += hex[ch & 15];
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::string file_sha256(const std::string& path) {
  if (path == "-") return "not hashed: standard input";
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return std::string("not hashed: cannot read: ") + std::strerror(errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return "not hashed: not a regular file";  // a pipe's data went to the calibration
  }
  sha256_ctx ctx;
  sha256_init(&ctx);
  static thread_local unsigned char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return std::string("not hashed: cannot read: ") + std::strerror(e);
    }
    if (n == 0) break;
    sha256_update(&ctx, static_cast<std::size_t>(n), buf);
  }
  ::close(fd);
  unsigned char digest[SHA256_DIGEST_SIZE];
  sha256_digest(&ctx, sizeof digest, digest);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const unsigned char b : digest) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

std::string calibration_header(const CalibrationOrigin& o) {
  std::error_code ec;
  const fs::path config = fs::absolute(o.config_path, ec);
  std::string base = config.lexically_normal().string();
  if (!o.out_path.empty() && o.out_path != "-") {
    // Relative (the pair can move together) when both lie under the same top folder, as a
    // vehicle's folder of design file and calibrations does; else absolute.
    const fs::path dir = fs::absolute(o.out_path, ec).parent_path().lexically_normal();
    const fs::path cfg = config.lexically_normal();
    const auto top = [](const fs::path& p) {
      auto it = p.begin();
      return it != p.end() && ++it != p.end() ? *it : fs::path();
    };
    const fs::path rel = cfg.lexically_relative(dir);
    if (!rel.empty() && !top(cfg).empty() && top(cfg) == top(dir)) base = rel.string();
  }
  std::string h = "schema_version: 1\n";
  h += "base: " + yaml_quoted(base) + "  # this calibration lies over it (docs/configuration.md)\n";
  h += "provenance:\n";
  h += "  command: " + yaml_quoted("tcestd " + o.command) + "\n";
  h += "  tcestd_version: " + yaml_quoted(o.tcestd_version) + "\n";
  h += "  written_utc: " + yaml_quoted(utc_now()) + "\n";
  h += "  logs:\n";
  for (const std::string& l : o.logs) {
    struct stat st {};
    const bool sized = l != "-" && ::stat(l.c_str(), &st) == 0 && S_ISREG(st.st_mode);
    h += "    - {path: " + yaml_quoted(l) +
         (sized ? ", bytes: " + yaml_quoted(std::to_string(st.st_size)) : std::string()) +
         ", sha256: " + yaml_quoted(file_sha256(l)) + "}\n";
  }
  return h;
}

std::array<std::uint8_t, 32> config_sha256(const config::Config& c) {
  std::vector<std::string> files{c.path};
  for (std::size_t i = 1; i < c.layers.size(); ++i) files.push_back(c.layers[i].path);
  files.insert(files.end(), c.dbc_paths.begin(), c.dbc_paths.end());
  sha256_ctx ctx;
  sha256_init(&ctx);
  std::array<std::uint8_t, 32> digest{};
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) return digest;  // unreadable: unknown (zero)
    std::uint8_t len[8];
    for (int k = 0; k < 8; ++k)
      len[k] = static_cast<std::uint8_t>(std::uint64_t(bytes.size()) >> (8 * k));
    sha256_update(&ctx, sizeof len, len);
    sha256_update(&ctx, bytes.size(), reinterpret_cast<const std::uint8_t*>(bytes.data()));
  }
  sha256_digest(&ctx, digest.size(), digest.data());
  return digest;
}

LearnedStateProvenance learned_state_provenance(StateWriter writer, const config::Config& c) {
  LearnedStateProvenance p;
  p.writer = writer;
  p.config_sha256 = config_sha256(c);
  set_provenance_version(p, TCESTD_VERSION);
  return p;
}

}  // namespace tcestd::daemon
