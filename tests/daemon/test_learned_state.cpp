// The learned-state file: round trip, corruption (truncated, any single flipped bit, wrong
// version, other node axis, other vehicle) moved aside and never overwritten, and the killer test:
// a child process saving in a loop is SIGKILLed at random points hundreds of times; afterwards the
// file always loads and holds either the old or a newer complete state.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <algorithm>
#include <array>
#include <utility>

#include "tcestd/daemon/learned_state_file.hpp"
#include "tcestd/daemon/state_json.hpp"
#include "tcestd/daemon/state_store.hpp"

using namespace tcestd;

namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/tcestd-state-XXXXXX";
  REQUIRE(::mkdtemp(tmpl) != nullptr);
  return tmpl;
}

// A state whose every value follows from its sequence number, so a mixed file shows.
est::PipelineLearnedState state_for(std::uint64_t seq, std::size_t nodes = 4) {
  est::PipelineLearnedState s;
  s.touchpoint.theta_nm = 1.0 + double(seq);
  s.touchpoint.samples = static_cast<std::uint32_t>(seq);
  s.touchpoint.valid = true;
  s.table.node_count = nodes;
  for (std::size_t k = 0; k < nodes; ++k) {
    s.table.nodes_rpm[k] = 5.0 * double(k);
    s.table.theta[k] = 0.1 + 1e-6 * double(seq) + double(k);
    s.table.r_diag[k] = 2.0 + double(seq);
    s.table.r_off[k] = k + 1 < nodes ? 0.5 : 0.0;
    s.table.counts[k] = static_cast<std::uint32_t>(seq + k);
  }
  s.table.residual_var = 1e-4;
  s.table.updates = seq * 10;
  s.engagements = seq;
  s.fusion_mean_square_nm2 = 100.0 + double(seq);
  s.has_backstepping = true;
  s.backstepping.theta_nm = -1.0 - double(seq);
  s.backstepping.p_cov = 0.01 + 1e-3 * double(seq);
  s.backstepping.prior_gain = 0.5;
  s.backstepping.last_a = 0.99;
  for (std::size_t l = 0; l < 5; ++l) {
    s.backstepping.coef_sum[l] = 1e-3 * double(seq + l);
    s.backstepping.resid_cov[l] = 1e-9 * double(seq + 2 * l);
  }
  s.backstepping.samples = static_cast<std::uint32_t>(3 * seq);
  s.backstepping.valid = true;
  return s;
}

bool consistent(const est::PipelineLearnedState& s, std::uint64_t seq) {
  const est::PipelineLearnedState e = state_for(seq);
  if (s.table.node_count != e.table.node_count || s.engagements != seq) return false;
  for (std::size_t k = 0; k < e.table.node_count; ++k)
    if (s.table.theta[k] != e.table.theta[k] || s.table.counts[k] != e.table.counts[k])
      return false;
  return s.touchpoint.theta_nm == e.touchpoint.theta_nm &&
         s.fusion_mean_square_nm2 == e.fusion_mean_square_nm2 && s.has_backstepping &&
         s.backstepping.theta_nm == e.backstepping.theta_nm &&
         s.backstepping.p_cov == e.backstepping.p_cov &&
         s.backstepping.coef_sum == e.backstepping.coef_sum &&
         s.backstepping.resid_cov == e.backstepping.resid_cov &&
         s.backstepping.samples == e.backstepping.samples && s.backstepping.valid;
}

std::vector<char> read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_file(const std::string& p, const std::vector<char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(b.data(), std::streamsize(b.size()));
}
std::vector<std::string> list_dir(const std::string& d) {
  std::vector<std::string> out;
  DIR* dir = ::opendir(d.c_str());
  while (dirent* e = ::readdir(dir))
    if (e->d_name[0] != '.') out.emplace_back(e->d_name);
  ::closedir(dir);
  return out;
}
void remove_dir(const std::string& d) {
  for (const auto& n : list_dir(d)) std::remove((d + "/" + n).c_str());
  ::rmdir(d.c_str());
}

est::AdaptiveTableParams axis4() {
  est::AdaptiveTableParams p;
  for (std::size_t k = 0; k < 4; ++k) p.nodes_rpm[k] = 5.0 * double(k);
  return p;
}

}  // namespace

TEST_CASE("CRC-32 is the IEEE one", "[state]") {
  CHECK(daemon::crc32("123456789", 9) == 0xCBF43926u);  // the standard check value
}

TEST_CASE("a saved state loads back exactly", "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  REQUIRE(daemon::save_learned_state(path, state_for(7), id, 7, err));
  const auto l = daemon::load_learned_state(path, id);
  CHECK(l.status == daemon::LearnedStateStatus::kRestored);
  CHECK(l.sequence == 7);
  CHECK(consistent(l.state, 7));
  CHECK(list_dir(dir).size() == 1);  // no temp file left
  const auto none = daemon::load_learned_state(dir + "/absent", id);
  CHECK(none.status == daemon::LearnedStateStatus::kNone);
  remove_dir(dir);
}

