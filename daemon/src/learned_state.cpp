#include "tcestd/daemon/learned_state.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace tcestd::daemon {
namespace {

constexpr char kMagic[8] = {'T', 'C', 'E', 'S', 'T', 'D', 'L', 'S'};

// CRC-32 written here rather than taken from zlib: 20 lines, no new dependency for the
// daemon, and the same reflected 0xEDB88320 polynomial (zlib's crc32() gives equal values).
constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

// Writes little-endian values into a caller's buffer, never past its end (the live loop
// encodes into a buffer sized once at start-up: no allocation).
class Writer {
 public:
  Writer(std::uint8_t* b, std::size_t cap, std::size_t at = 0) : b_(b), cap_(cap), at_(at) {}
  std::size_t size() const { return at_; }
  bool ok() const { return ok_; }
  void u8(std::uint8_t v) {
    if (at_ >= cap_) {
      ok_ = false;
      return;
    }
    b_[at_++] = v;
  }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f64(double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, 8);
    u64(v);
  }

 private:
  std::uint8_t* b_;
  std::size_t cap_;
  std::size_t at_;
  bool ok_ = true;
};

class Reader {
 public:
  Reader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  std::size_t left() const { return n_ - at_; }
  std::uint8_t u8() { return need(1) ? p_[at_++] : 0; }
  std::uint32_t u32() {
    if (!need(4)) return 0;
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= std::uint32_t(p_[at_++]) << (8 * k);
    return v;
  }
  std::uint64_t u64() {
    if (!need(8)) return 0;
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= std::uint64_t(p_[at_++]) << (8 * k);
    return v;
  }
  double f64() {
    const std::uint64_t v = u64();
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }

