// The learned-state file as JSON: export and import give the same bytes, each failure at its
// line and column.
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