namespace {
// An older schema rebuilt from a current encoding: schema 4 is schema 5 without its
// provenance block, schema 3 is schema 4's payload under a CRC over bytes 0..39 and the
// payload, schema 2 is schema 3 without the backstepping block, schema 1 is schema 2 without
// the fusion's m (the last f64).
std::vector<std::uint8_t> as_schema(std::vector<std::uint8_t> b, std::uint32_t version,
                                    std::size_t drop) {
  REQUIRE(b.size() > daemon::kLearnedStateHeaderSize + drop);
  b.resize(b.size() - drop);
  auto put_u32 = [&b](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  };
  put_u32(8, version);
  put_u32(12, static_cast<std::uint32_t>(b.size() - daemon::kLearnedStateHeaderSize));
  put_u32(40, 0);
  put_u32(40, daemon::learned_state_crc(b.data(), b.size(), version));
  return b;
}
}  // namespace

TEST_CASE("every single flipped bit of a file fails to load, in schema 5 and schema 3", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  const std::vector<std::uint8_t> now = daemon::encode_learned_state(state_for(5), id, 5);
  const std::vector<std::uint8_t> schema3 = as_schema(now, 3, daemon::kProvenanceBlockSize);
  for (const auto* file : {&now, &schema3}) {
    const std::uint32_t version = (*file)[8];
    INFO("schema " << version);
    REQUIRE(daemon::decode_learned_state(file->data(), file->size(), id).ok);
    std::size_t accepted = 0;
    std::vector<std::uint8_t> b = *file;
    for (std::size_t bit = 0; bit < 8 * b.size(); ++bit) {
      b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
      if (d.ok) {
        ++accepted;
        UNSCOPED_INFO("bit " << bit << " (byte " << bit / 8 << ") flipped still loads");
      }
      b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    CHECK(accepted == 0);
  }
}

TEST_CASE("a schema-3 file (CRC over bytes 0..39 and the payload) loads whole", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  const auto b =
      as_schema(daemon::encode_learned_state(state_for(5), id, 5), 3, daemon::kProvenanceBlockSize);
  const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
  INFO(d.why);
  REQUIRE(d.ok);
  CHECK(consistent(d.state, 5));
  // Its reserved word lies outside its CRC: set, the file is refused all the same.
  auto r = b;
  r[46] = 1;
  const auto dr = daemon::decode_learned_state(r.data(), r.size(), id);
  CHECK_FALSE(dr.ok);
  CHECK(dr.why.find("reserved") != std::string::npos);
}

TEST_CASE("schema-1 and schema-2 files still load", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  const std::vector<std::uint8_t> now = daemon::encode_learned_state(state_for(5), id, 5);
  const std::size_t block = daemon::kBacksteppingBlockSize + daemon::kProvenanceBlockSize;
  // Schema 2: everything but the backstepping's state, which then starts from its prior.
  {
    const auto b = as_schema(now, 2, block);
    const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
    INFO(d.why);
    REQUIRE(d.ok);
    CHECK(d.state.fusion_mean_square_nm2 == state_for(5).fusion_mean_square_nm2);
    CHECK_FALSE(d.state.has_backstepping);
  }
  // Schema 1: without the fused torque's m as well.
  const auto b = as_schema(now, 1, block + 8);
  const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
  INFO(d.why);
  REQUIRE(d.ok);
  CHECK(d.state.table.theta[2] == state_for(5).table.theta[2]);
  CHECK(std::isnan(d.state.fusion_mean_square_nm2));  // the fusion starts from its prior
  CHECK_FALSE(d.state.has_backstepping);
  // The same bytes claiming a newer schema are short: refused.
  CHECK_FALSE(
      daemon::decode_learned_state(as_schema(now, 2, block + 8).data(), now.size() - block - 8, id)
          .ok);
  CHECK_FALSE(
      daemon::decode_learned_state(as_schema(now, 3, block).data(), now.size() - block, id).ok);
  CHECK_FALSE(
      daemon::decode_learned_state(as_schema(now, 4, block).data(), now.size() - block, id).ok);
  CHECK_FALSE(daemon::decode_learned_state(as_schema(now, 5, daemon::kProvenanceBlockSize).data(),
                                           now.size() - daemon::kProvenanceBlockSize, id)
                  .ok);
}

TEST_CASE("the encoder writes each older schema as the files of that schema are", "[state]") {
  // `tcestd state import` rewrites a file in the schema it was exported from.
  const auto id = daemon::learned_state_identity("car", axis4());
  const std::vector<std::uint8_t> now = daemon::encode_learned_state(state_for(5), id, 5);
  const std::size_t bs = daemon::kBacksteppingBlockSize, pv = daemon::kProvenanceBlockSize;
  const std::pair<std::uint32_t, std::size_t> schemas[] = {
      {1, bs + pv + 8}, {2, bs + pv}, {3, pv}, {4, pv}};
  for (const auto& [version, drop] : schemas) {
    INFO("schema " << version);
    const auto old = as_schema(now, version, drop);
    const daemon::DecodedLearnedState d = daemon::decode_learned_state_file(old.data(), old.size());
    REQUIRE(d.ok);
    CHECK(daemon::encode_learned_state_file(d.file) == old);
  }
  // A part cleared by `state reset` exists only in schema 5.
  daemon::LearnedStateFile f;
  f.version = 4;
  f.id = id;
  f.state = state_for(5);
  daemon::clear_learned_parts(f.state, daemon::learned_part::kTable);
  CHECK(daemon::encode_learned_state_file(f).empty());
}

TEST_CASE("schema 5: parts cleared, provenance kept, one encoding per state", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  daemon::LearnedStateProvenance prov;
  prov.writer = daemon::StateWriter::kReplay;
  prov.learned_until_unix_ns = 1700000000123456789;
  prov.config_sha256[0] = 0xAB;
  prov.config_sha256[31] = 0xCD;
  daemon::set_provenance_version(prov, "0.1.0-this-is-cut-here");
  for (std::uint8_t mask = 0; mask <= daemon::learned_part::kAll; ++mask) {
    INFO("cleared parts " << int(mask));
    est::PipelineLearnedState s = state_for(7);
    daemon::clear_learned_parts(s, mask);
    const auto b = daemon::encode_learned_state(s, id, 7, prov);
    const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
    INFO(d.why);
    REQUIRE(d.ok);
    CHECK(daemon::learned_parts(d.state) == (daemon::learned_part::kAll & ~mask));
    CHECK(d.state.has_touchpoint == !(mask & daemon::learned_part::kTouchpoint));
    CHECK(d.state.has_table == !(mask & daemon::learned_part::kTable));
    CHECK(d.state.table.nodes_rpm == state_for(7).table.nodes_rpm);  // the axis stays
    if (!(mask & daemon::learned_part::kTable))
      CHECK(d.state.table.theta == state_for(7).table.theta);
    CHECK(d.file.provenance.writer == daemon::StateWriter::kReplay);
    CHECK(d.file.provenance.learned_until_unix_ns == prov.learned_until_unix_ns);
    CHECK(d.file.provenance.config_sha256 == prov.config_sha256);
    CHECK(std::string(d.file.provenance.tcestd_version.data()) == "0.1.0-this-is-c");
    CHECK(daemon::encode_learned_state_file(d.file) == b);
  }
  // No backstepping state saved: the block holds its defaults, whatever the struct held.
  {
    est::PipelineLearnedState s = state_for(7);
    s.has_backstepping = false;
    const auto b = daemon::encode_learned_state(s, id, 7, prov);
    const auto d = daemon::decode_learned_state(b.data(), b.size(), id);
    REQUIRE(d.ok);
    CHECK_FALSE(d.state.has_backstepping);
    CHECK(d.state.backstepping.theta_nm == 0.0);
  }
  // Values left in a part the parts byte calls absent: refused (not its one encoding).
  est::PipelineLearnedState s = state_for(7);
  daemon::clear_learned_parts(s, daemon::learned_part::kTouchpoint);
  auto b = daemon::encode_learned_state(s, id, 7, prov);
  b[daemon::kLearnedStateHeaderSize] = 1;  // theta's lowest byte
  auto put_crc = [&b] {
    for (int i = 0; i < 4; ++i) b[40 + i] = 0;
    const std::uint32_t crc = daemon::learned_state_crc(b.data(), b.size(), 5);
    for (int i = 0; i < 4; ++i) b[40 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  };
  put_crc();
  auto d = daemon::decode_learned_state(b.data(), b.size(), id);
  CHECK_FALSE(d.ok);
  CHECK(d.why.find("one encoding") != std::string::npos);
  // An unknown part bit or writer: refused.
  b = daemon::encode_learned_state(state_for(7), id, 7, prov);
  const std::size_t parts_at = b.size() - daemon::kProvenanceBlockSize;
  b[parts_at] |= 8;
  put_crc();
  d = daemon::decode_learned_state(b.data(), b.size(), id);
  CHECK_FALSE(d.ok);
  CHECK(d.why.find("parts byte") != std::string::npos);
  b = daemon::encode_learned_state(state_for(7), id, 7, prov);
  b[parts_at + 1] = 9;
  put_crc();
  d = daemon::decode_learned_state(b.data(), b.size(), id);
  CHECK_FALSE(d.ok);
  CHECK(d.why.find("writer") != std::string::npos);
}

TEST_CASE("the fuzz corpus holds a valid file of each schema, as this build writes them",
          "[state][corpus]") {
  // tests/fuzz/corpus/learned_state/: the seeds of fuzz_learned_state, made here. With
  // TCESTD_WRITE_STATE_SEEDS=DIR set this test writes them into DIR; otherwise it checks the
  // committed ones byte for byte, so an encoding that changes shows here first.
  const auto id = daemon::learned_state_identity("car", axis4());
  daemon::LearnedStateProvenance prov;
  prov.writer = daemon::StateWriter::kRun;
  prov.learned_until_unix_ns = 1700000000000000000;
  prov.config_sha256.fill(0x5A);
  daemon::set_provenance_version(prov, "0.1.0");
  const std::vector<std::uint8_t> now = daemon::encode_learned_state(state_for(5), id, 5, prov);
  const std::size_t pv = daemon::kProvenanceBlockSize;
  const std::size_t block = daemon::kBacksteppingBlockSize + pv;
  est::PipelineLearnedState cleared = state_for(5);
  daemon::clear_learned_parts(cleared, daemon::learned_part::kTouchpoint);
  const std::pair<const char*, std::vector<std::uint8_t>> seeds[] = {
      {"schema-1", as_schema(now, 1, block + 8)},
      {"schema-2", as_schema(now, 2, block)},
      {"schema-3", as_schema(now, 3, pv)},
      {"schema-4", as_schema(now, 4, pv)},
      {"schema-4-64-nodes",
       as_schema(daemon::encode_learned_state(state_for(9, est::kMaxTableNodes),
                                              daemon::learned_state_identity("van", {}), 9),
                 4, pv)},
      {"schema-5", now},
      {"schema-5-touchpoint-cleared", daemon::encode_learned_state(cleared, id, 5, prov)},
  };
  const char* out = std::getenv("TCESTD_WRITE_STATE_SEEDS");
  const std::string dir = out ? out : TCESTD_SOURCE_DIR "/tests/fuzz/corpus/learned_state";
  for (const auto& [name, bytes] : seeds) {
    INFO(name);
    const std::string path = dir + "/" + name;
    if (out) write_file(path, std::vector<char>(bytes.begin(), bytes.end()));
    const std::vector<char> file = read_file(path);
    CHECK(std::vector<std::uint8_t>(file.begin(), file.end()) == bytes);
    daemon::LearnedStateIdentity own;
    std::memcpy(&own.vehicle, bytes.data() + 24, 8);
    std::memcpy(&own.axis, bytes.data() + 32, 8);
    CHECK(daemon::decode_learned_state(bytes.data(), bytes.size(), own).ok);
  }
}

TEST_CASE("corrupt, incompatible or foreign files are moved aside, defaults used", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  est::AdaptiveTableParams other_axis = axis4();
  other_axis.nodes_rpm[3] = 20.0;
  struct Case {
    const char* name;
    void (*spoil)(std::vector<char>&);
    daemon::LearnedStateIdentity load_as;
    const char* why;
  };
  const Case cases[] = {
      {"truncated", [](std::vector<char>& b) { b.resize(b.size() - 9); }, id, "length"},
      {"truncated header", [](std::vector<char>& b) { b.resize(20); }, id, "truncated"},
      {"empty", [](std::vector<char>& b) { b.clear(); }, id, "truncated"},
      {"flipped bit", [](std::vector<char>& b) { b[70] = char(b[70] ^ 0x10); }, id, "CRC"},
      {"flipped header bit", [](std::vector<char>& b) { b[17] = char(b[17] ^ 1); }, id, "CRC"},
      {"wrong version", [](std::vector<char>& b) { b[8] = 99; }, id, "version"},
      {"bad magic", [](std::vector<char>& b) { b[0] = 'X'; }, id, "magic"},
      {"other node axis", [](std::vector<char>&) {},
       daemon::learned_state_identity("car", other_axis), "axis"},
      {"other vehicle", [](std::vector<char>&) {}, daemon::learned_state_identity("van", axis4()),
       "vehicle"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string dir = temp_dir();
    const std::string path = dir + "/learned.state";
    std::string err;
    REQUIRE(daemon::save_learned_state(path, state_for(3), id, 3, err));
    std::vector<char> b = read_file(path);
    c.spoil(b);
    write_file(path, b);
    const auto l = daemon::load_learned_state(path, c.load_as);
    CHECK(l.status == daemon::LearnedStateStatus::kMovedAside);
    CHECK(l.message.find(c.why) != std::string::npos);
    // Moved aside with a timestamped name, byte for byte; the path is free for a new save.
    REQUIRE_FALSE(l.moved_to.empty());
    CHECK(l.moved_to.find(".bad-") != std::string::npos);
    CHECK(read_file(l.moved_to) == b);
    CHECK(list_dir(dir).size() == 1);
    // A second bad file in the same second gets its own name: nothing is overwritten.
    write_file(path, b);
    const auto l2 = daemon::load_learned_state(path, c.load_as);
    CHECK(l2.moved_to != l.moved_to);
    CHECK(list_dir(dir).size() == 2);
    remove_dir(dir);
  }
}

TEST_CASE(
    "the temporary file never follows a link: a planted symbolic link is refused, the "
    "decoy and the old file unchanged",
    "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const std::string decoy = dir + "/decoy";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  REQUIRE(daemon::save_learned_state(path, state_for(1), id, 1, err));
  const std::vector<char> old = read_file(path);
  const std::vector<char> decoy_bytes = {'k', 'e', 'e', 'p'};
  write_file(decoy, decoy_bytes);
  REQUIRE(::symlink(decoy.c_str(), (path + ".tmp").c_str()) == 0);
  CHECK_FALSE(daemon::save_learned_state(path, state_for(2), id, 2, err));
  INFO(err);
  CHECK(err.find(path + ".tmp") == 0);
  CHECK(err.find("symbolic link") != std::string::npos);
  CHECK(err.find("remove it") != std::string::npos);
  CHECK(read_file(decoy) == decoy_bytes);
  CHECK(read_file(path) == old);
  struct stat st {};
  REQUIRE(::lstat((path + ".tmp").c_str(), &st) == 0);
  CHECK(S_ISLNK(st.st_mode));  // not ours to remove
  // A dangling link is refused as well: the exclusive open would otherwise create its target.
  std::remove((path + ".tmp").c_str());
  REQUIRE(::symlink((dir + "/created").c_str(), (path + ".tmp").c_str()) == 0);
  CHECK_FALSE(daemon::save_learned_state(path, state_for(2), id, 2, err));
  CHECK(::access((dir + "/created").c_str(), F_OK) != 0);
  CHECK(read_file(path) == old);
  remove_dir(dir);
}

TEST_CASE(
    "a leftover temporary file is removed and the save proceeds; a hard link there "
    "leaves its other name untouched",
    "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  // A crash between open and rename leaves a partial temporary file.
  write_file(path + ".tmp", {'h', 'a', 'l', 'f'});
  REQUIRE(daemon::save_learned_state(path, state_for(4), id, 4, err));
  auto l = daemon::load_learned_state(path, id);
  CHECK(l.status == daemon::LearnedStateStatus::kRestored);
  CHECK(consistent(l.state, 4));
  CHECK(list_dir(dir).size() == 1);
  // A second name of another file: unlink(2) removes the name, the file keeps its bytes.
  const std::string other = dir + "/other";
  const std::vector<char> other_bytes = {'o', 't', 'h', 'e', 'r'};
  write_file(other, other_bytes);
  REQUIRE(::link(other.c_str(), (path + ".tmp").c_str()) == 0);
  REQUIRE(daemon::save_learned_state(path, state_for(5), id, 5, err));
  CHECK(read_file(other) == other_bytes);
  l = daemon::load_learned_state(path, id);
  CHECK(consistent(l.state, 5));
  CHECK(list_dir(dir).size() == 2);
  remove_dir(dir);
}

TEST_CASE("check_state_dir: an existing folder writable by its owner only", "[state][path]") {
  const std::string dir = temp_dir();  // mkdtemp: 0700
  CHECK(daemon::check_state_dir(dir).empty());
  REQUIRE(::chmod(dir.c_str(), 0750) == 0);  // readable by others is fine
  CHECK(daemon::check_state_dir(dir).empty());
  for (const mode_t m : {mode_t(01777), mode_t(0777), mode_t(0770), mode_t(0702)}) {
    REQUIRE(::chmod(dir.c_str(), m) == 0);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", unsigned(m));
    const std::string e = daemon::check_state_dir(dir);
    INFO(e);
    CHECK(e == dir + ": group- or world-writable (mode " + mode +
                   "): a learned-state folder must be writable by its owner only; chmod go-w " +
                   dir + " or choose another folder");
  }
  REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  // A symbolic link to a folder is followed (systemd's DynamicUser= makes StateDirectory=
  // one): the folder it reaches is checked.
  const std::string target = temp_dir();
  const std::string link = dir + "/link";
  REQUIRE(::symlink(target.c_str(), link.c_str()) == 0);
  CHECK(daemon::check_state_dir(link).empty());
  REQUIRE(::chmod(target.c_str(), 01777) == 0);
  CHECK(daemon::check_state_dir(link).find("group- or world-writable (mode 1777)") !=
        std::string::npos);
  ::rmdir(target.c_str());
  // Not a folder, or none.
  write_file(dir + "/file", {'x'});
  CHECK(daemon::check_state_dir(dir + "/file") ==
        dir + "/file: a regular file, not a folder: learned state needs a folder");
  CHECK(daemon::check_state_dir(dir + "/absent").find(dir + "/absent: No such file") == 0);
  CHECK(daemon::check_state_dir("/dev/null").find("/dev/null: a character device") == 0);
  struct stat tmp {};
  if (::stat("/tmp", &tmp) == 0 && (tmp.st_mode & 022) != 0)
    CHECK(daemon::check_state_dir("/tmp").find("/tmp: group- or world-writable") == 0);
  if (::geteuid() == 0) {
    // Root writes anywhere; a folder another user owns is refused all the same.
    REQUIRE(::chown(dir.c_str(), 4242, 4242) == 0);
    CHECK(daemon::check_state_dir(dir).find("owned by uid 4242") != std::string::npos);
    REQUIRE(::chown(dir.c_str(), 0, 0) == 0);
  } else {
    REQUIRE(::chmod(dir.c_str(), 0500) == 0);
    CHECK(daemon::check_state_dir(dir).find("not writable by this user") != std::string::npos);
    REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  }
  remove_dir(dir);
}

TEST_CASE("check_state_path: a regular file or a free name, in a folder that passes",
          "[state][path]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  CHECK(daemon::check_state_path(path).empty());  // not there yet
  write_file(path, {'x'});
  CHECK(daemon::check_state_path(path).empty());
  const std::string expected =
      ": a learned-state file must be a regular file or a path that does not exist yet";
  CHECK(daemon::check_state_path("/dev/null") == "/dev/null: a character device" + expected);
  CHECK(daemon::check_state_path(dir) == dir + ": a folder" + expected);
  REQUIRE(::mkfifo((dir + "/fifo").c_str(), 0600) == 0);
  CHECK(daemon::check_state_path(dir + "/fifo") == dir + "/fifo: a fifo" + expected);
  // A symbolic link to anything, a regular file included: a save would replace the link.
  for (const std::string& to : {std::string("/dev/null"), dir, dir + "/fifo", path}) {
    INFO(to);
    const std::string link = dir + "/link";
    REQUIRE(::symlink(to.c_str(), link.c_str()) == 0);
    CHECK(daemon::check_state_path(link) == link + ": a symbolic link" + expected);
    std::remove(link.c_str());
  }
  // The folder: missing, a file, or open to others.
  CHECK(daemon::check_state_path(dir + "/absent/learned.state").find(dir + "/absent: ") == 0);
  CHECK(daemon::check_state_path(path + "/learned.state").find(path + ": a regular file") == 0);
  REQUIRE(::chmod(dir.c_str(), 01777) == 0);
  CHECK(daemon::check_state_path(path).find(dir + ": group- or world-writable (mode 1777)") == 0);
  REQUIRE(::chmod(dir.c_str(), 0700) == 0);
  CHECK(daemon::check_state_path("").find("empty") != std::string::npos);
  remove_dir(dir);
}

TEST_CASE("load_learned_state reads and moves aside regular files only", "[state][path]") {
  const std::string dir = temp_dir();
  const auto id = daemon::learned_state_identity("car", axis4());
  // A link to a bad file: neither read through nor moved; the link and its target stay.
  const std::string target = dir + "/target";
  write_file(target, {'b', 'a', 'd'});
  const std::string link = dir + "/link.state";
  REQUIRE(::symlink(target.c_str(), link.c_str()) == 0);
  auto l = daemon::load_learned_state(link, id);
  INFO(l.message);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.moved_to.empty());
  CHECK(l.message.find("a symbolic link") != std::string::npos);
  struct stat st {};
  REQUIRE(::lstat(link.c_str(), &st) == 0);
  CHECK(S_ISLNK(st.st_mode));
  CHECK(read_file(target) == std::vector<char>{'b', 'a', 'd'});
  // A folder and a fifo (whose open does not wait for a writer).
  const std::string sub = dir + "/sub.state";
  REQUIRE(::mkdir(sub.c_str(), 0700) == 0);
  l = daemon::load_learned_state(sub, id);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.message.find("a folder") != std::string::npos);
  const std::string fifo = dir + "/fifo.state";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  l = daemon::load_learned_state(fifo, id);
  CHECK(l.status == daemon::LearnedStateStatus::kDefaulted);
  CHECK(l.message.find("a fifo") != std::string::npos);
  CHECK(list_dir(dir).size() == 4);  // nothing moved aside
  ::rmdir(sub.c_str());
  remove_dir(dir);
}

TEST_CASE("the encoder writes into a fixed buffer and refuses one too small", "[state]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  std::array<std::uint8_t, daemon::kLearnedStateMaxSize> buf{};
  const std::size_t n = daemon::encode_learned_state(state_for(2), id, 2, buf.data(), buf.size());
  const std::vector<std::uint8_t> v = daemon::encode_learned_state(state_for(2), id, 2);
  REQUIRE(n == v.size());
  CHECK(std::equal(v.begin(), v.end(), buf.begin()));
  CHECK(daemon::encode_learned_state(state_for(2), id, 2, buf.data(), n - 1) == 0);
  // 64 nodes, the largest table, fits the live daemon's buffer exactly.
  CHECK(daemon::encode_learned_state(state_for(2, est::kMaxTableNodes), id, 2, buf.data(),
                                     buf.size()) == daemon::kLearnedStateMaxSize);
}

TEST_CASE("the estimators' own check rejects a state (R not positive definite)", "[state]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  est::AdaptiveTableParams p = axis4();
  const auto id = daemon::learned_state_identity("car", p);
  est::PipelineLearnedState s = state_for(1);
  s.table.r_diag[1] = -1.0;
  std::string err;
  REQUIRE(daemon::save_learned_state(path, s, id, 1, err));
  auto accept = [](const est::PipelineLearnedState& st, void* ctx) {
    est::AdaptiveTable t(*static_cast<est::AdaptiveTableParams*>(ctx));
    return t.set_state(st.table);
  };
  const auto l = daemon::load_learned_state(path, id, accept, &p);
  CHECK(l.status == daemon::LearnedStateStatus::kMovedAside);
  remove_dir(dir);
}

TEST_CASE("killer test: SIGKILL at random points never leaves a bad file", "[state][killer]") {
  const std::string dir = temp_dir();
  const std::string path = dir + "/learned.state";
  const auto id = daemon::learned_state_identity("car", axis4());
  std::string err;
  REQUIRE(daemon::save_learned_state(path, state_for(1), id, 1, err));
  std::uint64_t old_seq = 1;
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> delay_us(0, 3000);
  const auto t0 = std::chrono::steady_clock::now();
  int kills = 0, advanced = 0;
  for (int round = 0; round < 600; ++round) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      // The writer: the real save path, as fast as it goes, until killed.
      std::string e;
      for (std::uint64_t s = old_seq + 1;; ++s)
        daemon::save_learned_state(path, state_for(s), id, s, e);
    }
    ::usleep(static_cast<useconds_t>(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ++kills;
    const auto l = daemon::load_learned_state(path, id);
    INFO("round " << round << ": " << l.message);
    REQUIRE(l.status == daemon::LearnedStateStatus::kRestored);
    REQUIRE(l.sequence >= old_seq);            // the old state or a newer one, never older
    REQUIRE(consistent(l.state, l.sequence));  // and whole: never a mix of two
    if (l.sequence > old_seq) ++advanced;
    old_seq = l.sequence;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("killer test: " << kills << " kills in " << s << " s, the state advanced in " << advanced
                       << " rounds, last sequence " << old_seq);
  CHECK(advanced > 0);
  remove_dir(dir);
}

#include "tcestd/daemon/output_frames.hpp"

TEST_CASE("the friction frame sits at base_id + 5 and carries the table's outputs",
          "[state][can]") {
  config::OutputConfig oc;
  daemon::OutputFrames frames(oc);
  est::Outputs o;
  o.mu_table = 0.11234;
  o.mu_table_sd = 0.000321;
  o.t_c_table_nm = 412.5;
  o.t_c_fused_nm = -20.25;
  o.valid_bits = est::valid::kMuTable | est::valid::kTableTorque;  // fused not valid
  daemon::HealthCounters h;
  h.learned = daemon::LearnedStateStatus::kMovedAside;  // a file moved aside
  daemon::OutputFrameSet f{};
  frames.encode(o, h, f);
  CHECK(f[4].id == oc.base_id + 4);
  CHECK(f[5].id == oc.base_id + 5);
  CHECK(f[3].id == oc.base_id + 3);
  CHECK(frames.decode(f, "TcMuTable") == Approx(0.11234).margin(1e-5));
  CHECK(frames.decode(f, "TcMuTableSd") == Approx(0.000321).margin(1e-6));
  CHECK(frames.decode(f, "TcTorqueTable") == Approx(412.5));
  CHECK(std::isnan(frames.decode(f, "TcTorqueFused")));
  CHECK(frames.decode(f, "TcLearnedState") == 3.0);
}

TEST_CASE(
    "the live store: the writer thread saves the slot and a failed save is counted and the "
    "old file stays",
    "[state][store]") {
  config::Config c;
  c.vehicle_name = "car";
  c.pipeline.friction.table = axis4();
  const std::string dir = temp_dir();
  const std::string path = dir + "/" + daemon::kLearnedStateFileName;
  est::Pipeline p(c.pipeline);
  auto wait_idle = [](daemon::LearnedStateStore& s, std::uint64_t done) {
    for (int k = 0; k < 2000; ++k) {
      const auto r = s.report();
      if (r.saves + r.failures >= done) return r;
      ::usleep(1000);
    }
    return s.report();
  };
  {
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kDefaulted);  // no file yet
    REQUIRE(store.request(p));
    const auto r = wait_idle(store, 1);
    CHECK(r.saves == 1);
    CHECK_FALSE(r.last_failed);
    const auto id = daemon::learned_state_identity("car", axis4());
    const auto l = daemon::load_learned_state(path, id);
    CHECK(l.status == daemon::LearnedStateStatus::kRestored);
    CHECK(l.sequence == 1);
  }
  const std::vector<char> good = read_file(path);
  {
    // The temp file's name taken by a folder: refused, never removed, nothing replaces the
    // file.
    REQUIRE(::mkdir((path + ".tmp").c_str(), 0700) == 0);
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kRestored);
    for (;;)
      if (store.request(p)) break;
    const auto r = wait_idle(store, 1);
    CHECK(r.failures == 1);
    CHECK(r.last_failed);
    REQUIRE(r.last_error.step != nullptr);
    CHECK(std::string(r.last_error.step) == daemon::kSaveStepTmpNotFile);
    CHECK(read_file(path) == good);
    CHECK_FALSE(store.save_now(p, msg));  // the synchronous final save fails the same way
    INFO(msg);
    CHECK(msg.find(path + ".tmp: ") == 0);
    CHECK(msg.find("remove it") != std::string::npos);
    CHECK(msg.find("previous file is kept") != std::string::npos);
    CHECK(store.report().failures == 2);
    CHECK(read_file(path) == good);
    ::rmdir((path + ".tmp").c_str());
  }
  {
    // A symbolic link there, to a decoy: the writer thread refuses it, the decoy is kept.
    const std::string decoy = dir + "/decoy";
    write_file(decoy, {'d'});
    REQUIRE(::symlink(decoy.c_str(), (path + ".tmp").c_str()) == 0);
    daemon::LearnedStateStore store(dir, c);
    std::string msg;
    CHECK(store.load(p, msg) == daemon::LearnedStateStatus::kRestored);
    for (;;)
      if (store.request(p)) break;
    const auto r = wait_idle(store, 1);
    CHECK(r.failures == 1);
    REQUIRE(r.last_error.step != nullptr);
    CHECK(std::string(r.last_error.step) == daemon::kSaveStepTmpLink);
    CHECK(read_file(decoy) == std::vector<char>{'d'});
    CHECK(read_file(path) == good);
    std::remove((path + ".tmp").c_str());
    std::remove(decoy.c_str());
    // Removed, the next save goes through.
    for (;;)
      if (store.request(p)) break;
    CHECK(wait_idle(store, 2).saves == 1);
  }
  {
    daemon::LearnedStateStore none("", c);
    std::string msg;
    CHECK(none.load(p, msg) == daemon::LearnedStateStatus::kNone);
    CHECK_FALSE(none.request(p));
  }
  CHECK(daemon::live_state_dir("", "/var/lib/tcestd/can0:/var/lib/other") ==
        "/var/lib/tcestd/can0");
  CHECK(daemon::live_state_dir("/x", "/var/lib/tcestd/can0") == "/x");
  CHECK(daemon::live_state_dir("", nullptr).empty());
  remove_dir(dir);
}

