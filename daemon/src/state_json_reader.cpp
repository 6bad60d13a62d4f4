// Reading a learned-state file back from its JSON (state_json.hpp): the document parsed
// (json_tree.hpp), then its layout read out of the tree, each value at its own place.
#include <charconv>
#include <cmath>
#include <limits>

#include "json_tree.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/estimators/friction/adaptive_table.hpp"

namespace tcestd::daemon {
namespace {

using json::JMember;
using json::JsonError;
using json::JValue;
using json::kind_name;

// Reading the layout out of the tree: each getter names the value's path on failure.

class Layout {
 public:
  explicit Layout(JsonError& e) : e_(e) {}

  bool fail(const JValue& v, const std::string& path, const std::string& what) {
    e_ = JsonError{v.line, v.col, path + ": " + what};
    return false;
  }

  /// The object's members are exactly `keys` (in any order): an unknown one is reported at
  /// its key, a missing one at the object.
  bool keys(const JValue& v, const std::string& path, std::initializer_list<const char*> keys) {
    if (v.kind != JValue::kObject)
      return fail(v, path, std::string("expected an object, got ") + kind_name(v.kind));
    std::string all;
    for (const char* k : keys) all += std::string(all.empty() ? "" : ", ") + k;
    for (const JMember& m : v.members) {
      bool known = false;
      for (const char* k : keys) known = known || m.key == k;
      if (!known) {
        e_ = JsonError{m.line, m.col,
                       path + ": unknown key \"" + m.key + "\", expected one of " + all};
        return false;
      }
    }
    for (const char* k : keys)
      if (find(v, k) == nullptr) return fail(v, path, std::string("missing key \"") + k + "\"");
    return true;
  }

  static const JValue* find(const JValue& v, const char* key) {
    for (const JMember& m : v.members)
      if (m.key == key) return &m.value;
    return nullptr;
  }
  const JValue& at(const JValue& obj, const char* key) { return *find(obj, key); }

  bool f64(const JValue& v, const std::string& path, double& out, double lo = -HUGE_VAL,
           double hi = HUGE_VAL, const char* range = nullptr) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected a number, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec == std::errc::result_out_of_range || !std::isfinite(out))
      return fail(v, path, "expected a finite number, " + v.text + " is out of a double's range");
    if (r.ec != std::errc() || r.ptr != end)
      return fail(v, path, "expected a number, got " + v.text);
    if (out < lo || out > hi)
      return fail(v, path, std::string("expected ") + range + ", got " + v.text);
    return true;
  }

  bool u64(const JValue& v, const std::string& path, std::uint64_t& out,
           std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected an integer, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec != std::errc() || r.ptr != end || v.text[0] == '-' || out > hi)
      return fail(v, path,
                  "expected an integer from 0 to " + std::to_string(hi) + ", got " + v.text);
    return true;
  }
  bool u32(const JValue& v, const std::string& path, std::uint32_t& out) {
    std::uint64_t w = 0;
    if (!u64(v, path, w, std::numeric_limits<std::uint32_t>::max())) return false;
    out = static_cast<std::uint32_t>(w);
    return true;
  }
  bool i64(const JValue& v, const std::string& path, std::int64_t& out) {
    if (v.kind != JValue::kNumber)
      return fail(v, path, std::string("expected an integer, got ") + kind_name(v.kind));
    const char* b = v.text.data();
    const char* end = b + v.text.size();
    const auto r = std::from_chars(b, end, out);
    if (r.ec != std::errc() || r.ptr != end)
      return fail(v, path, "expected an integer of 64 bits (signed), got " + v.text);
    return true;
  }
  bool boolean(const JValue& v, const std::string& path, bool& out) {
    if (v.kind != JValue::kBool)
      return fail(v, path, std::string("expected true or false, got ") + kind_name(v.kind));
    out = v.boolean;
    return true;
  }
  bool str(const JValue& v, const std::string& path, std::string& out) {
    if (v.kind != JValue::kString)
      return fail(v, path, std::string("expected a string, got ") + kind_name(v.kind));
    out = v.text;
    return true;
  }
  /// `digits` lower-case hex digits into bytes, most significant first.
  bool hex(const JValue& v, const std::string& path, std::uint8_t* out, std::size_t bytes) {
    std::string s;
    if (!str(v, path, s)) return false;
    bool ok = s.size() == 2 * bytes;
    for (std::size_t k = 0; ok && k < s.size(); ++k)
      ok = (s[k] >= '0' && s[k] <= '9') || (s[k] >= 'a' && s[k] <= 'f');
    if (!ok)
      return fail(
          v, path,
          "expected " + std::to_string(2 * bytes) + " lower-case hex digits, got \"" + s + "\"");
    for (std::size_t k = 0; k < bytes; ++k) {
      auto nib = [](char c) {
        return static_cast<std::uint8_t>(c <= '9' ? c - '0' : c - 'a' + 10);
      };
      out[k] = static_cast<std::uint8_t>(nib(s[2 * k]) << 4 | nib(s[2 * k + 1]));
    }
    return true;
  }
  bool id64(const JValue& v, const std::string& path, std::uint64_t& out) {
    std::uint8_t b[8];
    if (!hex(v, path, b, 8)) return false;
    out = 0;
    for (std::uint8_t x : b) out = out << 8 | x;
    return true;
  }
  /// An array of exactly `n` items (n 0: any length from 2 to 64, returned in n).
  bool array(const JValue& v, const std::string& path, std::size_t& n) {
    if (v.kind != JValue::kArray)
      return fail(v, path, std::string("expected an array, got ") + kind_name(v.kind));
    if (n == 0) {
      if (v.items.size() < 2 || v.items.size() > est::kMaxTableNodes)
        return fail(v, path, "expected 2 to 64 nodes, got " + std::to_string(v.items.size()));
      n = v.items.size();
    } else if (v.items.size() != n) {
      return fail(v, path,
                  "expected " + std::to_string(n) + " items (one per node of axis_rpm), got " +
                      std::to_string(v.items.size()));
    }
    return true;
  }

 private:
  JsonError& e_;
};

}  // namespace

