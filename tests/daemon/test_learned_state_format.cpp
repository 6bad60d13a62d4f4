// The learned-state file's format: round trip, any single flipped bit, every schema, the one
// encoding per state, the fuzz corpus.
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

#include "learned_state_fixtures.hpp"

using namespace tcestd;
using namespace fixture;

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