#include "tcestd/estimators/pipeline.hpp"

TEST_CASE("the pipeline restores the backstepping's state only when it is the scheme", "[state]") {
  est::PipelineParams pp;
  pp.touchpoint.scheme = est::TouchpointScheme::kBackstepping;
  est::Pipeline a(pp);
  est::PipelineLearnedState s = a.learned_state();
  REQUIRE(s.has_backstepping);
  s.backstepping.theta_nm += 0.01;
  s.backstepping.samples = 123;
  s.backstepping.valid = true;
  est::Pipeline b(pp);
  REQUIRE(b.set_learned_state(s));
  CHECK(b.learned_state().backstepping.samples == 123);
  CHECK(b.learned_state().backstepping.theta_nm == s.backstepping.theta_nm);
  // A schema-2 file has none: the scheme keeps its prior.
  est::PipelineLearnedState old = s;
  old.has_backstepping = false;
  est::Pipeline c(pp);
  REQUIRE(c.set_learned_state(old));
  CHECK(c.learned_state().backstepping.samples == 0);
  // A bad one is refused as a whole: the table is not taken either.
  est::PipelineLearnedState bad = s;
  bad.backstepping.p_cov = -1.0;
  bad.engagements = 77;
  est::Pipeline d(pp);
  CHECK_FALSE(d.set_learned_state(bad));
  CHECK(d.learned_state().engagements == 0);
  // Under the adaptive scheme the backstepping's part is not applied.
  est::PipelineParams pa;
  est::Pipeline e(pa);
  REQUIRE(e.set_learned_state(s));
  CHECK(e.learned_state().backstepping.samples == 0);
}