bool learned_state_from_json(const std::string& text, const std::string& name,
                             LearnedStateFile& out, std::string& error) {
  JsonError e;
  JValue root;
  auto failed = [&] {
    error = name + ":" + std::to_string(e.line) + ":" + std::to_string(e.col) + ": " + e.what;
    return false;
  };
  if (!json::parse_document(text, root, e)) return failed();
  Layout L(e);
  if (!L.keys(root, "the document",
              {"format", "format_version", "schema", "sequence", "vehicle_identity",
               "axis_identity", "provenance", "axis_rpm", "touchpoint", "table", "torque"}))
    return failed();
  LearnedStateFile f;
  std::string format;
  if (!L.str(L.at(root, "format"), "format", format)) return failed();
  if (format != "tcestd learned state") {
    L.fail(L.at(root, "format"), "format",
           "expected \"tcestd learned state\", got " + json_string(format));
    return failed();
  }
  std::uint64_t fv = 0;
  if (!L.u64(L.at(root, "format_version"), "format_version", fv)) return failed();
  if (fv != kStateJsonVersion) {
    L.fail(L.at(root, "format_version"), "format_version",
           "expected " + std::to_string(kStateJsonVersion) +
               " (this build reads that version), got " + std::to_string(fv));
    return failed();
  }
  std::uint64_t schema = 0;
  if (!L.u64(L.at(root, "schema"), "schema", schema)) return failed();
  if (schema < kLearnedStateOldestVersion || schema > kLearnedStateVersion) {
    L.fail(L.at(root, "schema"), "schema",
           "expected a learned-state schema from " + std::to_string(kLearnedStateOldestVersion) +
               " to " + std::to_string(kLearnedStateVersion) + ", got " + std::to_string(schema));
    return failed();
  }
  f.version = static_cast<std::uint32_t>(schema);
  if (!L.u64(L.at(root, "sequence"), "sequence", f.sequence) ||
      !L.id64(L.at(root, "vehicle_identity"), "vehicle_identity", f.id.vehicle) ||
      !L.id64(L.at(root, "axis_identity"), "axis_identity", f.id.axis))
    return failed();

  // Provenance: schema 5 has it, older schemas do not.
  const JValue& pv = L.at(root, "provenance");
  if (f.version < 5) {
    if (pv.kind != JValue::kNull) {
      L.fail(pv, "provenance",
             "expected null: schema " + std::to_string(f.version) + " records none");
      return failed();
    }
  } else {
    if (!L.keys(pv, "provenance",
                {"writer", "learned_until_unix_ns", "config_sha256", "tcestd_version"}))
      return failed();
    LearnedStateProvenance& p = f.provenance;
    std::string wname, version;
    if (!L.str(L.at(pv, "writer"), "provenance.writer", wname)) return failed();
    bool known = false;
    for (std::size_t k = 0; k < 4; ++k)
      if (wname == state_writer_name(static_cast<StateWriter>(k))) {
        p.writer = static_cast<StateWriter>(k);
        known = true;
      }
    if (!known) {
      L.fail(
          L.at(pv, "writer"), "provenance.writer",
          "expected one of \"unknown\", \"run\", \"replay\", \"reset\", got " + json_string(wname));
      return failed();
    }
    if (!L.i64(L.at(pv, "learned_until_unix_ns"), "provenance.learned_until_unix_ns",
               p.learned_until_unix_ns) ||
        !L.hex(L.at(pv, "config_sha256"), "provenance.config_sha256", p.config_sha256.data(), 32) ||
        !L.str(L.at(pv, "tcestd_version"), "provenance.tcestd_version", version))
      return failed();
    bool printable = version.size() < p.tcestd_version.size();
    for (const char ch : version) printable = printable && ch >= 0x20 && ch < 0x7F;
    if (!printable) {
      L.fail(L.at(pv, "tcestd_version"), "provenance.tcestd_version",
             "expected at most 15 printable ASCII characters, got " + json_string(version));
      return failed();
    }
    set_provenance_version(p, version.c_str());
  }

  // The node axis: strictly increasing, 2 to 64 nodes.
  est::PipelineLearnedState& s = f.state;
  est::AdaptiveTableState& t = s.table;
  const JValue& axis = L.at(root, "axis_rpm");
  std::size_t n = 0;
  if (!L.array(axis, "axis_rpm", n)) return failed();
  t.node_count = n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string path = "axis_rpm[" + std::to_string(k) + "]";
    const double lo = k == 0 ? -HUGE_VAL : std::nextafter(t.nodes_rpm[k - 1], HUGE_VAL);
    if (!L.f64(axis.items[k], path, t.nodes_rpm[k], lo, HUGE_VAL,
               "a node above the one before (the axis increases strictly)"))
      return failed();
  }

  // Touchpoint.
  const JValue& tp = L.at(root, "touchpoint");
  s.has_touchpoint = tp.kind != JValue::kNull;
  if (!s.has_touchpoint && f.version < 5) {
    L.fail(tp, "touchpoint", "expected an object: a part may be absent in schema 5 only");
    return failed();
  }
  if (s.has_touchpoint) {
    if (!L.keys(tp, "touchpoint", {"adaptive", "backstepping"})) return failed();
    const JValue& a = L.at(tp, "adaptive");
    auto& ad = s.touchpoint;
    const std::string pa = "touchpoint.adaptive.";
    if (!L.keys(a, "touchpoint.adaptive",
                {"theta_nm", "resid_var_nm2", "decay", "gain", "samples", "valid"}) ||
        !L.f64(L.at(a, "theta_nm"), pa + "theta_nm", ad.theta_nm) ||
        !L.f64(L.at(a, "resid_var_nm2"), pa + "resid_var_nm2", ad.resid_var, 0.0, HUGE_VAL,
               "a variance, >= 0") ||
        !L.f64(L.at(a, "decay"), pa + "decay", ad.decay, 0.0, 1.0, "a share from 0 to 1") ||
        !L.f64(L.at(a, "gain"), pa + "gain", ad.gain) ||
        !L.u32(L.at(a, "samples"), pa + "samples", ad.samples) ||
        !L.boolean(L.at(a, "valid"), pa + "valid", ad.valid))
      return failed();
    const JValue& b = L.at(tp, "backstepping");
    s.has_backstepping = b.kind != JValue::kNull;
    if (s.has_backstepping && f.version < 3) {
      L.fail(b, "touchpoint.backstepping",
             "expected null: schema " + std::to_string(f.version) + " has no backstepping block");
      return failed();
    }
    if (s.has_backstepping) {
      auto& bs = s.backstepping;
      const std::string pb = "touchpoint.backstepping.";
      if (!L.keys(b, "touchpoint.backstepping",
                  {"theta_nm", "p_cov", "prior_gain", "last_a", "coef_sum", "resid_cov", "samples",
                   "valid"}) ||
          !L.f64(L.at(b, "theta_nm"), pb + "theta_nm", bs.theta_nm) ||
          !L.f64(L.at(b, "p_cov"), pb + "p_cov", bs.p_cov,
                 std::numeric_limits<double>::denorm_min(), HUGE_VAL, "a covariance, > 0") ||
          !L.f64(L.at(b, "prior_gain"), pb + "prior_gain", bs.prior_gain, 0.0, 1.0,
                 "a share from 0 to 1") ||
          !L.f64(L.at(b, "last_a"), pb + "last_a", bs.last_a, 0.0, 1.0, "a from 0 to 1") ||
          !L.u32(L.at(b, "samples"), pb + "samples", bs.samples) ||
          !L.boolean(L.at(b, "valid"), pb + "valid", bs.valid))
        return failed();
      for (const char* key : {"coef_sum", "resid_cov"}) {
        const JValue& arr = L.at(b, key);
        std::size_t five = 5;
        auto& dst = std::strcmp(key, "coef_sum") == 0 ? bs.coef_sum : bs.resid_cov;
        if (!L.array(arr, pb + key, five)) return failed();
        for (std::size_t k = 0; k < 5; ++k)
          if (!L.f64(arr.items[k], pb + key + "[" + std::to_string(k) + "]", dst[k],
                     k == 0 ? 0.0 : -HUGE_VAL, HUGE_VAL, "a sum of squares, >= 0"))
            return failed();
      }
    }
  }

  // Table.
  const JValue& tb = L.at(root, "table");
  s.has_table = tb.kind != JValue::kNull;
  if (!s.has_table && f.version < 5) {
    L.fail(tb, "table", "expected an object: a part may be absent in schema 5 only");
    return failed();
  }
  if (s.has_table) {
    if (!L.keys(tb, "table",
                {"mu", "r_diag", "r_off", "counts", "residual_var", "updates", "engagements"}))
      return failed();
    for (const char* key : {"mu", "r_diag", "r_off"}) {
      const JValue& arr = L.at(tb, key);
      std::size_t m = n;
      if (!L.array(arr, std::string("table.") + key, m)) return failed();
      double* dst = std::strcmp(key, "mu") == 0       ? t.theta.data()
                    : std::strcmp(key, "r_diag") == 0 ? t.r_diag.data()
                                                      : t.r_off.data();
      for (std::size_t k = 0; k < n; ++k)
        if (!L.f64(arr.items[k], std::string("table.") + key + "[" + std::to_string(k) + "]",
                   dst[k]))
          return failed();
    }
    const JValue& counts = L.at(tb, "counts");
    std::size_t m = n;
    if (!L.array(counts, "table.counts", m)) return failed();
    for (std::size_t k = 0; k < n; ++k)
      if (!L.u32(counts.items[k], "table.counts[" + std::to_string(k) + "]", t.counts[k]))
        return failed();
    if (!L.f64(L.at(tb, "residual_var"), "table.residual_var", t.residual_var, 0.0, HUGE_VAL,
               "a variance, >= 0") ||
        !L.u64(L.at(tb, "updates"), "table.updates", t.updates) ||
        !L.u64(L.at(tb, "engagements"), "table.engagements", s.engagements))
      return failed();
    // R (6.11) positive definite, as the table's own check on load.
    std::array<double, est::kMaxTableNodes> ones{}, z{};
    ones.fill(1.0);
    if (!est::AdaptiveTable::solve_tridiagonal(n, t.r_diag.data(), t.r_off.data(), ones.data(),
                                               z.data())) {
      L.fail(L.at(tb, "r_diag"), "table.r_diag",
             "expected R (r_diag, r_off) positive definite, it is not");
      return failed();
    }
  }

  // Torque.
  const JValue& tq = L.at(root, "torque");
  if (tq.kind == JValue::kNull) {
    if (f.version >= 2 && f.version < 5) {
      L.fail(tq, "torque",
             "expected an object: schema " + std::to_string(f.version) +
                 " holds the fused torque's m");
      return failed();
    }
  } else {
    if (f.version < 2) {
      L.fail(tq, "torque", "expected null: schema 1 holds no m");
      return failed();
    }
    if (!L.keys(tq, "torque", {"fusion_mean_square_nm2"}) ||
        !L.f64(L.at(tq, "fusion_mean_square_nm2"), "torque.fusion_mean_square_nm2",
               s.fusion_mean_square_nm2, 0.0, HUGE_VAL, "a mean square, >= 0"))
      return failed();
  }
  if (encode_learned_state_file(f).empty()) {
    L.fail(root, "the document", "does not fit the binary layout");
    return failed();
  }
  out = f;
  return true;
}

}  // namespace tcestd::daemon