 private:
  bool need(std::size_t k) {
    if (!ok_ || n_ - at_ < k) ok_ = false;
    return ok_;
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = kCrcTable[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::uint32_t learned_state_crc(const std::uint8_t* file, std::size_t n, std::uint32_t version) {
  constexpr std::uint8_t kZero[4] = {0, 0, 0, 0};
  std::uint32_t crc = crc32(file, 40);
  if (version < 4) return crc32(file + kLearnedStateHeaderSize, n - kLearnedStateHeaderSize, crc);
  crc = crc32(kZero, sizeof kZero, crc);
  return crc32(file + 44, n - 44, crc);
}

LearnedStateIdentity learned_state_identity(const std::string& vehicle_name,
                                            const est::AdaptiveTableParams& table) {
  LearnedStateIdentity id;
  id.vehicle = fnv1a(vehicle_name.data(), vehicle_name.size());
  const std::uint64_t n = table.node_count;
  id.axis = fnv1a(&n, sizeof n);
  id.axis = fnv1a(table.nodes_rpm.data(), table.node_count * sizeof(double), id.axis);
  return id;
}

std::uint8_t learned_parts(const est::PipelineLearnedState& s) {
  return static_cast<std::uint8_t>(
      (s.has_touchpoint ? learned_part::kTouchpoint : 0) |
      (s.has_table ? learned_part::kTable : 0) |
      (std::isnan(s.fusion_mean_square_nm2) ? 0 : learned_part::kTorque));
}

void clear_learned_parts(est::PipelineLearnedState& s, std::uint8_t mask) {
  if (mask & learned_part::kTouchpoint) {
    s.touchpoint = {};
    s.backstepping = {};
    s.has_backstepping = false;
    s.has_touchpoint = false;
  }
  if (mask & learned_part::kTable) {
    est::AdaptiveTableState t;  // the axis stays: it is the file's identity
    t.node_count = s.table.node_count;
    t.nodes_rpm = s.table.nodes_rpm;
    s.table = t;
    s.engagements = 0;
    s.has_table = false;
  }
  if (mask & learned_part::kTorque)
    s.fusion_mean_square_nm2 = std::numeric_limits<double>::quiet_NaN();
}

const char* state_writer_name(StateWriter w) {
  switch (w) {
    case StateWriter::kRun:
      return "run";
    case StateWriter::kReplay:
      return "replay";
    case StateWriter::kReset:
      return "reset";
    case StateWriter::kUnknown:
      break;
  }
  return "unknown";
}

void set_provenance_version(LearnedStateProvenance& p, const char* version) {
  p.tcestd_version.fill('\0');
  for (std::size_t k = 0; k + 1 < p.tcestd_version.size() && version[k] != '\0'; ++k)
    p.tcestd_version[k] = version[k];
}

std::size_t encode_learned_state_file(const LearnedStateFile& f, std::uint8_t* out,
                                      std::size_t capacity) {
  if (capacity < kLearnedStateHeaderSize) return 0;
  if (f.version < kLearnedStateOldestVersion || f.version > kLearnedStateVersion) return 0;
  const std::uint8_t parts = learned_parts(f.state);
  // Before schema 5 a file holds every part but m (NaN in schema 1, which has no m).
  if (f.version < 5 && (parts | learned_part::kTorque) != learned_part::kAll) return 0;
  // An absent part is written in its cleared form, so that a file is one byte string per
  // state and `state export` / `import` give the same bytes back.
  est::PipelineLearnedState s = f.state;
  clear_learned_parts(s, static_cast<std::uint8_t>(learned_part::kAll & ~parts));
  if (f.version >= 5 && !s.has_backstepping) s.backstepping = {};  // none saved: its defaults
  Writer w(out, capacity, kLearnedStateHeaderSize);
  // Touchpoint (Ch. 2) adaptation state.
  w.f64(s.touchpoint.theta_nm);
  w.f64(s.touchpoint.resid_var);
  w.f64(s.touchpoint.decay);
  w.f64(s.touchpoint.gain);
  w.u32(s.touchpoint.samples);
  w.u8(s.touchpoint.valid ? 1 : 0);
  // The table (Ch. 6): axis, nodes, information matrix, counts.
  const est::AdaptiveTableState& t = s.table;
  const std::size_t n = t.node_count <= est::kMaxTableNodes ? t.node_count : 0;
  w.u32(static_cast<std::uint32_t>(n));
  for (std::size_t k = 0; k < n; ++k) w.f64(t.nodes_rpm[k]);
  for (std::size_t k = 0; k < n; ++k) w.f64(t.theta[k]);
  for (std::size_t k = 0; k < n; ++k) w.f64(t.r_diag[k]);
  for (std::size_t k = 0; k < n; ++k) w.f64(t.r_off[k]);
  for (std::size_t k = 0; k < n; ++k) w.u32(t.counts[k]);
  w.f64(t.residual_var);
  w.u64(t.updates);
  w.u64(s.engagements);
  if (f.version >= 2) w.f64(s.fusion_mean_square_nm2);
  if (f.version >= 3) {
    // Schema 3: the backstepping scheme's estimate, covariance and health sums.
    const est::DeadbeatBackstepping::LearnedState& b = s.backstepping;
    w.u8(s.has_backstepping ? 1 : 0);
    w.f64(b.theta_nm);
    w.f64(b.p_cov);
    w.f64(b.prior_gain);
    w.f64(b.last_a);
    for (double v : b.coef_sum) w.f64(v);
    for (double v : b.resid_cov) w.f64(v);
    w.u32(b.samples);
    w.u8(b.valid ? 1 : 0);
  }
  if (f.version >= 5) {
    // Schema 5: the parts and the provenance.
    const LearnedStateProvenance& p = f.provenance;
    w.u8(parts);
    w.u8(static_cast<std::uint8_t>(p.writer));
    w.u64(static_cast<std::uint64_t>(p.learned_until_unix_ns));
    for (std::uint8_t b : p.config_sha256) w.u8(b);
    for (char ch : p.tcestd_version) w.u8(static_cast<std::uint8_t>(ch));
  }
  if (!w.ok()) return 0;
  const std::size_t size = w.size();
  // Header.
  const std::size_t payload = size - kLearnedStateHeaderSize;
  Writer hw(out, kLearnedStateHeaderSize);
  for (char ch : kMagic) hw.u8(static_cast<std::uint8_t>(ch));
  hw.u32(f.version);
  hw.u32(static_cast<std::uint32_t>(payload));
  hw.u64(f.sequence);
  hw.u64(f.id.vehicle);
  hw.u64(f.id.axis);
  hw.u32(0);  // the CRC's place, zero while it is computed
  hw.u32(0);  // reserved
  const std::uint32_t crc = learned_state_crc(out, size, f.version);
  for (int k = 0; k < 4; ++k) out[40 + k] = static_cast<std::uint8_t>(crc >> (8 * k));
  return size;
}

std::vector<std::uint8_t> encode_learned_state_file(const LearnedStateFile& f) {
  std::vector<std::uint8_t> b(kLearnedStateMaxSize);
  b.resize(encode_learned_state_file(f, b.data(), b.size()));
  return b;
}

std::size_t encode_learned_state(const est::PipelineLearnedState& s, const LearnedStateIdentity& id,
                                 std::uint64_t sequence, std::uint8_t* out, std::size_t capacity,
                                 const LearnedStateProvenance& prov) {
  LearnedStateFile f;
  f.sequence = sequence;
  f.id = id;
  f.provenance = prov;
  f.state = s;
  return encode_learned_state_file(f, out, capacity);
}

std::vector<std::uint8_t> encode_learned_state(const est::PipelineLearnedState& s,
                                               const LearnedStateIdentity& id,
                                               std::uint64_t sequence,
                                               const LearnedStateProvenance& prov) {
  std::vector<std::uint8_t> b(kLearnedStateMaxSize);
  b.resize(encode_learned_state(s, id, sequence, b.data(), b.size(), prov));
  return b;
}

DecodedLearnedState decode_learned_state_file(const std::uint8_t* data, std::size_t n) {
  DecodedLearnedState d;
  if (n < kLearnedStateHeaderSize) {
    d.why = "truncated (" + std::to_string(n) + " bytes, header is 48)";
    return d;
  }
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) {
    d.why = "not a tcestd learned-state file (bad magic)";
    return d;
  }
  Reader h(data + 8, 40);
  const std::uint32_t version = h.u32();
  const std::uint32_t payload = h.u32();
  d.sequence = h.u64();
  const std::uint64_t vehicle = h.u64();
  const std::uint64_t axis = h.u64();
  const std::uint32_t crc_stored = h.u32();
  const std::uint32_t reserved = h.u32();
  if (version < kLearnedStateOldestVersion || version > kLearnedStateVersion) {
    d.why = "schema version " + std::to_string(version) + ", this build reads " +
            std::to_string(kLearnedStateOldestVersion) + " to " +
            std::to_string(kLearnedStateVersion);
    return d;
  }
  if (n != kLearnedStateHeaderSize + payload) {
    d.why = "length " + std::to_string(n) + " does not match the header's " +
            std::to_string(kLearnedStateHeaderSize + payload);
    return d;
  }
  // Outside the CRC of schemas 1-3: only this check covers those bits there.
  if (reserved != 0) {
    d.why = "reserved header bytes 44-47 are not zero";
    return d;
  }
  if (learned_state_crc(data, n, version) != crc_stored) {
    d.why = "CRC-32 mismatch";
    return d;
  }
  d.file.version = version;
  d.file.sequence = d.sequence;
  d.file.id = LearnedStateIdentity{vehicle, axis};
  Reader r(data + kLearnedStateHeaderSize, payload);
  est::PipelineLearnedState& s = d.state;
  s.touchpoint.theta_nm = r.f64();
  s.touchpoint.resid_var = r.f64();
  s.touchpoint.decay = r.f64();
  s.touchpoint.gain = r.f64();
  s.touchpoint.samples = r.u32();
  s.touchpoint.valid = r.u8() != 0;
  const std::uint32_t nodes = r.u32();
  if (!r.ok() || nodes < 2 || nodes > est::kMaxTableNodes) {
    d.why = "bad node count";
    return d;
  }
  est::AdaptiveTableState& t = s.table;
  t.node_count = nodes;
  for (std::size_t k = 0; k < nodes; ++k) t.nodes_rpm[k] = r.f64();
  for (std::size_t k = 0; k < nodes; ++k) t.theta[k] = r.f64();
  for (std::size_t k = 0; k < nodes; ++k) t.r_diag[k] = r.f64();
  for (std::size_t k = 0; k < nodes; ++k) t.r_off[k] = r.f64();
  for (std::size_t k = 0; k < nodes; ++k) t.counts[k] = r.u32();
  t.residual_var = r.f64();
  t.updates = r.u64();
  s.engagements = r.u64();
  if (version >= 2) s.fusion_mean_square_nm2 = r.f64();
  if (version >= 3) {
    est::DeadbeatBackstepping::LearnedState& b = s.backstepping;
    s.has_backstepping = r.u8() != 0;
    b.theta_nm = r.f64();
    b.p_cov = r.f64();
    b.prior_gain = r.f64();
    b.last_a = r.f64();
    for (double& v : b.coef_sum) v = r.f64();
    for (double& v : b.resid_cov) v = r.f64();
    b.samples = r.u32();
    b.valid = r.u8() != 0;
  }
  if (version >= 5) {
    const std::uint8_t parts = r.u8();
    LearnedStateProvenance& p = d.file.provenance;
    p.writer = static_cast<StateWriter>(r.u8());
    p.learned_until_unix_ns = static_cast<std::int64_t>(r.u64());
    for (std::uint8_t& b : p.config_sha256) b = r.u8();
    for (char& ch : p.tcestd_version) ch = static_cast<char>(r.u8());
    if (r.ok() && (parts & ~learned_part::kAll) != 0) {
      d.why = "unknown bits in the parts byte";
      return d;
    }
    if (r.ok() &&
        static_cast<std::uint8_t>(p.writer) > static_cast<std::uint8_t>(StateWriter::kReset)) {
      d.why = "unknown writer " + std::to_string(static_cast<unsigned>(p.writer));
      return d;
    }
    s.has_touchpoint = (parts & learned_part::kTouchpoint) != 0;
    s.has_table = (parts & learned_part::kTable) != 0;
    // A file without m says so in its parts byte; one with m must hold a number there.
    if (r.ok() && ((parts & learned_part::kTorque) != 0) == std::isnan(s.fusion_mean_square_nm2)) {
      d.why = "the parts byte and the fused torque's m disagree";
      return d;
    }
  }
  if (!r.ok() || r.left() != 0) {
    d.why = "payload does not match its layout";
    return d;
  }
  d.file.state = s;
  if (version >= 5) {
    // One byte string per state: flags 0 or 1, absent parts in their cleared form.
    std::array<std::uint8_t, kLearnedStateMaxSize> again{};
    const std::size_t m = encode_learned_state_file(d.file, again.data(), again.size());
    if (m != n || std::memcmp(again.data(), data, n) != 0) {
      d.why =
          "not in its one encoding (a flag byte other than 0 or 1, or values in a part the "
          "parts byte says is absent)";
      return d;
    }
  }
  d.ok = true;
  return d;
}

DecodedLearnedState decode_learned_state(const std::uint8_t* data, std::size_t n,
                                         const LearnedStateIdentity& id) {
  DecodedLearnedState d = decode_learned_state_file(data, n);
  if (!d.ok) return d;
  if (d.file.id.vehicle != id.vehicle) {
    d.ok = false;
    d.why = "written for another vehicle";
  } else if (d.file.id.axis != id.axis) {
    d.ok = false;
    d.why = "written for another node axis of the friction table";
  }
  return d;
}

}  // namespace tcestd::daemon