TEST_CASE("JSON export and import give the same bytes, every schema and cleared part",
          "[state][json]") {
  const auto id = daemon::learned_state_identity("car", axis4());
  daemon::LearnedStateProvenance prov;
  prov.writer = daemon::StateWriter::kRun;
  prov.learned_until_unix_ns = -5;  // before 1970: the field is signed
  prov.config_sha256.fill(0xFE);
  daemon::set_provenance_version(prov, "v\"1\\");  // quote and backslash escaped
  auto round_trip = [](const std::vector<std::uint8_t>& bytes) {
    const auto d = daemon::decode_learned_state_file(bytes.data(), bytes.size());
    REQUIRE(d.ok);
    std::string doc, why;
    REQUIRE(daemon::learned_state_to_json(d.file, doc, why));
    daemon::LearnedStateFile back;
    std::string error;
    INFO(doc);
    REQUIRE(daemon::learned_state_from_json(doc, "x.json", back, error));
    CHECK(daemon::encode_learned_state_file(back) == bytes);
  };
  for (std::uint8_t mask = 0; mask <= daemon::learned_part::kAll; ++mask) {
    est::PipelineLearnedState s = state_for(3, 7);
    s.table.theta[1] = -0.0;            // the sign of zero survives
    s.touchpoint.theta_nm = 0.1 + 0.2;  // a double whose shortest form has 17 digits
    daemon::clear_learned_parts(s, mask);
    round_trip(daemon::encode_learned_state(s, id, 3, prov));
  }
  const auto now = daemon::encode_learned_state(state_for(5), id, 5, prov);
  const std::size_t bs = daemon::kBacksteppingBlockSize, pv = daemon::kProvenanceBlockSize;
  round_trip(as_schema(now, 4, pv));
  round_trip(as_schema(now, 3, pv));
  round_trip(as_schema(now, 2, bs + pv));
  round_trip(as_schema(now, 1, bs + pv + 8));
  // A value without a JSON number is not exported.
  daemon::LearnedStateFile f;
  f.id = id;
  f.state = state_for(5);
  f.state.table.theta[2] = std::numeric_limits<double>::infinity();
  std::string doc, why;
  CHECK_FALSE(daemon::learned_state_to_json(f, doc, why));
  CHECK(why == "table.mu is not finite: JSON has no number for it");
}

TEST_CASE("JSON import: each failure at its line and column, nothing else accepted",
          "[state][json]") {
  auto error_of = [](const std::string& text) {
    daemon::LearnedStateFile f;
    std::string error;
    CHECK_FALSE(daemon::learned_state_from_json(text, "x.json", f, error));
    return error;
  };
  CHECK(error_of("") == "x.json:1:1: expected a value, got the end of the file");
  CHECK(error_of("{\n  \"format\": 1\n}") ==
        "x.json:1:1: the document: missing key \"format_version\"");
  CHECK(error_of("{\"bogus\": 1}").rfind("x.json:1:2: the document: unknown key \"bogus\"", 0) ==
        0);
  CHECK(error_of("[01]") ==
        "x.json:1:3: expected no leading zero (JSON numbers are decimal), got '1'");
  CHECK(error_of("{} x") ==
        "x.json:1:4: expected the end of the document after its one value, got 'x'");
  CHECK(error_of("\"\\ud800\"") ==
        "x.json:1:8: expected the low surrogate (\\uDC00-\\uDFFF) of the pair, got '\"'");
  CHECK(error_of("\"a\tb\"").find("control character") != std::string::npos);
  CHECK(error_of(std::string(17, '[') + std::string(17, ']')) ==
        "x.json:1:17: expected at most 16 levels of nesting, got '['");
  // A whole document with one value changed: its place and what was expected.
  const auto id = daemon::learned_state_identity("car", axis4());
  const auto b = daemon::encode_learned_state(state_for(5), id, 5);
  const auto d = daemon::decode_learned_state_file(b.data(), b.size());
  REQUIRE(d.ok);
  std::string doc, why;
  REQUIRE(daemon::learned_state_to_json(d.file, doc, why));
  auto changed = [&doc](const std::string& from, const std::string& to) {
    std::string t = doc;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  CHECK(error_of(changed("\"valid\": true", "\"valid\": 1"))
            .find("touchpoint.adaptive.valid: expected true or false, got a number") !=
        std::string::npos);
  CHECK(error_of(changed("\"writer\": \"unknown\"", "\"writer\": \"me\""))
            .find("provenance.writer: expected one of") != std::string::npos);
  CHECK(error_of(changed("\"schema\": 5", "\"schema\": 4"))
            .find("provenance: expected null: schema 4 records none") != std::string::npos);
  CHECK(error_of(changed("\"tcestd_version\": \"\"", "\"tcestd_version\": \"\\u00e9\""))
            .find("expected at most 15 printable ASCII characters") != std::string::npos);
}
